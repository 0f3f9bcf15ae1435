//! The configuration of one leg controller (Tables I and IV) and its validation.

/// The joint laws G_c1, one file each in `controller/src/law/`: the one
/// list. Each entry is `Variant = "name" => its type in law/`; a law's
/// code on the bus is its place here, so a new one is appended. It makes
/// [`Law`] (and so `controller.law`, the LAW parameter, the DBC's value
/// table) and the dispatch of [`crate::law`] (`$then` is the macro each
/// side gives it).
macro_rules! for_each_law {
    ($then:ident) => {
        $then! {
            /// The paper's fractional-order PD^alpha, K_p + K_alpha D^alpha (eq. 14, 16).
            Fo = "fo" => fo::FoPd<N>,
            /// Proportional-derivative, the rate low-passed.
            Pd = "pd" => pd::Pd,
            /// PID with conditional-integration anti-windup, the rate low-passed.
            Pid = "pid" => pid::Pid,
        }
    };
}
pub(crate) use for_each_law;

/// [`Law`] from the list.
macro_rules! law_enum {
    ($($(#[$doc:meta])* $kind:ident = $name:literal => $ty:ty,)+) => {
        /// The joint laws this firmware has (the list `for_each_law` in config.rs).
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[repr(u8)]
        pub enum Law {
            $($(#[$doc])* $kind,)+
        }

        impl Law {
            /// Every law, by code.
            pub const ALL: &'static [Law] = &[$(Law::$kind,)+];
            /// Their names, in the order of [`Law::ALL`].
            pub const NAMES: &'static [&'static str] = &[$($name,)+];
        }
    };
}

for_each_law!(law_enum);

impl Law {
    /// Parses a name of [`Law::NAMES`] (ASCII case-insensitive).
    pub fn parse(s: &str) -> Option<Law> {
        Law::ALL
            .iter()
            .copied()
            .find(|l| l.name().eq_ignore_ascii_case(s))
    }

    /// The name that [`Law::parse`] accepts.
    pub fn name(self) -> &'static str {
        Law::NAMES[self as usize]
    }

    /// The code the protocol carries (the LAW parameter).
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The law of a code.
    pub fn from_code(code: u8) -> Option<Law> {
        Law::ALL.get(usize::from(code)).copied()
    }
}

/// The six gaits of the paper (section 3 of docs/MODEL.md): the one list of
/// gaits. The config keys, the CLI's choices, the protocol's code (the
/// discriminant) and the DBC's value table all come from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Gait {
    /// Wave gait.
    Wg,
    /// Equal phase half cycle.
    Ephc,
    /// Equal phase full cycle.
    Epfc,
    /// Backward wave.
    Bw,
    /// Backward equal phase half cycle.
    Bephc,
    /// Backward equal phase full cycle.
    Bepfc,
}

impl Gait {
    /// All six gaits, in the paper's order.
    pub const ALL: [Gait; 6] = [
        Gait::Wg,
        Gait::Ephc,
        Gait::Epfc,
        Gait::Bw,
        Gait::Bephc,
        Gait::Bepfc,
    ];

    /// Their names, in the order of [`Gait::ALL`].
    pub const NAMES: [&'static str; 6] = ["wg", "ephc", "epfc", "bw", "bephc", "bepfc"];

    /// Parses a lower-case name ("wg", "ephc", "epfc", "bw", "bephc", "bepfc"), ASCII case-insensitive.
    pub fn parse(s: &str) -> Option<Gait> {
        Gait::ALL
            .into_iter()
            .find(|g| g.name().eq_ignore_ascii_case(s))
    }

    /// The lower-case name that [`Gait::parse`] accepts.
    pub fn name(self) -> &'static str {
        Gait::NAMES[self as usize]
    }

    /// The code the protocol carries.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The gait of a code.
    pub fn from_code(code: u8) -> Option<Gait> {
        Gait::ALL.get(usize::from(code)).copied()
    }
}

/// The foot's transfer trajectory: cycloid (1a) or one of the two readings
/// of the sinusoid (1b) (docs/MODEL.md section 3.3); the one list, as
/// [`Gait`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Trajectory {
    /// Eq. (1a): vertical lift-off and touchdown.
    Cycloid,
    /// Eq. (1b), reading A: the sinusoid's y with the cycloid's x (every T of (1b) read as t_T).
    Sine,
    /// Eq. (1b) as printed, its [0, T) mapped onto the transfer in x as in y: x_dot = V_F beta / (1 - beta) at both contacts.
    SinePrinted,
}

impl Trajectory {
    /// Every trajectory, by code.
    pub const ALL: [Trajectory; 3] = [
        Trajectory::Cycloid,
        Trajectory::Sine,
        Trajectory::SinePrinted,
    ];

