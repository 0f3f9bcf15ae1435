//! The divergence guard: non-finite state, excessive penetration or joint speed stops the run.

use std::fmt;

/// Which quantity left its bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A state entry is NaN or infinite (named: `q`, `q'`, `motor`, `motor'`, `output`, `output'`, `energy`).
    NonFinite(&'static str),
    /// Foot penetration below y = 0 beyond `plant.max_penetration_m`.
    Penetration,
    /// Link, motor or output speed beyond `plant.max_joint_speed_rad_s` (named).
    JointSpeed(&'static str),
}

/// The run stopped: the step that would have produced the state, the leg (0-based), the quantity and its value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Divergence {
    /// Index of the step that failed (the state after `step` steps is still readable).
    pub step: u64,
    /// Leg index, 0-based (leg number = leg + 1).
    pub leg: usize,
    /// What diverged.
    pub quantity: Quantity,
    /// Its value.
    pub value: f64,
    /// The bound it broke (NaN for non-finite values).
    pub bound: f64,
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.quantity {
            Quantity::NonFinite(n) => format!("non-finite {n}"),
            Quantity::Penetration => "foot penetration [m]".to_string(),
            Quantity::JointSpeed(n) => format!("{n} speed [rad/s]"),
        };
        write!(
            f,
            "plant diverged at step {}, leg {}: {what} = {} (bound {})",
            self.step,
            self.leg + 1,
            self.value,
            self.bound
        )
    }
}

impl std::error::Error for Divergence {}

/// Names of the state blocks, for messages.
pub const BLOCKS: [(usize, usize, &str); 7] = [
    (crate::state::Q, 4, "q"),
    (crate::state::V, 4, "q'"),
    (crate::state::M, 2, "motor"),
    (crate::state::MV, 2, "motor'"),
    (crate::state::T, 2, "output"),
    (crate::state::TV, 2, "output'"),
    (crate::state::E, 4, "energy"),
];

/// Checks one leg's new state; `max_speed` bounds link, motor and output speeds.
#[inline]
pub fn check(
    s: &crate::state::LegState,
    max_speed: f64,
    step: u64,
    leg: usize,
) -> Result<(), Divergence> {
    use crate::state::{MV, TV, V};
    // x * 0 is NaN exactly when x is not finite: one cheap pass, details only on failure.
    let probe: f64 = s.iter().map(|x| x * 0.0).sum();
    let fast = s[V + 2]
        .abs()
        .max(s[V + 3].abs())
        .max(s[MV].abs())
        .max(s[MV + 1].abs())
        .max(s[TV].abs())
        .max(s[TV + 1].abs());
    if probe == 0.0 && fast <= max_speed {
        return Ok(());
    }
    for (start, len, name) in BLOCKS {
        if let Some(x) = s[start..start + len].iter().find(|x| !x.is_finite()) {
            return Err(Divergence {
                step,
                leg,
                quantity: Quantity::NonFinite(name),
                value: *x,
                bound: f64::NAN,
            });
        }
    }
    for (idx, name) in [
        (V + 2, "hip joint"),
        (V + 3, "knee joint"),
        (MV, "hip motor"),
        (MV + 1, "knee motor"),
        (TV, "hip output"),
        (TV + 1, "knee output"),
    ] {
        if s[idx].abs() > max_speed {
            return Err(Divergence {
                step,
                leg,
                quantity: Quantity::JointSpeed(name),
                value: s[idx],
                bound: max_speed,
            });
        }
    }
    Ok(())
}

/// Checks the first `legs` lanes of a block (legs `leg0`, `leg0 + 1`, ...) at once; on failure names the leg.
#[inline(always)]
pub fn check_block<const N: usize>(
    s: &crate::state::BlockState<N>,
    max_speed: f64,
    step: u64,
    leg0: usize,
    legs: usize,
) -> Result<(), Divergence> {
    use crate::simd::F;
    use crate::state::{MV, TV, V};
    // The sum of the entries times 0 is NaN if any entry is not finite (or the sum overflows:
    // then the lane-by-lane check below decides).
    let probe = s.iter().fold(F::<N>::splat(0.0), |a, x| a + *x) * 0.0;
    let fast = s[V + 2]
        .abs()
        .fast_max(s[V + 3].abs())
        .fast_max(s[MV].abs())
        .fast_max(s[MV + 1].abs())
        .fast_max(s[TV].abs())
        .fast_max(s[TV + 1].abs());
    // Padding lanes (beyond `legs`) mirror real ones, so all lanes are tested at once.
    let zero = F::splat(0.0);
    let ok = probe
        .ge(zero)
        .and(zero.ge(probe))
        .and(F::splat(max_speed).ge(fast));
    if ok.all() {
        return Ok(());
    }
    for lane in 0..legs {
        let leg: crate::state::LegState = std::array::from_fn(|j| s[j].0[lane]);
        check(&leg, max_speed, step, leg0 + lane)?;
    }
    Ok(())
}
