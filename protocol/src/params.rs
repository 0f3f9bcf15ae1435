//! The leg's configuration (`LegParams`) and its parameter table.
//!
//! The plant sends one Config frame per [`Param`] (index byte + 32-bit value;
//! f32 values as their raw IEEE 754 bits, so they arrive exact), then a
//! ConfigCommit with [`LegParams::hash`]; see [`crate::config`] for the receiver.
//!
//! | index | param | type | unit |
//! |---|---|---|---|
//! | 0 | GAIT | u32 code of the controller's gait list (the DBC's GAIT value table) | |
//! | 1 | TRAJECTORY | u32 code of the controller's trajectory list (TRAJECTORY value table) | |
//! | 2 | LEG_INDEX | u32, = node number, 1..=n_legs | |
//! | 3 | N_LEGS | u32, 1..=MAX_LEGS | |
//! | 4 | DUTY_FACTOR | f32, beta | |
//! | 5, 6 | KP1, KP2 | f32, K_p per joint (eq. 14) | N m/rad |
//! | 7, 8 | K_ALPHA1, K_ALPHA2 | f32, K_alpha per joint (eq. 14) | N m s^alpha/rad |
//! | 9, 10 | ALPHA1, ALPHA2 | f32, fractional order per joint (eq. 14) | |
//! | 11 | TORQUE_MAX | f32, tau_max (eq. 7) | N m |
//! | 12 | STEP_LENGTH | f32, L_S | m |
//! | 13 | BODY_HEIGHT | f32, H_B | m |
//! | 14 | FOOT_CLEARANCE | f32, F_C | m |
//! | 15 | BODY_VELOCITY | f32, V_F | m/s |
//! | 16 | STROKE_PITCH | f32, S_P | m |
//! | 17 | FOOT_OFFSET | f32, O_i | m |
//! | 18, 19 | LINK_LENGTH1, LINK_LENGTH2 | f32, L_i1, L_i2 | m |
//! | 20 | FORCE_FEEDBACK | u32, 0 off / 1 on | |
//! | 21 | K_C2 | f32, G_c2 gain of the force loop | |
//! | 22 | WATCHDOG_TICKS | u32, >= 1 | tick |
//! | 23 | TIME_ORIGIN | u32 code of the controller's time-origin list (TIME_ORIGIN value table) | |
//! | 24 | FORCE_LSB | u32, 1, 2, 4 or 8: newtons per count of the Sensor frame's FX and FY ([`ForceLsb`]) | N |
//! | 25 | LAW | u32 code of the controller's joint-law list (LAW value table) | |
//! | 26, 27 | KD1, KD2 | f32, K_d per joint (pd, pid) | N m s/rad |
//! | 28, 29 | KI1, KI2 | f32, K_i per joint (pid) | N m/(rad s) |
//! | 30 | D_CUTOFF | f32, cutoff of the pd and pid laws' rate filter | Hz |

use crate::error::{Error, Field};
use crate::id::MAX_LEGS;
use crate::param::ForceLsb;

pub use crate::param::{Param, PARAM_COUNT};

