//! Frames in, replies out: the firmware's whole job, free of hardware.
//!
//! The engine holds the leg nodes one controller serves (six in the QEMU
//! image, one on a board of a robot with a controller per leg). Over a
//! serial link every frame of a received batch goes to every node and all
//! replies leave as one batch with the received tick ([`Engine::on_batch`]);
//! over CAN each frame is handled as it arrives and every reply is sent at
//! once ([`Engine::on_frame`]). Each node's share of the work is counted on
//! the meter `M` (one controller tick per leg per sensor frame), and so is
//! each serial batch.

use crate::meter::{elapsed, Histogram, Meter};
use controller::node::{Node, NodeSettings};
use core::marker::PhantomData;
use protocol::serial::{encode, Batch, MAX_WIRE};
use protocol::{CanFrame, PLANT};

/// Bins of the per-leg histograms.
pub const LEG_BINS: usize = 1024;
/// Bins of the per-batch histogram.
pub const BATCH_BINS: usize = 4096;

/// The counts of one run, per leg and per batch.
pub struct Counts<M: Meter, const LEGS: usize> {
    /// Per leg: meter counts of one controller tick (the node handling
    /// every frame of a batch, or the one frame, that made it tick).
    pub leg: [Histogram<LEG_BINS, M>; LEGS],
    /// Meter counts of one sensor batch: all nodes plus encoding the reply
    /// (link time excluded: it depends on the host). Serial links only.
    pub batch: Histogram<BATCH_BINS, M>,
}

/// Why the engine could not start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BootError {
    /// More legs than the engine has room for.
    TooManyLegs,
    /// A leg number outside 1..=`protocol::MAX_LEGS`, or listed twice.
    BadLeg(u8),
}

/// The leg nodes of one controller and their counters.
pub struct Engine<M: Meter, const LEGS: usize> {
    nodes: heapless::Vec<Node, LEGS>,
    wire: [u8; MAX_WIRE],
    reply: Batch,
    /// Counts so far.
    pub counts: Counts<M, LEGS>,
    /// Serial batches handled.
    pub batches: u32,
    /// CAN frames handled.
    pub frames: u32,
    /// Reply frames produced.
    pub replies: u32,
    /// Reply batches that could not be encoded (never expected).
    pub encode_errors: u32,
    meter: PhantomData<M>,
}

impl<M: Meter, const LEGS: usize> Engine<M, LEGS> {
    /// An engine with no nodes yet (const and all zero bytes, so a static
    /// one lives in .bss: no flash copy, not built on the stack first).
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
            frames: 0,
            replies: 0,
            encode_errors: 0,
            meter: PhantomData,
        }
    }

    /// Creates a node for every leg of `legs` with `settings`, one at a time
    /// (the nodes are built in place, not on the stack).
    pub fn boot(&mut self, legs: &[u8], settings: NodeSettings) -> Result<(), BootError> {
        if legs.len() > LEGS {
            return Err(BootError::TooManyLegs);
        }
        self.nodes.clear();
        for (i, &leg) in legs.iter().enumerate() {
            if leg == PLANT || leg > protocol::MAX_LEGS || legs[..i].contains(&leg) {
                self.nodes.clear();
                return Err(BootError::BadLeg(leg));
            }
            self.nodes
                .push(Node::new(leg, settings))
                .map_err(|_| BootError::TooManyLegs)?;
        }
        Ok(())
    }

    /// The nodes.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// Handles one CAN frame: every node it is addressed to handles it, and
    /// each reply goes to `send` as soon as that node is done (lockstep: the
    /// sensor frame runs the tick).
    pub fn on_frame(&mut self, frame: &CanFrame, send: &mut impl FnMut(CanFrame)) {
        self.frame_to_nodes(frame, send, Node::handle);
    }

    /// As [`Engine::on_frame`] for a free-running firmware: the nodes hold
    /// the sensor frame's sample for [`Engine::tick_at`] (`Node::handle_held`).
    pub fn on_frame_held(&mut self, frame: &CanFrame, send: &mut impl FnMut(CanFrame)) {
        self.frame_to_nodes(frame, send, Node::handle_held);
    }

    /// Every node runs tick `k` of the timer schedule (`Node::tick_at`); the
    /// work of each configured node is counted and its replies go to `send`.
    pub fn tick_at(&mut self, k: u32, send: &mut impl FnMut(CanFrame)) {
        for (i, node) in self.nodes.iter_mut().enumerate() {
            let configured = node.controller().is_some();
            let t0 = M::now();
            let replies = node.tick_at(k);
            let d = elapsed::<M>(t0, M::now());
            if configured {
                if let Some(h) = self.counts.leg.get_mut(i) {
                    h.record(d);
                }
            }
            for r in replies {
                self.replies = self.replies.wrapping_add(1);
                send(r);
            }
        }
    }

    #[inline(always)]
    fn frame_to_nodes(
        &mut self,
        frame: &CanFrame,
        send: &mut impl FnMut(CanFrame),
        handle: impl Fn(&mut Node, &CanFrame) -> controller::node::Replies,
    ) {
        self.frames = self.frames.wrapping_add(1);
        for (i, node) in self.nodes.iter_mut().enumerate() {
            if !addressed_to(frame.raw_id(), node.leg()) {
                continue;
            }
            let before = node.counters().ticks;
            let t0 = M::now();
            let replies = handle(node, frame);
            let d = elapsed::<M>(t0, M::now());
            if node.counters().ticks != before {
                if let Some(h) = self.counts.leg.get_mut(i) {
                    h.record(d);
                }
            }
            for r in replies {
                self.replies = self.replies.wrapping_add(1);
                send(r);
            }
        }
    }

    /// Handles one serial batch; `send` gets the encoded reply packets (none if no node replied).
    pub fn on_batch(&mut self, batch: &Batch, send: &mut dyn FnMut(&[u8])) {
        let t_batch = M::now();
        self.batches = self.batches.wrapping_add(1);
        self.reply.tick = batch.tick;
        self.reply.frames.clear();
        let mut ticked = false;
        for (i, node) in self.nodes.iter_mut().enumerate() {
            let leg = node.leg();
            let before = node.counters().ticks;
            let t0 = M::now();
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
            let d = elapsed::<M>(t0, M::now());
            if node.counters().ticks != before {
                if let Some(h) = self.counts.leg.get_mut(i) {
                    h.record(d);
                }
                ticked = true;
            }
        }
        self.replies = self.replies.wrapping_add(self.reply.frames.len() as u32);
        let n = encode(&self.reply, &mut self.wire);
        if ticked {
            self.counts.batch.record(elapsed::<M>(t_batch, M::now()));
        }
        match n {
            Ok(n) if !self.reply.frames.is_empty() => send(&self.wire[..n]),
            Ok(_) => {}
            Err(_) => self.encode_errors = self.encode_errors.wrapping_add(1),
        }
    }
}

impl<M: Meter, const LEGS: usize> Default for Engine<M, LEGS> {
    fn default() -> Self {
        Self::new()
    }
}

/// True for frames with node field `leg` or the plant's (broadcast) node.
#[inline]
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
