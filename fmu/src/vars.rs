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

use plant::config::{Field, Key, KEYS};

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

/// A leg's real outputs: ticks.csv's name (without `legN_`), unit, meaning.
pub const LEG_OUTPUTS: &[(&str, &str, &str)] = &[
    (
        "theta1",
        "rad",
        "hip angle theta_1 from the downward vertical",
    ),
    ("theta2", "rad", "knee angle theta_2 relative to link 1"),
    ("theta1_dot", "rad/s", "hip angular rate"),
    ("theta2_dot", "rad/s", "knee angular rate"),
    ("motor1", "rad", "hip motor angle (after the gear)"),
    ("motor2", "rad", "knee motor angle (after the gear)"),
    ("hip_x", "m", "hip x"),
    ("hip_y", "m", "hip y"),
    ("foot_x", "m", "foot x"),
    ("foot_y", "m", "foot y"),
    ("fx", "N", "ground force on the foot, x (eq. 11-13)"),
    ("fy", "N", "ground force on the foot, y (eq. 11-13)"),
    (
        "tau_m1",
        "N m",
        "hip torque the actuator applies (saturated, eq. 7)",
    ),
    (
        "tau_m2",
        "N m",
        "knee torque the actuator applies (saturated, eq. 7)",
    ),
];

/// The robot's real outputs after the legs': name, unit, meaning.
pub const BODY_OUTPUTS: &[(&str, &str, &str)] = &[
    (
        "body_x",
        "m",
        "body centre x: the mean of the hips (forward)",
    ),
    (
        "body_y",
        "m",
        "body centre y: the mean of the hips (up), the body height",
    ),
    ("energy_kinetic", "J", "kinetic energy of the robot"),
    (
        "energy_potential",
        "J",
        "potential energy (gravity and springs)",
    ),
    (
        "energy_dissipated",
        "J",
        "energy dissipated so far (dampers, friction, impacts)",
    ),
    ("actuator_work", "J", "work done by the actuators so far"),
];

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
        for (which, (name, unit, meaning)) in LEG_OUTPUTS.iter().enumerate() {
            v.push(Var {
                name: format!("leg{}_{name}", leg + 1),
                vr,
                role: Role::LegOutput { leg, which },
                unit,
                description: (*meaning).into(),
            });
            vr += 1;
        }
    }
    for (which, (name, unit, meaning)) in BODY_OUTPUTS.iter().enumerate() {
        v.push(Var {
            name: (*name).into(),
            vr,
            role: Role::BodyOutput { which },
            unit,
            description: (*meaning).into(),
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
        // Each kind stays inside its range.
        assert!(v
            .iter()
            .filter(|x| x.is_output() && x.ty() == Type::Real)
            .all(|x| (VR_OUTPUT..VR_FLAG).contains(&x.vr)));
    }
}
