//! The model's parameters by key: one table ([`KEYS`]) through which a
//! [`Model`] is set, read and validated, each value a typed [`Param`]. The
//! plant reads no file format: `hil`'s TOML configuration is one front end
//! of this table (in `hil-engine`); another (an FMU's variables, a Python
//! binding) sets the same keys with the same values and gets the same
//! errors.

use crate::ground::Soil;
use crate::model::{
    ContactSolver, EncoderSide, GroundModel, ImpactInertia, Integrator, JointLevel, Model,
};
use std::fmt;

/// What is wrong with a configuration.
#[derive(Debug, Clone, PartialEq)]
pub enum ConfigError {
    /// A key this crate does not know.
    UnknownKey {
        /// `section.key`.
        key: String,
    },
    /// A value of the wrong kind or outside the allowed range.
    Invalid {
        /// `section.key` (with `[j]` for an array element).
        key: String,
        /// The value as given.
        value: String,
        /// The allowed range or set.
        allowed: String,
    },
    /// `plant.soil` names no known soil.
    UnknownSoil {
        /// The name given.
        name: String,
        /// The names known.
        known: Vec<String>,
    },
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::UnknownKey { key } => write!(f, "unknown key {key}"),
            Self::Invalid {
                key,
                value,
                allowed,
            } => write!(f, "{key} = {value}: allowed {allowed}"),
            Self::UnknownSoil { name, known } => {
                write!(
                    f,
                    "plant.soil = {name:?}: unknown soil; known: {}",
                    known.join(", ")
                )
            }
        }
    }
}

impl std::error::Error for ConfigError {}

fn invalid(key: &str, value: impl fmt::Display, allowed: &str) -> ConfigError {
    ConfigError::Invalid {
        key: key.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// A parameter's value as the key table takes and gives it.
#[derive(Debug, Clone, PartialEq)]
pub enum Param {
    /// A number, in the key's unit.
    Number(f64),
    /// `[hip, knee]`, in the key's unit.
    Pair([f64; 2]),
    /// An integer (the number of legs; a number key takes one too).
    Integer(i64),
    /// A word: one of a key's words, `none`, `eq13`, a soil's name.
    Word(String),
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Param::Number(x) => write!(f, "{x}"),
            Param::Pair([a, b]) => write!(f, "[{a}, {b}]"),
            Param::Integer(i) => write!(f, "{i}"),
            Param::Word(w) => write!(f, "{w:?}"),
        }
    }
}

impl From<f64> for Param {
    fn from(x: f64) -> Self {
        Param::Number(x)
    }
}

impl From<[f64; 2]> for Param {
    fn from(x: [f64; 2]) -> Self {
        Param::Pair(x)
    }
}

impl From<i64> for Param {
    fn from(i: i64) -> Self {
        Param::Integer(i)
    }
}

impl From<&str> for Param {
    fn from(w: &str) -> Self {
        Param::Word(w.to_string())
    }
}

impl Param {
    /// A number (an integer as one).
    fn number(&self) -> Option<f64> {
        match *self {
            Param::Number(x) => Some(x),
            Param::Integer(i) => Some(i as f64),
            _ => None,
        }
    }
}

/// A number range: `[lo, hi]`, or `(lo, hi]` when `lo_open`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub lo: f64,
    /// The lower bound itself is excluded.
    pub lo_open: bool,
    /// Upper bound (included).
    pub hi: f64,
}

impl Range {
    /// Whether `x` is finite and inside.
    pub fn contains(&self, x: f64) -> bool {
        x.is_finite()
            && (if self.lo_open {
                x > self.lo
            } else {
                x >= self.lo
            })
            && x <= self.hi
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let lb = if self.lo_open { '(' } else { '[' };
        write!(f, "{lb}{}, {}]", self.lo, self.hi)
    }
}

