//! The pictures of one run folder: the standard plots and the viewer that
//! `hil run` writes next to its logs, and `hil plot DIR --signal ...`.

use crate::plot::{self, Figure, Panel, Series};
use crate::ticks::{unit_of, Ticks};
use crate::viewer::{self, ViewerOptions};
use hil_engine::log::columns::{Col, LegCol};
use hil_engine::HilError;
use std::path::{Path, PathBuf};

/// What `hil plot` draws.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotRequest {
    /// The run folders (or ticks.csv files), the first the reference of `diff`.
    pub dirs: Vec<PathBuf>,
    /// Legend names of the runs, one per folder; empty = the folders' names.
    pub labels: Vec<String>,
    /// Panels, top to bottom: the ticks.csv columns each overlays.
    pub panels: Vec<Vec<String>>,
    /// Under each panel, one of every other run minus the first.
    pub diff: bool,
    /// Output file (.png or .svg); `None` = FIRST_DIR/plots/<signals>.png and .svg.
    pub out: Option<PathBuf>,
    /// Time window [s]; `None` = the whole run.
    pub window: Option<(f64, f64)>,
}

fn plot_err(e: plot::PlotError) -> HilError {
    HilError::BadInput(e.to_string())
}

/// A `ticks.csv` read error as a run-folder error.
pub fn ticks_err(e: crate::ticks::TicksError) -> HilError {
    HilError::BadInput(e.to_string())
}

/// A y-axis label: the column name and its unit.
pub fn label(column: &str) -> String {
    match unit_of(column) {
        "" => column.to_string(),
        u => format!("{column} [{u}]"),
    }
}

/// `hil plot`: panels of overlaid signals of one or more runs over the time
/// axis, with difference panels if asked; returns the files written.
pub fn plot_signals(req: &PlotRequest) -> Result<Vec<PathBuf>, HilError> {
    if req.panels.iter().all(Vec::is_empty) {
        return Err(HilError::BadInput(
            "--signal: give at least one column of ticks.csv".into(),
        ));
    }
    if req.dirs.is_empty() {
        return Err(HilError::BadInput("give at least one run folder".into()));
    }
    if req.diff && req.dirs.len() < 2 {
        return Err(HilError::BadInput(
            "--diff: give two or more run folders (the others minus the first)".into(),
        ));
    }
    if !req.labels.is_empty() && req.labels.len() != req.dirs.len() {
        return Err(HilError::BadInput(format!(
            "--label: {} label(s) for {} run folder(s); give one per folder or none",
            req.labels.len(),
            req.dirs.len()
        )));
    }
    if let Some((a, b)) = req.window {
        if !(a.is_finite() && b.is_finite() && b > a) {
            return Err(HilError::BadInput(format!(
                "--from {a} --to {b}: the window must be finite with from < to"
            )));
        }
    }
    let runs: Vec<Ticks> = req
        .dirs
        .iter()
        .map(|d| Ticks::read(d).map_err(ticks_err))
        .collect::<Result<_, _>>()?;
    let names = if req.labels.is_empty() {
        run_names(&req.dirs)
    } else {
        req.labels.clone()
    };
    let one_run = runs.len() == 1;
    // One axis per unit: a panel whose columns have several units becomes
    // one panel per unit, in the order the units first appear.
    let mut by_unit: Vec<Vec<String>> = Vec::new();
    for cols in req.panels.iter().filter(|p| !p.is_empty()) {
        let mut units: Vec<&str> = Vec::new();
        for c in cols {
            if !units.contains(&unit_of(c)) {
                units.push(unit_of(c));
            }
        }
        for u in units {
            by_unit.push(cols.iter().filter(|c| unit_of(c) == u).cloned().collect());
        }
    }
    let mut panels = Vec::new();
    for cols in &by_unit {
        let mut lines = Vec::new();
        let mut diffs = Vec::new();
        for (k, (run, name)) in runs.iter().zip(&names).enumerate() {
            let t = run.get(Col::T).map_err(ticks_err)?;
            for c in cols {
                let y = run.col(c).map_err(|e| {
                    HilError::BadInput(format!("--signal: {}: {e}", req.dirs[k].display()))
                })?;
                let legend = if one_run {
                    c.clone()
                } else {
                    format!("{name}: {c}")
                };
                lines.push(Series::new(legend, t, y));
                if req.diff && k > 0 {
                    let t0 = runs[0].get(Col::T).map_err(ticks_err)?;
                    let y0 = runs[0].col(c).map_err(ticks_err)?;
                    let (x, d) = difference(t0, y0, t, y);
                    diffs.push(Series::new(format!("{name} - {}: {c}", names[0]), &x, &d));
                }
            }
        }
        let y_label = match (cols.len(), unit_of(&cols[0])) {
            (1, _) => label(&cols[0]),
            (_, "") => String::new(),
            (_, u) => format!("[{u}]"),
        };
        panels.push(Panel::new(y_label.clone(), lines));
        if req.diff {
            let d_label = if y_label.is_empty() {
                "difference".to_string()
            } else {
                format!("difference {y_label}")
            };
            panels.push(Panel::new(d_label, diffs));
        }
    }
    let all: Vec<String> = req.panels.iter().flatten().cloned().collect();
    let title = if one_run {
        format!("{}: {}", req.dirs[0].display(), all.join(", "))
    } else {
        format!("{}: {}", names.join(" vs "), all.join(", "))
    };
    let fig = Figure {
        title,
        x_label: "t [s]".into(),
        x_range: req.window,
        panels,
    };
    match &req.out {
        Some(path) => {
            plot::write(&fig, path).map_err(plot_err)?;
            Ok(vec![path.clone()])
        }
        None => {
            let first = &req.dirs[0];
            let dir = if first.is_dir() {
                first.clone()
            } else {
                first.parent().map(Path::to_path_buf).unwrap_or_default()
            };
            let mut stem = all.join("+");
            if !one_run {
                stem = format!("{stem}-vs-{}", names[1..].join("+"));
            }
            if req.diff {
                stem.push_str("-diff");
            }
            let stem: String = stem
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '_' || c == '+' || c == '-' {
                        c
                    } else {
                        '-'
                    }
                })
                .take(120)
                .collect();
            plot::write_png_svg(&fig, &dir.join("plots").join(stem)).map_err(plot_err)
        }
    }
}