    /// Their names, in the order of [`Trajectory::ALL`].
    pub const NAMES: [&'static str; 3] = ["cycloid", "sine", "sine-printed"];

    /// Parses "cycloid", "sine" or "sine-printed" (ASCII case-insensitive).
    pub fn parse(s: &str) -> Option<Trajectory> {
        Trajectory::ALL
            .into_iter()
            .find(|t| t.name().eq_ignore_ascii_case(s))
    }

    /// The name that [`Trajectory::parse`] accepts.
    pub fn name(self) -> &'static str {
        Trajectory::NAMES[self as usize]
    }

    /// The code the protocol carries.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The trajectory of a code.
    pub fn from_code(code: u8) -> Option<Trajectory> {
        Trajectory::ALL.get(usize::from(code)).copied()
    }
}

/// What happens at t = 0 (docs/MODEL.md section 3.5): leg 1 lifts off (eq.
/// 1's example) or touches down (the clock of the paper's Section V text);
/// the one list, as [`Gait`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum TimeOrigin {
    /// Leg 1 lifts off at t = 0 and touches down at t_T.
    Liftoff,
    /// Leg 1 touches down at t = 0: it lifts off at t_S = beta T and touches down again at T.
    Touchdown,
}

impl TimeOrigin {
    /// Every time origin, by code.
    pub const ALL: [TimeOrigin; 2] = [TimeOrigin::Liftoff, TimeOrigin::Touchdown];

    /// Their names, in the order of [`TimeOrigin::ALL`].
    pub const NAMES: [&'static str; 2] = ["liftoff", "touchdown"];

    /// Parses "liftoff" or "touchdown" (ASCII case-insensitive).
    pub fn parse(s: &str) -> Option<TimeOrigin> {
        TimeOrigin::ALL
            .into_iter()
            .find(|t| t.name().eq_ignore_ascii_case(s))
    }

    /// The name that [`TimeOrigin::parse`] accepts.
    pub fn name(self) -> &'static str {
        TimeOrigin::NAMES[self as usize]
    }

    /// The code the protocol carries.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The time origin of a code.
    pub fn from_code(code: u8) -> Option<TimeOrigin> {
        TimeOrigin::ALL.get(usize::from(code)).copied()
    }

    /// The cycle fraction by which every leg's lift-off is moved later: 0,
    /// or beta for touchdown (leg 1's lift-off then falls at t = -t_T, that
    /// is beta T modulo T).
    pub fn lift_off_shift(self, duty_factor: f32) -> f32 {
        match self {
            TimeOrigin::Liftoff => 0.0,
            TimeOrigin::Touchdown => duty_factor,
        }
    }
}

/// The torque a faulted controller commands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SafeOutput {
    /// `tau = 0`.
    Zero,
    /// `tau_j = -kd_j theta_dot_j` \[N m s/rad\], theta_dot from the backward difference of the last two fresh samples (zero when this tick has none), clamped to `torque_max`.
    Damping {
        /// Damping gain per joint \[N m s/rad\].
        kd: [f32; 2],
    },
}

/// How a faulted controller may return to running.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Recovery {
    /// Stays faulted until [`crate::LegController::reset`] (or a new controller).
    Latched,
    /// Returns to running (filters cleared) after this many consecutive good ticks.
    AutoAfter(u16),
}

/// Gains of one joint's law: G_c1 = K_p + K_alpha D^alpha (eq. 14, Table
/// IV) for [`Law::Fo`]; K_p, K_d (and K_i) for [`Law::Pd`] and [`Law::Pid`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointGains {
    /// Proportional gain K_p \[N m/rad\] (every law).
    pub kp: f32,
    /// Fractional-derivative gain K_alpha \[N m s^alpha/rad\] (fo).
    pub k_alpha: f32,
    /// Fractional order alpha in (0, 1) (fo).
    pub alpha: f32,
    /// Derivative gain K_d \[N m s/rad\] (pd, pid).
    pub kd: f32,
    /// Integral gain K_i \[N m/(rad s)\] (pid).
    pub ki: f32,
}

