//! The configuration exchange: the plant's frames and the leg's assembler.
//!
//! Plant: `params.to_frames(node)` yields PARAM_COUNT Config frames then one
//! ConfigCommit(hash, count). Leg: [`ConfigAssembler::push`] every frame; at the
//! commit it returns a [`Commit`] with the parameters (or why not) and the
//! [`AckRepr`] to send back. The plant accepts the leg when the ack is
//! `Accepted` with the hash it sent.

use crate::error::Error;
use crate::frame::CanFrame;
use crate::id::Function;
use crate::message::Message;
use crate::params::{raw_hash, LegParams, Param, PARAM_COUNT};
use crate::wire::config::{AckRepr, AckResult, CommitRepr, ConfigRepr};

impl LegParams {
    /// The Config frames then the ConfigCommit for leg `node` (checked as the leg would).
    pub fn to_frames(&self, node: u8) -> Result<impl Iterator<Item = CanFrame>, Error> {
        let raw = self.to_raw();
        LegParams::from_raw(node, &raw)?;
        // Every id/value is valid now, so emit cannot fail; failures are filtered, not unwrapped.
        let params = Param::ALL.into_iter().map(move |param| {
            Message::Config(ConfigRepr {
                param,
                raw: raw[param as usize],
            })
        });
        let commit = Message::ConfigCommit(CommitRepr {
            hash: raw_hash(&raw),
            count: PARAM_COUNT as u8,
        });
        Ok(params
            .chain(core::iter::once(commit))
            .filter_map(move |m| m.emit(node).ok()))
    }

    /// True when `ack` accepts exactly these parameters.
    pub fn acked_by(&self, ack: &AckRepr) -> bool {
        ack.result == AckResult::Accepted && ack.hash == self.hash()
    }
}

/// Why a committed parameter set was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigError {
    /// This parameter never arrived.
    Missing(Param),
    /// The commit announced another parameter count.
    CountMismatch {
        /// Count in the commit.
        sent: u8,
    },
    /// A value was refused (the inner error names the parameter).
    BadValue(Error),
    /// The hash over what arrived differs from the commit's.
    HashMismatch {
        /// Hash in the commit.
        sent: u32,
        /// Hash over what arrived.
        computed: u32,
    },
}

/// The outcome of a ConfigCommit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Commit {
    /// The acknowledgement to send to the plant.
    pub ack: AckRepr,
    /// The parameters, if accepted.
    pub params: Result<LegParams, ConfigError>,
}

/// Collects Config frames for one leg until a ConfigCommit.
#[derive(Debug, Clone, Copy)]
pub struct ConfigAssembler {
    node: u8,
    raw: [u32; PARAM_COUNT],
    received: u32,
}

impl ConfigAssembler {
    /// An empty assembler for leg `node`.
    pub const fn new(node: u8) -> ConfigAssembler {
        ConfigAssembler {
            node,
            raw: [0; PARAM_COUNT],
            received: 0,
        }
    }

    /// Forgets everything received.
    pub fn reset(&mut self) {
        *self = ConfigAssembler::new(self.node);
    }

    /// Takes any frame: config frames for this node are used, others ignored (`Ok(None)`).
    ///
    /// A malformed config frame for this node is an `Err` (and is otherwise ignored).
    pub fn push(&mut self, frame: &CanFrame) -> Result<Option<Commit>, Error> {
        let function = match crate::id::unpack(frame.raw_id()) {
            Ok((f, n)) if n == self.node => f,
            _ => return Ok(None),
        };
        if !matches!(function, Function::Config | Function::ConfigCommit) {
            return Ok(None);
        }
        Ok(self.push_message(&Message::parse(frame)?))
    }

    /// Takes a parsed message addressed to this node.
    pub fn push_message(&mut self, message: &Message) -> Option<Commit> {
        match message {
            Message::Config(c) => {
                self.raw[c.param as usize] = c.raw;
                self.received |= 1 << c.param as u32;
                None
            }
            Message::ConfigCommit(c) => {
                let commit = self.commit(c);
                self.reset();
                Some(commit)
            }
            _ => None,
        }
    }

    fn commit(&self, c: &CommitRepr) -> Commit {
        let computed = raw_hash(&self.raw);
        let fail = |result, e| Commit {
            ack: AckRepr {
                hash: computed,
                result,
            },
            params: Err(e),
        };
        if let Some(p) = Param::ALL
            .into_iter()
            .find(|p| self.received & (1 << *p as u32) == 0)
        {
            return fail(AckResult::Incomplete, ConfigError::Missing(p));
        }
        if usize::from(c.count) != PARAM_COUNT {
            return fail(
                AckResult::Incomplete,
                ConfigError::CountMismatch { sent: c.count },
            );
        }
        if computed != c.hash {
            return fail(
                AckResult::HashMismatch,
                ConfigError::HashMismatch {
                    sent: c.hash,
                    computed,
                },
            );
        }
        match LegParams::from_raw(self.node, &self.raw) {
            Ok(p) => Commit {
                ack: AckRepr {
                    hash: computed,
                    result: AckResult::Accepted,
                },
                params: Ok(p),
            },
            Err(e) => fail(AckResult::InvalidValue, ConfigError::BadValue(e)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Field;
    use crate::params::tests::paper_leg;

    fn run(a: &mut ConfigAssembler, frames: impl Iterator<Item = CanFrame>) -> Option<Commit> {
        let mut out = None;
        for f in frames {
            if let Some(c) = a.push(&f).unwrap() {
                out = Some(c);
            }
        }
        out
    }

    #[test]
    fn exchange_accepts_and_acks_with_the_hash() {
        let p = paper_leg(4);
        let frames = p.to_frames(4).unwrap();
        let mut a = ConfigAssembler::new(4);
        let c = run(&mut a, frames).unwrap();
        assert_eq!(c.params, Ok(p));
        assert!(p.acked_by(&c.ack));
        assert_eq!(p.to_frames(4).unwrap().count(), PARAM_COUNT + 1);
    }

    #[test]
    fn frames_for_other_legs_are_ignored() {
        let mut a = ConfigAssembler::new(2);
        assert!(run(&mut a, paper_leg(3).to_frames(3).unwrap()).is_none());
    }

    #[test]
    fn missing_corrupt_and_invalid_sets_are_refused() {
        let p = paper_leg(1);
        let mut a = ConfigAssembler::new(1);
        let c = run(
            &mut a,
            p.to_frames(1)
                .unwrap()
                .filter(|f| f.payload()[0] != 7 || f.raw_id() != 0x781),
        )
        .unwrap();
        assert_eq!(c.params, Err(ConfigError::Missing(Param::KAlpha1)));
        assert_eq!(c.ack.result, AckResult::Incomplete);
        assert!(!p.acked_by(&c.ack));

        let corrupt = p.to_frames(1).unwrap().map(|f| {
            if f.raw_id() == 0x781 && f.payload()[0] == 13 {
                let mut d = [0u8; 5];
                d.copy_from_slice(f.payload());
                d[1] ^= 1;
                CanFrame::new(f.raw_id(), &d).unwrap()
            } else {
                f
            }
        });
        let c = run(&mut a, corrupt).unwrap();
        assert!(matches!(c.params, Err(ConfigError::HashMismatch { .. })));
        assert_eq!(c.ack.result, AckResult::HashMismatch);
        assert_ne!(c.ack.hash, p.hash());

        let mut bad = p;
        bad.leg_index = 2;
        assert_eq!(
            bad.to_frames(1).err(),
            Some(Error::OutOfRange(Field::Param(Param::LegIndex)))
        );
    }
}