/// Legend names of run folders: each folder's own name, or the whole path
/// given when two folders share a name.
fn run_names(dirs: &[PathBuf]) -> Vec<String> {
    let short: Vec<String> = dirs
        .iter()
        .map(|d| {
            let d = if d.file_name().is_some_and(|n| n == "ticks.csv") {
                d.parent().unwrap_or(d)
            } else {
                d.as_path()
            };
            d.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| d.display().to_string())
        })
        .collect();
    let unique = short
        .iter()
        .enumerate()
        .all(|(i, a)| short.iter().skip(i + 1).all(|b| a != b));
    if unique {
        short
    } else {
        dirs.iter().map(|d| d.display().to_string()).collect()
    }
}

/// `y(t) - y0(t)` at the reference times `t0` inside the other run's span
/// (`y` linearly interpolated between its samples; exact where the times
/// coincide, as in two runs of one rate).
pub fn difference(t0: &[f64], y0: &[f64], t: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (mut xs, mut ds) = (Vec::new(), Vec::new());
    let mut j = 0;
    for (&x, &r) in t0.iter().zip(y0) {
        while j + 1 < t.len() && t[j + 1] <= x {
            j += 1;
        }
        let Some(&tj) = t.get(j) else { break };
        if x < tj {
            continue;
        }
        let v = if tj == x {
            y[j]
        } else if j + 1 < t.len() {
            let w = (x - tj) / (t[j + 1] - tj);
            y[j] + (y[j + 1] - y[j]) * w
        } else {
            break;
        };
        xs.push(x);
        ds.push(v - r);
    }
    (xs, ds)
}

