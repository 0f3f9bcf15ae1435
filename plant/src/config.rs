//! TOML reading, `section.key` setting and validation of a [`Model`].

use crate::ground::Soil;
use crate::model::{
    ContactSolver, EncoderSide, GroundModel, ImpactInertia, Integrator, JointLevel, Model,
};
use std::fmt;
use toml::{Table, Value};

/// What is wrong with a configuration.
#[derive(Debug, Clone, PartialEq)]
pub enum ConfigError {
    /// The text is not TOML.
    Parse(String),
    /// A section this crate does not know (and the caller did not declare foreign).
    UnknownSection {
        /// Section name.
        section: String,
    },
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
            Self::Parse(e) => write!(f, "config is not valid TOML: {e}"),
            Self::UnknownSection { section } => write!(
                f,
                "unknown section [{section}]: the plant reads [robot], [joint], [ground], [[soil]], [plant]"
            ),
            Self::UnknownKey { key } => write!(f, "unknown key {key}"),
            Self::Invalid {
                key,
                value,
                allowed,
            } => write!(f, "{key} = {value}: allowed {allowed}"),
            Self::UnknownSoil { name, known } => {
                write!(f, "plant.soil = {name:?}: unknown soil; known: {}", known.join(", "))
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

/// Parses a document over the paper defaults.
pub fn parse(text: &str, foreign: &[&str]) -> Result<Model, ConfigError> {
    let doc: Table = text
        .parse()
        .map_err(|e: toml::de::Error| ConfigError::Parse(e.to_string()))?;
    let mut m = Model::paper_default();
    for (section, body) in &doc {
        if foreign.contains(&section.as_str()) {
            continue;
        }
        if section == "soil" {
            read_soils(&mut m, body)?;
            continue;
        }
        if !matches!(section.as_str(), "robot" | "joint" | "ground" | "plant") {
            return Err(ConfigError::UnknownSection {
                section: section.clone(),
            });
        }
        let table = body
            .as_table()
            .ok_or_else(|| invalid(section, body, "a section (table)"))?;
        for (key, value) in table {
            apply(&mut m, section, key, value)?;
        }
    }
    validate(&m)?;
    Ok(m)
}

fn num(key: &str, v: &Value) -> Result<f64, ConfigError> {
    match v {
        Value::Float(x) => Ok(*x),
        Value::Integer(i) => Ok(*i as f64),
        _ => Err(invalid(key, v, "a number")),
    }
}

/// A pair: `[a, b]`, or one number for both.
fn pair(key: &str, v: &Value) -> Result<[f64; 2], ConfigError> {
    match v {
        Value::Array(a) if a.len() == 2 => Ok([num(key, &a[0])?, num(key, &a[1])?]),
        Value::Array(_) => Err(invalid(key, v, "two numbers [hip, knee] or one number")),
        _ => num(key, v).map(|x| [x, x]),
    }
}

fn word<'a>(key: &str, v: &'a Value, allowed: &str) -> Result<&'a str, ConfigError> {
    v.as_str().ok_or_else(|| invalid(key, v, allowed))
}

fn read_soils(m: &mut Model, body: &Value) -> Result<(), ConfigError> {
    let list = body
        .as_array()
        .ok_or_else(|| invalid("soil", body, "an array of tables [[soil]]"))?;
    for (i, entry) in list.iter().enumerate() {
        let t = entry
            .as_table()
            .ok_or_else(|| invalid(&format!("soil[{i}]"), entry, "a table"))?;
        let mut s = Soil {
            name: String::new(),
            young_kn_m2: [0.0, 0.0],
            stiffness: [0.0; 2],
            damping: [0.0; 2],
        };
        let mut have = [false; 5];
        for (k, v) in t {
            let key = format!("soil[{i}].{k}");
            match k.as_str() {
                "name" => {
                    s.name = word(&key, v, "a string")?.to_string();
                    have[0] = true;
                }
                "young_kn_m2" => s.young_kn_m2 = pair(&key, v)?,
                "k_x" => (s.stiffness[0], have[1]) = (num(&key, v)?, true),
                "b_x" => (s.damping[0], have[2]) = (num(&key, v)?, true),
                "k_y" => (s.stiffness[1], have[3]) = (num(&key, v)?, true),
                "b_y" => (s.damping[1], have[4]) = (num(&key, v)?, true),
                _ => return Err(ConfigError::UnknownKey { key }),
            }
        }
        let names = ["name", "k_x", "b_x", "k_y", "b_y"];
        if let Some(j) = have.iter().position(|h| !h) {
            return Err(invalid(
                &format!("soil[{i}].{}", names[j]),
                "(missing)",
                "required",
            ));
        }
        match m.soils.iter_mut().find(|o| o.name == s.name) {
            Some(o) => *o = s,
            None => m.soils.push(s),
        }
    }
    Ok(())
}

