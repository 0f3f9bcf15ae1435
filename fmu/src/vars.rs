//! The FMU's variables, listed once: the model description (`xml.rs`) and
//! the instance's get and set (`instance.rs`) both read this table, so a
//! value reference means the same thing in the XML and in the binary.
//!
//! Value references by kind, each a range of its own: the inputs (every
//! joint's torque command) from [`VR_INPUT`], the real outputs from
//! [`VR_OUTPUT`], the boolean outputs from [`VR_FLAG`], the plant's number
//! keys (a pair key as two elements) from [`VR_REAL_PARAM`], its word keys
//! from [`VR_WORD_PARAM`]. The names are ticks.csv's (`leg1_theta1`) and
//! the plant's keys' (`joint.backlash_rad[0]`).

use hil_engine::log::columns::{self, Col, LegCol};
use plant::config::{Field, Key, KEYS};
use plant::{LegOutputs, Plant};

/// The first input's value reference (leg 1's hip torque).
pub const VR_INPUT: u32 = 1000;
/// The first real output's value reference.
pub const VR_OUTPUT: u32 = 2000;
/// The first boolean output's value reference.
pub const VR_FLAG: u32 = 3000;
/// The first real parameter's value reference.
pub const VR_REAL_PARAM: u32 = 4000;
/// The first word (string) parameter's value reference.
pub const VR_WORD_PARAM: u32 = 5000;

/// A leg's output value.
pub type LegValue = fn(&LegOutputs) -> f64;
/// A robot's output value.
pub type BodyValue = fn(&Plant) -> f64;

/// A leg's real outputs: ticks.csv's columns (their names, units and
/// meanings are `hil_engine::log::columns`'), and their values.
pub const LEG_OUTPUTS: &[(LegCol, LegValue)] = &[
    (LegCol::Theta1, |o| o.theta[0]),
    (LegCol::Theta2, |o| o.theta[1]),
    (LegCol::Theta1Dot, |o| o.theta_dot[0]),
    (LegCol::Theta2Dot, |o| o.theta_dot[1]),
    (LegCol::Motor1, |o| o.motor[0]),
    (LegCol::Motor2, |o| o.motor[1]),
    (LegCol::HipX, |o| o.hip[0]),
    (LegCol::HipY, |o| o.hip[1]),
    (LegCol::FootX, |o| o.foot[0]),
    (LegCol::FootY, |o| o.foot[1]),
    (LegCol::Fx, |o| o.ground_force[0]),
    (LegCol::Fy, |o| o.ground_force[1]),
    (LegCol::TauM1, |o| o.tau_motor[0]),
    (LegCol::TauM2, |o| o.tau_motor[1]),
];

/// The robot's real outputs after the legs': ticks.csv's columns and their values.
pub const BODY_OUTPUTS: &[(Col, BodyValue)] = &[
    (Col::BodyX, |p| body(p)[0]),
    (Col::BodyY, |p| body(p)[1]),
    (Col::EnergyKinetic, |p| p.energy().kinetic),
    (Col::EnergyPotential, |p| p.energy().potential()),
    (Col::EnergyDissipated, |p| p.energy().dissipated.total()),
    (Col::ActuatorWork, |p| p.energy().actuator_work),
];

/// The body centre (mean of the hips) [m], as ticks.csv's `body_x`, `body_y`.
pub fn body(p: &Plant) -> [f64; 2] {
    let n = p.model().n_legs();
    let (mut x, mut y) = (0.0, 0.0);
    for i in 0..n {
        x += p.leg(i).hip[0];
        y += p.leg(i).hip[1];
    }
    [x / n as f64, y / n as f64]
}

/// A column's unit and meaning by its full name (ticks.csv's list).
fn described(name: &str) -> (&'static str, String) {
    columns::info_of(name).map_or(("", String::new()), |c| (c.unit, c.meaning.to_string()))
}

