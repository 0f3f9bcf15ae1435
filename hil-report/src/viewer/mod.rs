//! `viewer.html`: one self-contained page (no network, data embedded) that
//! animates the walk as a stick figure (hips, knees from theta_i1 and L_i1,
//! feet, ground line) with the ground forces as arrows and faulted legs
//! marked, and plots any number of logged signals in a time-series panel
//! that zooms and pans, its cursor moving the stick figure.
//!
//! The plot is uPlot (MIT, vendored in `vendor/` with its licence), inlined
//! so the page stays one offline file. The data are every row of
//! `ticks.csv` (up to [`MAX_VALUES`] numbers; beyond that every k-th row,
//! and the page says so): `t` as float64, every other column as float32,
//! little-endian, base64 in one script element, about 5.3 bytes a number.
//!
//! URL parameters: `viewer.html#t=0.5&signals=leg1_fy,leg2_fy&zoom=0.4,0.9&speed=5&play=1`.

use crate::ticks::{unit_of, Ticks};
use hil_engine::log::columns::{self, Col, LegCol};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const TEMPLATE: &str = include_str!("viewer.html");
const UPLOT_JS: &str = include_str!("vendor/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("vendor/uPlot.min.css");
const UPLOT_LICENSE: &str = include_str!("vendor/LICENSE");

/// Numbers embedded at most (rows x columns): 16 s of the default walk at
/// every tick, a page of about 45 MB.
pub const MAX_VALUES: usize = 8_000_000;

/// What the page shows beyond the data.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewerOptions {
    /// Heading of the page.
    pub title: String,
    /// Link lengths L_i1, L_i2 [m] (the knee is drawn from theta_i1 and L_i1).
    pub link_lengths: [f64; 2],
    /// The run's faults as summary.json dates them: the leg's own time
    /// (ticks.csv's fault code starts then) and when the plant heard of it.
    pub faults: Vec<FaultTime>,
}

/// A fault's two times (summary.json's `faults`: `tick`, `seen_tick`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultTime {
    /// The leg (1-based).
    pub leg: u8,
    /// When the leg's controller faulted [s] (its tick / f_sc).
    pub t_s: f64,
    /// When the plant heard of it [s].
    pub seen_s: f64,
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

/// The page as text, every `stride`-th row embedded (stride 1 up to [`MAX_VALUES`]).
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
    // `t` first (as float64), then the other columns in file order.
    let mut names: Vec<&str> = vec![Col::T.name()];
    names.extend(
        ticks
            .header
            .iter()
            .map(String::as_str)
            .filter(|h| *h != Col::T.name()),
    );
    let stride = stride_for(rows, names.len());
    let frames = rows.div_ceil(stride);
    let mut meta = String::with_capacity(64 * names.len());
    let note = if stride == 1 {
        format!(
            "All {rows} rows of ticks.csv are embedded. Knees drawn from theta1 and L1 = {} m; feet at the logged foot position.",
            opts.link_lengths[0]
        )
    } else {
        format!(
            "{rows} rows of ticks.csv read; every {stride}th embedded ({frames} frames: the page holds at most {MAX_VALUES} numbers; `hil plot` reads every row). Knees drawn from theta1 and L1 = {} m; feet at the logged foot position.",
            opts.link_lengths[0]
        )
    };
    let _ = write!(
        meta,
        "{{\"legs\":{n},\"links\":[{},{}],\"rows\":{frames},\"stride\":{stride},\"note\":{},\"names\":[",
        opts.link_lengths[0],
        opts.link_lengths[1],
        json_str(&note)
    );
    for (k, h) in names.iter().enumerate() {
        let sep = if k == 0 { "" } else { "," };
        let _ = write!(meta, "{sep}{}", json_str(h));
    }
    meta.push_str("],\"faults\":[");
    for (k, f) in opts.faults.iter().enumerate() {
        let sep = if k == 0 { "" } else { "," };
        let _ = write!(
            meta,
            "{sep}{{\"leg\":{},\"t\":{},\"seen\":{}}}",
            f.leg, f.t_s, f.seen_s
        );
    }
    meta.push_str("],\"units\":{");
    for (k, h) in names.iter().enumerate() {
        let sep = if k == 0 { "" } else { "," };
        let _ = write!(meta, "{sep}{}:{}", json_str(h), json_str(unit_of(h)));
    }
    meta.push_str("},\"meaning\":{");
    for (k, h) in names.iter().enumerate() {
        let sep = if k == 0 { "" } else { "," };
        let meaning = columns::info_of(h).map(|i| i.meaning).unwrap_or("");
        let _ = write!(meta, "{sep}{}:{}", json_str(h), json_str(meaning));
    }
    meta.push_str("}}");
    let mut bytes = Vec::with_capacity(frames * (8 + 4 * names.len()));
    for (k, h) in names.iter().enumerate() {
        let col = ticks.col(h).unwrap_or(&[]);
        for v in col.iter().step_by(stride) {
            if k == 0 {
                bytes.extend_from_slice(&v.to_le_bytes());
            } else {
                // Beyond f32's range reads as +-inf, NaN stays NaN: the page
                // draws both as gaps.
                bytes.extend_from_slice(&(*v as f32).to_le_bytes());
            }
        }
    }
    let licence = format!(
        "/* uPlot {}, vendored unmodified; its licence:\n{}*/",
        uplot_version(),
        UPLOT_LICENSE
    );
    Ok(TEMPLATE
        .replace("__HIL_TITLE__", &html_escape(&opts.title))
        .replace("__HIL_UPLOT_CSS__", UPLOT_CSS)
        .replace("__HIL_UPLOT_JS__", &format!("{licence}\n{UPLOT_JS}"))
        .replace("__HIL_META__", &meta)
        .replace("__HIL_DATA__", &base64(&bytes)))
}

