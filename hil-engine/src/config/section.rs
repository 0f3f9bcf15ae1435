//! A strict reader of one TOML section: typed getters whose range and
//! default come from the key list ([`super::keys`]), and a final check that
//! no unknown key was given (with the closest known one suggested).

use super::keys::{self, DefaultValue, Key, Kind};
use crate::error::ConfigError;
use std::collections::BTreeSet;
use toml::{Table, Value};

/// Reads keys of `[name]` and remembers which ones were read.
pub struct Section<'a> {
    name: &'static str,
    table: Option<&'a Table>,
    read: BTreeSet<&'static str>,
}

fn as_f64(v: &Value) -> Option<f64> {
    match v {
        Value::Float(x) => Some(*x),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn inside(x: f64, lo: f64, hi: f64, open: bool) -> bool {
    x.is_finite()
        && if open {
            x > lo && x < hi
        } else {
            x >= lo && x <= hi
        }
}

impl<'a> Section<'a> {
    /// Opens `[name]` of `doc`; a missing section reads as all defaults.
    pub fn open(doc: &'a Table, name: &'static str) -> Result<Self, ConfigError> {
        let table = match doc.get(name) {
            None => None,
            Some(Value::Table(t)) => Some(t),
            Some(other) => {
                return Err(ConfigError::NotASection {
                    section: name.into(),
                    found: other.type_str().into(),
                })
            }
        };
        Ok(Self {
            name,
            table,
            read: BTreeSet::new(),
        })
    }

    /// The key's entry in the list (a key read here but not listed is a
    /// bug of this crate, which the key list's tests catch).
    fn key(&self, name: &'static str) -> &'static Key {
        keys::find(self.name, name)
            .unwrap_or_else(|| panic!("{}.{name} is read but not in the key list", self.name))
    }

    fn raw(&mut self, name: &'static str) -> (&'static Key, Option<&'a Value>) {
        self.read.insert(name);
        (self.key(name), self.table.and_then(|t| t.get(name)))
    }

    fn err(&self, k: &Key, v: &Value) -> ConfigError {
        ConfigError::value(format!("{}.{}", self.name, k.name), v, k.kind.allowed())
    }

    /// A number in the key's range.
    pub fn number(&mut self, name: &'static str) -> Result<f64, ConfigError> {
        let (k, v) = self.raw(name);
        let (Kind::Number { lo, hi, open }, DefaultValue::Number(default)) = (k.kind, k.default)
        else {
            panic!("{}.{name} is not a number key", self.name);
        };
        let Some(v) = v else { return Ok(default) };
        as_f64(v)
            .filter(|x| inside(*x, lo, hi, open))
            .ok_or_else(|| self.err(k, v))
    }

    /// A pair `[hip, knee]` in the key's range.
    pub fn pair(&mut self, name: &'static str) -> Result<[f64; 2], ConfigError> {
        let (k, v) = self.raw(name);
        let (Kind::Pair { lo, hi, open }, DefaultValue::Pair(default)) = (k.kind, k.default) else {
            panic!("{}.{name} is not a pair key", self.name);
        };
        let Some(v) = v else { return Ok(default) };
        let arr = v
            .as_array()
            .filter(|a| a.len() == 2)
            .ok_or_else(|| self.err(k, v))?;
        let mut out = [0.0; 2];
        for (o, a) in out.iter_mut().zip(arr) {
            *o = as_f64(a)
                .filter(|x| inside(*x, lo, hi, open))
                .ok_or_else(|| self.err(k, v))?;
        }
        Ok(out)
    }

    /// An integer in the key's range.
    pub fn integer(&mut self, name: &'static str) -> Result<i64, ConfigError> {
        let (k, v) = self.raw(name);
        let (Kind::Integer { lo, hi }, DefaultValue::Integer(default)) = (k.kind, k.default) else {
            panic!("{}.{name} is not an integer key", self.name);
        };
        let Some(v) = v else { return Ok(default) };
        v.as_integer()
            .filter(|x| (lo..=hi).contains(x))
            .ok_or_else(|| self.err(k, v))
    }

    /// An integer of the key's set.
    pub fn one_of(&mut self, name: &'static str) -> Result<u32, ConfigError> {
        let (k, v) = self.raw(name);
        let (Kind::OneOf(values), DefaultValue::Integer(default)) = (k.kind, k.default) else {
            panic!("{}.{name} is not a one-of key", self.name);
        };
        let Some(v) = v else {
            return Ok(u32::try_from(default).expect("a one-of key's default is one of its values"));
        };
        v.as_integer()
            .and_then(|x| u32::try_from(x).ok())
            .filter(|x| values.contains(x))
            .ok_or_else(|| self.err(k, v))
    }

    /// A flag; also `"on"` / `"off"`.
    pub fn flag(&mut self, name: &'static str) -> Result<bool, ConfigError> {
        let (k, v) = self.raw(name);
        let DefaultValue::Flag(default) = k.default else {
            panic!("{}.{name} is not a flag key", self.name);
        };
        let Some(v) = v else { return Ok(default) };
        match v {
            Value::Boolean(b) => Ok(*b),
            Value::String(s) if s == "on" => Ok(true),
            Value::String(s) if s == "off" => Ok(false),
            _ => Err(self.err(k, v)),
        }
    }

    /// One of the key's words.
    pub fn word(&mut self, name: &'static str) -> Result<&'static str, ConfigError> {
        let (k, v) = self.raw(name);
        let (Kind::Word(words), DefaultValue::Text(default)) = (k.kind, k.default) else {
            panic!("{}.{name} is not a word key", self.name);
        };
        let Some(v) = v else { return Ok(default) };
        let given = v.as_str().ok_or_else(|| self.err(k, v))?;
        match words.iter().find(|w| **w == given) {
            Some(w) => Ok(w),
            None => {
                let mut e = self.err(k, v);
                if let (ConfigError::Value { allowed, .. }, Some(s)) =
                    (&mut e, keys::closest(given, words.iter().copied()))
                {
                    *allowed = format!("{allowed} (did you mean {s}?)");
                }
                Err(e)
            }
        }
    }

    /// The log formats a `run.log`-like key names, in `log::FORMATS`' order
    /// (none for `none`); a format unknown or named twice is refused, with
    /// the closest name.
    pub fn logs(&mut self, name: &'static str) -> Result<Vec<&'static str>, ConfigError> {
        let (k, v) = self.raw(name);
        let (Kind::Logs, DefaultValue::Text(default)) = (k.kind, k.default) else {
            panic!("{}.{name} is not a log-list key", self.name);
        };
        let given = match v {
            None => default,
            Some(v) => v.as_str().ok_or_else(|| self.err(k, v))?,
        };
        if given == "none" {
            return Ok(Vec::new());
        }
        let names = || crate::log::FORMATS.iter().map(|f| f.name);
        let mut seen = Vec::new();
        for part in given.split(',').map(str::trim) {
            match names().find(|n| *n == part) {
                Some(n) if !seen.contains(&n) => seen.push(n),
                found => {
                    let v = v
                        .cloned()
                        .unwrap_or_else(|| toml::Value::String(given.into()));
                    let mut e = self.err(k, &v);
                    if let ConfigError::Value { allowed, .. } = &mut e {
                        match (found, keys::closest(part, names())) {
                            (Some(n), _) => *allowed = format!("{allowed} ({n} is named twice)"),
                            (None, Some(s)) => {
                                *allowed =
                                    format!("{allowed} (no format {part:?}; did you mean {s}?)")
                            }
                            (None, None) => *allowed = format!("{allowed} (no format {part:?})"),
                        }
                    }
                    return Err(e);
                }
            }
        }
        Ok(names().filter(|n| seen.contains(n)).collect())
    }

    /// Text, checked by the caller.
    pub fn text(&mut self, name: &'static str) -> Result<String, ConfigError> {
        let (k, v) = self.raw(name);
        let DefaultValue::Text(default) = k.default else {
            panic!("{}.{name} is not a text key", self.name);
        };
        let Some(v) = v else {
            return Ok(default.to_string());
        };
        v.as_str().map(str::to_string).ok_or_else(|| self.err(k, v))
    }

    /// Fails if the section holds a key that no getter asked for, naming
    /// the closest known key.
    pub fn finish(self) -> Result<(), ConfigError> {
        let Some(t) = self.table else { return Ok(()) };
        let known: Vec<&str> = keys::of_section(self.name).map(|k| k.name).collect();
        for k in t.keys() {
            if !self.read.contains(k.as_str()) {
                return Err(ConfigError::UnknownKey {
                    section: self.name.into(),
                    key: k.clone(),
                    suggestion: keys::closest(k, known.iter().copied()).map(str::to_string),
                    known: known.iter().map(|s| s.to_string()).collect(),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(s: &str) -> Table {
        s.parse().unwrap()
    }

    #[test]
    fn defaults_ranges_and_unknown_keys() {
        let d = doc("[locomotion]\nduty_factor = 0.25\nduty_facter = 7\n");
        let mut s = Section::open(&d, "locomotion").unwrap();
        assert_eq!(s.number("duty_factor").unwrap(), 0.25);
        assert_eq!(s.number("step_length_m").unwrap(), 1.0);
        let e = s.finish().unwrap_err().to_string();
        assert!(
            e.contains("locomotion.duty_facter")
                && e.contains("did you mean locomotion.duty_factor"),
            "{e}"
        );

        let d = doc("[locomotion]\nduty_factor = 1.0\n");
        let mut s = Section::open(&d, "locomotion").unwrap();
        let e = s.number("duty_factor").unwrap_err();
        assert_eq!(e.key().as_deref(), Some("locomotion.duty_factor"));
        assert!(e.to_string().contains("(0, 1)"), "{e}");
    }

    #[test]
    fn words_and_pairs() {
        let d = doc("[locomotion]\ngait = \"WG\"\n[controller]\nkp = [1, 2, 3]\n");
        let mut s = Section::open(&d, "locomotion").unwrap();
        let e = s.word("gait").unwrap_err().to_string();
        assert!(
            e.contains("one of wg,") && e.contains("did you mean wg?"),
            "{e}"
        );
        let mut c = Section::open(&d, "controller").unwrap();
        assert!(c.pair("kp").is_err());
    }

    #[test]
    fn one_of_takes_only_its_values() {
        let d = doc("[controller]\nforce_lsb_n = 4\n");
        let mut c = Section::open(&d, "controller").unwrap();
        assert_eq!(c.one_of("force_lsb_n").unwrap(), 4);
        let empty = doc("");
        let mut c = Section::open(&empty, "controller").unwrap();
        assert_eq!(c.one_of("force_lsb_n").unwrap(), 1);
        for bad in ["3", "0", "-2", "2.0", "\"2\""] {
            let d = doc(&format!("[controller]\nforce_lsb_n = {bad}\n"));
            let mut c = Section::open(&d, "controller").unwrap();
            let e = c.one_of("force_lsb_n").unwrap_err();
            assert_eq!(e.key().as_deref(), Some("controller.force_lsb_n"));
            let text = e.to_string();
            assert!(
                text.contains(bad) && text.contains("one of 1, 2, 4, 8"),
                "{text}"
            );
        }
    }
}
