//! The configuration parameters a leg receives, one per Config frame: their
//! index, value type and description (the table is in [`crate::params`]).

/// Number of configuration parameters.
pub const PARAM_COUNT: usize = 25;

/// One configuration parameter (its index is the Config frame's index byte).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Param {
    /// Gait code.
    Gait = 0,
    /// Trajectory code.
    Trajectory,
    /// Leg index i (= node).
    LegIndex,
    /// Number of legs n.
    NLegs,
    /// beta.
    DutyFactor,
    /// K_p1.
    Kp1,
    /// K_p2.
    Kp2,
    /// K_alpha1.
    KAlpha1,
    /// K_alpha2.
    KAlpha2,
    /// alpha_1.
    Alpha1,
    /// alpha_2.
    Alpha2,
    /// tau_max.
    TorqueMax,
    /// L_S.
    StepLength,
    /// H_B.
    BodyHeight,
    /// F_C.
    FootClearance,
    /// V_F.
    BodyVelocity,
    /// S_P.
    StrokePitch,
    /// O_i.
    FootOffset,
    /// L_i1.
    LinkLength1,
    /// L_i2.
    LinkLength2,
    /// Force feedback on/off.
    ForceFeedback,
    /// K_c2.
    KC2,
    /// Watchdog, in ticks.
    WatchdogTicks,
    /// Time origin code (leg 1's lift-off or touchdown at t = 0).
    TimeOrigin,
    /// Newtons per count of the Sensor frame's FX and FY (1, 2, 4 or 8).
    ForceLsb,
}

impl Param {
    /// Every parameter, by index.
    pub const ALL: [Param; PARAM_COUNT] = [
        Param::Gait,
        Param::Trajectory,
        Param::LegIndex,
        Param::NLegs,
        Param::DutyFactor,
        Param::Kp1,
        Param::Kp2,
        Param::KAlpha1,
        Param::KAlpha2,
        Param::Alpha1,
        Param::Alpha2,
        Param::TorqueMax,
        Param::StepLength,
        Param::BodyHeight,
        Param::FootClearance,
        Param::BodyVelocity,
        Param::StrokePitch,
        Param::FootOffset,
        Param::LinkLength1,
        Param::LinkLength2,
        Param::ForceFeedback,
        Param::KC2,
        Param::WatchdogTicks,
        Param::TimeOrigin,
        Param::ForceLsb,
    ];

    /// The parameter of an index byte.
    pub fn from_index(index: u8) -> Option<Param> {
        Param::ALL.get(usize::from(index)).copied()
    }

    /// True when the value is an f32 (raw bits), false for a u32.
    pub const fn is_float(self) -> bool {
        !matches!(
            self,
            Param::Gait
                | Param::Trajectory
                | Param::LegIndex
                | Param::NLegs
                | Param::ForceFeedback
                | Param::WatchdogTicks
                | Param::TimeOrigin
                | Param::ForceLsb
        )
    }

    /// DBC signal name, unit and comment.
    pub const fn describe(self) -> (&'static str, &'static str, &'static str) {
        match self {
            Param::Gait => ("GAIT", "", "gait code (the GAIT value table)"),
            Param::Trajectory => (
                "TRAJECTORY",
                "",
                "foot trajectory code (the TRAJECTORY value table)",
            ),
            Param::LegIndex => ("LEG_INDEX", "", "leg index i = node number"),
            Param::NLegs => ("N_LEGS", "", "number of legs n"),
            Param::DutyFactor => ("DUTY_FACTOR", "", "duty factor beta"),
            Param::Kp1 => ("KP1", "N.m/rad", "proportional gain K_p, hip (eq. 14)"),
            Param::Kp2 => ("KP2", "N.m/rad", "proportional gain K_p, knee (eq. 14)"),
            Param::KAlpha1 => (
                "K_ALPHA1",
                "N.m.s^a/rad",
                "fractional gain K_alpha, hip (eq. 14)",
            ),
            Param::KAlpha2 => (
                "K_ALPHA2",
                "N.m.s^a/rad",
                "fractional gain K_alpha, knee (eq. 14)",
            ),
            Param::Alpha1 => ("ALPHA1", "", "fractional order alpha, hip (eq. 14)"),
            Param::Alpha2 => ("ALPHA2", "", "fractional order alpha, knee (eq. 14)"),
            Param::TorqueMax => ("TORQUE_MAX", "N.m", "actuator limit tau_max (eq. 7)"),
            Param::StepLength => ("STEP_LENGTH", "m", "step length L_S"),
            Param::BodyHeight => ("BODY_HEIGHT", "m", "body height H_B"),
            Param::FootClearance => ("FOOT_CLEARANCE", "m", "foot clearance F_C"),
            Param::BodyVelocity => ("BODY_VELOCITY", "m/s", "forward body velocity V_F"),
            Param::StrokePitch => ("STROKE_PITCH", "m", "stroke pitch S_P"),
            Param::FootOffset => ("FOOT_OFFSET", "m", "foot offset O_i"),
            Param::LinkLength1 => ("LINK_LENGTH1", "m", "link length L_i1"),
            Param::LinkLength2 => ("LINK_LENGTH2", "m", "link length L_i2"),
            Param::ForceFeedback => ("FORCE_FEEDBACK", "", "force feedback: 0 off, 1 on"),
            Param::KC2 => ("K_C2", "", "force-loop gain K_c2 (G_c2)"),
            Param::WatchdogTicks => (
                "WATCHDOG_TICKS",
                "tick",
                "ticks without valid sensor data before a fault",
            ),
            Param::TimeOrigin => (
                "TIME_ORIGIN",
                "",
                "what happens at t = 0: leg 1's lift-off or touchdown (the TIME_ORIGIN value table)",
            ),
            Param::ForceLsb => (
                "FORCE_LSB",
                "N",
                "newtons per count of the Sensor frame's FX and FY: 1, 2, 4 or 8 (powers of two only)",
            ),
        }
    }
}