/// Where a key's value lives in the [`Model`] and what it may be.
#[derive(Clone, Copy)]
pub enum Field {
    /// A number in a range.
    Number(fn(&mut Model) -> &mut f64, Range),
    /// `[hip, knee]` (or one number for both), each in a range.
    Pair(fn(&mut Model) -> &mut [f64; 2], Range),
    /// The number of legs: an even integer in `[lo, hi]`.
    Legs(fn(&mut Model) -> &mut usize, usize, usize),
    /// One of a list of words.
    Word {
        /// The words.
        words: &'static [&'static str],
        /// The model's word.
        get: fn(&Model) -> &'static str,
        /// Sets the word; `false` if it is not one of `words`.
        set: fn(&mut Model, &str) -> bool,
    },
    /// `"none"` (off) or a number in a range.
    NoneOrNumber(fn(&mut Model) -> &mut Option<f64>, Range),
    /// A number in a range, or `"eq13"`: derived from the non-linear damping by eq. (13).
    Eq13OrNumber(fn(&mut Model) -> &mut Option<f64>, Range),
    /// `"none"` (the `[ground]` numbers) or the name of a soil.
    Soil,
}

impl fmt::Debug for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.allowed())
    }
}

impl Field {
    /// What is allowed, in words (errors and `hil config show`).
    pub fn allowed(&self) -> String {
        match self {
            Field::Number(_, r) => format!("a number in {r}"),
            Field::Pair(_, r) => format!("two numbers [hip, knee] or one number, each in {r}"),
            Field::Legs(_, lo, hi) => format!("an even integer in [{lo}, {hi}]"),
            Field::Word { words, .. } => format!(
                "one of {}",
                words
                    .iter()
                    .map(|w| format!("\"{w}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Field::NoneOrNumber(_, r) => format!("\"none\" or a number in {r}"),
            Field::Eq13OrNumber(_, r) => format!("\"eq13\" (from B' by eq. 13) or a number in {r}"),
            Field::Soil => {
                "\"none\" (the [ground] numbers) or a soil of Table II or [[soil]]".into()
            }
        }
    }
}

/// One plant configuration key.
#[derive(Debug, Clone, Copy)]
pub struct Key {
    /// Its section: `robot`, `joint`, `ground` or `plant`.
    pub section: &'static str,
    /// Its name inside the section.
    pub name: &'static str,
    /// Where it lives and what it may be.
    pub field: Field,
    /// Its SI unit ("" when dimensionless).
    pub unit: &'static str,
    /// What it means, with the paper's symbol or equation.
    pub meaning: &'static str,
}

impl Key {
    /// `section.name`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.section, self.name)
    }

    /// The key's value in `m`.
    pub fn get(&self, m: &Model) -> Param {
        let mut m = m.clone();
        match self.field {
            Field::Number(at, _) => Param::Number(*at(&mut m)),
            Field::Pair(at, _) => Param::Pair(*at(&mut m)),
            Field::Legs(at, ..) => Param::Integer(*at(&mut m) as i64),
            Field::Word { get, .. } => Param::Word(get(&m).into()),
            Field::NoneOrNumber(at, _) => at(&mut m).map_or("none".into(), Param::Number),
            Field::Eq13OrNumber(at, _) => at(&mut m).map_or("eq13".into(), Param::Number),
            Field::Soil => Param::Word(m.plant.soil.clone().unwrap_or_else(|| "none".into())),
        }
    }

    /// Writes `v` into the model (the range is checked by [`validate`]).
    fn set(&self, m: &mut Model, v: &Param) -> Result<(), ConfigError> {
        let k = self.path();
        let bad = || invalid(&k, v, &self.field.allowed());
        let word = || match v {
            Param::Word(w) => Some(w.as_str()),
            _ => None,
        };
        match self.field {
            Field::Number(at, _) => *at(m) = v.number().ok_or_else(bad)?,
            Field::Pair(at, _) => {
                *at(m) = match v {
                    Param::Pair(p) => *p,
                    // One number for both joints.
                    _ => [v.number().ok_or_else(bad)?; 2],
                }
            }
            Field::Legs(at, ..) => {
                let Param::Integer(n) = v else {
                    return Err(bad());
                };
                *at(m) = usize::try_from(*n).map_err(|_| bad())?;
            }
            Field::Word { set, .. } => {
                if !set(m, word().ok_or_else(bad)?) {
                    return Err(bad());
                }
            }
            Field::NoneOrNumber(at, _) | Field::Eq13OrNumber(at, _) => {
                let off = if matches!(self.field, Field::NoneOrNumber(..)) {
                    "none"
                } else {
                    "eq13"
                };
                *at(m) = match word() {
                    Some(w) if w == off => None,
                    _ => Some(v.number().ok_or_else(bad)?),
                }
            }
            Field::Soil => {
                let s = word().ok_or_else(bad)?;
                m.plant.soil = (s != "none").then(|| s.to_string());
            }
        }
        Ok(())
    }

    /// Checks the key's value in `m` against its range.
    fn check(&self, m: &Model) -> Result<(), ConfigError> {
        let mut c = m.clone();
        let k = self.path();
        let out = |x: f64, key: &str, r: &Range| within(key, x, *r);
        match self.field {
            Field::Number(at, r) => out(*at(&mut c), &k, &r),
            Field::Pair(at, r) => {
                let x = *at(&mut c);
                out(x[0], &format!("{k}[0]"), &r)?;
                out(x[1], &format!("{k}[1]"), &r)
            }
            Field::Legs(at, lo, hi) => {
                let n = *at(&mut c);
                if n < lo || n > hi || !n.is_multiple_of(2) {
                    return Err(invalid(&k, n, &self.field.allowed()));
                }
                Ok(())
            }
            Field::Word { .. } => Ok(()),
            Field::NoneOrNumber(at, r) | Field::Eq13OrNumber(at, r) => match *at(&mut c) {
                Some(x) => out(x, &k, &r),
                None => Ok(()),
            },
            Field::Soil => match &m.plant.soil {
                Some(name) if m.soil(name).is_none() => Err(ConfigError::UnknownSoil {
                    name: name.clone(),
                    known: m.soils.iter().map(|s| s.name.clone()).collect(),
                }),
                _ => Ok(()),
            },
        }
    }
}

/// `x` in `r`, else the error naming `key`.
fn within(key: &str, x: f64, r: Range) -> Result<(), ConfigError> {
    if r.contains(x) {
        Ok(())
    } else {
        Err(invalid(key, x, &format!("a number in {r}")))
    }
}

const BIG: f64 = 1.0e12;
const STIFF: f64 = 1.0e13;

/// `[lo, hi]`.
const fn closed(lo: f64, hi: f64) -> Range {
    Range {
        lo,
        lo_open: false,
        hi,
    }
}

/// `(lo, hi]`.
const fn above(lo: f64, hi: f64) -> Range {
    Range {
        lo,
        lo_open: true,
        hi,
    }
}

const fn key(
    section: &'static str,
    name: &'static str,
    field: Field,
    unit: &'static str,
    meaning: &'static str,
) -> Key {
    Key {
        section,
        name,
        field,
        unit,
        meaning,
    }
}

macro_rules! word {
    ($ty:ty, $($path:ident).+) => {
        Field::Word {
            words: &<$ty>::NAMES,
            get: |m| m.$($path).+.name(),
            set: |m, w| <$ty>::parse(w).map(|x| m.$($path).+ = x).is_some(),
        }
    };
}

/// The plant's keys (`[robot]`, `[joint]`, `[ground]`, `[plant]`), listed once:
/// [`apply`] sets through them, [`validate`] checks their ranges, [`resolved`]
/// and `hil config show` print them. Defaults are [`Model::paper_default`]'s.
#[rustfmt::skip]
pub const KEYS: &[Key] = &[
    // [robot]: Table I.
    key("robot", "legs", Field::Legs(|m| &mut m.robot.legs, 4, 1000), "", "number of legs n"),
    key("robot", "stroke_pitch_m", Field::Number(|m| &mut m.robot.stroke_pitch_m, above(0.0, 100.0)), "m", "stroke pitch S_P: the x spacing of consecutive pairs' hips"),
    key("robot", "link_length_m", Field::Pair(|m| &mut m.robot.link_length_m, above(0.0, 100.0)), "m", "link lengths L_i1, L_i2"),
    key("robot", "foot_offset_m", Field::Number(|m| &mut m.robot.foot_offset_m, closed(-100.0, 100.0)), "m", "foot offset O_i (a planning quantity)"),
    key("robot", "body_mass_kg", Field::Number(|m| &mut m.robot.body_mass_kg, above(0.0, 1.0e6)), "kg", "body mass M_b, divided into n segments of M_b/n"),
    key("robot", "link_mass_kg", Field::Pair(|m| &mut m.robot.link_mass_kg, above(0.0, 1.0e6)), "kg", "link masses M_ij [hip link, knee link]"),
    key("robot", "foot_mass_kg", Field::Number(|m| &mut m.robot.foot_mass_kg, above(0.0, 1.0e6)), "kg", "foot mass M_if"),
    key("robot", "body_stiffness_x", Field::Number(|m| &mut m.robot.body_stiffness[0], above(0.0, BIG)), "N/m", "stiffness K_xH of the springs between body segments, x"),
    key("robot", "body_stiffness_y", Field::Number(|m| &mut m.robot.body_stiffness[1], above(0.0, BIG)), "N/m", "stiffness K_yH of the springs between body segments, y"),
    key("robot", "body_damping_x", Field::Number(|m| &mut m.robot.body_damping[0], closed(0.0, BIG)), "N s/m", "damping B_xH between body segments, x"),
    key("robot", "body_damping_y", Field::Number(|m| &mut m.robot.body_damping[1], closed(0.0, BIG)), "N s/m", "damping B_yH between body segments, y"),
    // [joint]: Table I, eq. (7)-(9).
    key("joint", "motor_inertia", Field::Pair(|m| &mut m.joint.motor_inertia, above(0.0, 1.0e3)), "kg m^2", "motor inertia J_ijm [hip, knee], eq. (8)"),
    key("joint", "motor_friction", Field::Pair(|m| &mut m.joint.motor_friction, closed(0.0, BIG)), "N m s/rad", "motor viscous friction B_ijm [hip, knee], eq. (8)"),
    key("joint", "transmission_stiffness", Field::Pair(|m| &mut m.joint.transmission_stiffness, above(0.0, BIG)), "N m/rad", "transmission stiffness K_ijT [hip, knee], eq. (8)"),
    key("joint", "transmission_damping", Field::Pair(|m| &mut m.joint.transmission_damping, closed(0.0, BIG)), "N m s/rad", "transmission damping B_ijT [hip, knee], eq. (8)"),
    key("joint", "transmission_inertia", Field::Pair(|m| &mut m.joint.transmission_inertia, above(0.0, 1.0e3)), "kg m^2", "transmission output inertia J_ijT [hip, knee] (backlash joints), eq. (9)"),
    key("joint", "backlash_rad", Field::Pair(|m| &mut m.joint.backlash_rad, closed(0.0, 0.5)), "rad", "backlash dead-zone total width h_ij [hip, knee], eq. (9)"),
    key("joint", "restitution", Field::Pair(|m| &mut m.joint.restitution, closed(0.0, 1.0)), "", "restitution coefficient epsilon_ij of the gear impacts, eq. (9b, 9c)"),
    key("joint", "impact_inertia", word!(ImpactInertia, joint.impact_inertia), "", "the inertia the motor collides with at a backlash impact, eq. (9b, 9c): the transmission output or the link"),
    key("joint", "torque_max_nm", Field::Number(|m| &mut m.joint.torque_max_nm, above(0.0, 1.0e7)), "N m", "actuator saturation tau_ijMax, eq. (7)"),
    // [ground]: Table I, eq. (11)-(13).
    key("ground", "stiffness_x", Field::Number(|m| &mut m.ground.stiffness[0], above(0.0, STIFF)), "N/m", "ground stiffness K_xF, eq. (11, 12)"),
    key("ground", "stiffness_y", Field::Number(|m| &mut m.ground.stiffness[1], above(0.0, STIFF)), "N/m", "ground stiffness K_yF, eq. (11, 12)"),
    key("ground", "damping_nl_x", Field::Number(|m| &mut m.ground.damping_nl[0], closed(0.0, STIFF)), "N s/m^(1+v_x)", "non-linear ground damping B'_xF, eq. (12)"),
    key("ground", "damping_nl_y", Field::Number(|m| &mut m.ground.damping_nl[1], closed(0.0, STIFF)), "N s/m^(1+v_y)", "non-linear ground damping B'_yF, eq. (12)"),
    key("ground", "exponent_x", Field::Number(|m| &mut m.ground.exponent[0], closed(0.0, 3.0)), "", "penetration exponent v_x, eq. (12)"),
    key("ground", "exponent_y", Field::Number(|m| &mut m.ground.exponent[1], closed(0.0, 3.0)), "", "penetration exponent v_y, eq. (12)"),
    key("ground", "damping_x", Field::Eq13OrNumber(|m| &mut m.ground.damping_lin[0], closed(0.0, STIFF)), "N s/m", "linear ground damping B_xF of a linear run without a soil, eq. (11)"),
    key("ground", "damping_y", Field::Eq13OrNumber(|m| &mut m.ground.damping_lin[1], closed(0.0, STIFF)), "N s/m", "linear ground damping B_yF of a linear run without a soil, eq. (11)"),
    // [plant]: the simulation.
    key("plant", "rate_hz", Field::Number(|m| &mut m.plant.rate_hz, closed(1.0, 1.0e8)), "Hz", "plant step rate f_sr (the same as controller.plant_rate_hz)"),
    key("plant", "integrator", word!(Integrator, plant.integrator), "", "fixed-step integrator: rk2 (Heun, the paper's) or rk4"),
    key("plant", "joint_level", word!(JointLevel, plant.joint_level), "", "joint model: ideal (Fig. 2a), flexible (eq. 8, Fig. 2b) or backlash (eq. 9, Fig. 2c)"),
    key("plant", "ground_model", word!(GroundModel, plant.ground_model), "", "contact law: linear (eq. 11) or nonlinear (eq. 12)"),
    key("plant", "contact_solver", word!(ContactSolver, plant.contact_solver), "", "how the contact spring-damper is stepped: explicit, implicit (backward Euler through the foot mobility) or auto (implicit where explicit would be unstable)"),
    key("plant", "encoder", word!(EncoderSide, plant.encoder), "", "which angle the joint sensor reports: the link or the motor"),
    key("plant", "soil", Field::Soil, "", "the soil of Table II (or [[soil]]) whose K and B the ground uses; none: the [ground] numbers"),
    key("plant", "coulomb_friction", Field::NoneOrNumber(|m| &mut m.plant.coulomb_friction, above(0.0, 100.0)), "", "Coulomb friction coefficient mu limiting |f_x| <= mu f_y (beyond the paper); none: off"),
    key("plant", "conversion_penetration_m", Field::Number(|m| &mut m.plant.conversion_penetration_m, above(0.0, 1.0)), "m", "penetration Delta_yFMax of eq. (13) converting B <-> B'"),
    key("plant", "backlash_engage_speed_rad_s", Field::Number(|m| &mut m.plant.backlash_engage_speed_rad_s, closed(0.0, 1.0e3)), "rad/s", "relative gear speed below which a backlash impact ends in engagement"),
    key("plant", "gravity_mps2", Field::Number(|m| &mut m.plant.gravity_mps2, closed(0.0, 100.0)), "m/s^2", "gravity acceleration g"),
    key("plant", "max_penetration_m", Field::Number(|m| &mut m.plant.guard.max_penetration_m, above(0.0, 10.0)), "m", "divergence guard: the largest foot penetration below y = 0"),
    key("plant", "max_joint_speed_rad_s", Field::Number(|m| &mut m.plant.guard.max_joint_speed_rad_s, above(0.0, 1.0e7)), "rad/s", "divergence guard: the largest link, motor or transmission speed"),
];

/// The sections of [`KEYS`], in order (`[[soil]]` is read apart).
pub const SECTIONS: &[&str] = &["robot", "joint", "ground", "plant"];

/// The key `section.name`.
pub fn find(section: &str, name: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.section == section && k.name == name)
}

