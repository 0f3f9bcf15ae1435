//! The chattering of Figs 15-17 over the backlash model's uncertain
//! parameters, one at a time around Table I: the gap h, the motor friction
//! B_m, the restitution epsilon, the impact inertia pair and the plant rate.
//! Each backlash walk is set against the same joints without backlash at the
//! same B_m and plant rate (its control); the link-side measures come from
//! `plant.csv`, leg 1's hip at every plant step.

use super::claims::{foot_rms, rebounds};
use super::experiments::{at_rate, paper, Done, Experiment, DOUBLED_SUFFIX};
use super::metrics as m;
use crate::plot::{Figure, Panel, Series};
use crate::ticks::Ticks;
use hil_engine::log::columns::LegCol;
use hil_engine::HilError;
use toml::Value;

/// The band of the high-band energy [Hz]: above the 2 kHz control rate's
/// Nyquist frequency, below the 20 kHz plant rate's (so that every plant
/// rate of the study resolves the same band).
pub const BAND_HZ: (f64, f64) = (1_000.0, 5_000.0);

/// An amplitude ratio that counts as chattering: the Figs 15-16 rule's 1.2
/// (and 1.2^2 for energies).
pub const CHATTER_RATIO: f64 = 1.2;

/// The Table I walk with backlash, and its control without.
pub const TABLE_I: (&str, &str) = ("wg-backlash", "wg-flexible");

/// The finer plant rate every point is run again at [Hz]: the rate axis
/// shows the 20 kHz chattering measures still moving at 40 kHz.
pub const FINE_RATE_HZ: f64 = 80_000.0;

/// One point of the study: a backlash walk and its control.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The parameter varied (`h`, `B_m`, `epsilon`, `inertia pair`, `f_sr`).
    pub axis: &'static str,
    /// Its value here, as printed (with the unit).
    pub value: String,
    /// The value as a number on the axis (the pair: 0 transmission, 1 link).
    pub x: f64,
    /// Table I's point (and the plant rate of the paper's runs).
    pub table_i: bool,
    /// The backlash run.
    pub run: String,
    /// The run without backlash it is compared with.
    pub control: String,
    /// The same two at [`FINE_RATE_HZ`] (`None` on the rate axis).
    pub fine: Option<(String, String)>,
}

fn pair(v: f64) -> Value {
    Value::Array(vec![Value::Float(v), Value::Float(v)])
}

/// The walk with `level` joints ("backlash" or "flexible") and `extra` set,
/// logging leg 1 at the plant rate.
fn walk(
    level: &str,
    name: &str,
    what: &str,
    extra: &[(&'static str, &'static str, Value)],
) -> Experiment {
    let mut set = vec![
        ("plant", "joint_level", Value::String(level.into())),
        ("run", "plant_log", Value::Integer(1)),
    ];
    set.extend(extra.iter().cloned());
    paper(name, what, &set)
}

/// `e` with the plant at [`FINE_RATE_HZ`].
fn fine(e: &Experiment) -> Experiment {
    let khz = FINE_RATE_HZ / 1000.0;
    at_rate(e, FINE_RATE_HZ, &format!("-{khz:.0}khz"), "")
}

