//! The constant model: Tables I-II parameters and the simulation settings.

pub use crate::ground::{GroundModel, GroundParams};
use crate::ground::{Soil, TABLE_II};

/// Joint model level of detail (Fig. 2, eq. 7-9).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointLevel {
    /// Ideal actuator and transmission: the link receives the saturated torque (Fig. 2a).
    Ideal,
    /// Motor friction and transmission flexibility, eq. (8) (Fig. 2b).
    Flexible,
    /// Level 2 plus a backlash dead zone with impacts, eq. (9) (Fig. 2c).
    Backlash,
}

impl JointLevel {
    /// Every variant, in the order of the config's word list.
    pub const ALL: [Self; 3] = [Self::Ideal, Self::Flexible, Self::Backlash];

    /// The config words, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 3] = [
        Self::Ideal.name(),
        Self::Flexible.name(),
        Self::Backlash.name(),
    ];

    /// The config word (`ideal | flexible | backlash`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Ideal => "ideal",
            Self::Flexible => "flexible",
            Self::Backlash => "backlash",
        }
    }

    /// Parses `ideal | flexible | backlash`.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == s)
    }
}

/// Fixed-step explicit integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Second-order Runge-Kutta (Heun), the paper's method.
    Rk2,
    /// Classic fourth-order Runge-Kutta.
    Rk4,
}

impl Integrator {
    /// Every variant, in the order of the config's word list.
    pub const ALL: [Self; 2] = [Self::Rk2, Self::Rk4];

    /// The config words, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 2] = [Self::Rk2.name(), Self::Rk4.name()];

    /// The config word (`rk2 | rk4`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Rk2 => "rk2",
            Self::Rk4 => "rk4",
        }
    }

    /// Parses `rk2 | rk4`.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == s)
    }
}

/// Which angle the joint sensor reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EncoderSide {
    /// The link (true joint) angle theta.
    Link,
    /// The motor angle theta_m (equal to the link angle for ideal joints).
    Motor,
}

impl EncoderSide {
    /// Every variant, in the order of the config's word list.
    pub const ALL: [Self; 2] = [Self::Link, Self::Motor];

    /// The config words, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 2] = [Self::Link.name(), Self::Motor.name()];

    /// The config word (`link | motor`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Link => "link",
            Self::Motor => "motor",
        }
    }

    /// Parses `link | motor`.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == s)
    }
}

/// Which inertia the motor collides with at a backlash impact, eq. (9b, 9c).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImpactInertia {
    /// The transmission output J_T alone (Table I lists J_ijT; Fig. 2c draws the gap between
    /// motor and transmission): the stiff K_T spring passes no impulse.
    Transmission,
    /// The link (the text of eq. 9 calls J_ij the leg link inertia): the output and the link move
    /// as one body during the impact, inertia J_T + 1 / (H^-1)_jj at the current pose.
    Link,
}

impl ImpactInertia {
    /// Every variant, in the order of the config's word list.
    pub const ALL: [Self; 2] = [Self::Transmission, Self::Link];

    /// The config words, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 2] = [Self::Transmission.name(), Self::Link.name()];

    /// The config word (`transmission | link`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Transmission => "transmission",
            Self::Link => "link",
        }
    }

    /// Parses `transmission | link`.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == s)
    }
}

/// How the foot-ground spring-damper is stepped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactSolver {
    /// Eq. (11) or (12) evaluated at each stage of the explicit integrator.
    Explicit,
    /// The force of a backward-Euler step of the foot on its spring-damper over one plant step,
    /// through the leg's foot mobility J_F H^-1 J_F^T: stable for any ground stiffness.
    Implicit,
    /// `Implicit` where the explicit estimate of the ground modes (`stability.rs`) needs more than
    /// half the plant rate, else `Explicit`.
    Auto,
}

impl ContactSolver {
    /// Every variant, in the order of the config's word list.
    pub const ALL: [Self; 3] = [Self::Explicit, Self::Implicit, Self::Auto];

    /// The config words, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 3] = [
        Self::Explicit.name(),
        Self::Implicit.name(),
        Self::Auto.name(),
    ];

    /// The config word (`explicit | implicit | auto`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Explicit => "explicit",
            Self::Implicit => "implicit",
            Self::Auto => "auto",
        }
    }

    /// Parses `explicit | implicit | auto`.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == s)
    }
}