/// The boolean outputs after each leg's `contact`: name, meaning.
pub const STATUS_FLAGS: &[(&str, &str)] = &[
    (
        "faulted",
        "the plant diverged (its divergence guard stopped it): fmi DoStep returned an error",
    ),
    ("fell", "the body centre is below run.min_body_height_m"),
];

/// What a variable is.
#[derive(Debug, Clone, Copy)]
pub enum Role {
    /// The independent variable, time [s] (value reference 0).
    Time,
    /// A joint's torque command.
    Input {
        /// The leg (0-based).
        leg: usize,
        /// The joint: 0 hip, 1 knee.
        joint: usize,
    },
    /// A leg's output.
    LegOutput {
        /// The leg (0-based).
        leg: usize,
        /// Its index in [`LEG_OUTPUTS`].
        which: usize,
    },
    /// A robot's output.
    BodyOutput {
        /// Its index in [`BODY_OUTPUTS`].
        which: usize,
    },
    /// The robot's total mass (a calculated parameter).
    TotalMass,
    /// A leg's contact flag.
    Contact {
        /// The leg (0-based).
        leg: usize,
    },
    /// A status flag.
    Status {
        /// Its index in [`STATUS_FLAGS`].
        which: usize,
    },
    /// A number key of the plant.
    RealParam {
        /// The key.
        key: &'static Key,
        /// A pair's element (0 hip, 1 knee); `None` for a number key.
        element: Option<usize>,
    },
    /// A word key of the plant (also the "none"-or-number keys and the soil).
    WordParam {
        /// The key.
        key: &'static Key,
    },
}

/// The type of a variable's value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    /// fmi2Real / fmi3Float64.
    Real,
    /// fmi2Boolean / fmi3Boolean.
    Boolean,
    /// fmi2String / fmi3String.
    String,
}

/// One variable of the FMU.
#[derive(Debug, Clone)]
pub struct Var {
    /// Its name.
    pub name: String,
    /// Its value reference.
    pub vr: u32,
    /// What it is.
    pub role: Role,
    /// Its unit ("" none).
    pub unit: &'static str,
    /// Its description.
    pub description: String,
}

impl Var {
    /// The type of its value.
    pub fn ty(&self) -> Type {
        match self.role {
            Role::Contact { .. } | Role::Status { .. } => Type::Boolean,
            Role::WordParam { .. } => Type::String,
            _ => Type::Real,
        }
    }

    /// True for a parameter the importer may set (before initialization ends).
    pub fn is_parameter(&self) -> bool {
        matches!(self.role, Role::RealParam { .. } | Role::WordParam { .. })
    }

    /// True for an output (what the FMU computes).
    pub fn is_output(&self) -> bool {
        matches!(
            self.role,
            Role::LegOutput { .. }
                | Role::BodyOutput { .. }
                | Role::Contact { .. }
                | Role::Status { .. }
        )
    }

    /// True for the plant rate and the integrator: they decide which steps
    /// the FMU can take (FMI 3.0's structural parameters).
    pub fn is_structural(&self) -> bool {
        match self.role {
            Role::RealParam { key, .. } | Role::WordParam { key } => {
                key.section == "plant" && (key.name == "rate_hz" || key.name == "integrator")
            }
            _ => false,
        }
    }
}

/// The plant keys the FMU exposes: every key but the number of legs (it
/// decides the variables themselves: set it when the FMU is built).
fn keys() -> impl Iterator<Item = &'static Key> {
    KEYS.iter().filter(|k| !matches!(k.field, Field::Legs(..)))
}

