//! Overrides of the configuration document, one mechanism for every flag
//! that sets a key: `--set SECTION.KEY=VALUE`, `--set SECTION.KEY[i]=VALUE`
//! (one element of a pair, such as `controller.kp[0]`, the hip's K_p of eq.
//! 14), the named flags (`--gait`, `--beta`, ...), `--fault KEY=VALUE` and
//! the sweep's axes.

use crate::error::ConfigError;
use toml::{Table, Value};

/// Where a value goes in the config document.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyPath {
    /// Section name (`controller`, `locomotion`, `plant`, ...).
    pub section: String,
    /// Key inside the section.
    pub key: String,
    /// For an array key, the element set (0 = hip, 1 = knee for pairs).
    pub index: Option<usize>,
}

fn valid(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

impl KeyPath {
    /// Parses `section.key` or `section.key[i]`; `flag` names the flag in errors.
    pub fn parse(text: &str, flag: &str) -> Result<Self, ConfigError> {
        let bad = |why: &str| ConfigError::Override {
            flag: flag.into(),
            text: text.into(),
            reason: why.into(),
        };
        let (section, rest) = text.trim().split_once('.').ok_or_else(|| {
            bad("the key must name its section, as in robot.body_mass_kg or controller.kp[0]")
        })?;
        let (key, index) = match rest.split_once('[') {
            None => (rest, None),
            Some((k, i)) => {
                let i = i
                    .strip_suffix(']')
                    .and_then(|i| i.parse::<usize>().ok())
                    .ok_or_else(|| bad("an element is written key[i], i = 0, 1, ..."))?;
                (k, Some(i))
            }
        };
        if !valid(section) || !valid(key) {
            return Err(bad("section and key are letters, digits, '_' or '-'"));
        }
        Ok(Self {
            section: section.into(),
            key: key.into(),
            index,
        })
    }

    /// `section.key` or `section.key[i]`.
    pub fn name(&self) -> String {
        match self.index {
            None => format!("{}.{}", self.section, self.key),
            Some(i) => format!("{}.{}[{i}]", self.section, self.key),
        }
    }

    /// Writes `value` into `doc`, creating the section if needed; an
    /// element needs the whole array, taken from `doc` or else from the
    /// key's default.
    pub fn apply(&self, doc: &mut Table, value: &Value) -> Result<(), ConfigError> {
        let current = doc
            .get(&self.section)
            .and_then(Value::as_table)
            .and_then(|t| t.get(&self.key))
            .cloned();
        let section = doc
            .entry(self.section.clone())
            .or_insert_with(|| Value::Table(Table::new()));
        let Value::Table(t) = section else {
            return Err(ConfigError::NotASection {
                section: self.section.clone(),
                found: section.type_str().into(),
            });
        };
        let Some(i) = self.index else {
            t.insert(self.key.clone(), value.clone());
            return Ok(());
        };
        let mut arr = match current {
            Some(Value::Array(a)) => a,
            Some(other) => {
                return Err(ConfigError::value(
                    self.name(),
                    format!("{}.{} = {other}", self.section, self.key),
                    "an element of an array key",
                ))
            }
            None => super::default_array(&self.section, &self.key).ok_or_else(|| {
                if let Some(e) = super::unknown(&self.section, &self.key) {
                    return e;
                }
                ConfigError::value(
                    self.name(),
                    value,
                    format!(
                        "an element of a pair key; {}.{} has none (give the whole value with --set {}.{}=...)",
                        self.section, self.key, self.section, self.key
                    ),
                )
            })?,
        };
        let len = arr.len();
        let slot = arr.get_mut(i).ok_or_else(|| {
            ConfigError::value(self.name(), value, format!("an index below {len}"))
        })?;
        *slot = value.clone();
        t.insert(self.key.clone(), Value::Array(arr));
        Ok(())
    }
}

/// One parsed `SECTION.KEY=VALUE` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Where it goes.
    pub path: KeyPath,
    /// The value, parsed as a TOML value (a bare word becomes a string).
    pub value: Value,
}