/// Robot model parameters, Table I (`[robot]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Number of legs n (even, >= 4).
    pub legs: usize,
    /// Stroke pitch S_P [m]: the x spacing of consecutive pairs' hips.
    pub stroke_pitch_m: f64,
    /// Link lengths L_i1, L_i2 [m].
    pub link_length_m: [f64; 2],
    /// Foot offset O_i [m] (a planning quantity; kept for completeness).
    pub foot_offset_m: f64,
    /// Total body mass M_b [kg], split into n segments.
    pub body_mass_kg: f64,
    /// Link masses M_i1, M_i2 [kg] (uniform rods).
    pub link_mass_kg: [f64; 2],
    /// Foot point mass M_if [kg].
    pub foot_mass_kg: f64,
    /// Body spring stiffness K_xH, K_yH [N/m], eq. (10).
    pub body_stiffness: [f64; 2],
    /// Body damping B_xH, B_yH [N s/m], eq. (10).
    pub body_damping: [f64; 2],
}

/// Joint actuator and transmission parameters, Table I (`[joint]`); index 0 hip, 1 knee.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Motor inertia J_ijm [kg m^2].
    pub motor_inertia: [f64; 2],
    /// Motor viscous friction B_ijm [N m s/rad].
    pub motor_friction: [f64; 2],
    /// Transmission stiffness K_ijT [N m/rad].
    pub transmission_stiffness: [f64; 2],
    /// Transmission damping B_ijT [N m s/rad].
    pub transmission_damping: [f64; 2],
    /// Transmission output inertia J_ijT [kg m^2] (level 3 only).
    pub transmission_inertia: [f64; 2],
    /// Backlash dead-zone total width h_ij [rad].
    pub backlash_rad: [f64; 2],
    /// Restitution coefficient epsilon_ij of the gear impacts, eq. (9b, 9c).
    pub restitution: [f64; 2],
    /// The inertia pair of eq. (9b, 9c): motor with transmission output, or with the link.
    pub impact_inertia: ImpactInertia,
    /// Actuator saturation tau_ijMax [N m], eq. (7).
    pub torque_max_nm: f64,
}

/// Non-linear ground parameters, Table I (`[ground]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Ground {
    /// Stiffness K_xF, K_yF [N/m].
    pub stiffness: [f64; 2],
    /// Non-linear damping B'_xF, B'_yF, eq. (12).
    pub damping_nl: [f64; 2],
    /// Exponents v_x, v_y, eq. (12).
    pub exponent: [f64; 2],
    /// Linear damping B_xF, B_yF [N s/m] for a linear run without a soil; `None` = from B' by eq. (13).
    pub damping_lin: [Option<f64>; 2],
}

/// Divergence-guard bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guard {
    /// Largest allowed foot penetration below y = 0 [m].
    pub max_penetration_m: f64,
    /// Largest allowed link, motor or transmission speed [rad/s].
    pub max_joint_speed_rad_s: f64,
}

/// Simulation settings (`[plant]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Plant step rate f_sr [Hz].
    pub rate_hz: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Joint model level.
    pub joint_level: JointLevel,
    /// Ground contact law.
    pub ground_model: GroundModel,
    /// How the contact spring-damper is stepped.
    pub contact_solver: ContactSolver,
    /// Selected soil by name, `None` = the `[ground]` numbers.
    pub soil: Option<String>,
    /// Coulomb friction coefficient mu limiting |f_x| <= mu f_y (beyond the paper); `None` = off.
    pub coulomb_friction: Option<f64>,
    /// Which angle the joint sensor reports.
    pub encoder: EncoderSide,
    /// Maximum penetration Delta_yFMax of eq. (13) used to convert B <-> B' [m].
    pub conversion_penetration_m: f64,
    /// Relative gear speed below which a backlash impact ends in engagement [rad/s].
    pub backlash_engage_speed_rad_s: f64,
    /// Gravity acceleration g [m/s^2] (the paper: 9.81).
    pub gravity_mps2: f64,
    /// Divergence bounds.
    pub guard: Guard,
}

