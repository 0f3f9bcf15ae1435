//! One sweep axis: a config key (`section.key`, or `section.key[i]` for one
//! element of a pair such as `controller.kp[0]`, the hip's K_p of eq. 14)
//! and its list of values, from `--set-grid` (a list) or `--range` (lo:hi:n).

use hil_engine::HilError;
use toml::{Table, Value};

pub use hil_engine::config::overrides::KeyPath;

/// A swept key and its values, in sweep order.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The key.
    pub key: KeyPath,
    /// Its values (at least one).
    pub values: Vec<Value>,
}

impl Axis {
    /// Parses `KEY=[a,b,c]` or `KEY=a,b,c` (`--set-grid`); words need no quotes.
    pub fn grid(text: &str) -> Result<Self, HilError> {
        let (k, raw) = split(text, "--set-grid")?;
        let key = KeyPath::parse(k, "--set-grid")?;
        let values = list(raw.trim());
        if values.is_empty() {
            return Err(HilError::BadInput(format!(
                "--set-grid {text:?}: the list of values is empty"
            )));
        }
        Ok(Self { key, values })
    }

    /// Parses `KEY=lo:hi:n` (`--range`): n values evenly from lo to hi inclusive.
    pub fn range(text: &str) -> Result<Self, HilError> {
        let (k, raw) = split(text, "--range")?;
        let key = KeyPath::parse(k, "--range")?;
        let bad = |why: &str| HilError::BadInput(format!("--range {text:?}: {why}"));
        let parts: Vec<&str> = raw.split(':').map(str::trim).collect();
        let [lo, hi, n] = parts[..] else {
            return Err(bad(
                "expected KEY=lo:hi:n, e.g. controller.k_alpha[0]=100:500:5",
            ));
        };
        let num = |s: &str| s.parse::<f64>().ok().filter(|x| x.is_finite());
        let (Some(a), Some(b)) = (num(lo), num(hi)) else {
            return Err(bad("lo and hi must be finite numbers"));
        };
        let n: usize = n
            .parse()
            .ok()
            .filter(|n| (1..=100_000).contains(n))
            .ok_or_else(|| bad("n must be a whole number of points in 1..=100000"))?;
        Ok(Self {
            key,
            values: linspace(a, b, n, integral(lo) && integral(hi)),
        })
    }

    /// The column name of this axis.
    pub fn name(&self) -> String {
        self.key.name()
    }
}

fn split<'a>(text: &'a str, flag: &str) -> Result<(&'a str, &'a str), HilError> {
    text.split_once('=')
        .ok_or_else(|| HilError::BadInput(format!("{flag} {text:?}: expected KEY=VALUES")))
}

fn integral(s: &str) -> bool {
    s.parse::<i64>().is_ok()
}

/// `n` values from `a` to `b`; integers when both ends and every step are whole.
fn linspace(a: f64, b: f64, n: usize, ints: bool) -> Vec<Value> {
    if n == 1 {
        return vec![number(a, ints)];
    }
    let step = (b - a) / (n - 1) as f64;
    let whole = ints && step.fract() == 0.0;
    (0..n)
        .map(|i| {
            let x = if i + 1 == n { b } else { a + step * i as f64 };
            number(tidy(x), whole)
        })
        .collect()
}