/// The standard plots of a run: body height and distance, leg-1 joint
/// tracking, leg-1 ground forces (file stem, figure).
pub fn standard_figures(ticks: &Ticks) -> Result<Vec<(&'static str, Figure)>, HilError> {
    let c = |col: Col| ticks.get(col).map_err(ticks_err);
    let l1 = |col: LegCol| ticks.of_leg(1, col).map_err(ticks_err);
    let t = c(Col::T)?;
    let x = c(Col::BodyX)?;
    let x0 = x.first().copied().unwrap_or(0.0);
    let dist: Vec<f64> = x.iter().map(|v| v - x0).collect();
    let fig = |title: &str, panels| Figure {
        title: title.into(),
        x_label: "t [s]".into(),
        x_range: None,
        panels,
    };
    let body = fig(
        "Body height and distance walked (mean of the hips)",
        vec![
            Panel::new(
                "body height y [m]",
                vec![Series::new("body_y", t, c(Col::BodyY)?)],
            ),
            Panel::new(
                "distance x - x(0) [m]",
                vec![Series::new("body_x - body_x(0)", t, &dist)],
            ),
        ],
    );
    let joints = fig(
        "Leg 1 joint tracking: measured vs planned",
        vec![
            Panel::new(
                "hip θ11 [rad]",
                vec![
                    Series::new("θ11 measured", t, l1(LegCol::Theta1)?),
                    Series::new("θ11d planned", t, l1(LegCol::Theta1D)?),
                ],
            ),
            Panel::new(
                "knee θ12 [rad]",
                vec![
                    Series::new("θ12 measured", t, l1(LegCol::Theta2)?),
                    Series::new("θ12d planned", t, l1(LegCol::Theta2D)?),
                ],
            ),
        ],
    );
    let forces = fig(
        "Leg 1 ground reaction force",
        vec![
            Panel::new(
                "f1xF [N]",
                vec![Series::new("f1xF horizontal", t, l1(LegCol::Fx)?)],
            ),
            Panel::new(
                "f1yF [N]",
                vec![Series::new("f1yF vertical", t, l1(LegCol::Fy)?)],
            ),
        ],
    );
    Ok(vec![
        ("body", body),
        ("leg1-joints", joints),
        ("leg1-ground-force", forces),
    ])
}

/// Link lengths of a run folder: from its config.toml, else estimated from
/// the log (foot - hip = L1 (sin t1, -cos t1) + L2 (sin t12, -cos t12)).
pub fn link_lengths(dir: &Path, ticks: &Ticks) -> [f64; 2] {
    let from_config = hil_engine::config::load_file(&dir.join("config.toml"))
        .and_then(hil_engine::config::build)
        .ok()
        .map(|c| c.legs[0].link_lengths.map(f64::from));
    from_config
        .or_else(|| estimate_links(ticks))
        .unwrap_or([0.5, 0.5])
}

fn estimate_links(ticks: &Ticks) -> Option<[f64; 2]> {
    let g = |c: LegCol| ticks.of_leg(1, c).ok();
    let (t1, t2, hx, hy, fx, fy) = (
        g(LegCol::Theta1)?,
        g(LegCol::Theta2)?,
        g(LegCol::HipX)?,
        g(LegCol::HipY)?,
        g(LegCol::FootX)?,
        g(LegCol::FootY)?,
    );
    (0..t1.len()).find_map(|k| {
        let (s1, c1) = t1[k].sin_cos();
        let (s12, c12) = (t1[k] + t2[k]).sin_cos();
        let det = -s1 * c12 + c1 * s12; // sin(theta_2)
        if det.abs() < 0.2 {
            return None;
        }
        let (dx, dy) = (fx[k] - hx[k], fy[k] - hy[k]);
        let l1 = (-c12 * dx - s12 * dy) / det;
        let l2 = (c1 * dx + s1 * dy) / det;
        (l1 > 0.0 && l2 > 0.0).then_some([l1, l2])
    })
}

/// The faults of DIR/summary.json with both their times (the leg's tick
/// and the plant's, over the run's tick rate); none without a summary.
fn fault_times(dir: &Path) -> Vec<viewer::FaultTime> {
    let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) else {
        return Vec::new();
    };
    let Ok(s) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Vec::new();
    };
    let (ticks, time) = (s["ticks"].as_f64(), s["simulated_time_s"].as_f64());
    let Some(rate) = ticks
        .zip(time)
        .filter(|(_, t)| *t > 0.0)
        .map(|(k, t)| k / t)
    else {
        return Vec::new();
    };
    let faults = s["faults"].as_array().map(Vec::as_slice).unwrap_or(&[]);
    faults
        .iter()
        .filter_map(|f| {
            Some(viewer::FaultTime {
                leg: u8::try_from(f["leg"].as_u64()?).ok()?,
                t_s: f["tick"].as_f64()? / rate,
                seen_s: f["seen_tick"].as_f64()? / rate,
            })
        })
        .collect()
}

