//! The plant's sections of the document (`[robot]`, `[joint]`, `[ground]`,
//! `[plant]`, `[[soil]]`) read into a `plant::Model` through its typed
//! parameter API: each value becomes a `plant::Param` and is set by its key
//! of `plant::config::KEYS` (no text in between); the model is validated
//! once at the end. [`resolved`] is the way back: every key's value as TOML.

use crate::error::ConfigError;
use plant::config::{apply, find, validate, KEYS};
use plant::{Model, Param, Soil};
use toml::{Table, Value};

/// The plant's sections: its keys' and `soil` (the `[[soil]]` array of Table II).
pub fn sections() -> impl Iterator<Item = &'static str> {
    plant::config::SECTIONS.iter().copied().chain(["soil"])
}

fn number(key: &str, v: &Value) -> Result<f64, ConfigError> {
    match v {
        Value::Float(x) => Ok(*x),
        Value::Integer(i) => Ok(*i as f64),
        _ => Err(ConfigError::value(key, v, "a number")),
    }
}

/// The TOML value `v` of key `path` as a parameter (what the key allows, if not).
fn param(path: &str, v: &Value, allowed: impl Fn() -> String) -> Result<Param, ConfigError> {
    let bad = || ConfigError::value(path, v, allowed());
    Ok(match v {
        Value::Float(x) => Param::Number(*x),
        Value::Integer(i) => Param::Integer(*i),
        Value::String(w) => Param::Word(w.clone()),
        Value::Array(a) if a.len() == 2 => Param::Pair([
            number(path, &a[0]).map_err(|_| bad())?,
            number(path, &a[1]).map_err(|_| bad())?,
        ]),
        _ => return Err(bad()),
    })
}

/// As TOML.
fn toml_of(p: Param) -> Value {
    match p {
        Param::Number(x) => Value::Float(x),
        Param::Pair(p) => Value::Array(p.iter().map(|x| Value::Float(*x)).collect()),
        Param::Integer(i) => Value::Integer(i),
        Param::Word(w) => Value::String(w),
    }
}

/// The model `doc`'s plant sections give over the paper defaults.
pub fn read(doc: &Table) -> Result<Model, ConfigError> {
    let mut m = Model::paper_default();
    // The soils first: `plant.soil` may name one of them.
    if let Some(list) = doc.get("soil") {
        read_soils(&mut m, list)?;
    }
    for section in plant::config::SECTIONS {
        let Some(body) = doc.get(*section) else {
            continue;
        };
        let table = body.as_table().ok_or_else(|| ConfigError::NotASection {
            section: section.to_string(),
            found: body.type_str().into(),
        })?;
        for (key, value) in table {
            let path = format!("{section}.{key}");
            let k = find(section, key).ok_or_else(|| {
                ConfigError::from(plant::ConfigError::UnknownKey { key: path.clone() })
            })?;
            let p = param(&path, value, || k.field.allowed())?;
            apply(&mut m, section, key, &p)?;
        }
    }
    validate(&m)?;
    Ok(m)
}

fn read_soils(m: &mut Model, body: &Value) -> Result<(), ConfigError> {
    let list = body
        .as_array()
        .ok_or_else(|| ConfigError::value("soil", body, "an array of tables [[soil]]"))?;
    for (i, entry) in list.iter().enumerate() {
        let at = |k: &str| format!("soil[{i}].{k}");
        let t = entry
            .as_table()
            .ok_or_else(|| ConfigError::value(format!("soil[{i}]"), entry, "a table"))?;
        let mut s = Soil {
            name: String::new(),
            young_kn_m2: [0.0, 0.0],
            stiffness: [0.0; 2],
            damping: [0.0; 2],
        };
        let mut have = [false; 5];
        for (k, v) in t {
            let key = at(k);
            match k.as_str() {
                "name" => {
                    s.name = v
                        .as_str()
                        .ok_or_else(|| ConfigError::value(&key, v, "a string"))?
                        .to_string();
                    have[0] = true;
                }
                "young_kn_m2" => {
                    s.young_kn_m2 = match param(&key, v, || "two numbers or one number".into())? {
                        Param::Pair(p) => p,
                        _ => [number(&key, v)?; 2],
                    }
                }
                "k_x" => (s.stiffness[0], have[1]) = (number(&key, v)?, true),
                "b_x" => (s.damping[0], have[2]) = (number(&key, v)?, true),
                "k_y" => (s.stiffness[1], have[3]) = (number(&key, v)?, true),
                "b_y" => (s.damping[1], have[4]) = (number(&key, v)?, true),
                _ => {
                    return Err(ConfigError::from(plant::ConfigError::UnknownKey { key }));
                }
            }
        }
        let names = ["name", "k_x", "b_x", "k_y", "b_y"];
        if let Some(j) = have.iter().position(|h| !h) {
            return Err(ConfigError::value(at(names[j]), "(missing)", "required"));
        }
        m.put_soil(s);
    }
    Ok(())
}