/// Everything a leg controller needs for a run (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LegParams {
    /// Gait code (the controller's list of gaits decides what a code means;
    /// this crate only carries it).
    pub gait: u8,
    /// Foot trajectory code (the controller's list).
    pub trajectory: u8,
    /// Leg index i, equal to the node number.
    pub leg_index: u8,
    /// Number of legs n.
    pub n_legs: u8,
    /// Duty factor beta.
    pub duty_factor: f32,
    /// K_p per joint (N m/rad) (eq. 14).
    pub kp: [f32; 2],
    /// K_alpha per joint (N m s^alpha/rad) (eq. 14).
    pub k_alpha: [f32; 2],
    /// alpha per joint (eq. 14).
    pub alpha: [f32; 2],
    /// tau_max (N m) (eq. 7).
    pub torque_max: f32,
    /// L_S (m).
    pub step_length: f32,
    /// H_B (m).
    pub body_height: f32,
    /// F_C (m).
    pub foot_clearance: f32,
    /// V_F (m/s).
    pub body_velocity: f32,
    /// S_P (m).
    pub stroke_pitch: f32,
    /// O_i (m).
    pub foot_offset: f32,
    /// L_i1, L_i2 (m).
    pub link_length: [f32; 2],
    /// Force feedback cascade on.
    pub force_feedback: bool,
    /// K_c2.
    pub k_c2: f32,
    /// Ticks without a valid Sensor frame before the Watchdog fault.
    pub watchdog_ticks: u32,
    /// Time origin code (the controller's list: leg 1's lift-off or touchdown at t = 0).
    pub time_origin: u8,
    /// Newtons per count of the Sensor frame's FX and FY \[N\].
    pub force_lsb: ForceLsb,
    /// Joint law code (the controller's list).
    pub law: u8,
    /// K_d per joint (N m s/rad).
    pub kd: [f32; 2],
    /// K_i per joint (N m/(rad s)).
    pub ki: [f32; 2],
    /// Cutoff of the rate filter (Hz).
    pub d_cutoff_hz: f32,
}

const CRC32C: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISCSI);

/// CRC-32C over `index, value (4 bytes little-endian)` for every slot, in index order.
pub fn raw_hash(raw: &[u32; PARAM_COUNT]) -> u32 {
    let mut d = CRC32C.digest();
    for (i, v) in raw.iter().enumerate() {
        d.update(&[i as u8]);
        d.update(&v.to_le_bytes());
    }
    d.finalize()
}

impl LegParams {
    /// The 32-bit value of each parameter, by index.
    pub fn to_raw(&self) -> [u32; PARAM_COUNT] {
        let mut raw = [0u32; PARAM_COUNT];
        for p in Param::ALL {
            raw[p as usize] = self.raw(p);
        }
        raw
    }

    /// The 32-bit value of one parameter (f32 as raw bits).
    pub fn raw(&self, p: Param) -> u32 {
        let f = |v: f32| v.to_bits();
        match p {
            Param::Gait => u32::from(self.gait),
            Param::Trajectory => u32::from(self.trajectory),
            Param::LegIndex => u32::from(self.leg_index),
            Param::NLegs => u32::from(self.n_legs),
            Param::DutyFactor => f(self.duty_factor),
            Param::Kp1 => f(self.kp[0]),
            Param::Kp2 => f(self.kp[1]),
            Param::KAlpha1 => f(self.k_alpha[0]),
            Param::KAlpha2 => f(self.k_alpha[1]),
            Param::Alpha1 => f(self.alpha[0]),
            Param::Alpha2 => f(self.alpha[1]),
            Param::TorqueMax => f(self.torque_max),
            Param::StepLength => f(self.step_length),
            Param::BodyHeight => f(self.body_height),
            Param::FootClearance => f(self.foot_clearance),
            Param::BodyVelocity => f(self.body_velocity),
            Param::StrokePitch => f(self.stroke_pitch),
            Param::FootOffset => f(self.foot_offset),
            Param::LinkLength1 => f(self.link_length[0]),
            Param::LinkLength2 => f(self.link_length[1]),
            Param::ForceFeedback => u32::from(self.force_feedback),
            Param::KC2 => f(self.k_c2),
            Param::WatchdogTicks => self.watchdog_ticks,
            Param::TimeOrigin => u32::from(self.time_origin),
            Param::ForceLsb => self.force_lsb.newtons(),
            Param::Law => u32::from(self.law),
            Param::Kd1 => f(self.kd[0]),
            Param::Kd2 => f(self.kd[1]),
            Param::Ki1 => f(self.ki[0]),
            Param::Ki2 => f(self.ki[1]),
            Param::DCutoff => f(self.d_cutoff_hz),
        }
    }

