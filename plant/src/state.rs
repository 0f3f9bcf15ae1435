//! The evolving data of one leg: a flat integrated state plus discrete modes.

/// Length of one leg's integrated state.
pub const NS: usize = 20;
/// Index of q = [x_H, y_H, theta1, theta2].
pub const Q: usize = 0;
/// Index of q'.
pub const V: usize = 4;
/// Index of the motor angles theta_m (levels 2, 3).
pub const M: usize = 8;
/// Index of the motor speeds theta_m'.
pub const MV: usize = 10;
/// Index of the transmission output angles theta_T (level 3).
pub const T: usize = 12;
/// Index of the transmission output speeds theta_T'.
pub const TV: usize = 14;
/// Index of the integrated powers: motor friction, transmission damping, ground damping, actuator work.
pub const E: usize = 16;

/// One leg's integrated state (positions, velocities and energy quadratures).
pub type LegState = [f64; NS];

/// Initial condition of one leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegInit {
    /// Hip position (x_H, y_H) [m].
    pub hip: [f64; 2],
    /// Hip velocity [m/s].
    pub hip_vel: [f64; 2],
    /// Link angles theta1 (hip, absolute from the downward vertical), theta2 (knee, relative) [rad].
    pub theta: [f64; 2],
    /// Link angular rates [rad/s].
    pub theta_dot: [f64; 2],
}

/// State of one backlash gear between motor and transmission output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gear {
    /// Inside the dead zone (or separating): no torque passes.
    Free,
    /// Motor and output move as one body, in contact on side +1 (motor ahead) or -1.
    Engaged(i8),
}

/// Discrete (non-integrated) data of one leg: modes, latched points, the held command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegMode {
    /// Foot in contact with the ground.
    pub contact: bool,
    /// Latched touchdown point (x_F0, y_F0 = 0) [m].
    pub anchor: [f64; 2],
    /// Backlash gear modes, hip and knee.
    pub gear: [Gear; 2],
    /// Commanded torque tau_C (held) [N m].
    pub cmd: [f64; 2],
    /// Applied motor torque after eq. (7) [N m].
    pub tau_m: [f64; 2],
    /// Eq. (7) clamp active.
    pub saturated: [bool; 2],
    /// Cumulative backlash impacts.
    pub impacts: [u64; 2],
    /// Event losses [J]: backlash impacts, ground latch/release, Coulomb slip.
    pub event_loss: [f64; 3],
}

impl LegMode {
    /// Free gears, no contact, zero command.
    pub fn new() -> LegMode {
        LegMode {
            contact: false,
            anchor: [0.0; 2],
            gear: [Gear::Free; 2],
            cmd: [0.0; 2],
            tau_m: [0.0; 2],
            saturated: [false; 2],
            impacts: [0; 2],
            event_loss: [0.0; 3],
        }
    }
}

impl Default for LegMode {
    fn default() -> Self {
        Self::new()
    }
}

/// Builds the integrated state of a leg: motor and transmission angles equal the link angles.
pub fn initial_state(init: &LegInit) -> LegState {
    let mut s = [0.0; NS];
    s[Q..Q + 2].copy_from_slice(&init.hip);
    s[Q + 2..Q + 4].copy_from_slice(&init.theta);
    s[V..V + 2].copy_from_slice(&init.hip_vel);
    s[V + 2..V + 4].copy_from_slice(&init.theta_dot);
    s[M..M + 2].copy_from_slice(&init.theta);
    s[MV..MV + 2].copy_from_slice(&init.theta_dot);
    s[T..T + 2].copy_from_slice(&init.theta);
    s[TV..TV + 2].copy_from_slice(&init.theta_dot);
    s
}

/// The integrated state of a block of legs, field-major: `s[field]` holds every leg's value.
pub type BlockState<const N: usize> = [crate::simd::F<N>; NS];