/// Writes one `section.key = value` into the model (no range checks; see [`validate`]).
pub fn apply(m: &mut Model, section: &str, key: &str, v: &Value) -> Result<(), ConfigError> {
    let full = format!("{section}.{key}");
    let k = full.as_str();
    let (r, j, g, p) = (&mut m.robot, &mut m.joint, &mut m.ground, &mut m.plant);
    match (section, key) {
        ("robot", "legs") => {
            let n = v
                .as_integer()
                .ok_or_else(|| invalid(k, v, "an even integer >= 4"))?;
            r.legs = usize::try_from(n).map_err(|_| invalid(k, n, "an even integer >= 4"))?;
        }
        ("robot", "stroke_pitch_m") => r.stroke_pitch_m = num(k, v)?,
        ("robot", "link_length_m") => r.link_length_m = pair(k, v)?,
        ("robot", "foot_offset_m") => r.foot_offset_m = num(k, v)?,
        ("robot", "body_mass_kg") => r.body_mass_kg = num(k, v)?,
        ("robot", "link_mass_kg") => r.link_mass_kg = pair(k, v)?,
        ("robot", "foot_mass_kg") => r.foot_mass_kg = num(k, v)?,
        ("robot", "body_stiffness_x") => r.body_stiffness[0] = num(k, v)?,
        ("robot", "body_stiffness_y") => r.body_stiffness[1] = num(k, v)?,
        ("robot", "body_damping_x") => r.body_damping[0] = num(k, v)?,
        ("robot", "body_damping_y") => r.body_damping[1] = num(k, v)?,
        ("joint", "motor_inertia") => j.motor_inertia = pair(k, v)?,
        ("joint", "motor_friction") => j.motor_friction = pair(k, v)?,
        ("joint", "transmission_stiffness") => j.transmission_stiffness = pair(k, v)?,
        ("joint", "transmission_damping") => j.transmission_damping = pair(k, v)?,
        ("joint", "transmission_inertia") => j.transmission_inertia = pair(k, v)?,
        ("joint", "backlash_rad") => j.backlash_rad = pair(k, v)?,
        ("joint", "restitution") => j.restitution = pair(k, v)?,
        ("joint", "torque_max_nm") => j.torque_max_nm = num(k, v)?,
        ("joint", "impact_inertia") => {
            let a = "\"transmission\" or \"link\"";
            j.impact_inertia =
                ImpactInertia::parse(word(k, v, a)?).ok_or_else(|| invalid(k, v, a))?;
        }
        ("ground", "stiffness_x") => g.stiffness[0] = num(k, v)?,
        ("ground", "stiffness_y") => g.stiffness[1] = num(k, v)?,
        ("ground", "damping_nl_x") => g.damping_nl[0] = num(k, v)?,
        ("ground", "damping_nl_y") => g.damping_nl[1] = num(k, v)?,
        ("ground", "exponent_x") => g.exponent[0] = num(k, v)?,
        ("ground", "exponent_y") => g.exponent[1] = num(k, v)?,
        ("ground", "damping_x") => g.damping_lin.get_or_insert([0.0; 2])[0] = num(k, v)?,
        ("ground", "damping_y") => g.damping_lin.get_or_insert([0.0; 2])[1] = num(k, v)?,
        ("plant", "rate_hz") => p.rate_hz = num(k, v)?,
        ("plant", "integrator") => {
            let a = "\"rk2\" or \"rk4\"";
            p.integrator = Integrator::parse(word(k, v, a)?).ok_or_else(|| invalid(k, v, a))?;
        }
        ("plant", "joint_level") => {
            let a = "\"ideal\", \"flexible\" or \"backlash\"";
            p.joint_level = JointLevel::parse(word(k, v, a)?).ok_or_else(|| invalid(k, v, a))?;
        }
        ("plant", "ground_model") => {
            let a = "\"linear\" or \"nonlinear\"";
            p.ground_model = GroundModel::parse(word(k, v, a)?).ok_or_else(|| invalid(k, v, a))?;
        }
        ("plant", "contact_solver") => {
            let a = "\"auto\", \"explicit\" or \"implicit\"";
            p.contact_solver =
                ContactSolver::parse(word(k, v, a)?).ok_or_else(|| invalid(k, v, a))?;
        }
        ("plant", "encoder") => {
            let a = "\"link\" or \"motor\"";
            p.encoder = EncoderSide::parse(word(k, v, a)?).ok_or_else(|| invalid(k, v, a))?;
        }
        ("plant", "soil") => {
            let s = word(k, v, "a soil name or \"none\"")?;
            p.soil = (s != "none").then(|| s.to_string());
        }
        ("plant", "coulomb_friction") => {
            p.coulomb_friction = match v {
                Value::String(s) if s == "none" => None,
                _ => {
                    Some(num(k, v).map_err(|_| invalid(k, v, "\"none\" or a number in (0, 100]"))?)
                }
            }
        }
        ("plant", "conversion_penetration_m") => p.conversion_penetration_m = num(k, v)?,
        ("plant", "backlash_engage_speed_rad_s") => p.backlash_engage_speed_rad_s = num(k, v)?,
        ("plant", "gravity_mps2") => p.gravity_mps2 = num(k, v)?,
        ("plant", "max_penetration_m") => p.guard.max_penetration_m = num(k, v)?,
        ("plant", "max_joint_speed_rad_s") => p.guard.max_joint_speed_rad_s = num(k, v)?,
        _ => return Err(ConfigError::UnknownKey { key: full }),
    }
    Ok(())
}