/// Constant, validated parameters plus simulation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// `[robot]`.
    pub robot: Robot,
    /// `[joint]`.
    pub joint: Joint,
    /// `[ground]`.
    pub ground: Ground,
    /// The soil presets of Table II plus any `[[soil]]` given.
    pub soils: Vec<Soil>,
    /// `[plant]`.
    pub plant: Settings,
}

/// Default eq. (13) penetration: B_xF / B'_xF of compact clay (Table II / Table I) [m].
pub const CONVERSION_PENETRATION_M: f64 = 3423.0 / 2364932.0;

impl Model {
    /// Hexapod of Tables I-II: backlash joints, non-linear ground, Table I ground numbers, RK2, 20 kHz.
    pub fn paper_default() -> Model {
        Model {
            robot: Robot {
                legs: 6,
                stroke_pitch_m: 1.0,
                link_length_m: [0.5, 0.5],
                foot_offset_m: 0.0,
                body_mass_kg: 88.0,
                link_mass_kg: [1.0, 1.0],
                foot_mass_kg: 0.1,
                body_stiffness: [1.0e5, 1.0e4],
                body_damping: [1.0e3, 1.0e2],
            },
            joint: Joint {
                motor_inertia: [0.00375, 0.000625],
                motor_friction: [10.0, 10.0],
                transmission_stiffness: [1.0e5, 1.0e5],
                transmission_damping: [10.0, 10.0],
                transmission_inertia: [0.001875, 0.0003125],
                backlash_rad: [0.001, 0.001],
                restitution: [0.8, 0.8],
                impact_inertia: ImpactInertia::Link,
                torque_max_nm: 400.0,
            },
            ground: Ground {
                stiffness: [1302152.0, 1705199.0],
                damping_nl: [2364932.0, 2706233.0],
                exponent: [1.0, 0.9],
                damping_lin: [None, None],
            },
            soils: TABLE_II.iter().map(|s| s.to_soil()).collect(),
            plant: Settings {
                rate_hz: 20000.0,
                integrator: Integrator::Rk2,
                joint_level: JointLevel::Backlash,
                ground_model: GroundModel::NonLinear,
                contact_solver: ContactSolver::Auto,
                soil: None,
                coulomb_friction: None,
                encoder: EncoderSide::Link,
                conversion_penetration_m: CONVERSION_PENETRATION_M,
                backlash_engage_speed_rad_s: 0.1,
                gravity_mps2: 9.81,
                guard: Guard {
                    max_penetration_m: 0.05,
                    max_joint_speed_rad_s: 1.0e3,
                },
            },
        }
    }

    /// Number of legs n.
    pub fn n_legs(&self) -> usize {
        self.robot.legs
    }

    /// Plant step 1 / f_sr [s].
    pub fn dt(&self) -> f64 {
        1.0 / self.plant.rate_hz
    }

    /// The soil of that name, if known.
    pub fn soil(&self, name: &str) -> Option<&Soil> {
        self.soils.iter().find(|s| s.name == name)
    }

    /// Ground numbers for this run: `[ground]` or the selected soil, converted by eq. (13).
    pub fn ground_params(&self) -> GroundParams {
        let g = &self.ground;
        let delta = self.plant.conversion_penetration_m;
        let soil = self.plant.soil.as_deref().and_then(|n| self.soil(n));
        let (stiffness, damping) = match (self.plant.ground_model, soil) {
            (GroundModel::Linear, Some(s)) => (s.stiffness, s.damping),
            (GroundModel::NonLinear, Some(s)) => (
                s.stiffness,
                [0, 1].map(|k| {
                    crate::ground::nonlinear_from_linear(s.damping[k], delta, g.exponent[k])
                }),
            ),
            (GroundModel::Linear, None) => (
                g.stiffness,
                [0, 1].map(|k| {
                    g.damping_lin[k].unwrap_or_else(|| {
                        crate::ground::linear_from_nonlinear(g.damping_nl[k], delta, g.exponent[k])
                    })
                }),
            ),
            (GroundModel::NonLinear, None) => (g.stiffness, g.damping_nl),
        };
        GroundParams {
            model: self.plant.ground_model,
            stiffness,
            damping,
            exponent: g.exponent,
            coulomb: self.plant.coulomb_friction,
        }
    }
}
