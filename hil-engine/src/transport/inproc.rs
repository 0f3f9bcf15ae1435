//! In-process transport: the controller host runs inside `send`, and its
//! replies wait in a queue for `recv`. Fully deterministic.

use super::{LinkError, LinkStats, Port, PortInfo};
use crate::host::ControllerHost;
use protocol::CanFrame;
use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;
use std::time::{Duration, Instant};

/// The controllers and the frames they sent that the plant has not read.
struct Shared {
    host: ControllerHost,
    queue: VecDeque<CanFrame>,
    /// The controllers' time on the frames that run their ticks, when measured.
    ticks: Option<Duration>,
}

/// The plant's end of an in-process link to a [`ControllerHost`].
pub struct InprocPort {
    shared: Rc<RefCell<Shared>>,
    stats: LinkStats,
}

/// The in-process controllers as the plant's side reaches them: power-cycles
/// one (fault injection: a brown-out of one leg's board), times their ticks
/// (`hil bench`); only this transport can reach its controllers.
#[derive(Clone)]
pub struct InprocHandle(Rc<RefCell<Shared>>);

impl InprocHandle {
    /// Reboots leg `leg`'s node; its boot-up frames are queued for the plant.
    pub fn reset(&self, leg: u8) -> Result<(), LinkError> {
        let mut s = self.0.borrow_mut();
        let Shared { host, queue, .. } = &mut *s;
        if host.reboot(leg, |f| queue.push_back(f)) {
            Ok(())
        } else {
            Err(LinkError::Io(format!(
                "no controller for leg {leg} in this process"
            )))
        }
    }

    /// From now on, times the controllers' work on each Sensor frame: the
    /// node's parse, its tick (planner, IK, the law, the force cascade) and
    /// the frames it answers with.
    pub fn time_ticks(&self) {
        self.0.borrow_mut().ticks.get_or_insert(Duration::ZERO);
    }

    /// The controllers' time on their ticks since [`InprocHandle::time_ticks`].
    pub fn tick_time(&self) -> Option<Duration> {
        self.0.borrow().ticks
    }
}

impl InprocPort {
    /// Links the plant to `host`.
    pub fn new(host: ControllerHost) -> Self {
        Self {
            shared: Rc::new(RefCell::new(Shared {
                host,
                queue: VecDeque::new(),
                ticks: None,
            })),
            stats: LinkStats::default(),
        }
    }

    /// The handle to this link's controllers.
    pub fn handle(&self) -> InprocHandle {
        InprocHandle(self.shared.clone())
    }
}

impl Port for InprocPort {
    fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        let mut s = self.shared.borrow_mut();
        let Shared { host, queue, ticks } = &mut *s;
        for f in frames {
            self.stats.frames_out += 1;
            self.stats.bytes_out += u64::from(f.len());
            let sensor = || {
                protocol::id::unpack(f.raw_id())
                    .is_ok_and(|(func, _)| func == protocol::Function::Sensor)
            };
            match ticks {
                Some(spent) if sensor() => {
                    let t0 = Instant::now();
                    host.handle(f, |reply| queue.push_back(reply));
                    *spent += t0.elapsed();
                }
                _ => host.handle(f, |reply| queue.push_back(reply)),
            }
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
            withheld_commands: 0,
        }
    }
}