/// A closed or half-open range check; `lo_open` excludes `lo`.
fn range(key: &str, x: f64, lo: f64, lo_open: bool, hi: f64) -> Result<(), ConfigError> {
    let ok = x.is_finite() && (if lo_open { x > lo } else { x >= lo }) && x <= hi;
    if ok {
        Ok(())
    } else {
        let lb = if lo_open { '(' } else { '[' };
        Err(invalid(key, x, &format!("a number in {lb}{lo}, {hi}]")))
    }
}

fn range2(key: &str, x: [f64; 2], lo: f64, lo_open: bool, hi: f64) -> Result<(), ConfigError> {
    for (i, xi) in x.iter().enumerate() {
        range(&format!("{key}[{i}]"), *xi, lo, lo_open, hi)?;
    }
    Ok(())
}

/// Rejects every non-physical value, naming the key, the value and the allowed range.
pub fn validate(m: &Model) -> Result<(), ConfigError> {
    let r = &m.robot;
    if r.legs < 4 || !r.legs.is_multiple_of(2) || r.legs > 1000 {
        return Err(invalid(
            "robot.legs",
            r.legs,
            "an even integer in [4, 1000]",
        ));
    }
    const BIG: f64 = 1.0e12;
    range("robot.stroke_pitch_m", r.stroke_pitch_m, 0.0, true, 100.0)?;
    range2("robot.link_length_m", r.link_length_m, 0.0, true, 100.0)?;
    range("robot.foot_offset_m", r.foot_offset_m, -100.0, false, 100.0)?;
    range("robot.body_mass_kg", r.body_mass_kg, 0.0, true, 1.0e6)?;
    range2("robot.link_mass_kg", r.link_mass_kg, 0.0, true, 1.0e6)?;
    range("robot.foot_mass_kg", r.foot_mass_kg, 0.0, true, 1.0e6)?;
    range(
        "robot.body_stiffness_x",
        r.body_stiffness[0],
        0.0,
        true,
        BIG,
    )?;
    range(
        "robot.body_stiffness_y",
        r.body_stiffness[1],
        0.0,
        true,
        BIG,
    )?;
    range("robot.body_damping_x", r.body_damping[0], 0.0, false, BIG)?;
    range("robot.body_damping_y", r.body_damping[1], 0.0, false, BIG)?;
    let j = &m.joint;
    range2("joint.motor_inertia", j.motor_inertia, 0.0, true, 1.0e3)?;
    range2("joint.motor_friction", j.motor_friction, 0.0, false, BIG)?;
    range2(
        "joint.transmission_stiffness",
        j.transmission_stiffness,
        0.0,
        true,
        BIG,
    )?;
    range2(
        "joint.transmission_damping",
        j.transmission_damping,
        0.0,
        false,
        BIG,
    )?;
    range2(
        "joint.transmission_inertia",
        j.transmission_inertia,
        0.0,
        true,
        1.0e3,
    )?;
    range2("joint.backlash_rad", j.backlash_rad, 0.0, false, 0.5)?;
    range2("joint.restitution", j.restitution, 0.0, false, 1.0)?;
    range("joint.torque_max_nm", j.torque_max_nm, 0.0, true, 1.0e7)?;
    let g = &m.ground;
    range("ground.stiffness_x", g.stiffness[0], 0.0, true, 1.0e13)?;
    range("ground.stiffness_y", g.stiffness[1], 0.0, true, 1.0e13)?;
    range("ground.damping_nl_x", g.damping_nl[0], 0.0, false, 1.0e13)?;
    range("ground.damping_nl_y", g.damping_nl[1], 0.0, false, 1.0e13)?;
    range("ground.exponent_x", g.exponent[0], 0.0, false, 3.0)?;
    range("ground.exponent_y", g.exponent[1], 0.0, false, 3.0)?;
    if let Some(b) = g.damping_lin {
        range("ground.damping_x", b[0], 0.0, false, 1.0e13)?;
        range("ground.damping_y", b[1], 0.0, false, 1.0e13)?;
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
        range2(&key("young_kn_m2"), s.young_kn_m2, 0.0, false, 1.0e12)?;
        range(&key("k_x"), s.stiffness[0], 0.0, true, 1.0e13)?;
        range(&key("k_y"), s.stiffness[1], 0.0, true, 1.0e13)?;
        range(&key("b_x"), s.damping[0], 0.0, false, 1.0e13)?;
        range(&key("b_y"), s.damping[1], 0.0, false, 1.0e13)?;
    }
    let p = &m.plant;
    range("plant.rate_hz", p.rate_hz, 1.0, false, 1.0e8)?;
    if let Some(name) = &p.soil {
        if m.soil(name).is_none() {
            return Err(ConfigError::UnknownSoil {
                name: name.clone(),
                known: m.soils.iter().map(|s| s.name.clone()).collect(),
            });
        }
    }
    if let Some(mu) = p.coulomb_friction {
        range("plant.coulomb_friction", mu, 0.0, true, 100.0)?;
    }
    range(
        "plant.conversion_penetration_m",
        p.conversion_penetration_m,
        0.0,
        true,
        1.0,
    )?;
    range(
        "plant.backlash_engage_speed_rad_s",
        p.backlash_engage_speed_rad_s,
        0.0,
        false,
        1.0e3,
    )?;
    range("plant.gravity_mps2", p.gravity_mps2, 0.0, false, 100.0)?;
    range(
        "plant.max_penetration_m",
        p.guard.max_penetration_m,
        0.0,
        true,
        10.0,
    )?;
    range(
        "plant.max_joint_speed_rad_s",
        p.guard.max_joint_speed_rad_s,
        0.0,
        true,
        1.0e7,
    )?;
    Ok(())
}

impl Model {
    /// Parses a TOML document over the paper defaults; `foreign_sections` are skipped.
    pub fn from_toml_str(text: &str, foreign_sections: &[&str]) -> Result<Model, ConfigError> {
        parse(text, foreign_sections)
    }

    /// Sets one `section.key` (as in the TOML schema) and re-validates.
    pub fn set(&mut self, key: &str, value: toml::Value) -> Result<(), ConfigError> {
        let (section, name) = key.split_once('.').ok_or_else(|| ConfigError::UnknownKey {
            key: key.to_string(),
        })?;
        let mut m = self.clone();
        apply(&mut m, section, name, &value)?;
        validate(&m)?;
        *self = m;
        Ok(())
    }
}