/// The study's own runs (the Table I point and the 40 kHz point are the
/// paper runs `wg-backlash`, `wg-flexible` and their twins) and its points.
pub fn experiments() -> (Vec<Experiment>, Vec<Point>) {
    let mut exps: Vec<Experiment> = Vec::new();
    let mut points = Vec::new();
    let (bl, fl) = TABLE_I;
    // Table I at the fine rate, the control of every point with Table I's B_m.
    let [bl_fine, fl_fine] = [bl, fl].map(|name| {
        let e = super::experiments::paper_experiments()
            .into_iter()
            .find(|e| e.name == name)
            .expect("wg-backlash and wg-flexible are paper experiments");
        fine(&e)
    });
    let fine_names = (bl_fine.name.clone(), fl_fine.name.clone());
    exps.extend([bl_fine, fl_fine]);
    let mut add =
        |axis, value: String, x: f64, set: Option<(&'static str, Value)>, own_control: bool| {
            let Some((key, v)) = set else {
                points.push(Point {
                    axis,
                    value,
                    x,
                    table_i: true,
                    run: bl.into(),
                    control: fl.into(),
                    fine: Some(fine_names.clone()),
                });
                return;
            };
            let tag = format!("{axis}-{value}").replace([' ', '/'], "");
            let b = walk(
                "backlash",
                &format!("sens-{tag}"),
                &format!("WG 0.5, backlash, {axis} = {value}"),
                &[("joint", key, v.clone())],
            );
            let c = if own_control {
                let c = walk(
                    "flexible",
                    &format!("sens-{tag}-flexible"),
                    &format!("WG 0.5, no backlash, {axis} = {value}"),
                    &[("joint", key, v)],
                );
                exps.push(c.clone());
                exps.push(fine(&c));
                Some(c)
            } else {
                None
            };
            let (bf, cf) = (fine(&b), c.as_ref().map(fine));
            points.push(Point {
                axis,
                value,
                x,
                table_i: false,
                run: b.name.clone(),
                control: c.map_or(fl.to_string(), |c| c.name),
                fine: Some((bf.name.clone(), cf.map_or(fine_names.1.clone(), |c| c.name))),
            });
            exps.push(b);
            exps.push(bf);
        };
    for h in [0.25e-3, 0.5e-3, 1e-3, 2e-3, 5e-3, 10e-3] {
        let set = (h != 1e-3).then(|| ("backlash_rad", pair(h)));
        add("h", format!("{} mrad", h * 1e3), h * 1e3, set, false);
    }
    // B_m above 15 needs a plant rate above 20 kHz (its explicit modes).
    for b in [1.0, 3.0, 10.0, 15.0] {
        let set = (b != 10.0).then(|| ("motor_friction", pair(b)));
        add("B_m", format!("{b} N m s/rad"), b, set, true);
    }
    for e in [0.5, 0.8, 0.95] {
        let set = (e != 0.8).then(|| ("restitution", pair(e)));
        add("epsilon", format!("{e}"), e, set, false);
    }
    // The link, the text of eq. (9)'s J_ij, is the default (Table I's point).
    add(
        "inertia pair",
        "transmission".into(),
        0.0,
        Some(("impact_inertia", Value::String("transmission".into()))),
        false,
    );
    add("inertia pair", "link".into(), 1.0, None, false);
    let rate = |label: &str, x: f64, run: String, control: String| Point {
        axis: "f_sr",
        value: label.into(),
        x,
        table_i: x == 20.0,
        run,
        control,
        fine: None,
    };
    points.push(rate("20 kHz", 20.0, bl.into(), fl.into()));
    points.push(rate(
        "40 kHz",
        40.0,
        format!("{bl}{DOUBLED_SUFFIX}"),
        format!("{fl}{DOUBLED_SUFFIX}"),
    ));
    points.push(rate(
        "80 kHz",
        80.0,
        fine_names.0.clone(),
        fine_names.1.clone(),
    ));
    (exps, points)
}

/// The chattering measures of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chatter {
    /// RMS of d2theta_11/dt2 at the plant rate [rad/s^2].
    pub accel_rms: f64,
    /// Energy of d2theta_11/dt2 in [`BAND_HZ`], integral of its square over the run [rad^2/s^3].
    pub high_band: f64,
    /// RMS change of tau_11I between 0.5 ms samples [N m].
    pub torque_step_rms: f64,
    /// RMS |P_1F - P_1Fd| [m].
    pub foot_rms: f64,
    /// Foot 1's rebounds.
    pub rebounds: u32,
    /// Leg-1 hip gear impacts in the run.
    pub impacts: f64,
}

/// One row of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The point.
    pub point: Point,
    /// With backlash.
    pub backlash: Chatter,
    /// Without (the control).
    pub control: Chatter,
    /// The same two at [`FINE_RATE_HZ`].
    pub fine: Option<(Chatter, Chatter)>,
    /// Why the row has no finding (a run did not complete cleanly).
    pub invalid: Option<String>,
}