/// Writes one `section.key = value` into the model (no range checks; see [`validate`]).
pub fn apply(m: &mut Model, section: &str, key: &str, v: &Param) -> Result<(), ConfigError> {
    match find(section, key) {
        Some(k) => k.set(m, v),
        None => Err(ConfigError::UnknownKey {
            key: format!("{section}.{key}"),
        }),
    }
}

/// Rejects every non-physical value, naming the key, the value and the allowed range.
pub fn validate(m: &Model) -> Result<(), ConfigError> {
    for k in KEYS {
        k.check(m)?;
    }
    for (i, s) in m.soils.iter().enumerate() {
        if s.name.is_empty() || s.name == "none" {
            return Err(invalid(
                &format!("soil[{i}].name"),
                format!("{:?}", s.name),
                "a non-empty name other than \"none\"",
            ));
        }
        let key = |k: &str| format!("soil[{i}].{k}");
        within(&key("young_kn_m2[0]"), s.young_kn_m2[0], closed(0.0, BIG))?;
        within(&key("young_kn_m2[1]"), s.young_kn_m2[1], closed(0.0, BIG))?;
        within(&key("k_x"), s.stiffness[0], above(0.0, STIFF))?;
        within(&key("k_y"), s.stiffness[1], above(0.0, STIFF))?;
        within(&key("b_x"), s.damping[0], closed(0.0, STIFF))?;
        within(&key("b_y"), s.damping[1], closed(0.0, STIFF))?;
    }
    Ok(())
}