/// ticks.csv size [bytes] above which `hil run` reads back only every
/// k-th row for its plots and viewer (about 10 s of the hexapod at 2 kHz).
pub const FULL_VIEW_BYTES: u64 = 64 << 20;

/// Writes DIR/plots/*.png|svg and DIR/viewer.html from DIR/ticks.csv.
pub fn write_run_views(dir: &Path) -> Result<Vec<PathBuf>, HilError> {
    let size = std::fs::metadata(dir.join("ticks.csv")).map_or(0, |m| m.len());
    let stride = size.div_ceil(FULL_VIEW_BYTES).max(1) as usize;
    let ticks = Ticks::read_every(dir, stride).map_err(ticks_err)?;
    let mut written = Vec::new();
    for (stem, fig) in standard_figures(&ticks)? {
        written.extend(plot::write_png_svg(&fig, &dir.join("plots").join(stem)).map_err(plot_err)?);
    }
    let opts = ViewerOptions {
        title: format!("hil run {}", dir.display()),
        link_lengths: link_lengths(dir, &ticks),
        faults: fault_times(dir),
    };
    written.push(viewer::write(dir, &ticks, &opts).map_err(HilError::BadInput)?);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_are_recovered_from_the_log() {
        let (l1, l2) = (0.4, 0.6);
        let mut text = String::from(
            "t,leg1_theta1,leg1_theta2,leg1_hip_x,leg1_hip_y,leg1_foot_x,leg1_foot_y\n",
        );
        for k in 0..5 {
            let (a, b) = (0.1 * k as f64, -0.8 - 0.05 * k as f64);
            let fx = 1.0 + l1 * a.sin() + l2 * (a + b).sin();
            let fy = 0.9 - l1 * a.cos() - l2 * (a + b).cos();
            text.push_str(&format!("{k},{a},{b},1,0.9,{fx},{fy}\n"));
        }
        let t = Ticks::parse(&text).unwrap();
        let [e1, e2] = estimate_links(&t).unwrap();
        assert!(
            (e1 - l1).abs() < 1e-9 && (e2 - l2).abs() < 1e-9,
            "{e1} {e2}"
        );
    }

    #[test]
    fn differences_are_exact_on_one_grid_and_interpolated_on_another() {
        let t0 = [0.0, 0.5, 1.0, 1.5, 2.0];
        let y0 = [1.0, 2.0, 3.0, 4.0, 5.0];
        let (x, d) = difference(&t0, &y0, &t0, &[1.5, 2.0, 2.5, 4.0, 5.5]);
        assert_eq!(x, t0);
        assert_eq!(d, [0.5, 0.0, -0.5, 0.0, 0.5]);
        // The other run sampled at 0.25..1.75 s every 0.5 s, y = 10 t:
        // compared at 0.5, 1.0 and 1.5 s only (inside its span).
        let t = [0.25, 0.75, 1.25, 1.75];
        let y = [2.5, 7.5, 12.5, 17.5];
        let (x, d) = difference(&t0, &y0, &t, &y);
        assert_eq!(x, [0.5, 1.0, 1.5]);
        assert_eq!(d, [5.0 - 2.0, 10.0 - 3.0, 15.0 - 4.0]);
    }

    #[test]
    fn run_names_are_the_folders_unless_they_clash() {
        let p = |v: &[&str]| v.iter().map(PathBuf::from).collect::<Vec<_>>();
        assert_eq!(
            run_names(&p(&["a/soft", "b/stiff/ticks.csv"])),
            ["soft", "stiff"]
        );
        assert_eq!(run_names(&p(&["a/run", "b/run"])), ["a/run", "b/run"]);
    }

    #[test]
    fn labels_carry_units() {
        assert_eq!(label("leg2_fy"), "leg2_fy [N]");
        assert_eq!(label("leg2_contact"), "leg2_contact");
    }
}
