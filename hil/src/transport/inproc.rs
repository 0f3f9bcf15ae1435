//! In-process transport: the controller host runs inside `send`, and its
//! replies wait in a queue for `recv`. Fully deterministic.

use super::{LinkError, LinkStats, Port};
use crate::host::ControllerHost;
use protocol::CanFrame;
use std::collections::VecDeque;
use std::time::Instant;

/// The plant's end of an in-process link to a [`ControllerHost`].
pub struct InprocPort {
    host: ControllerHost,
    queue: VecDeque<CanFrame>,
    stats: LinkStats,
}

impl InprocPort {
    /// Links the plant to `host`.
    pub fn new(host: ControllerHost) -> Self {
        Self {
            host,
            queue: VecDeque::new(),
            stats: LinkStats::default(),
        }
    }

    /// The controller host (for tests that look inside).
    pub fn host(&self) -> &ControllerHost {
        &self.host
    }
}

impl Port for InprocPort {
    fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        for f in frames {
            self.stats.frames_out += 1;
            self.stats.bytes_out += u64::from(f.len());
            let queue = &mut self.queue;
            self.host.handle(f, |reply| queue.push_back(reply));
        }
        Ok(())
    }

    fn recv(&mut self, _deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        for f in self.queue.drain(..) {
            self.stats.frames_in += 1;
            self.stats.bytes_in += u64::from(f.len());
            out.push(f);
        }
        Ok(())
    }

    fn iface(&self) -> &str {
        "can0"
    }

    fn reset_node(&mut self, leg: u8) -> Result<(), LinkError> {
        let queue = &mut self.queue;
        if self.host.reboot(leg, |f| queue.push_back(f)) {
            Ok(())
        } else {
            Err(LinkError::Io(format!(
                "no controller for leg {leg} in this process"
            )))
        }
    }

    fn quiescent(&self) -> bool {
        self.queue.is_empty()
    }

    fn stats(&self) -> LinkStats {
        self.stats
    }
}
