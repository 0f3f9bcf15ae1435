//! Batches in, replies out: the firmware's whole job, free of hardware.
//! Every frame of a received batch goes to every node (as the host's
//! `ControllerHost` does) and all replies leave as one batch with the
//! received tick. Each node's share of the work is counted in SysTick counts
//! (one controller tick per leg per sensor batch), and so is the whole batch.

use crate::meter::{self, Histogram};
use crate::LEGS;
use controller::node::{Node, NodeSettings};
use protocol::serial::{encode, Batch, MAX_WIRE};
use protocol::PLANT;

/// Bins of the per-leg histograms (one SysTick count each: 40 instructions).
pub const LEG_BINS: usize = 1024;
/// Bins of the per-batch histogram.
pub const BATCH_BINS: usize = 4096;

/// The counts of one run, per leg and per batch.
pub struct Counts {
    /// Per leg: SysTick counts of one controller tick (the node handling
    /// every frame of a batch that held its sensor frame).
    pub leg: [Histogram<LEG_BINS>; LEGS],
    /// SysTick counts of one sensor batch: all nodes plus encoding the reply
    /// (UART time excluded: it depends on the host).
    pub batch: Histogram<BATCH_BINS>,
}

/// The six leg nodes and their counters.
pub struct Engine {
    nodes: heapless::Vec<Node, LEGS>,
    wire: [u8; MAX_WIRE],
    reply: Batch,
    /// Instruction counts so far.
    pub counts: Counts,
    /// Batches handled.
    pub batches: u32,
    /// Reply batches that could not be encoded (never expected).
    pub encode_errors: u32,
}

impl Engine {
    /// An engine with no nodes yet (const and all zero, so it lives in
    /// .bss without being built on the stack first).
    pub const fn new() -> Self {
        Self {
            nodes: heapless::Vec::new(),
            wire: [0; MAX_WIRE],
            reply: Batch {
                tick: 0,
                frames: heapless::Vec::new(),
            },
            counts: Counts {
                leg: [const { Histogram::new() }; LEGS],
                batch: Histogram::new(),
            },
            batches: 0,
            encode_errors: 0,
        }
    }

    /// Creates the nodes for legs 1..=6 with the host's default settings
    /// (2 kHz, zero torque in fault, latched recovery), one at a time.
    pub fn boot(&mut self) {
        self.nodes.clear();
        for leg in 1..=LEGS as u8 {
            // LEGS nodes fit by construction; push cannot fail.
            let _ = self.nodes.push(Node::new(leg, NodeSettings::default()));
        }
    }

    /// Handles one batch; `send` gets the encoded reply packets (none if no node replied).
    pub fn on_batch(&mut self, batch: &Batch, send: &mut dyn FnMut(&[u8])) {
        let t_batch = meter::now();
        self.batches = self.batches.wrapping_add(1);
        self.reply.tick = batch.tick;
        self.reply.frames.clear();
        let mut ticked = false;
        for (i, node) in self.nodes.iter_mut().enumerate() {
            let leg = node.leg();
            let before = node.counters().ticks;
            let t0 = meter::now();
            // The acceptance filter a CAN controller would apply: only frames
            // from the plant to everyone or to this leg reach the node (the
            // node ignores all others anyway, so replies are unchanged).
            for f in batch
                .frames
                .iter()
                .filter(|f| addressed_to(f.raw_id(), leg))
            {
                for r in node.handle(f) {
                    if self.reply.frames.push(r).is_err() {
                        flush(
                            &mut self.reply,
                            &mut self.wire,
                            &mut self.encode_errors,
                            send,
                        );
                        let _ = self.reply.frames.push(r);
                    }
                }
            }
            let d = meter::elapsed(t0, meter::now());
            if node.counters().ticks != before {
                if let Some(h) = self.counts.leg.get_mut(i) {
                    h.record(d);
                }
                ticked = true;
            }
        }
        let n = encode(&self.reply, &mut self.wire);
        if ticked {
            self.counts
                .batch
                .record(meter::elapsed(t_batch, meter::now()));
        }
        match n {
            Ok(n) if !self.reply.frames.is_empty() => send(&self.wire[..n]),
            Ok(_) => {}
            Err(_) => self.encode_errors = self.encode_errors.wrapping_add(1),
        }
    }
}

impl Default for Engine {
    fn default() -> Self {
        Self::new()
    }
}

/// True for frames with node field `leg` or the plant's (broadcast) node.
fn addressed_to(raw_id: u16, leg: u8) -> bool {
    protocol::id::unpack(raw_id).is_ok_and(|(_, node)| node == leg || node == PLANT)
}

fn flush(reply: &mut Batch, wire: &mut [u8], errors: &mut u32, send: &mut dyn FnMut(&[u8])) {
    match encode(reply, wire) {
        Ok(n) => send(&wire[..n]),
        Err(_) => *errors = errors.wrapping_add(1),
    }
    reply.frames.clear();
}
