//! `viewer.html`: one self-contained page (no network, data embedded) that
//! animates the walk as a stick figure (hips, knees from theta_i1 and L_i1,
//! feet, ground line) with the ground forces as arrows, play/pause, a time
//! slider, and a plot of any logged signal under the animation.
//!
//! URL parameters: `viewer.html#t=0.5&signal=leg1_fy&play=1`.

use crate::ticks::{unit_of, Ticks};
use hil_engine::log::columns::{self, Col, LegCol};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const TEMPLATE: &str = include_str!("viewer.html");

/// Numbers embedded at most (rows x columns), so the page stays a few MB.
const MAX_CELLS: usize = 260_000;

/// What the page shows beyond the data.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewerOptions {
    /// Heading of the page.
    pub title: String,
    /// Link lengths L_i1, L_i2 [m] (the knee is drawn from theta_i1 and L_i1).
    pub link_lengths: [f64; 2],
}

/// Why the viewer cannot be made.
#[derive(Debug, Clone, PartialEq)]
pub enum ViewerError {
    /// A column the drawing needs is missing.
    MissingColumn(String),
    /// The log has no rows.
    NoRows,
}

impl std::fmt::Display for ViewerError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::MissingColumn(c) => write!(f, "viewer: ticks.csv has no column {c}"),
            Self::NoRows => write!(f, "viewer: ticks.csv has no complete row"),
        }
    }
}

impl std::error::Error for ViewerError {}

/// The per-leg columns the stick figure is drawn from.
const DRAWN: [LegCol; 7] = [
    LegCol::HipX,
    LegCol::HipY,
    LegCol::Theta1,
    LegCol::FootX,
    LegCol::FootY,
    LegCol::Fx,
    LegCol::Fy,
];

/// Number of legs in a `ticks.csv` (from its `leg{i}_theta1` columns).
pub fn legs_of(ticks: &Ticks) -> usize {
    (1..)
        .take_while(|i| ticks.of_leg(*i, LegCol::Theta1).is_ok())
        .count()
}

/// The page as text, every `stride`-th row embedded (stride chosen from MAX_CELLS).
pub fn render(ticks: &Ticks, opts: &ViewerOptions) -> Result<String, ViewerError> {
    let n = legs_of(ticks);
    let mut need = vec![Col::T.name().to_string(), Col::BodyX.name().to_string()];
    for i in 1..=n.max(1) {
        for c in DRAWN {
            need.push(columns::leg_name(i, c));
        }
    }
    if let Some(c) = need.iter().find(|c| ticks.col(c).is_err()) {
        return Err(ViewerError::MissingColumn(c.clone()));
    }
    let rows = ticks.rows();
    if rows == 0 {
        return Err(ViewerError::NoRows);
    }
    let cols = ticks.header.len().max(1);
    let stride = (rows * cols).div_ceil(MAX_CELLS).max(1);
    let mut data = String::with_capacity(MAX_CELLS * 10);
    let _ = write!(
        data,
        "{{\"legs\":{n},\"links\":[{},{}],\"stride\":{stride},\"note\":{},\"units\":{{",
        opts.link_lengths[0],
        opts.link_lengths[1],
        json_str(&format!(
            "{rows} rows of ticks.csv read; every {stride}th embedded ({} frames). Knees drawn from theta1 and L1 = {} m; feet at the logged foot position.",
            rows.div_ceil(stride),
            opts.link_lengths[0]
        ))
    );
    for (k, h) in ticks.header.iter().enumerate() {
        let sep = if k == 0 { "" } else { "," };
        let _ = write!(data, "{sep}{}:{}", json_str(h), json_str(unit_of(h)));
    }
    data.push_str("},\"columns\":{");
    for (k, h) in ticks.header.iter().enumerate() {
        let sep = if k == 0 { "" } else { "," };
        let _ = write!(data, "{sep}{}:[", json_str(h));
        let col = ticks.col(h).unwrap_or(&[]);
        for (j, v) in col.iter().step_by(stride).enumerate() {
            if j > 0 {
                data.push(',');
            }
            number(&mut data, *v);
        }
        data.push(']');
    }
    data.push_str("}}");
    Ok(TEMPLATE
        .replace("__HIL_TITLE__", &html_escape(&opts.title))
        .replace("__HIL_DATA__", &data))
}

/// Writes DIR/viewer.html from DIR/ticks.csv data already read.
pub fn write(dir: &Path, ticks: &Ticks, opts: &ViewerOptions) -> Result<PathBuf, String> {
    let page = render(ticks, opts).map_err(|e| e.to_string())?;
    let path = dir.join("viewer.html");
    std::fs::write(&path, page).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

/// A number as JSON (f32 precision is plenty for a picture; beyond f32's range or non-finite = null).
fn number(out: &mut String, v: f64) {
    let x = v as f32;
    if x.is_finite() {
        // The same text as `{x}`, several times faster.
        hil_engine::log::decimal::push(out, x);
    } else {
        out.push_str("null");
    }
}

/// A JSON string literal that is also safe inside a `<script>` element.
fn json_str(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ticks(rows: usize) -> Ticks {
        let mut text = String::from("t,body_x");
        let per = [
            "hip_x", "hip_y", "theta1", "foot_x", "foot_y", "fx", "fy", "theta2",
        ];
        for i in 1..=2 {
            for s in per {
                let _ = write!(text, ",leg{i}_{s}");
            }
        }
        text.push('\n');
        for k in 0..rows {
            let _ = write!(text, "{},{}", k as f64 * 0.001, k as f64 * 0.001);
            for _ in 0..2 * per.len() {
                text.push_str(",0.5");
            }
            text.push('\n');
        }
        Ticks::parse(&text).unwrap()
    }

    #[test]
    fn embeds_data_decimated_and_script_safe() {
        let opts = ViewerOptions {
            title: "a </script> b".into(),
            link_lengths: [0.5, 0.5],
        };
        let page = render(&ticks(100_000), &opts).unwrap();
        assert!(!page.contains("__HIL_"), "placeholders filled");
        assert_eq!(
            page.matches("</script>").count(),
            3,
            "the title cannot close a script"
        );
        let start = page.find("id=\"hil-data\">").unwrap() + 14;
        let end = start + page[start..].find("</script>").unwrap();
        let v: serde_json::Value = serde_json::from_str(&page[start..end]).unwrap();
        assert_eq!(v["legs"], 2);
        let frames = v["columns"]["t"].as_array().unwrap().len();
        assert!(
            frames * 18 <= MAX_CELLS + 18 && frames > 1000,
            "{frames} frames"
        );
        assert_eq!(v["units"]["leg1_fx"], "N");
    }

    #[test]
    fn missing_columns_are_named() {
        let t = Ticks::parse("t,body_x\n0,0\n").unwrap();
        let e = render(
            &t,
            &ViewerOptions {
                title: String::new(),
                link_lengths: [0.5, 0.5],
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("leg1_hip_x"), "{e}");
    }
}