impl Override {
    /// Parses `SECTION.KEY=VALUE` or `SECTION.KEY[i]=VALUE`; `flag` names
    /// the flag in errors.
    pub fn parse(text: &str, flag: &str) -> Result<Self, ConfigError> {
        let (path, raw) = text.split_once('=').ok_or_else(|| ConfigError::Override {
            flag: flag.into(),
            text: text.into(),
            reason: "expected SECTION.KEY=VALUE".into(),
        })?;
        Ok(Self {
            path: KeyPath::parse(path, flag).map_err(|e| match e {
                ConfigError::Override { reason, .. } => ConfigError::Override {
                    flag: flag.into(),
                    text: text.into(),
                    reason,
                },
                e => e,
            })?,
            value: parse_value(raw.trim()),
        })
    }

    /// Writes the override into `doc`.
    pub fn apply(&self, doc: &mut Table) -> Result<(), ConfigError> {
        self.path.apply(doc, &self.value)
    }
}

/// Parses a TOML value; a bare word that is not valid TOML becomes a string.
pub fn parse_value(raw: &str) -> Value {
    let probe = format!("v = {raw}");
    match probe.parse::<Table>() {
        Ok(mut t) => t.remove("v").unwrap_or(Value::String(raw.to_string())),
        Err(_) => Value::String(raw.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_arrays_and_words() {
        let o = Override::parse("joint.torque_max_nm=150", "--set").unwrap();
        assert_eq!(o.value, Value::Integer(150));
        let o = Override::parse("controller.kp=[1.0, 2.5]", "--set").unwrap();
        assert_eq!(o.value.as_array().unwrap().len(), 2);
        let o = Override::parse("plant.soil=sand", "--set").unwrap();
        assert_eq!(o.value, Value::String("sand".into()));
    }

    #[test]
    fn malformed_is_refused_with_the_text() {
        let e = Override::parse("torque=3", "--set")
            .unwrap_err()
            .to_string();
        assert!(e.contains("torque=3") && e.contains("section"), "{e}");
        let e = Override::parse("joint.torque", "--set")
            .unwrap_err()
            .to_string();
        assert!(e.contains("SECTION.KEY=VALUE"), "{e}");
        let e = Override::parse("controller.kp[x]=3", "--set")
            .unwrap_err()
            .to_string();
        assert!(e.contains("key[i]"), "{e}");
    }

    #[test]
    fn apply_creates_and_replaces() {
        let mut doc = Table::new();
        Override::parse("run.duration_s=1.5", "--set")
            .unwrap()
            .apply(&mut doc)
            .unwrap();
        assert_eq!(doc["run"]["duration_s"].as_float(), Some(1.5));
        doc.insert("x".into(), Value::Integer(1));
        assert!(Override::parse("x.y=1", "--set")
            .unwrap()
            .apply(&mut doc)
            .is_err());
    }

    #[test]
    fn an_element_takes_the_rest_from_the_default() {
        let mut doc = Table::new();
        Override::parse("controller.kp[0]=2000", "--set")
            .unwrap()
            .apply(&mut doc)
            .unwrap();
        let kp = doc["controller"]["kp"].as_array().unwrap();
        assert_eq!(kp[0], Value::Integer(2000));
        assert_eq!(kp[1].as_float(), Some(4000.0));
        Override::parse("joint.backlash_rad[1]=0.002", "--set")
            .unwrap()
            .apply(&mut doc)
            .unwrap();
        assert_eq!(doc["joint"]["backlash_rad"][0].as_float(), Some(0.001));
        let e = Override::parse("run.duration_s[0]=1", "--set")
            .unwrap()
            .apply(&mut doc)
            .unwrap_err()
            .to_string();
        assert!(e.contains("pair"), "{e}");
    }
}