/// Every plant key with its value in `m`, and the soils as `[[soil]]`: a
/// configuration that builds the same model.
pub fn resolved(m: &Model) -> Table {
    let mut out = Table::new();
    for k in KEYS {
        let section = out
            .entry(k.section)
            .or_insert_with(|| Value::Table(Table::new()));
        if let Value::Table(t) = section {
            t.insert(k.name.into(), toml_of(k.get(m)));
        }
    }
    let soils = m
        .soils
        .iter()
        .map(|s| {
            let mut t = Table::new();
            t.insert("name".into(), Value::String(s.name.clone()));
            t.insert("young_kn_m2".into(), toml_of(Param::Pair(s.young_kn_m2)));
            for (name, x) in [
                ("k_x", s.stiffness[0]),
                ("b_x", s.damping[0]),
                ("k_y", s.stiffness[1]),
                ("b_y", s.damping[1]),
            ] {
                t.insert(name.into(), Value::Float(x));
            }
            Value::Table(t)
        })
        .collect();
    out.insert("soil".into(), Value::Array(soils));
    for d in derived(m).into_iter().filter(|d| d.replaces) {
        if let Some(Value::Table(g)) = out.get_mut("ground") {
            g.insert(d.key.into(), Value::Float(d.value));
        }
    }
    out
}

/// A `[ground]` key whose value this run takes from elsewhere.
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// The key of `[ground]`.
    pub key: &'static str,
    /// The value the run uses (the key's unit).
    pub value: f64,
    /// What set it.
    pub why: String,
    /// The resolved configuration writes `value` for the key (a soil's
    /// numbers); else the key keeps its word (`"eq13"`) and the value is
    /// only told.
    pub replaces: bool,
}

/// The `[ground]` keys whose value this run takes from elsewhere: with a
/// soil selected, its K and B (and B' from B by eq. 13) replace the
/// `[ground]` numbers; without one, a linear ground's `"eq13"` damping.
pub fn derived(m: &Model) -> Vec<Derived> {
    let delta = m.plant.conversion_penetration_m;
    let soil = m.plant.soil.as_deref().and_then(|n| m.soil(n));
    let Some(s) = soil else {
        // Without a soil, a linear ground's B given as "eq13" comes from B'.
        let linear = m.plant.ground_model == plant::model::GroundModel::Linear;
        let g = &m.ground;
        return [("damping_x", 0), ("damping_y", 1)]
            .into_iter()
            .filter(|&(_, k)| linear && g.damping_lin[k].is_none())
            .map(|(key, k)| Derived {
                key,
                value: plant::ground::linear_from_nonlinear(g.damping_nl[k], delta, g.exponent[k]),
                why: format!(
                    "\"eq13\": from ground.{} by eq. (13)",
                    ["damping_nl_x", "damping_nl_y"][k]
                ),
                replaces: false,
            })
            .collect();
    };
    let name = m.plant.soil.as_deref().unwrap_or_default();
    let nl =
        |k: usize| plant::ground::nonlinear_from_linear(s.damping[k], delta, m.ground.exponent[k]);
    let why = format!("plant.soil = {name:?} (its K and B; B' by eq. 13)");
    [
        ("stiffness_x", s.stiffness[0]),
        ("stiffness_y", s.stiffness[1]),
        ("damping_nl_x", nl(0)),
        ("damping_nl_y", nl(1)),
        ("damping_x", s.damping[0]),
        ("damping_y", s.damping[1]),
    ]
    .into_iter()
    .map(|(key, value)| Derived {
        key,
        value,
        why: why.clone(),
        replaces: true,
    })
    .collect()
}