/// The chatter conditions of `b` against its control `c`: link acceleration
/// RMS, high-band energy and inertial-torque steps each above the control's
/// by [`CHATTER_RATIO`] (squared for the energy).
pub fn chatter(b: &Chatter, c: &Chatter) -> [bool; 3] {
    [
        b.accel_rms >= CHATTER_RATIO * c.accel_rms,
        b.high_band >= CHATTER_RATIO * CHATTER_RATIO * c.high_band,
        b.torque_step_rms >= CHATTER_RATIO * c.torque_step_rms,
    ]
}

/// The Fig. 17 picture for `b` against `c`: foot tracking worse, more
/// rebounds, and at least two.
pub fn rebound(b: &Chatter, c: &Chatter) -> bool {
    b.foot_rms > c.foot_rms && b.rebounds > c.rebounds && b.rebounds >= c.rebounds + 2
}

impl Point {
    /// The backlash run and its control at the paper's rate, or (`fine`) at
    /// [`FINE_RATE_HZ`] (`None` on the rate axis).
    pub fn runs(&self, fine: bool) -> Option<(&str, &str)> {
        if fine {
            self.fine.as_ref().map(|(b, c)| (b.as_str(), c.as_str()))
        } else {
            Some((&self.run, &self.control))
        }
    }
}

impl Row {
    /// The measures with and without backlash at the paper's rate, or
    /// (`fine`) at [`FINE_RATE_HZ`] (`None` on the rate axis).
    pub fn at(&self, fine: bool) -> Option<(&Chatter, &Chatter)> {
        if fine {
            self.fine.as_ref().map(|(b, c)| (b, c))
        } else {
            Some((&self.backlash, &self.control))
        }
    }

    /// The Figs 15-16 picture: every chatter condition holds, on clean runs.
    pub fn chatters(&self, fine: bool) -> Option<bool> {
        let (b, c) = self.at(fine)?;
        Some(self.invalid.is_none() && chatter(b, c).iter().all(|c| *c))
    }

    /// The Fig. 17 picture, on clean runs.
    pub fn rebounds_more(&self, fine: bool) -> Option<bool> {
        let (b, c) = self.at(fine)?;
        Some(self.invalid.is_none() && rebound(b, c))
    }
}

/// A 2nd-order Butterworth section (high- or low-pass at `f0` for sampling
/// rate `fs`, bilinear transform), run forward: `(b0, b1, b2, a1, a2)`.
fn biquad(f0: f64, fs: f64, high: bool) -> [f64; 5] {
    let w = (std::f64::consts::PI * f0 / fs).tan();
    let (w2, q) = (w * w, std::f64::consts::SQRT_2);
    let n = 1.0 / (1.0 + q * w + w2);
    let (b0, b1) = if high {
        (n, -2.0 * n)
    } else {
        (w2 * n, 2.0 * w2 * n)
    };
    [b0, b1, b0, 2.0 * (w2 - 1.0) * n, (1.0 - q * w + w2) * n]
}

fn filter(c: [f64; 5], x: &mut [f64]) {
    let (mut x1, mut x2, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0);
    for v in x.iter_mut() {
        let y = c[0] * *v + c[1] * x1 + c[2] * x2 - c[3] * y1 - c[4] * y2;
        (x2, x1, y2, y1) = (x1, *v, y1, y);
        *v = y;
    }
}

/// `x` band-passed to `band` by two Butterworth sections run forward and
/// backward (zero phase, 4th order each side).
pub fn band_pass(x: &[f64], fs: f64, band: (f64, f64)) -> Vec<f64> {
    let mut y = x.to_vec();
    for c in [biquad(band.0, fs, true), biquad(band.1, fs, false)] {
        filter(c, &mut y);
        y.reverse();
        filter(c, &mut y);
        y.reverse();
    }
    y
}