/// Every how many rows the page embeds: 1 while rows x columns fit [`MAX_VALUES`].
fn stride_for(rows: usize, columns: usize) -> usize {
    (rows * columns).div_ceil(MAX_VALUES).max(1)
}

/// The version in the vendored file's first line (`(v1.6.32)`).
fn uplot_version() -> &'static str {
    UPLOT_JS
        .lines()
        .next()
        .and_then(|l| l.split("(v").nth(1))
        .and_then(|l| l.split(')').next())
        .unwrap_or("(unknown version)")
}

/// Standard base64 with padding (RFC 4648), as `atob` reads it.
fn base64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let v = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for (k, shift) in [18u32, 12, 6, 0].into_iter().enumerate() {
            if k <= chunk.len() {
                out.push(char::from(A[(v >> shift & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Writes DIR/viewer.html from DIR/ticks.csv data already read.
pub fn write(dir: &Path, ticks: &Ticks, opts: &ViewerOptions) -> Result<PathBuf, String> {
    let page = render(ticks, opts).map_err(|e| e.to_string())?;
    let path = dir.join("viewer.html");
    std::fs::write(&path, page).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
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

    /// Decodes standard base64 (the test's own reading of RFC 4648).
    fn unbase64(s: &str) -> Vec<u8> {
        let val = |c: u8| match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c}"),
        };
        let mut out = Vec::new();
        for q in s.as_bytes().chunks(4) {
            let pad = q.iter().filter(|c| **c == b'=').count();
            let v = q
                .iter()
                .take(4 - pad)
                .fold(0u32, |a, c| a << 6 | u32::from(val(*c)))
                << (6 * pad);
            out.extend_from_slice(&v.to_be_bytes()[1..4 - pad]);
        }
        out
    }

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (plain, enc) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), enc);
            assert_eq!(unbase64(enc), plain.as_bytes());
        }
    }

    #[test]
    fn embeds_every_row_and_is_script_safe() {
        let opts = ViewerOptions {
            title: "a </script> b".into(),
            link_lengths: [0.5, 0.5],
            faults: vec![FaultTime {
                leg: 3,
                t_s: 0.602,
                seen_s: 0.7,
            }],
        };
        let rows = 100_000;
        let page = render(&ticks(rows), &opts).unwrap();
        assert!(!page.contains("__HIL_"), "placeholders filled");
        assert_eq!(
            page.matches("</script>").count(),
            5,
            "the title cannot close a script"
        );
        let inner = |id: &str| {
            let key = format!("id=\"{id}\">");
            let start = page.find(&key).unwrap() + key.len();
            let end = start + page[start..].find("</script>").unwrap();
            &page[start..end]
        };
        let v: serde_json::Value = serde_json::from_str(inner("hil-meta")).unwrap();
        assert_eq!(v["legs"], 2);
        assert_eq!(v["rows"], rows, "every row embedded");
        assert_eq!(v["stride"], 1);
        assert_eq!(v["units"]["leg1_fx"], "N");
        let names = v["names"].as_array().unwrap();
        assert_eq!(v["faults"][0]["leg"], 3);
        assert_eq!(v["faults"][0]["t"], 0.602);
        assert_eq!(v["faults"][0]["seen"], 0.7);
        assert_eq!(names[0], "t");
        let bytes = unbase64(inner("hil-data").trim());
        assert_eq!(bytes.len(), rows * (8 + 4 * (names.len() - 1)));
        // Row 777's t (float64) and body_x (float32, the next column).
        let t777 = f64::from_le_bytes(bytes[777 * 8..777 * 8 + 8].try_into().unwrap());
        assert_eq!(t777, 777.0 * 0.001);
        let o = rows * 8 + 777 * 4;
        let x777 = f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
        assert_eq!(x777, (777.0f64 * 0.001) as f32);
    }

    #[test]
    fn long_logs_are_decimated_and_say_so() {
        assert_eq!(stride_for(6_000, 241), 1);
        assert_eq!(
            stride_for(33_000, 241),
            1,
            "16 s of the default walk: every tick"
        );
        assert_eq!(stride_for(34_000, 241), 2);
        assert_eq!(
            stride_for(7_200_000, 241),
            217,
            "an hour: a page of MAX_VALUES numbers"
        );
    }

    #[test]
    fn missing_columns_are_named() {
        let t = Ticks::parse("t,body_x\n0,0\n").unwrap();
        let e = render(
            &t,
            &ViewerOptions {
                title: String::new(),
                link_lengths: [0.5, 0.5],
                faults: Vec::new(),
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("leg1_hip_x"), "{e}");
    }
}
