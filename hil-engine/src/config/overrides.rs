//! `--set SECTION.KEY=VALUE` overrides applied to a TOML document.

use crate::error::HilError;
use toml::{Table, Value};

/// One parsed `SECTION.KEY=VALUE` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Section name (`robot`, `joint`, `plant`, ...).
    pub section: String,
    /// Key inside the section.
    pub key: String,
    /// The value, parsed as a TOML value (a bare word becomes a string).
    pub value: Value,
}

impl Override {
    /// Parses `SECTION.KEY=VALUE`; `what` names the flag in errors.
    pub fn parse(text: &str, what: &str) -> Result<Self, HilError> {
        let bad = |why: &str| HilError::BadInput(format!("{what} {text:?}: {why}"));
        let (path, raw) = text
            .split_once('=')
            .ok_or_else(|| bad("expected SECTION.KEY=VALUE"))?;
        let (section, key) = path
            .trim()
            .split_once('.')
            .ok_or_else(|| bad("the key must name its section, as in robot.body_mass_kg"))?;
        let valid = |s: &str| {
            !s.is_empty()
                && s.chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        };
        if !valid(section) || !valid(key) {
            return Err(bad("section and key are letters, digits, '_' or '-'"));
        }
        Ok(Self {
            section: section.to_string(),
            key: key.to_string(),
            value: parse_value(raw.trim()),
        })
    }

    /// Writes the override into `doc`, creating the section if needed.
    pub fn apply(&self, doc: &mut Table) -> Result<(), HilError> {
        let entry = doc
            .entry(self.section.clone())
            .or_insert_with(|| Value::Table(Table::new()));
        match entry {
            Value::Table(t) => {
                t.insert(self.key.clone(), self.value.clone());
                Ok(())
            }
            _ => Err(HilError::BadInput(format!(
                "--set {}.{}: `{}` is not a section in this config",
                self.section, self.key, self.section
            ))),
        }
    }
}

/// Parses a TOML value; a bare word that is not valid TOML becomes a string.
fn parse_value(raw: &str) -> Value {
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
}
