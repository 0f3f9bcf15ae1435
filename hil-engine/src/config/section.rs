//! A strict reader of one TOML section: typed getters with defaults and
//! ranges, and a final check that no unknown key was given.

use crate::error::HilError;
use std::collections::BTreeSet;
use toml::{Table, Value};

/// Reads keys of `[name]` and remembers which ones were read.
pub struct Section<'a> {
    name: &'a str,
    table: Option<&'a Table>,
    read: BTreeSet<&'static str>,
}

impl<'a> Section<'a> {
    /// Opens `[name]` of `doc`; a missing section reads as all defaults.
    pub fn open(doc: &'a Table, name: &'a str) -> Result<Self, HilError> {
        let table = match doc.get(name) {
            None => None,
            Some(Value::Table(t)) => Some(t),
            Some(other) => {
                return Err(HilError::BadInput(format!(
                    "`{name}` must be a section ([{name}]), found {}",
                    other.type_str()
                )))
            }
        };
        Ok(Self {
            name,
            table,
            read: BTreeSet::new(),
        })
    }

    fn raw(&mut self, key: &'static str) -> Option<&'a Value> {
        self.read.insert(key);
        self.table.and_then(|t| t.get(key))
    }

    fn err(&self, key: &str, v: &Value, allowed: &str) -> HilError {
        HilError::BadInput(format!("{}.{key} = {v}: allowed {allowed}", self.name))
    }

    /// A finite number in `[lo, hi]` (bounds inclusive unless `open`).
    pub fn number(
        &mut self,
        key: &'static str,
        default: f64,
        lo: f64,
        hi: f64,
        open: bool,
    ) -> Result<f64, HilError> {
        let Some(v) = self.raw(key) else {
            return Ok(default);
        };
        let range = if open {
            format!("a number in ({lo}, {hi})")
        } else {
            format!("a number in [{lo}, {hi}]")
        };
        let x = as_f64(v).ok_or_else(|| self.err(key, v, &range))?;
        let inside = if open {
            x > lo && x < hi
        } else {
            x >= lo && x <= hi
        };
        if !x.is_finite() || !inside {
            return Err(self.err(key, v, &range));
        }
        Ok(x)
    }

    /// A pair of finite numbers, each in `[lo, hi]`.
    pub fn pair(
        &mut self,
        key: &'static str,
        default: [f64; 2],
        lo: f64,
        hi: f64,
    ) -> Result<[f64; 2], HilError> {
        let Some(v) = self.raw(key) else {
            return Ok(default);
        };
        let allowed = format!("two numbers [hip, knee], each in [{lo}, {hi}]");
        let arr = v.as_array().ok_or_else(|| self.err(key, v, &allowed))?;
        if arr.len() != 2 {
            return Err(self.err(key, v, &allowed));
        }
        let mut out = [0.0; 2];
        for (o, a) in out.iter_mut().zip(arr) {
            *o = as_f64(a)
                .filter(|x| x.is_finite() && *x >= lo && *x <= hi)
                .ok_or_else(|| self.err(key, v, &allowed))?;
        }
        Ok(out)
    }

    /// An integer in `[lo, hi]`.
    pub fn integer(
        &mut self,
        key: &'static str,
        default: i64,
        lo: i64,
        hi: i64,
    ) -> Result<i64, HilError> {
        let Some(v) = self.raw(key) else {
            return Ok(default);
        };
        let allowed = format!("an integer in [{lo}, {hi}]");
        match v.as_integer() {
            Some(x) if (lo..=hi).contains(&x) => Ok(x),
            _ => Err(self.err(key, v, &allowed)),
        }
    }

    /// A boolean; also accepts the strings "on"/"off".
    pub fn flag(&mut self, key: &'static str, default: bool) -> Result<bool, HilError> {
        let Some(v) = self.raw(key) else {
            return Ok(default);
        };
        match v {
            Value::Boolean(b) => Ok(*b),
            Value::String(s) if s == "on" => Ok(true),
            Value::String(s) if s == "off" => Ok(false),
            _ => Err(self.err(key, v, "true/false (or \"on\"/\"off\")")),
        }
    }

    /// One of the listed words.
    pub fn word(
        &mut self,
        key: &'static str,
        default: &'static str,
        choices: &[&str],
    ) -> Result<String, HilError> {
        let Some(v) = self.raw(key) else {
            return Ok(default.to_string());
        };
        match v.as_str() {
            Some(s) if choices.contains(&s) => Ok(s.to_string()),
            _ => Err(self.err(key, v, &format!("one of {}", choices.join(", ")))),
        }
    }

    /// Any string (checked by the caller).
    pub fn string(&mut self, key: &'static str, default: &str) -> Result<String, HilError> {
        let Some(v) = self.raw(key) else {
            return Ok(default.to_string());
        };
        v.as_str()
            .map(str::to_string)
            .ok_or_else(|| self.err(key, v, "a string"))
    }

    /// Fails if the section holds a key that no getter asked for.
    pub fn finish(self) -> Result<(), HilError> {
        if let Some(t) = self.table {
            for k in t.keys() {
                if !self.read.contains(k.as_str()) {
                    let known: Vec<&str> = self.read.iter().copied().collect();
                    return Err(HilError::BadInput(format!(
                        "{}.{k}: unknown key; the keys of [{}] are {}",
                        self.name,
                        self.name,
                        known.join(", ")
                    )));
                }
            }
        }
        Ok(())
    }
}

fn as_f64(v: &Value) -> Option<f64> {
    match v {
        Value::Float(x) => Some(*x),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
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
        let d = doc("[a]\nx = 0.5\ny = 7\n");
        let mut s = Section::open(&d, "a").unwrap();
        assert_eq!(s.number("x", 1.0, 0.0, 1.0, true).unwrap(), 0.5);
        assert_eq!(s.number("z", 0.25, 0.0, 1.0, true).unwrap(), 0.25);
        let e = s.finish().unwrap_err().to_string();
        assert!(e.contains("a.y") && e.contains("unknown"), "{e}");

        let d = doc("[a]\nx = 1.0\n");
        let mut s = Section::open(&d, "a").unwrap();
        let e = s.number("x", 0.5, 0.0, 1.0, true).unwrap_err().to_string();
        assert!(e.contains("a.x = 1.0") && e.contains("(0, 1)"), "{e}");
    }

    #[test]
    fn words_and_pairs() {
        let d = doc("[a]\ng = \"zz\"\np = [1, 2, 3]\n");
        let mut s = Section::open(&d, "a").unwrap();
        let e = s.word("g", "wg", &["wg", "bw"]).unwrap_err().to_string();
        assert!(e.contains("one of wg, bw"), "{e}");
        assert!(s.pair("p", [0.0; 2], 0.0, 9.0).is_err());
    }
}
