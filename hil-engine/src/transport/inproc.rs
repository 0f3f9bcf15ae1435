//! In-process transport: the controller host runs inside `send`, and its
//! replies wait in a queue for `recv`. Fully deterministic.

use super::{LinkError, LinkStats, Port, PortInfo};
use crate::host::ControllerHost;
use protocol::CanFrame;
use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;
use std::time::Instant;

/// The controllers and the frames they sent that the plant has not read.
struct Shared {
    host: ControllerHost,
    queue: VecDeque<CanFrame>,
}

/// The plant's end of an in-process link to a [`ControllerHost`].
pub struct InprocPort {
    shared: Rc<RefCell<Shared>>,
    stats: LinkStats,
}

/// Power-cycles a controller of an in-process link (fault injection: a
/// brown-out of one leg's board); only this transport can reach them.
#[derive(Clone)]
pub struct ResetHandle(Rc<RefCell<Shared>>);

impl ResetHandle {
    /// Reboots leg `leg`'s node; its boot-up frames are queued for the plant.
    pub fn reset(&self, leg: u8) -> Result<(), LinkError> {
        let mut s = self.0.borrow_mut();
        let Shared { host, queue } = &mut *s;
        if host.reboot(leg, |f| queue.push_back(f)) {
            Ok(())
        } else {
            Err(LinkError::Io(format!(
                "no controller for leg {leg} in this process"
            )))
        }
    }
}

impl InprocPort {
    /// Links the plant to `host`.
    pub fn new(host: ControllerHost) -> Self {
        Self {
            shared: Rc::new(RefCell::new(Shared {
                host,
                queue: VecDeque::new(),
            })),
            stats: LinkStats::default(),
        }
    }

    /// The handle that power-cycles this link's controllers.
    pub fn reset_handle(&self) -> ResetHandle {
        ResetHandle(self.shared.clone())
    }
}

impl Port for InprocPort {
    fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        let mut s = self.shared.borrow_mut();
        let Shared { host, queue } = &mut *s;
        for f in frames {
            self.stats.frames_out += 1;
            self.stats.bytes_out += u64::from(f.len());
            host.handle(f, |reply| queue.push_back(reply));
        }
        Ok(())
    }

    fn recv(&mut self, _deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        for f in self.shared.borrow_mut().queue.drain(..) {
            self.stats.frames_in += 1;
            self.stats.bytes_in += u64::from(f.len());
            out.push(f);
        }
        Ok(())
    }

    fn info(&self) -> PortInfo<'_> {
        PortInfo {
            iface: "can0",
            stats: self.stats,
            quiescent: self.shared.borrow().queue.is_empty(),
        }
    }
}