/// Everything one leg controller needs: gait (Table I), geometry, gains (Table IV), safety.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegConfig {
    /// Leg number i in 1..=n_legs (paper numbering: odd left, even right, front to rear).
    pub leg: u8,
    /// Number of legs n, even, >= 4.
    pub n_legs: u8,
    /// Gait (phase table of MODEL.md section 3).
    pub gait: Gait,
    /// Transfer trajectory (eq. 1a or 1b).
    pub trajectory: Trajectory,
    /// What happens at t = 0: leg 1's lift-off or touchdown (docs/MODEL.md section 3.5).
    pub time_origin: TimeOrigin,
    /// Duty factor beta in (0, 1).
    pub duty_factor: f32,
    /// Step length L_S \[m\].
    pub step_length: f32,
    /// Body height H_B \[m\].
    pub body_height: f32,
    /// Maximum foot clearance F_C \[m\].
    pub foot_clearance: f32,
    /// Body velocity V_F \[m/s\].
    pub body_velocity: f32,
    /// Stroke pitch S_P \[m\] (hip spacing between pairs).
    pub stroke_pitch: f32,
    /// Foot trajectory offset O_i \[m\] (foot ahead of the hip at mid-stance).
    pub foot_offset: f32,
    /// Link lengths L_i1, L_i2 \[m\].
    pub link_lengths: [f32; 2],
    /// The joint law G_c1 (the paper's: [`Law::Fo`]).
    pub law: Law,
    /// Joint gains, hip then knee (Table IV).
    pub gains: [JointGains; 2],
    /// Cutoff of the pd and pid laws' rate filter \[Hz\].
    pub d_cutoff_hz: f32,
    /// Torque limit tau_max \[N m\] (eq. 7).
    pub torque_max: f32,
    /// Whether the force-feedback cascade with G_c2 is on (docs/MODEL.md section 7.3).
    pub force_feedback: bool,
    /// Proportional gain K_c2 of G_c2 (dimensionless).
    pub k_c2: f32,
    /// Newtons per count of the Sensor frame's foot force (FORCE_LSB: 1, 2, 4
    /// or 8 N; the force loop sees the forces in steps of it).
    pub force_lsb: protocol::ForceLsb,
    /// Control rate f_sc \[Hz\].
    pub control_rate_hz: f32,
    /// Consecutive missing samples tolerated before `Fault::MissedSamples`.
    pub watchdog_ticks: u16,
    /// Torque commanded in fault.
    pub safe_output: SafeOutput,
    /// How a fault is cleared.
    pub recovery: Recovery,
}

/// Which configuration field is wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigField {
    /// [`LegConfig::leg`].
    Leg,
    /// [`LegConfig::n_legs`].
    NLegs,
    /// [`LegConfig::duty_factor`].
    DutyFactor,
    /// [`LegConfig::step_length`].
    StepLength,
    /// [`LegConfig::body_height`].
    BodyHeight,
    /// [`LegConfig::foot_clearance`].
    FootClearance,
    /// [`LegConfig::body_velocity`].
    BodyVelocity,
    /// [`LegConfig::stroke_pitch`].
    StrokePitch,
    /// [`LegConfig::foot_offset`].
    FootOffset,
    /// [`LegConfig::link_lengths`], element j.
    LinkLength(u8),
    /// `gains[j].kp`.
    Kp(u8),
    /// `gains[j].k_alpha`.
    KAlpha(u8),
    /// `gains[j].alpha`.
    Alpha(u8),
    /// `gains[j].kd`.
    Kd(u8),
    /// `gains[j].ki`.
    Ki(u8),
    /// [`LegConfig::d_cutoff_hz`].
    DCutoff,
    /// [`LegConfig::torque_max`].
    TorqueMax,
    /// [`LegConfig::k_c2`].
    KC2,
    /// [`LegConfig::control_rate_hz`].
    ControlRate,
    /// `SafeOutput::Damping { kd }`, element j.
    DampingGain(u8),
    /// The cycle time L_S / V_F in ticks (must fit the planner's range).
    CycleTicks,
    /// The Pade order `N` of `LegController<N>` (a const generic).
    PadeOrder,
}

/// A configuration the controller refuses, naming the field, the value and the allowed range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConfigError {
    /// `value` is NaN or outside `[min, max]` (for open ends see the field's doc).
    OutOfRange {
        /// The field.
        field: ConfigField,
        /// The value given.
        value: f32,
        /// Smallest allowed value.
        min: f32,
        /// Largest allowed value.
        max: f32,
    },
    /// The planned foot leaves the leg's workspace (MODEL.md section 2).
    Unreachable {
        /// The leg.
        leg: u8,
        /// Time of the first unreachable point \[s\].
        time: f32,
        /// Hip-foot distance there \[m\].
        distance: f32,
    },
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ConfigError::OutOfRange {
                field,
                value,
                min,
                max,
            } => write!(f, "{field:?} = {value} is outside [{min}, {max}]"),
            ConfigError::Unreachable {
                leg,
                time,
                distance,
            } => write!(
                f,
                "leg {leg}: foot target unreachable at t = {time} s (hip-foot distance {distance} m)"
            ),
        }
    }
}