    /// Rebuilds the parameters from raw values, checking every code and value.
    ///
    /// Refuses (naming the parameter): gait/trajectory/time-origin/law codes beyond a byte, a
    /// force-feedback flag other than 0/1, `n_legs` outside 1..=MAX_LEGS, a
    /// leg index other than `node` or above `n_legs`, a zero watchdog,
    /// non-finite floats, and a FORCE_LSB other than 1, 2, 4 or 8 (that one
    /// as [`Error::NotAllowed`], with the value and the allowed set).
    pub fn from_raw(node: u8, raw: &[u32; PARAM_COUNT]) -> Result<LegParams, Error> {
        let bad = |p: Param| Error::OutOfRange(Field::Param(p));
        for p in Param::ALL {
            if p.is_float() && !f32::from_bits(raw[p as usize]).is_finite() {
                return Err(bad(p));
            }
        }
        let f = |p: Param| f32::from_bits(raw[p as usize]);
        let u = |p: Param| raw[p as usize];
        let n_legs = u8::try_from(u(Param::NLegs))
            .ok()
            .filter(|n| (1..=MAX_LEGS).contains(n))
            .ok_or(bad(Param::NLegs))?;
        let leg_index = u8::try_from(u(Param::LegIndex))
            .ok()
            .filter(|&i| i == node && i >= 1 && i <= n_legs)
            .ok_or(bad(Param::LegIndex))?;
        let force_feedback = match u(Param::ForceFeedback) {
            0 => false,
            1 => true,
            _ => return Err(bad(Param::ForceFeedback)),
        };
        if u(Param::WatchdogTicks) == 0 {
            return Err(bad(Param::WatchdogTicks));
        }
        let force_lsb = ForceLsb::from_newtons(u(Param::ForceLsb)).ok_or(Error::NotAllowed {
            field: Field::Param(Param::ForceLsb),
            value: u(Param::ForceLsb),
        })?;
        Ok(LegParams {
            gait: u8::try_from(u(Param::Gait)).map_err(|_| bad(Param::Gait))?,
            trajectory: u8::try_from(u(Param::Trajectory)).map_err(|_| bad(Param::Trajectory))?,
            leg_index,
            n_legs,
            duty_factor: f(Param::DutyFactor),
            kp: [f(Param::Kp1), f(Param::Kp2)],
            k_alpha: [f(Param::KAlpha1), f(Param::KAlpha2)],
            alpha: [f(Param::Alpha1), f(Param::Alpha2)],
            torque_max: f(Param::TorqueMax),
            step_length: f(Param::StepLength),
            body_height: f(Param::BodyHeight),
            foot_clearance: f(Param::FootClearance),
            body_velocity: f(Param::BodyVelocity),
            stroke_pitch: f(Param::StrokePitch),
            foot_offset: f(Param::FootOffset),
            link_length: [f(Param::LinkLength1), f(Param::LinkLength2)],
            force_feedback,
            k_c2: f(Param::KC2),
            watchdog_ticks: u(Param::WatchdogTicks),
            time_origin: u8::try_from(u(Param::TimeOrigin)).map_err(|_| bad(Param::TimeOrigin))?,
            force_lsb,
            law: u8::try_from(u(Param::Law)).map_err(|_| bad(Param::Law))?,
            kd: [f(Param::Kd1), f(Param::Kd2)],
            ki: [f(Param::Ki1), f(Param::Ki2)],
            d_cutoff_hz: f(Param::DCutoff),
        })
    }