fn split(key: &str) -> Result<(&str, &str), ConfigError> {
    key.split_once('.').ok_or_else(|| ConfigError::UnknownKey {
        key: key.to_string(),
    })
}

impl Model {
    /// Adds soil `s`, or replaces the soil of its name (checked by [`validate`]).
    pub fn put_soil(&mut self, s: Soil) {
        match self.soils.iter_mut().find(|o| o.name == s.name) {
            Some(o) => *o = s,
            None => self.soils.push(s),
        }
    }

    /// Sets one `section.key` ([`KEYS`]) and re-validates; on an error the
    /// model is unchanged.
    pub fn set(&mut self, key: &str, value: impl Into<Param>) -> Result<(), ConfigError> {
        let (section, name) = split(key)?;
        let mut m = self.clone();
        apply(&mut m, section, name, &value.into())?;
        validate(&m)?;
        *self = m;
        Ok(())
    }

    /// The value of one `section.key` ([`KEYS`]).
    pub fn get(&self, key: &str) -> Result<Param, ConfigError> {
        let (section, name) = split(key)?;
        find(section, name)
            .map(|k| k.get(self))
            .ok_or_else(|| ConfigError::UnknownKey { key: key.into() })
    }

    /// Checks every key's value and the soils ([`validate`]).
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate(self)
    }
}