/// The pd and pid laws' default K_d, hip then knee \[N m s/rad\]: this
/// project's choice (docs/MODEL.md section 7.2), not the paper's.
pub const PD_KD: [f32; 2] = [150.0, 40.0];
/// The pid law's default K_i, hip then knee \[N m/(rad s)\] (ours too).
pub const PID_KI: [f32; 2] = [500.0, 1000.0];
/// The default cutoff of their rate filter \[Hz\] (ours too).
pub const PD_CUTOFF_HZ: f32 = 200.0;

/// Smallest positive value used as the open lower end of a range.
const TINY: f32 = f32::MIN_POSITIVE;

fn check(field: ConfigField, value: f32, min: f32, max: f32) -> Result<(), ConfigError> {
    if value >= min && value <= max {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange {
            field,
            value,
            min,
            max,
        })
    }
}

impl LegConfig {
    /// The paper's default experiment (Tables I, IV; WG, beta = 0.5, cycloid) for leg `leg` of `n_legs`.
    pub fn paper_default(leg: u8, n_legs: u8) -> Self {
        let hip = JointGains {
            kp: 1500.0,
            k_alpha: 300.0,
            alpha: 0.5,
            kd: PD_KD[0],
            ki: PID_KI[0],
        };
        let knee = JointGains {
            kp: 4000.0,
            k_alpha: 10.0,
            alpha: 0.5,
            kd: PD_KD[1],
            ki: PID_KI[1],
        };
        LegConfig {
            leg,
            n_legs,
            gait: Gait::Wg,
            trajectory: Trajectory::Cycloid,
            time_origin: TimeOrigin::Liftoff,
            duty_factor: 0.5,
            step_length: 1.0,
            body_height: 0.9,
            foot_clearance: 0.1,
            body_velocity: 1.0,
            stroke_pitch: 1.0,
            foot_offset: 0.0,
            link_lengths: [0.5, 0.5],
            law: Law::Fo,
            gains: [hip, knee],
            d_cutoff_hz: PD_CUTOFF_HZ,
            torque_max: 400.0,
            force_feedback: true,
            k_c2: 0.75,
            force_lsb: protocol::ForceLsb::N1,
            control_rate_hz: 2000.0,
            watchdog_ticks: 4,
            safe_output: SafeOutput::Zero,
            recovery: Recovery::Latched,
        }
    }

    /// Checks every field's range (not yet reachability: see [`crate::LegController::new`]).
    pub fn validate(&self) -> Result<(), ConfigError> {
        use ConfigField as F;
        check(F::NLegs, self.n_legs as f32, 4.0, 254.0)?;
        if !self.n_legs.is_multiple_of(2) {
            return Err(ConfigError::OutOfRange {
                field: F::NLegs,
                value: self.n_legs as f32,
                min: 4.0,
                max: 254.0,
            });
        }
        check(F::Leg, self.leg as f32, 1.0, self.n_legs as f32)?;
        // beta in the open interval (0, 1).
        check(F::DutyFactor, self.duty_factor, 1e-3, 0.999)?;
        check(F::StepLength, self.step_length, 1e-3, 100.0)?;
        check(F::BodyHeight, self.body_height, 0.0, 100.0)?;
        check(F::FootClearance, self.foot_clearance, 0.0, 100.0)?;
        check(F::BodyVelocity, self.body_velocity, 1e-3, 100.0)?;
        check(F::StrokePitch, self.stroke_pitch, 0.0, 100.0)?;
        check(F::FootOffset, self.foot_offset, -100.0, 100.0)?;
        for j in 0..2u8 {
            let g = &self.gains[j as usize];
            check(F::LinkLength(j), self.link_lengths[j as usize], 1e-3, 100.0)?;
            check(F::Kp(j), g.kp, 0.0, 1e7)?;
            check(F::KAlpha(j), g.k_alpha, 0.0, 1e7)?;
            check(F::Alpha(j), g.alpha, 1e-3, 0.999)?;
            check(F::Kd(j), g.kd, 0.0, 1e7)?;
            check(F::Ki(j), g.ki, 0.0, 1e9)?;
            if let SafeOutput::Damping { kd } = self.safe_output {
                check(F::DampingGain(j), kd[j as usize], 0.0, 1e7)?;
            }
        }
        check(F::TorqueMax, self.torque_max, TINY, 1e7)?;
        check(F::KC2, self.k_c2, 0.0, 1e3)?;
        check(F::ControlRate, self.control_rate_hz, 1.0, 1e6)?;
        check(F::DCutoff, self.d_cutoff_hz, TINY, self.control_rate_hz)?;
        let cycle_ticks = self.step_length / self.body_velocity * self.control_rate_hz;
        check(F::CycleTicks, cycle_ticks, 2.0, 1e9)?;
        Ok(())
    }
}