/// Rounds to 12 significant digits, so 0.1 + 0.2 prints as 0.3.
fn tidy(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

fn number(x: f64, int: bool) -> Value {
    if int && x.abs() < 9.0e15 {
        Value::Integer(x as i64)
    } else {
        Value::Float(x)
    }
}

/// A list: a TOML array, else comma-separated items (each TOML or a bare word).
fn list(raw: &str) -> Vec<Value> {
    if let Ok(mut t) = format!("v = {raw}").parse::<Table>() {
        match t.remove("v") {
            Some(Value::Array(a)) => return a,
            Some(v) if !raw.contains(',') => return vec![v],
            _ => {}
        }
    }
    let inner = raw
        .strip_prefix('[')
        .and_then(|r| r.strip_suffix(']'))
        .unwrap_or(raw);
    split_top(inner)
        .into_iter()
        .filter(|s| !s.is_empty())
        .map(|s| scalar(&s))
        .collect()
}

/// Splits at commas outside brackets and quotes.
fn split_top(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quoted) = (Vec::new(), String::new(), 0i32, false);
    for c in s.chars() {
        match c {
            '"' => quoted = !quoted,
            '[' if !quoted => depth += 1,
            ']' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(cur.trim().to_string());
                cur.clear();
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur.trim().to_string());
    out
}

/// One item: a TOML value, or the bare word as a string.
fn scalar(raw: &str) -> Value {
    match format!("v = {raw}").parse::<Table>() {
        Ok(mut t) => t.remove("v").unwrap_or(Value::String(raw.into())),
        Err(_) => Value::String(raw.into()),
    }
}

/// A value as written in the CSV: words bare, numbers shortest round-trip.
pub fn show(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Integer(i) => i.to_string(),
        Value::Float(x) => format!("{x}"),
        Value::Boolean(b) => b.to_string(),
        Value::Array(a) => format!("[{}]", a.iter().map(show).collect::<Vec<_>>().join(",")),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_of_words_numbers_and_arrays() {
        let a = Axis::grid("locomotion.gait=wg,epfc").unwrap();
        assert_eq!(
            a.values,
            vec![Value::String("wg".into()), Value::String("epfc".into())]
        );
        let a = Axis::grid("controller.kp[0]=[1000,1500,2000]").unwrap();
        assert_eq!(a.key.index, Some(0));
        assert_eq!(a.values.len(), 3);
        assert_eq!(a.name(), "controller.kp[0]");
        let a = Axis::grid("controller.kp=[[1000,4000],[1500,4000]]").unwrap();
        assert_eq!(a.values.len(), 2);
        assert_eq!(show(&a.values[1]), "[1500,4000]");
        let a = Axis::grid("locomotion.gait=[wg, bw]").unwrap();
        assert_eq!(show(&a.values[1]), "bw");
        assert!(Axis::grid("locomotion.gait=").is_err());
        assert!(Axis::grid("gait=wg").is_err());
    }

    #[test]
    fn ranges_are_inclusive_and_tidy() {
        let a = Axis::range("controller.k_alpha[0]=100:500:5").unwrap();
        let shown: Vec<String> = a.values.iter().map(show).collect();
        assert_eq!(shown, ["100", "200", "300", "400", "500"]);
        assert!(matches!(a.values[0], Value::Integer(100)));
        let a = Axis::range("locomotion.duty_factor=0.1:0.9:9").unwrap();
        assert_eq!(show(&a.values[2]), "0.3");
        assert_eq!(show(&a.values[8]), "0.9");
        let a = Axis::range("x.y=1:2:1").unwrap();
        assert_eq!(a.values.len(), 1);
        assert!(Axis::range("x.y=1:2").is_err());
        assert!(Axis::range("x.y=1:2:0").is_err());
        assert!(Axis::range("x.y=a:2:3").is_err());
    }

    #[test]
    fn element_keys_fill_in_the_default_pair() {
        let base = hil_engine::config::build(Table::new()).unwrap();
        let k = KeyPath::parse("controller.kp[0]", "--set-grid").unwrap();
        let mut doc = Table::new();
        k.apply(&mut doc, &Value::Integer(900)).unwrap();
        let kp = doc["controller"]["kp"].as_array().unwrap();
        assert_eq!(kp[0], Value::Integer(900));
        assert_eq!(kp[1].as_float(), Some(f64::from(base.legs[0].gains[1].kp)));
        let k = KeyPath::parse("controller.kp[2]", "--set-grid").unwrap();
        assert!(k.apply(&mut doc, &Value::Integer(1)).is_err());
        assert!(KeyPath::parse("controller.kp[x]", "--set-grid").is_err());
    }
}
