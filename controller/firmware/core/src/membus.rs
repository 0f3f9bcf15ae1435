//! An in-memory CAN bus for host tests (feature `std`): controllers
//! ([`MemCan`]) that implement `embedded_can::nb::Can` and
//! [`AcceptanceFilters`] like a bxCAN or FDCAN does, a receive FIFO and
//! transmit mailboxes of a chosen depth, and a bus ([`MemBus`]) that moves
//! one frame per [`MemBus::step`]: the lowest identifier waiting in any
//! mailbox wins arbitration and every other controller whose filters pass
//! it receives it (a full receive FIFO loses it and reports an overrun, as
//! the hardware does). A controller does not receive its own frames.
//! Deterministic and single-threaded: the test decides when the RX
//! interrupts and the tick work run.

use crate::filter::{AcceptanceFilters, FilterError};
use embedded_can::ErrorKind;
use protocol::id::Acceptance;
use protocol::CanFrame;
use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

/// The receive error of a [`MemCan`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MemError {
    /// Frames were lost because the receive FIFO was full.
    Overrun,
}

impl embedded_can::Error for MemError {
    fn kind(&self) -> ErrorKind {
        ErrorKind::Overrun
    }
}

struct Port {
    filters: Option<Vec<Acceptance>>,
    filter_room: usize,
    rx: VecDeque<CanFrame>,
    rx_depth: usize,
    tx: Vec<CanFrame>,
    tx_depth: usize,
    overrun: bool,
    overruns: u64,
}

#[derive(Default)]
struct Bus {
    ports: Vec<Port>,
    frames: u64,
}

/// The bus: shared by the controllers attached to it.
#[derive(Clone, Default)]
pub struct MemBus {
    bus: Rc<RefCell<Bus>>,
}

/// One controller on a [`MemBus`].
pub struct MemCan {
    bus: Rc<RefCell<Bus>>,
    index: usize,
}

impl MemBus {
    /// An empty bus.
    pub fn new() -> Self {
        Self::default()
    }

    /// Attaches a controller with a receive FIFO of `rx_depth` frames,
    /// `tx_depth` transmit mailboxes and room for `filter_room` filter
    /// entries; it receives every frame until its filters are set.
    pub fn attach(&self, rx_depth: usize, tx_depth: usize, filter_room: usize) -> MemCan {
        let mut b = self.bus.borrow_mut();
        b.ports.push(Port {
            filters: None,
            filter_room,
            rx: VecDeque::new(),
            rx_depth,
            tx: Vec::new(),
            tx_depth,
            overrun: false,
            overruns: 0,
        });
        MemCan {
            bus: self.bus.clone(),
            index: b.ports.len() - 1,
        }
    }

    /// One frame time: arbitration among every waiting mailbox, then
    /// delivery. Returns the frame that went on the bus and its sender.
    pub fn step(&self) -> Option<(usize, CanFrame)> {
        let mut b = self.bus.borrow_mut();
        let (sender, slot) = b
            .ports
            .iter()
            .enumerate()
            .flat_map(|(p, port)| port.tx.iter().enumerate().map(move |(i, f)| (p, i, f)))
            .min_by_key(|(p, i, f)| (f.raw_id(), *p, *i))
            .map(|(p, i, _)| (p, i))?;
        let frame = b.ports[sender].tx.remove(slot);
        b.frames += 1;
        for (p, port) in b.ports.iter_mut().enumerate() {
            if p == sender {
                continue;
            }
            let pass = port
                .filters
                .as_ref()
                .is_none_or(|fs| fs.iter().any(|a| a.passes(frame.raw_id())));
            if !pass {
                continue;
            }
            if port.rx.len() < port.rx_depth {
                port.rx.push_back(frame);
            } else {
                port.overrun = true;
                port.overruns += 1;
            }
        }
        Some((sender, frame))
    }

    /// True when no mailbox holds a frame.
    pub fn idle(&self) -> bool {
        self.bus.borrow().ports.iter().all(|p| p.tx.is_empty())
    }

    /// Frames that went on the bus so far.
    pub fn frames(&self) -> u64 {
        self.bus.borrow().frames
    }
}

impl MemCan {
    /// Frames this controller lost to a full receive FIFO.
    pub fn overruns(&self) -> u64 {
        self.bus.borrow().ports[self.index].overruns
    }

    /// Frames waiting in the receive FIFO.
    pub fn rx_pending(&self) -> usize {
        self.bus.borrow().ports[self.index].rx.len()
    }

    /// The filters programmed (None: accepts everything).
    pub fn filters(&self) -> Option<Vec<Acceptance>> {
        self.bus.borrow().ports[self.index].filters.clone()
    }
}

impl embedded_can::nb::Can for MemCan {
    type Frame = CanFrame;
    type Error = MemError;

    fn transmit(&mut self, frame: &CanFrame) -> nb::Result<Option<CanFrame>, MemError> {
        let mut b = self.bus.borrow_mut();
        let port = &mut b.ports[self.index];
        if port.tx.len() < port.tx_depth {
            port.tx.push(*frame);
            return Ok(None);
        }
        // As bxCAN: a full set of mailboxes gives up its lowest-priority
        // frame for a higher-priority one.
        let (i, worst) = port
            .tx
            .iter()
            .enumerate()
            .max_by_key(|(_, f)| f.raw_id())
            .map(|(i, f)| (i, *f))
            .ok_or(nb::Error::WouldBlock)?;
        if worst.raw_id() > frame.raw_id() {
            port.tx[i] = *frame;
            Ok(Some(worst))
        } else {
            Err(nb::Error::WouldBlock)
        }
    }

    fn receive(&mut self) -> nb::Result<CanFrame, MemError> {
        let mut b = self.bus.borrow_mut();
        let port = &mut b.ports[self.index];
        if port.overrun {
            port.overrun = false;
            return Err(nb::Error::Other(MemError::Overrun));
        }
        port.rx.pop_front().ok_or(nb::Error::WouldBlock)
    }
}

impl AcceptanceFilters for MemCan {
    fn set_filters(&mut self, entries: &[Acceptance]) -> Result<(), FilterError> {
        let mut b = self.bus.borrow_mut();
        let port = &mut b.ports[self.index];
        if entries.len() > port.filter_room {
            return Err(FilterError::NoRoom {
                need: entries.len(),
                have: port.filter_room,
            });
        }
        port.filters = Some(entries.to_vec());
        Ok(())
    }
}