/// Every variable of an FMU of `legs` legs, in value-reference order per kind.
pub fn variables(legs: usize) -> Vec<Var> {
    let mut v = vec![Var {
        name: "time".into(),
        vr: 0,
        role: Role::Time,
        unit: "s",
        description: "simulated time: plant steps / f_sr".into(),
    }];
    let joint = ["hip", "knee"];
    for leg in 0..legs {
        for (j, name) in joint.iter().enumerate() {
            v.push(Var {
                name: format!("leg{}_tau{}", leg + 1, j + 1),
                vr: VR_INPUT + (2 * leg + j) as u32,
                role: Role::Input { leg, joint: j },
                unit: "N m",
                description: format!(
                    "{name} torque command of leg {} (eq. 7 saturates it)",
                    leg + 1
                ),
            });
        }
    }
    let mut vr = VR_OUTPUT;
    for leg in 0..legs {
        for (which, (c, _)) in LEG_OUTPUTS.iter().enumerate() {
            let name = columns::leg_name(leg + 1, *c);
            let (unit, description) = described(&name);
            v.push(Var {
                name,
                vr,
                role: Role::LegOutput { leg, which },
                unit,
                description,
            });
            vr += 1;
        }
    }
    for (which, (c, _)) in BODY_OUTPUTS.iter().enumerate() {
        let (unit, description) = described(c.name());
        v.push(Var {
            name: c.name().into(),
            vr,
            role: Role::BodyOutput { which },
            unit,
            description,
        });
        vr += 1;
    }
    v.push(Var {
        name: "total_mass_kg".into(),
        vr,
        role: Role::TotalMass,
        unit: "kg",
        description: "the robot's total mass (body, links and feet)".into(),
    });
    let mut vr = VR_FLAG;
    for leg in 0..legs {
        v.push(Var {
            name: format!("leg{}_contact", leg + 1),
            vr,
            role: Role::Contact { leg },
            unit: "",
            description: "true while the foot touches the ground".into(),
        });
        vr += 1;
    }
    for (which, (name, meaning)) in STATUS_FLAGS.iter().enumerate() {
        v.push(Var {
            name: (*name).into(),
            vr,
            role: Role::Status { which },
            unit: "",
            description: (*meaning).into(),
        });
        vr += 1;
    }
    let (mut real, mut word) = (VR_REAL_PARAM, VR_WORD_PARAM);
    for key in keys() {
        let description = format!("{} ({})", key.meaning, key.field.allowed());
        match key.field {
            Field::Number(..) => {
                v.push(Var {
                    name: key.path(),
                    vr: real,
                    role: Role::RealParam { key, element: None },
                    unit: key.unit,
                    description,
                });
                real += 1;
            }
            Field::Pair(_, range) => {
                for (e, j) in joint.iter().enumerate() {
                    v.push(Var {
                        name: format!("{}[{e}]", key.path()),
                        vr: real,
                        role: Role::RealParam {
                            key,
                            element: Some(e),
                        },
                        unit: key.unit,
                        description: format!("{} ({j}; a number in {range})", key.meaning),
                    });
                    real += 1;
                }
            }
            _ => {
                v.push(Var {
                    name: key.path(),
                    vr: word,
                    role: Role::WordParam { key },
                    unit: "",
                    description,
                });
                word += 1;
            }
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_value_references_are_unique() {
        let v = variables(6);
        let mut names: Vec<&str> = v.iter().map(|x| x.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), v.len());
        let mut vrs: Vec<u32> = v.iter().map(|x| x.vr).collect();
        vrs.sort_unstable();
        vrs.dedup();
        assert_eq!(vrs.len(), v.len());
        assert!(v.iter().any(|x| x.name == "joint.backlash_rad[1]"));
        assert!(v
            .iter()
            .any(|x| x.name == "plant.soil" && x.ty() == Type::String));
        assert!(!v.iter().any(|x| x.name == "robot.legs"));
        // Every output is a ticks.csv column, with its unit and meaning.
        for x in v.iter().filter(|x| x.is_output() && x.ty() == Type::Real) {
            assert!(
                !x.description.is_empty(),
                "{} is not a ticks.csv column",
                x.name
            );
        }
        // Each kind stays inside its range.
        assert!(v
            .iter()
            .filter(|x| x.is_output() && x.ty() == Type::Real)
            .all(|x| (VR_OUTPUT..VR_FLAG).contains(&x.vr)));
    }
}