    /// The configuration hash: [`raw_hash`] of [`LegParams::to_raw`].
    pub fn hash(&self) -> u32 {
        raw_hash(&self.to_raw())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The paper's default hexapod leg (Table I, IV) for leg `i`.
    pub fn paper_leg(i: u8) -> LegParams {
        LegParams {
            gait: 0,
            trajectory: 0,
            leg_index: i,
            n_legs: 6,
            duty_factor: 0.5,
            kp: [1500.0, 4000.0],
            k_alpha: [300.0, 10.0],
            alpha: [0.5, 0.5],
            torque_max: 400.0,
            step_length: 1.0,
            body_height: 0.9,
            foot_clearance: 0.1,
            body_velocity: 1.0,
            stroke_pitch: 1.0,
            foot_offset: 0.0,
            link_length: [0.5, 0.5],
            force_feedback: true,
            k_c2: 1.0,
            watchdog_ticks: 20,
            time_origin: 1,
            force_lsb: ForceLsb::N2,
            law: 2,
            kd: [60.0, 20.0],
            ki: [3000.0, 8000.0],
            d_cutoff_hz: 200.0,
        }
    }

    #[test]
    fn raw_round_trip_is_exact() {
        let p = paper_leg(3);
        assert_eq!(LegParams::from_raw(3, &p.to_raw()), Ok(p));
        for (i, q) in Param::ALL.iter().enumerate() {
            assert_eq!(*q as usize, i);
            assert_eq!(Param::from_index(i as u8), Some(*q));
        }
        assert_eq!(Param::from_index(PARAM_COUNT as u8), None);
    }

    #[test]
    fn from_raw_refuses_bad_values() {
        let p = paper_leg(2);
        let check = |param: Param, v: u32, node: u8| {
            let mut raw = p.to_raw();
            raw[param as usize] = v;
            assert_eq!(
                LegParams::from_raw(node, &raw),
                Err(Error::OutOfRange(Field::Param(param))),
                "{param:?}"
            );
        };
        check(Param::Gait, 256, 2);
        check(Param::Trajectory, 256, 2);
        check(Param::TimeOrigin, 256, 2);
        check(Param::ForceFeedback, 2, 2);
        check(Param::LegIndex, 2, 3);
        check(Param::LegIndex, 7, 7);
        check(Param::NLegs, 0, 2);
        check(Param::NLegs, 128, 2);
        check(Param::WatchdogTicks, 0, 2);
        check(Param::KC2, f32::NAN.to_bits(), 2);
        check(Param::BodyHeight, f32::INFINITY.to_bits(), 2);
    }

    #[test]
    fn force_lsb_is_1_2_4_or_8_and_anything_else_is_named_with_the_allowed_set() {
        let p = paper_leg(2);
        for lsb in ForceLsb::ALL {
            let mut raw = p.to_raw();
            raw[Param::ForceLsb as usize] = lsb.newtons();
            assert_eq!(LegParams::from_raw(2, &raw).map(|q| q.force_lsb), Ok(lsb));
        }
        for bad in [0u32, 3, 5, 6, 7, 9, 16, 1 << 31] {
            let mut raw = p.to_raw();
            raw[Param::ForceLsb as usize] = bad;
            let e = LegParams::from_raw(2, &raw).unwrap_err();
            assert_eq!(
                e,
                Error::NotAllowed {
                    field: Field::Param(Param::ForceLsb),
                    value: bad,
                }
            );
            let text = std::format!("{e}");
            assert!(
                text.contains(&std::format!("= {bad}")) && text.contains("1, 2, 4, 8"),
                "{text}"
            );
        }
        // The default (a LegParams::default(), as the plant of before sent) is 1 N.
        assert_eq!(LegParams::default().force_lsb, ForceLsb::N1);
        assert_eq!(LegParams::default().raw(Param::ForceLsb), 1);
    }

    #[test]
    fn hash_sees_every_parameter() {
        let p = paper_leg(1);
        let h = p.hash();
        for q in Param::ALL {
            let mut raw = p.to_raw();
            raw[q as usize] ^= 1;
            assert_ne!(raw_hash(&raw), h, "{q:?}");
        }
        // CRC-32C check value ("123456789") proves the algorithm is the catalogued one.
        assert_eq!(CRC32C.checksum(b"123456789"), 0xE306_9283);
    }
}