/// The measures of `d`, from its `plant.csv` and `ticks.csv`.
pub fn measure(d: &Done) -> Result<Chatter, HilError> {
    let path = d.dir.join("plant.csv");
    let p = Ticks::read(&path).map_err(|e| HilError::RunFailed(format!("{}: {e}", d.exp.name)))?;
    let col = |n: &str| {
        p.col(n)
            .map_err(|e| HilError::RunFailed(format!("{}: {e}", path.display())))
    };
    let a = col("theta1_ddot")?;
    let fs = d.cfg.model.plant.rate_hz;
    if fs <= 2.0 * BAND_HZ.1 {
        return Err(HilError::BadInput(format!(
            "{}: a plant rate of {fs} Hz cannot resolve the {:.0}-{:.0} Hz band (needs more than {:.0} Hz)",
            d.exp.name,
            BAND_HZ.0,
            BAND_HZ.1,
            2.0 * BAND_HZ.1
        )));
    }
    let hb = band_pass(a, fs, BAND_HZ);
    let impacts = col("impacts1")?;
    Ok(Chatter {
        accel_rms: m::rms(a),
        high_band: hb.iter().map(|v| v * v).sum::<f64>() / fs,
        torque_step_rms: m::rms_step(d.ticks.of_leg(1, LegCol::TauI1).unwrap_or(&[])),
        foot_rms: foot_rms(d),
        rebounds: rebounds(d).0,
        impacts: impacts.last().copied().unwrap_or(0.0) - impacts.first().copied().unwrap_or(0.0),
    })
}

/// Every row of the study from the finished runs.
pub fn rows(points: &[Point], runs: &[Done]) -> Result<Vec<Row>, HilError> {
    let find = |name: &str| {
        runs.iter()
            .find(|d| d.exp.name == name)
            .ok_or_else(|| HilError::RunFailed(format!("sensitivity run {name} missing")))
    };
    points
        .iter()
        .map(|p| {
            let mut used = vec![find(&p.run)?, find(&p.control)?];
            if let Some((b, c)) = &p.fine {
                used.extend([find(b)?, find(c)?]);
            }
            let bad: Vec<String> = used
                .iter()
                .filter_map(|d| d.invalid().map(|w| format!("`{}` {w}", d.exp.name)))
                .collect();
            let fine = match used.get(2..4) {
                Some([b, c]) => Some((measure(b)?, measure(c)?)),
                _ => None,
            };
            Ok(Row {
                point: p.clone(),
                backlash: measure(used[0])?,
                control: measure(used[1])?,
                fine,
                invalid: (!bad.is_empty()).then(|| bad.join("; ")),
            })
        })
        .collect()
}

/// Where each picture appears: (Figs 15-16, Fig. 17), each a phrase naming
/// the points at the paper's rate and at [`FINE_RATE_HZ`].
pub fn findings(rows: &[Row]) -> (String, String) {
    let names = |f: &dyn Fn(&Row) -> Option<bool>| -> String {
        let mut hit: Vec<String> = Vec::new();
        for r in rows
            .iter()
            .filter(|r| r.point.axis != "f_sr" && f(r) == Some(true))
        {
            // Table I is a point of every axis: named once.
            let name = if r.point.table_i {
                "Table I".to_string()
            } else {
                format!("{} = {}", r.point.axis, r.point.value)
            };
            if !hit.contains(&name) {
                hit.push(name);
            }
        }
        if hit.is_empty() {
            "at none of the study's points".to_string()
        } else {
            format!("at {}", hit.join(", "))
        }
    };
    let fine_khz = FINE_RATE_HZ / 1000.0;
    let phrase = |f: &dyn Fn(&Row, bool) -> Option<bool>| {
        format!(
            "{} with the plant at 20 kHz, and {} at {fine_khz:.0} kHz",
            names(&|r| f(r, false)),
            names(&|r| f(r, true))
        )
    };
    // A point whose runs did not complete is no finding either way: named.
    let invalid: Vec<String> = rows
        .iter()
        .filter(|r| r.invalid.is_some())
        .map(|r| format!("{} = {}", r.point.axis, r.point.value))
        .collect();
    let unknown = if invalid.is_empty() {
        String::new()
    } else {
        format!(
            " (unknown at {}: a run did not complete cleanly)",
            invalid.join(", ")
        )
    };
    (
        phrase(&Row::chatters) + &unknown,
        phrase(&Row::rebounds_more) + &unknown,
    )
}

