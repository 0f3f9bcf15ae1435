//! The configuration parameters a leg receives, one per Config frame: their
//! index, value type and description (the table is in [`crate::params`]),
//! and the value type of FORCE_LSB, [`ForceLsb`].

/// Number of configuration parameters.
pub const PARAM_COUNT: usize = 31;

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
    /// Joint law code (the controller's list).
    Law,
    /// K_d, hip.
    Kd1,
    /// K_d, knee.
    Kd2,
    /// K_i, hip.
    Ki1,
    /// K_i, knee.
    Ki2,
    /// Cutoff of the rate filter of the pd and pid laws.
    DCutoff,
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
        Param::Law,
        Param::Kd1,
        Param::Kd2,
        Param::Ki1,
        Param::Ki2,
        Param::DCutoff,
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
                | Param::Law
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
            Param::Law => ("LAW", "", "joint law code (the LAW value table)"),
            Param::Kd1 => ("KD1", "N.m.s/rad", "derivative gain K_d, hip (pd, pid)"),
            Param::Kd2 => ("KD2", "N.m.s/rad", "derivative gain K_d, knee (pd, pid)"),
            Param::Ki1 => ("KI1", "N.m/(rad.s)", "integral gain K_i, hip (pid)"),
            Param::Ki2 => ("KI2", "N.m/(rad.s)", "integral gain K_i, knee (pid)"),
            Param::DCutoff => (
                "D_CUTOFF",
                "Hz",
                "cutoff of the pd and pid laws' rate filter",
            ),
        }
    }
}

/// The largest count of the Sensor frame's FX and FY (i15, -16384 being
/// "not available"; [`crate::wire::sensor`]).
pub const FORCE_COUNTS_MAX: i64 = 16383;

/// Newtons per count of FX and FY (the FORCE_LSB parameter): 1, 2, 4 or 8 N.
///
/// Only powers of two: dividing a force by one and multiplying a count by
/// one are exact in f32 (barring overflow), so the plant's counts and the
/// leg's newtons are the same bits on every processor. At 1 N (the default)
/// the frame carries exactly what it did before the parameter existed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[repr(u8)]
pub enum ForceLsb {
    /// 1 N per count: +-16,383 N (the default).
    #[default]
    N1 = 1,
    /// 2 N per count: +-32,766 N.
    N2 = 2,
    /// 4 N per count: +-65,532 N.
    N4 = 4,
    /// 8 N per count: +-131,064 N.
    N8 = 8,
}

impl ForceLsb {
    /// Every allowed resolution, finest first.
    pub const ALL: [ForceLsb; 4] = [ForceLsb::N1, ForceLsb::N2, ForceLsb::N4, ForceLsb::N8];

    /// The allowed values in newtons, finest first (for errors and the config check).
    pub const ALLOWED_N: [u32; 4] = [1, 2, 4, 8];

    /// Newtons per count \[N\].
    #[inline]
    pub const fn newtons(self) -> u32 {
        self as u32
    }

    /// The resolution of `n` newtons per count; `None` unless `n` is 1, 2, 4 or 8.
    pub fn from_newtons(n: u32) -> Option<ForceLsb> {
        ForceLsb::ALL.into_iter().find(|l| l.newtons() == n)
    }

    /// A force \[N\] in counts (not rounded: emit rounds); exact, the divisor
    /// being a power of two (but for subnormal forces, 0 counts either way).
    #[inline]
    pub fn counts(self, force_n: f32) -> f32 {
        force_n / self.newtons() as f32
    }

    /// Counts in newtons \[N\]; exact, the factor being a power of two.
    /// At 1 N per count the counts are returned as they are: on a core
    /// without an FPU the multiply (and an integer-to-float conversion) is a
    /// library call, and the default must cost what version 3 cost.
    #[inline]
    pub fn force_n(self, counts: f32) -> f32 {
        let k: f32 = match self {
            ForceLsb::N1 => return counts,
            ForceLsb::N2 => 2.0,
            ForceLsb::N4 => 4.0,
            ForceLsb::N8 => 8.0,
        };
        counts * k
    }

    /// The largest magnitude FX and FY carry at this resolution \[N\]: 16,383 counts.
    pub fn range_n(self) -> f64 {
        (FORCE_COUNTS_MAX * i64::from(self.newtons())) as f64
    }

    /// The finest resolution whose range holds `force_n` \[N\] in magnitude
    /// (`None`: beyond even 8 N per count, or not finite).
    pub fn finest_fitting(force_n: f64) -> Option<ForceLsb> {
        ForceLsb::ALL
            .into_iter()
            .find(|l| force_n.abs() <= l.range_n())
    }
}