/// The gap axis as a picture: each measure with backlash over its control,
/// against h, at both plant rates, with the chattering threshold.
pub fn figure(rows: &[Row]) -> Figure {
    let gap: Vec<&Row> = rows.iter().filter(|r| r.point.axis == "h").collect();
    let x: Vec<f64> = gap.iter().map(|r| r.point.x).collect();
    let fine_label = format!("{:.0} kHz", FINE_RATE_HZ / 1000.0);
    let panel = |label: &str, f: &dyn Fn(&Chatter) -> f64, threshold: f64| {
        let coarse: Vec<f64> = gap.iter().map(|r| f(&r.backlash) / f(&r.control)).collect();
        let fine: Vec<f64> = gap
            .iter()
            .map(|r| r.fine.map_or(f64::NAN, |(b, c)| f(&b) / f(&c)))
            .collect();
        Panel::new(
            label,
            vec![
                Series::new("20 kHz", &x, &coarse),
                Series::new(fine_label.clone(), &x, &fine),
                Series::new("threshold", &x, &vec![threshold; x.len()]),
            ],
        )
    };
    let r2 = CHATTER_RATIO * CHATTER_RATIO;
    let band_label = format!(
        "{:.0}-{:.0} kHz energy ratio",
        BAND_HZ.0 / 1000.0,
        BAND_HZ.1 / 1000.0
    );
    Figure {
        title: "With over without backlash, against the gap h (WG 0.5; Table I: h = 1 mrad)".into(),
        x_label: "h [mrad]".into(),
        x_range: None,
        panels: vec![
            panel("link accel. RMS ratio", &|c| c.accel_rms, CHATTER_RATIO),
            panel(&band_label, &|c| c.high_band, r2),
            panel(
                "tau_11I step RMS ratio",
                &|c| c.torque_step_rms,
                CHATTER_RATIO,
            ),
            panel("foot RMS ratio", &|c| c.foot_rms, 1.0),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The band-pass keeps a tone inside the band and removes tones outside it.
    #[test]
    fn band_pass_keeps_the_band() {
        let fs = 20_000.0;
        let tone = |f: f64| -> Vec<f64> {
            (0..20_000)
                .map(|k| (2.0 * std::f64::consts::PI * f * k as f64 / fs).sin())
                .collect()
        };
        let gain = |f: f64| {
            let x = tone(f);
            let y = band_pass(&x, fs, BAND_HZ);
            // Away from the ends, where the filters settle.
            m::rms(&y[2000..18_000]) / m::rms(&x[2000..18_000])
        };
        assert!(
            (gain(2_000.0) - 1.0).abs() < 0.1,
            "2 kHz: {}",
            gain(2_000.0)
        );
        assert!(gain(100.0) < 1e-3, "100 Hz: {}", gain(100.0));
        assert!(gain(9_000.0) < 0.05, "9 kHz: {}", gain(9_000.0));
    }

    /// Every point names a run of the study or a paper run, and each axis
    /// marks exactly one Table I point.
    #[test]
    fn each_axis_marks_table_i_once() {
        let (exps, points) = experiments();
        for axis in ["h", "B_m", "epsilon", "inertia pair", "f_sr"] {
            let n = points
                .iter()
                .filter(|p| p.axis == axis && p.table_i)
                .count();
            assert_eq!(n, 1, "{axis}");
        }
        let paper = [TABLE_I.0, TABLE_I.1];
        for p in &points {
            for r in [&p.run, &p.control] {
                let base = r.trim_end_matches(DOUBLED_SUFFIX);
                assert!(
                    exps.iter().any(|e| e.name == *r) || paper.contains(&base),
                    "{r}"
                );
            }
        }
    }
}
