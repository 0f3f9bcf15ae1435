//! Section V's claims, the numbers of this run that test them, and the
//! verdict each rule gives on those numbers (as printed: values are rounded
//! to the printed digits before any rule sees them).

use super::experiments::{ff_name, Done, FF_SOILS, FF_TORQUE_MAX_NM, TT_BETAS};
use super::figures::{self, Planned};
use super::metrics as m;
use hil_engine::log::columns::{Col, LegCol};
use hil_engine::summary::Summary;
use std::fmt;

/// How well a claim is reproduced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Every condition of the rule holds.
    Reproduced,
    /// Some do.
    Partly,
    /// Too few do, or a measurement is missing.
    Not,
    /// No verdict: a run it rests on did not complete cleanly.
    Invalid,
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Reproduced => "reproduced",
            Self::Partly => "partly",
            Self::Not => "not reproduced",
            Self::Invalid => "no verdict (invalid run)",
        })
    }
}

/// One measured number, as printed.
#[derive(Debug, Clone, PartialEq)]
pub struct Measure {
    /// Stable key (used in the report and its test).
    pub key: String,
    /// The printed text of the value.
    pub text: String,
    /// The value the rules see (the printed text read back).
    pub value: f64,
    /// SI unit ("" if none).
    pub unit: &'static str,
    /// What it is.
    pub what: String,
    /// The same measure with the plant at twice its rate (the value the
    /// rules would see); `None` before [`Claim::set_doubled`] or if missing.
    pub doubled: Option<f64>,
}

/// Prints a value with 4 significant digits (scientific below 1e-3).
pub fn print_value(v: f64) -> String {
    if !v.is_finite() {
        return "NaN".into();
    }
    let a = v.abs();
    if v.fract() == 0.0 && a < 1e9 {
        return format!("{v:.0}");
    }
    if a != 0.0 && a < 1e-3 {
        return format!("{v:.3e}");
    }
    let digits = if a == 0.0 {
        0
    } else {
        (3 - a.log10().floor() as i32).max(0) as usize
    };
    format!("{v:.digits$}")
}

/// One claim of the paper and its test on this run.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// Stable id, e.g. `fx_trajectory`.
    pub id: &'static str,
    /// The paper's figures it covers.
    pub figures: Vec<u8>,
    /// Short title.
    pub title: &'static str,
    /// The paper's claim in one line (for `ours`, the project's expectation).
    pub paper: &'static str,
    /// The project's own expectation, not a claim of the paper: reported
    /// apart, never counted as the paper's.
    pub ours: bool,
    /// The runs (folders under runs/) the numbers come from.
    pub runs: Vec<String>,
    /// The control: the run the tested one is compared with (the same
    /// configuration but the one factor the claim is about) and its values.
    pub control: &'static str,
    /// The numbers.
    pub measures: Vec<Measure>,
    /// The rule, in words, over the keys.
    pub rule: String,
    /// The verdict of the rule.
    pub verdict: Verdict,
    /// Why, in one line.
    pub reason: String,
    /// Where this project's reading of the paper (docs/MODEL.md) matters.
    pub model_note: &'static str,
    /// The verdict of the same rule on the runs with the plant at twice its
    /// rate (the convergence check); `None` if they were not run.
    pub verdict_doubled: Option<Verdict>,
    /// The differences the rule judged against their change with the plant
    /// rate doubled, one line each.
    pub differences: Vec<String>,
}

impl Claim {
    /// Takes the convergence check from `twin`, the same claim computed on
    /// the runs at twice the plant rate: its values by key, and its verdict.
    pub fn set_doubled(&mut self, twin: &Claim) {
        for m in &mut self.measures {
            m.doubled = twin
                .measures
                .iter()
                .find(|t| t.key == m.key)
                .map(|t| t.value);
        }
        self.verdict_doubled = Some(twin.verdict);
    }
}

/// Collects measures and looks them up by key; judges differences between
/// two of them against their change with the plant rate doubled.
#[derive(Debug, Default)]
struct Ms {
    list: Vec<Measure>,
    /// The twin claim's values (the plant at twice its rate) by key.
    twin: Option<Vec<(String, f64)>>,
    /// One line per difference judged, for the report.
    differences: Vec<String>,
}

impl Ms {
    /// Measures for a claim whose twin at twice the plant rate is `twin`.
    fn new(twin: Option<&Claim>) -> Self {
        Self {
            twin: twin.map(|c| {
                c.measures
                    .iter()
                    .map(|m| (m.key.clone(), m.value))
                    .collect()
            }),
            ..Self::default()
        }
    }

    fn value(&self, key: &str) -> f64 {
        self.list
            .iter()
            .find(|m| m.key == key)
            .map_or(f64::NAN, |m| m.value)
    }

    fn twin_value(&self, key: &str) -> Option<f64> {
        let t = self.twin.as_ref()?;
        t.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
    }

    /// Whether `a` exceeds `factor` times `b` (`strict`: >, else >=) by more
    /// than that difference changes with the plant rate doubled: a smaller
    /// difference counts as none. Without a twin, the plain comparison.
    fn exceeds(&mut self, a: &str, factor: f64, b: &str, strict: bool) -> bool {
        let d = self.value(a) - factor * self.value(b);
        let scaled = if factor == 1.0 {
            format!("`{b}`")
        } else {
            format!("{factor} `{b}`")
        };
        let op = if strict { ">" } else { ">=" };
        let Some((a2, b2)) = self.twin_value(a).zip(self.twin_value(b)) else {
            return if strict { d > 0.0 } else { d >= 0.0 };
        };
        let change = (a2 - factor * b2 - d).abs();
        if !change.is_finite() || !d.is_finite() {
            self.differences.push(format!(
                "`{a}` {op} {scaled}: not measured at both rates: does not count"
            ));
            return false;
        }
        let holds = if strict { d > change } else { d >= change };
        self.differences.push(format!(
            "`{a}` {op} {scaled}: difference {}, its change with the plant rate doubled {}: {}",
            print_value(d),
            print_value(change),
            match (holds, d > 0.0 || (!strict && d == 0.0)) {
                (true, _) => "holds",
                (false, true) => "no difference (smaller than its change)",
                (false, false) => "does not hold",
            }
        ));
        holds
    }

    fn put(
        &mut self,
        key: impl Into<String>,
        v: f64,
        unit: &'static str,
        what: impl Into<String>,
    ) -> f64 {
        let text = print_value(v);
        let value = text.parse().unwrap_or(f64::NAN);
        self.list.push(Measure {
            key: key.into(),
            text,
            value,
            unit,
            what: what.into(),
            doubled: None,
        });
        value
    }
}

/// Counts the conditions that hold: all -> reproduced, at least `partly` -> partly.
fn grade(conds: &[(bool, &str)], partly: usize, values: &[f64]) -> (Verdict, String) {
    if values.iter().any(|v| !v.is_finite()) {
        return (
            Verdict::Not,
            "a measurement is missing (a run failed or logged no event)".into(),
        );
    }
    let held = conds.iter().filter(|c| c.0).count();
    let failed: Vec<&str> = conds.iter().filter(|c| !c.0).map(|c| c.1).collect();
    let verdict = if held == conds.len() {
        Verdict::Reproduced
    } else if held >= partly {
        Verdict::Partly
    } else {
        Verdict::Not
    };
    let reason = if failed.is_empty() {
        format!("all {} conditions hold", conds.len())
    } else {
        format!(
            "{held} of {} conditions hold; fails: {}",
            conds.len(),
            failed.join("; ")
        )
    };
    (verdict, reason)
}

fn col(d: &Done, c: Col) -> &[f64] {
    d.ticks.get(c).unwrap_or(&[])
}

fn legc(d: &Done, leg: usize, c: LegCol) -> &[f64] {
    d.ticks.of_leg(leg, c).unwrap_or(&[])
}

/// Planned touchdowns and lift-offs of leg 1 [s].
fn events(d: &Done) -> (Vec<f64>, Vec<f64>) {
    let (t, s) = (col(d, Col::T), legc(d, 1, LegCol::SupportD));
    (m::edges(t, s, true), m::edges(t, s, false))
}

/// Foot 1's events as its contact force shows them [s], not the plan's:
/// its landings (the contact that ends each planned transfer, however
/// early) and its lift-offs (contact lost within 50 ms of a planned
/// lift-off: not a rebound).
fn contacts(d: &Done) -> (Vec<f64>, Vec<f64>) {
    let t = col(d, Col::T);
    let (c, s) = (legc(d, 1, LegCol::Contact), legc(d, 1, LegCol::SupportD));
    let planned = events(d).1;
    let lifts = m::edges(t, c, false)
        .into_iter()
        .filter(|x| planned.iter().any(|p| (x - p).abs() <= 0.05))
        .collect();
    (m::landings(t, c, s), lifts)
}

/// Peak |v| from 10 ms before to 40 ms after each landing of foot 1.
fn touchdown_peak(d: &Done, c: LegCol) -> f64 {
    m::peak_near(col(d, Col::T), legc(d, 1, c), &contacts(d).0, 0.01, 0.04)
}

/// Peak |v| from 10 ms before to 40 ms after each lift-off of foot 1.
fn liftoff_peak(d: &Done, c: LegCol) -> f64 {
    m::peak_near(col(d, Col::T), legc(d, 1, c), &contacts(d).1, 0.01, 0.04)
}

/// Figs 4-5: the planned foot height, velocity and acceleration, WG 0.5 vs EPFC 0.35.
pub fn foot_planning(wg: &Planned, epfc: &Planned, t_t: [f64; 2], twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    ms.put(
        "t_transfer_wg",
        t_t[0],
        "s",
        "transfer time t_T = (1 - beta) T, WG beta 0.5",
    );
    ms.put(
        "t_transfer_epfc",
        t_t[1],
        "s",
        "transfer time t_T, EPFC beta 0.35",
    );
    let yw = ms.put(
        "y_peak_wg",
        m::peak(&wg.foot_y[0]),
        "m",
        "peak planned y_1F, WG",
    );
    let ye = ms.put(
        "y_peak_epfc",
        m::peak(&epfc.foot_y[0]),
        "m",
        "peak planned y_1F, EPFC",
    );
    let vw = ms.put(
        "vy_peak_wg",
        m::peak(&wg.foot_y[1]),
        "m/s",
        "peak |dy_1F/dt|, WG",
    );
    let ve = ms.put(
        "vy_peak_epfc",
        m::peak(&epfc.foot_y[1]),
        "m/s",
        "peak |dy_1F/dt|, EPFC",
    );
    let aw = ms.put(
        "ay_peak_wg",
        m::peak(&wg.foot_y[2]),
        "m/s^2",
        "peak |d2y_1F/dt2|, WG",
    );
    let ae = ms.put(
        "ay_peak_epfc",
        m::peak(&epfc.foot_y[2]),
        "m/s^2",
        "peak |d2y_1F/dt2|, EPFC",
    );
    let same = (ye - yw).abs() <= 0.01 * yw;
    let conds = [
        (same, "same foot clearance (within 1 %)"),
        (
            ms.exceeds("vy_peak_wg", 1.0, "vy_peak_epfc", true),
            "EPFC velocity lower",
        ),
        (
            ms.exceeds("ay_peak_wg", 1.0, "ay_peak_epfc", true),
            "EPFC acceleration lower",
        ),
    ];
    let (mut verdict, reason) = grade(&conds, 2, &[yw, ye, vw, ve, aw, ae]);
    if !same && verdict == Verdict::Partly {
        verdict = Verdict::Not;
    }
    Claim {
        id: "foot_planning",
        control: "the WG 0.5 plan (`wg-ideal`) for the EPFC 0.35 plan; the same clearance and stroke, a shorter t_T: `vy_peak_wg`, `ay_peak_wg`",
        figures: vec![4, 5],
        title: "Planned foot trajectory, WG 0.5 vs EPFC 0.35",
        paper: "With EPFC at beta = 0.35 the same foot trajectory is achieved with lower velocity and acceleration, because t_T is longer.",
        ours: false,
        runs: vec!["wg-ideal".into(), "epfc-ideal".into()],
        measures: ms.list,
        differences: ms.differences,
        rule: "reproduced if |y_peak_epfc - y_peak_wg| <= 0.01 y_peak_wg and vy_peak_epfc < vy_peak_wg and ay_peak_epfc < ay_peak_wg; partly if the clearance matches and one of the two is lower; not otherwise".into(),
        verdict,
        reason,
        model_note: "Eq. (1a)/(1b) are printed with the cycle time T where the transfer time t_T belongs (MODEL.md section 3); with the printed T the foot would not finish its stroke in t_T. The claim depends on t_T, so it is tested with the corrected reading.",
        verdict_doubled: None,
    }
}

/// Fig. 6: planned hip joint trajectory; null foot velocity at landing and lift-off.
pub fn joint_planning(wg: &Planned, twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    let lo = wg.theta[0].iter().copied().fold(f64::INFINITY, f64::min);
    let hi = wg.theta[0]
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    ms.put("theta11_min", lo, "rad", "smallest planned theta_11");
    ms.put("theta11_max", hi, "rad", "largest planned theta_11");
    let vpk = m::peak(&wg.theta[1]);
    ms.put("dtheta11_peak", vpk, "rad/s", "peak |dtheta_11/dt|");
    ms.put(
        "ddtheta11_peak",
        m::peak(&wg.theta[2]),
        "rad/s^2",
        "peak |d2theta_11/dt2|",
    );
    let mut at_events = 0.0f64;
    for k in 1..wg.support.len() {
        if wg.support[k] != wg.support[k - 1] {
            at_events = at_events.max(wg.foot_speed[k]).max(wg.foot_speed[k - 1]);
        }
    }
    let fpk = m::peak(&wg.foot_speed);
    let fr = ms.put(
        "foot_speed_event_ratio",
        at_events / fpk,
        "",
        "planned foot speed on the samples next to touchdown and lift-off / its peak",
    );
    let sr = ms.put(
        "dtheta11_step_ratio",
        m::max_step(&wg.theta[1]) / vpk,
        "",
        "largest change of dtheta_11/dt between 0.5 ms samples / its peak",
    );
    let conds = [
        (
            fr <= 0.02,
            "foot velocity null at touchdown and lift-off (<= 2 % of peak)",
        ),
        (
            sr <= 0.05,
            "joint velocity continuous (no step > 5 % of peak)",
        ),
    ];
    let (verdict, reason) = grade(&conds, 1, &[fr, sr]);
    Claim {
        id: "joint_planning",
        control: "none needed: a property of one planned trajectory, judged against fixed bounds",
        figures: vec![6],
        title: "Planned hip joint trajectory, WG 0.5",
        paper: "Planning makes the foot velocity null at landing and lift-off, so the planned joint velocity is continuous.",
        ours: false,
        runs: vec!["wg-ideal".into()],
        measures: ms.list,
        differences: ms.differences,
        rule: "reproduced if foot_speed_event_ratio <= 0.02 and dtheta11_step_ratio <= 0.05; partly if one holds; not otherwise".into(),
        verdict,
        reason,
        model_note: "Joint references by inverse kinematics of the forward-knee branch theta_2 < 0 (MODEL.md section 2); the planned acceleration of the cycloid jumps at touchdown (d2y/dt2 = F_C/2 (2 pi / t_T)^2 at s = 1), which the paper does not discuss.",
        verdict_doubled: None,
    }
}

/// Figs 7-8: torque terms, WG 0.5 vs EPFC 0.35.
pub fn torque_gait(wg: &Done, epfc: &Done, twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    let iw = ms.put(
        "tau_i_air_p90_wg",
        wg.air_p90(LegCol::TauI1),
        "N m",
        "90th percentile of abs(tau_11I) while foot 1 is in the air (the smooth part), WG",
    );
    let ie = ms.put(
        "tau_i_air_p90_epfc",
        epfc.air_p90(LegCol::TauI1),
        "N m",
        "same, EPFC",
    );
    let cw = ms.put(
        "tau_c_air_p90_wg",
        wg.air_p90(LegCol::TauC1),
        "N m",
        "90th percentile of abs(tau_11C) while foot 1 is in the air, WG",
    );
    let ce = ms.put(
        "tau_c_air_p90_epfc",
        epfc.air_p90(LegCol::TauC1),
        "N m",
        "same, EPFC",
    );
    let gw = ms.put(
        "tau_g_mean_wg",
        m::mean_abs(legc(wg, 1, LegCol::TauG1)),
        "N m",
        "mean abs(tau_11G), WG",
    );
    let ge = ms.put(
        "tau_g_mean_epfc",
        m::mean_abs(legc(epfc, 1, LegCol::TauG1)),
        "N m",
        "mean abs(tau_11G), EPFC",
    );
    let tw = ms.put(
        "tau_i_touchdown_wg",
        touchdown_peak(wg, LegCol::TauI1),
        "N m",
        "peak abs(tau_11I) from 10 ms before to 40 ms after each landing of foot 1 (from its contact force), WG",
    );
    let sr = ms.put(
        "tau_i_spike_ratio_wg",
        tw / iw,
        "",
        "tau_i_touchdown_wg / tau_i_air_p90_wg",
    );
    // Fig. 8 on its own: the event the paper names is the feet's impact, so
    // EPFC's spike is taken at its landings too (as the contact force
    // finds them: EPFC's feet land before the plan says); the lift-off
    // spikes are printed beside them.
    let te = ms.put(
        "tau_i_touchdown_epfc",
        touchdown_peak(epfc, LegCol::TauI1),
        "N m",
        "peak abs(tau_11I) from 10 ms before to 40 ms after each landing of foot 1, EPFC",
    );
    let se = ms.put(
        "tau_i_spike_ratio_epfc",
        te / ie,
        "",
        "tau_i_touchdown_epfc / tau_i_air_p90_epfc",
    );
    ms.put(
        "tau_i_liftoff_wg",
        liftoff_peak(wg, LegCol::TauI1),
        "N m",
        "peak abs(tau_11I) from 10 ms before to 40 ms after each lift-off of foot 1 (from its contact force), WG; not in the rule",
    );
    ms.put(
        "tau_i_liftoff_epfc",
        liftoff_peak(epfc, LegCol::TauI1),
        "N m",
        "same, EPFC; not in the rule",
    );
    ms.put(
        "tau_i_peak_wg",
        m::peak(legc(wg, 1, LegCol::TauI1)),
        "N m",
        "peak abs(tau_11I) over the run, WG",
    );
    ms.put(
        "tau_i_peak_epfc",
        m::peak(legc(epfc, 1, LegCol::TauI1)),
        "N m",
        "peak abs(tau_11I) over the run, EPFC",
    );
    let gr = ge / gw;
    let conds = [
        (
            ms.exceeds("tau_i_air_p90_wg", 1.0, "tau_i_air_p90_epfc", true),
            "inertial term higher for WG",
        ),
        (
            ms.exceeds("tau_c_air_p90_wg", 1.0, "tau_c_air_p90_epfc", true),
            "Coriolis term higher for WG",
        ),
        (
            (gr - 1.0).abs() <= 0.25,
            "gravity term similar (means within 25 %)",
        ),
        (
            sr >= 2.0,
            "touchdown spike at least twice the smooth part, WG (Fig. 7)",
        ),
        (
            se >= 2.0,
            "touchdown spike at least twice the smooth part, EPFC (Fig. 8)",
        ),
    ];
    let (verdict, reason) = grade(&conds, 3, &[iw, ie, cw, ce, gw, ge, sr, se]);
    Claim {
        id: "torque_gait",
        control: "`epfc-ideal` for `wg-ideal` (the same robot, joints and ground; only beta, so t_T, differs): the `_epfc` values",
        figures: vec![7, 8],
        title: "Hip torque terms, WG 0.5 vs EPFC 0.35",
        paper: "The inertial and Coriolis terms are higher for WG 0.5 (shorter t_T), gravity is similar, and the inertial term spikes at touchdown.",
        ours: false,
        runs: vec!["wg-ideal".into(), "epfc-ideal".into()],
        measures: ms.list,
        differences: ms.differences,
        rule: "five conditions: tau_i_air_p90_wg > tau_i_air_p90_epfc; tau_c_air_p90_wg > tau_c_air_p90_epfc; |tau_g_mean_epfc / tau_g_mean_wg - 1| <= 0.25; tau_i_spike_ratio_wg >= 2; tau_i_spike_ratio_epfc >= 2. Reproduced if all hold, partly if 3 or 4, not otherwise".into(),
        verdict,
        reason,
        model_note: "The terms are the joint rows of H q'', c and g with q = [x_H, y_H, theta_1, theta_2] (MODEL.md section 4), so they include the hip's coupling. The runs use the paper's clock (leg 1 touches down at t = 0 and is planned to land again at T = 1 s in both gaits, docs/MODEL.md section 3.5); the section 'Event times' prints the spike times found beside the paper's 'around t = 0.9 s'. Events are foot 1's landings and lift-offs as its contact force shows them, not the plan's.",
        verdict_doubled: None,
    }
}

/// The planned horizontal foot speed of leg 1 [m/s] at its first lift-off
/// and touchdown in run `d`'s plan: the first and the last tick of the
/// transfer (within a thousandth of the transfer of the contacts).
fn contact_speeds(d: &Done) -> (f64, f64) {
    use controller::trajectory::{Phase, Planner};
    let c = &d.cfg.legs[0];
    let p = Planner::new(c);
    let cycle = (c.step_length / c.body_velocity * c.control_rate_hz).round() as u32;
    let transfer = |k: u32| matches!(p.at_tick(k).phase, Phase::Transfer);
    let lift = (1..2 * cycle).find(|&k| transfer(k) && !transfer(k - 1));
    let land = lift.and_then(|l| (l..l + 2 * cycle).find(|&k| !transfer(k)));
    match (lift, land) {
        (Some(l), Some(t)) => (
            f64::from(p.at_tick(l).foot.v[0]),
            f64::from(p.at_tick(t - 1).foot.v[0]),
        ),
        _ => (f64::NAN, f64::NAN),
    }
}

/// Fig. 9: f_1xF at touchdown and lift-off, cycloid vs eq. (1b) as
/// printed (mapped onto the transfer); the other reading (A) is measured beside it.
pub fn fx_trajectory(cyc: &Done, printed: &Done, sine_a: &Done, twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    // The foot's own events, from its contact force: landings come up to
    // ~60 ms before the planned ones as the body sags (MODEL.md section 3.5).
    let near = |d: &Done, td: bool| {
        let t = col(d, Col::T);
        if td {
            let lands = m::landings(t, legc(d, 1, LegCol::Contact), legc(d, 1, LegCol::SupportD));
            m::peak_near(t, legc(d, 1, LegCol::Fx), &lands, 0.01, 0.05)
        } else {
            m::peak_near(t, legc(d, 1, LegCol::Fx), &contacts(d).1, 0.05, 0.01)
        }
    };
    let tc = ms.put(
        "fx_td_cycloid",
        near(cyc, true),
        "N",
        "peak |f_1xF| from 10 ms before to 50 ms after each landing of foot 1 (its contact onset ending a planned transfer), cycloid",
    );
    let ts = ms.put(
        "fx_td_sine_printed",
        near(printed, true),
        "N",
        "same, eq. (1b) as printed (its [0, T) mapped onto the transfer in x and y)",
    );
    let lc = ms.put(
        "fx_lo_cycloid",
        near(cyc, false),
        "N",
        "peak |f_1xF| from 50 ms before to 10 ms after each lift-off of foot 1 (its contact lost near a planned one), cycloid",
    );
    let ls = ms.put(
        "fx_lo_sine_printed",
        near(printed, false),
        "N",
        "same, eq. (1b) as printed (mapped onto the transfer in x and y)",
    );
    let ta = ms.put(
        "fx_td_sine_a",
        near(sine_a, true),
        "N",
        "peak |f_1xF| near touchdown, sinusoid with the cycloid's x (reading A); not in the rule",
    );
    let la = ms.put(
        "fx_lo_sine_a",
        near(sine_a, false),
        "N",
        "peak |f_1xF| near lift-off, reading A; not in the rule",
    );
    let (v_lo, v_td) = contact_speeds(printed);
    ms.put(
        "vx_lo_plan_sine_printed",
        v_lo,
        "m/s",
        "the planned horizontal foot speed at lift-off, printed sinusoid (1 m/s at Table I's values: V_F beta / (1 - beta))",
    );
    ms.put(
        "vx_td_plan_sine_printed",
        v_td,
        "m/s",
        "the planned horizontal foot speed at touchdown, printed sinusoid (the same as at lift-off)",
    );
    ms.put(
        "fx_peak_cycloid",
        m::peak(legc(cyc, 1, LegCol::Fx)),
        "N",
        "peak |f_1xF| over the run, cycloid",
    );
    ms.put(
        "fx_peak_sine_printed",
        m::peak(legc(printed, 1, LegCol::Fx)),
        "N",
        "peak |f_1xF| over the run, eq. (1b) as printed",
    );
    ms.put(
        "fx_peak_sine_a",
        m::peak(legc(sine_a, 1, LegCol::Fx)),
        "N",
        "peak |f_1xF| over the run, reading A",
    );
    let conds = [
        (
            ms.exceeds("fx_td_sine_printed", 1.0, "fx_td_cycloid", true),
            "printed sinusoid higher at touchdown",
        ),
        (
            ms.exceeds("fx_lo_sine_printed", 1.0, "fx_lo_cycloid", true),
            "printed sinusoid higher at lift-off",
        ),
    ];
    let (verdict, mut reason) = grade(&conds, 1, &[tc, ts, lc, ls]);
    let pct = |x: f64, base: f64| 100.0 * (x / base - 1.0);
    let a_conds = [ta > tc, la > lc];
    let a_verdict = match a_conds.iter().filter(|c| **c).count() {
        2 => Verdict::Reproduced,
        1 => Verdict::Partly,
        _ => Verdict::Not,
    };
    reason = format!(
        "{reason}; eq. (1b) as printed vs cycloid: {:+.0} % at touchdown, {:+.0} % at lift-off; reading A (sine, the cycloid's x) by the same rule: {a_verdict} ({:+.0} % at touchdown, {:+.0} % at lift-off)",
        pct(ts, tc),
        pct(ls, lc),
        pct(ta, tc),
        pct(la, lc)
    );
    Claim {
        id: "fx_trajectory",
        control: "`wg-ideal`, the cycloid, for the printed sinusoid `wg-sine-printed-ideal` (only the trajectory differs): the `_cycloid` values",
        figures: vec![9],
        title: "Horizontal ground force, cycloid vs sinusoid",
        paper: "The sinusoidal foot trajectory imposes higher f_1xF, particularly at landing and take-off.",
        ours: false,
        runs: vec![
            "wg-ideal".into(),
            "wg-sine-printed-ideal".into(),
            "wg-sine-ideal".into(),
        ],
        measures: ms.list,
        differences: ms.differences,
        rule: "reproduced if fx_td_sine_printed > fx_td_cycloid and fx_lo_sine_printed > fx_lo_cycloid; partly if one holds; not otherwise (reading A's numbers are printed, not judged)".into(),
        verdict,
        reason,
        model_note: "The rule judges eq. (1b) as printed, its [0, T) mapped onto the transfer phase in x as in y (MODEL.md section 3.3): the foot leaves and meets the ground horizontally, at the planned speeds printed above (1 m/s at both contacts at Table I's values), which is what the paper's comparison is about. Reading A (the cycloid's x, zero velocity at contact) differs from the cycloid only in y's acceleration profile; its numbers are printed, not judged.",
        verdict_doubled: None,
    }
}

/// Figs 10-11: linear vs non-linear ground.
pub fn ground_model(lin: &Done, nl: &Done, foot_clearance: f64, twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    let fl = ms.put(
        "fy_min_linear",
        legc(lin, 1, LegCol::Fy)
            .iter()
            .copied()
            .fold(f64::NAN, f64::min),
        "N",
        "smallest f_1yF, linear ground",
    );
    let fnl = ms.put(
        "fy_min_nonlinear",
        legc(nl, 1, LegCol::Fy)
            .iter()
            .copied()
            .fold(f64::NAN, f64::min),
        "N",
        "smallest f_1yF, non-linear ground",
    );
    let jl = ms.put("first_ratio_linear", m::first_contact_ratio(legc(lin, 1, LegCol::Contact), legc(lin, 1, LegCol::Fy)), "", "f_1yF on the first logged contact sample / that contact's peak (largest over landings), linear");
    let jn = ms.put(
        "first_ratio_nonlinear",
        m::first_contact_ratio(legc(nl, 1, LegCol::Contact), legc(nl, 1, LegCol::Fy)),
        "",
        "same, non-linear",
    );
    let dy = m::rms_diff(legc(lin, 1, LegCol::FootY), legc(nl, 1, LegCol::FootY));
    ms.put(
        "y_rms_diff",
        dy,
        "m",
        "RMS of y_1F(linear) - y_1F(non-linear)",
    );
    let dr = ms.put(
        "y_rms_diff_ratio",
        dy / foot_clearance,
        "",
        "y_rms_diff / F_C",
    );
    let conds = [
        (fl < 0.0, "linear ground pulls the foot (f_1yF < 0)"),
        (fnl >= 0.0, "non-linear ground never pulls"),
        (
            ms.exceeds("first_ratio_linear", 1.0, "first_ratio_nonlinear", true),
            "linear force jumps more at contact",
        ),
        (dr <= 0.1, "y_1F similar (RMS difference <= 0.1 F_C)"),
    ];
    let (verdict, reason) = grade(&conds, 2, &[fl, fnl, jl, jn, dr]);
    Claim {
        id: "ground_model",
        control: "`wg-ideal`, the non-linear ground, for the linear ground `wg-linear-ideal` (only the ground model differs): the `_nonlinear` values",
        figures: vec![10, 11],
        title: "Linear vs non-linear ground",
        paper: "y_1F is similar for both models, but the linear model gives f_1yF < 0 (the ground pulls) and a jump at contact; the non-linear model has neither.",
        ours: false,
        runs: vec!["wg-linear-ideal".into(), "wg-ideal".into()],
        measures: ms.list,
        differences: ms.differences,
        rule: "four conditions: fy_min_linear < 0; fy_min_nonlinear >= 0; first_ratio_linear > first_ratio_nonlinear; y_rms_diff_ratio <= 0.1. Reproduced if all hold, partly if 2 or 3, not otherwise".into(),
        verdict,
        reason,
        model_note: "The linear run uses Table II's compact clay (its K equals Table I's; B_yF = 3917 N s/m); the non-linear run Table I's B' with v_y = 0.9 (MODEL.md section 6). Forces are logged at 2 kHz, so 'instantaneous' means within 0.5 ms.",
        verdict_doubled: None,
    }
}

/// Figs 12-13: friction and flexibility vs ideal joints.
pub fn flexible(flex: &Done, ideal: &Done, twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    let both: Vec<bool> = flex
        .airborne()
        .iter()
        .zip(ideal.airborne())
        .map(|(a, b)| *a && b)
        .collect();
    let diff = m::rms_diff_masked(
        legc(flex, 1, LegCol::TauI1),
        legc(ideal, 1, LegCol::TauI1),
        &both,
    );
    let base = m::rms_diff_masked(legc(ideal, 1, LegCol::TauI1), &vec![0.0; both.len()], &both);
    let dr = ms.put("tau_i_diff_ratio", diff / base, "", "RMS(tau_11I flexible - ideal) / RMS(tau_11I ideal), while foot 1 is in the air in both runs");
    let err = m::rms_diff(
        legc(flex, 1, LegCol::Theta1),
        legc(flex, 1, LegCol::Theta1D),
    );
    ms.put(
        "theta11_err_flex",
        err,
        "rad",
        "RMS(theta_11 - theta_11d), flexible",
    );
    let th_d = legc(flex, 1, LegCol::Theta1D);
    let range = th_d.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - th_d.iter().copied().fold(f64::INFINITY, f64::min);
    let er = ms.put(
        "theta11_err_ratio",
        err / range,
        "",
        "theta11_err_flex / range of theta_11d",
    );
    let tsr = ms.put(
        "tau_i_spike_ratio_flex",
        touchdown_peak(flex, LegCol::TauI1) / flex.air_p90(LegCol::TauI1),
        "",
        "peak abs(tau_11I) near touchdown / its 90th percentile in the air, flexible",
    );
    let asr = ms.put(
        "ddtheta_spike_ratio_flex",
        touchdown_peak(flex, LegCol::Theta1Ddot) / flex.air_p90(LegCol::Theta1Ddot),
        "",
        "same for d2theta_11/dt2, flexible",
    );
    let conds = [
        (
            dr <= 0.25,
            "torque terms almost as with ideal joints (RMS difference <= 25 %)",
        ),
        (
            er <= 0.05,
            "joint position follows the plan (RMS error <= 5 % of its range)",
        ),
        (tsr >= 2.0, "inertial torque spikes at touchdown (>= 2x)"),
        (asr >= 2.0, "joint acceleration spikes at touchdown (>= 2x)"),
    ];
    let (verdict, reason) = grade(&conds, 2, &[dr, er, tsr, asr]);
    Claim {
        id: "flexible",
        control: "`wg-ideal`, ideal joints, for `wg-flexible` (only the joint model differs): `tau_i_diff_ratio` and the spike ratios against its",
        figures: vec![12, 13],
        title: "Joints with friction and flexibility: torque terms and joint motion",
        paper: "With friction and flexibility the torque terms and joint motion are almost as with ideal joints (Figs 7, 6), with large spikes at landing.",
        ours: false,
        runs: vec!["wg-flexible".into(), "wg-ideal".into()],
        measures: ms.list,
        differences: ms.differences,
        rule: "four conditions: tau_i_diff_ratio <= 0.25; theta11_err_ratio <= 0.05; tau_i_spike_ratio_flex >= 2; ddtheta_spike_ratio_flex >= 2. Reproduced if all hold, partly if 2 or 3, not otherwise".into(),
        verdict,
        reason,
        model_note: "Eq. (8) omits the transmission damping B_T of Table I; it is included (MODEL.md section 5). The encoder reads the link side.",
        verdict_doubled: None,
    }
}

/// Leg-1 foot tracking RMS [m].
pub(crate) fn foot_rms(d: &Done) -> f64 {
    m::rms(&figures::foot_error(d))
}

/// Foot 1's rebounds: contact losses more than 50 ms from a planned lift-off.
pub(crate) fn rebounds(d: &Done) -> (u32, f64) {
    let t = col(d, Col::T);
    let mut lift_offs = events(d).1;
    if legc(d, 1, LegCol::SupportD).first() == Some(&0.0) {
        lift_offs.push(t.first().copied().unwrap_or(0.0)); // transfer starts at t = 0
    }
    m::rebounds(
        t,
        legc(d, 1, LegCol::Contact),
        &lift_offs,
        legc(d, 1, LegCol::FootY),
        0.05,
    )
}

/// Fig. 14: the foot trajectory with flexible joints: smooth, a small rebound.
pub fn flexible_foot(flex: &Done, foot_clearance: f64, twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    ms.put(
        "foot_rms_flex",
        foot_rms(flex),
        "m",
        "RMS |P_1F - P_1Fd|, flexible",
    );
    let (n, h) = rebounds(flex);
    let n = ms.put(
        "rebounds_flex",
        f64::from(n),
        "",
        "times foot 1 leaves the ground more than 50 ms from a planned lift-off",
    );
    let h = ms.put(
        "rebound_height_flex",
        h,
        "m",
        "highest y_1F in those rebounds",
    );
    let conds = [
        (n >= 1.0, "at least one rebound after touchdown"),
        (h <= 0.1 * foot_clearance, "rebound small (<= 0.1 F_C)"),
    ];
    let (verdict, reason) = grade(&conds, 1, &[n, h]);
    Claim {
        id: "flexible_foot",
        control: "none: the rebound is judged against the foot clearance F_C (a fixed bound)",
        figures: vec![14],
        title: "Foot trajectory with friction and flexibility",
        paper: "The foot trajectory is quite smooth, with a small rebound of y_1F after touchdown.",
        ours: false,
        runs: vec!["wg-flexible".into()],
        measures: ms.list,
        differences: ms.differences,
        rule: "reproduced if rebounds_flex >= 1 and rebound_height_flex <= 0.1 F_C (0.01 m); partly if one holds; not otherwise".into(),
        verdict,
        reason,
        model_note: "On the paper's clock (leg 1 touches down at t = 0, lifts off at 0.5 s and is planned to land at 1 s, docs/MODEL.md section 3.5); the section 'Event times' prints the first contact and rebound times beside the paper's 't ≈ 0.95 s'.",
        verdict_doubled: None,
    }
}

/// Figs 15-16: backlash adds chattering to the inertial torque and joint acceleration.
pub fn backlash(bl: &Done, flex: &Done, twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    let imp = legc(bl, 1, LegCol::Impacts1);
    let count = imp.last().copied().unwrap_or(f64::NAN) - imp.first().copied().unwrap_or(0.0);
    let n = ms.put(
        "impacts_backlash",
        count,
        "",
        "leg-1 hip gear impacts during the run",
    );
    let af = ms.put(
        "ddtheta_rms_flex",
        m::rms(legc(flex, 1, LegCol::Theta1Ddot)),
        "rad/s^2",
        "RMS d2theta_11/dt2, friction and flexibility",
    );
    let ab = ms.put(
        "ddtheta_rms_backlash",
        m::rms(legc(bl, 1, LegCol::Theta1Ddot)),
        "rad/s^2",
        "same, with backlash",
    );
    let sf = ms.put(
        "tau_i_step_flex",
        m::rms_step(legc(flex, 1, LegCol::TauI1)),
        "N m",
        "RMS change of tau_11I between 0.5 ms samples (chattering), flexible",
    );
    let sb = ms.put(
        "tau_i_step_backlash",
        m::rms_step(legc(bl, 1, LegCol::TauI1)),
        "N m",
        "same, with backlash",
    );
    let motor_acc = |d: &Done| {
        let f = 1.0
            / col(d, Col::T)
                .windows(2)
                .next()
                .map_or(f64::NAN, |w| w[1] - w[0]);
        let q = legc(d, 1, LegCol::Motor1);
        let dd: Vec<f64> = q
            .windows(3)
            .map(|w| (w[2] - 2.0 * w[1] + w[0]) * f * f)
            .collect();
        m::rms(&dd)
    };
    ms.put("motor_ddtheta_rms_flex", motor_acc(flex), "rad/s^2", "RMS motor-side acceleration (second differences of theta_11m at 2 kHz), flexible; not in the rule");
    ms.put(
        "motor_ddtheta_rms_backlash",
        motor_acc(bl),
        "rad/s^2",
        "same, with backlash; not in the rule",
    );
    let conds = [
        (n > 0.0, "gear impacts occur"),
        (
            ms.exceeds("ddtheta_rms_backlash", 1.2, "ddtheta_rms_flex", false),
            "joint acceleration RMS >= 1.2x without backlash",
        ),
        (
            ms.exceeds("tau_i_step_backlash", 1.2, "tau_i_step_flex", false),
            "inertial torque chatter >= 1.2x without backlash",
        ),
    ];
    let (mut verdict, reason) = grade(&conds, 2, &[n, af, ab, sf, sb]);
    if n <= 0.0 && verdict == Verdict::Partly {
        verdict = Verdict::Not;
    }
    Claim {
        id: "backlash",
        control: "`wg-flexible`, the same joints without backlash, for `wg-backlash`: the `_flex` values",
        figures: vec![15, 16],
        title: "Backlash: chattering in torque and joint acceleration",
        paper: "With backlash the inertial torque and the joint acceleration chatter, from the multiple impacts at the gear.",
        ours: false,
        runs: vec!["wg-backlash".into(), "wg-flexible".into()],
        measures: ms.list,
        differences: ms.differences,
        rule: "reproduced if impacts_backlash > 0 and ddtheta_rms_backlash >= 1.2 ddtheta_rms_flex and tau_i_step_backlash >= 1.2 tau_i_step_flex; partly if there are impacts and one of the two holds; not otherwise".into(),
        verdict,
        reason,
        model_note: "Impacts by (9b, 9c) with restitution 0.8 and engagement once repeated impacts decay (MODEL.md section 5: no Zeno chatter); the motor strikes the link through the output (joint.impact_inertia = link, the text of eq. 9; the motor/transmission pair is the labelled variant of the sensitivity study). The paper's figures are link-side quantities; here the link sits behind K_T = 1e5 N m/rad and B_T = 10 N m s/rad. The sensitivity study measures the same chattering at every plant step at 20 and 80 kHz (plant.csv): its verdicts are beside this one.",
        verdict_doubled: None,
    }
}

/// Fig. 17: backlash degrades the foot trajectory, with several rebounds.
pub fn backlash_foot(bl: &Done, flex: &Done, twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    let rf = ms.put(
        "foot_rms_flex",
        foot_rms(flex),
        "m",
        "RMS |P_1F - P_1Fd|, friction and flexibility",
    );
    let rb = ms.put(
        "foot_rms_backlash",
        foot_rms(bl),
        "m",
        "same, with backlash",
    );
    let nf = ms.put(
        "rebounds_flex",
        f64::from(rebounds(flex).0),
        "",
        "rebounds of foot 1 (contact lost > 50 ms from a planned lift-off), flexible",
    );
    let nb = ms.put(
        "rebounds_backlash",
        f64::from(rebounds(bl).0),
        "",
        "same, with backlash",
    );
    ms.put(
        "rebound_height_backlash",
        rebounds(bl).1,
        "m",
        "highest y_1F in those rebounds, with backlash",
    );
    let conds = [
        (
            ms.exceeds("foot_rms_backlash", 1.0, "foot_rms_flex", true),
            "foot tracking worse with backlash",
        ),
        (
            ms.exceeds("rebounds_backlash", 1.0, "rebounds_flex", true),
            "more rebounds with backlash",
        ),
        (
            nb >= nf + 2.0,
            "several (>= 2) rebounds more than without backlash",
        ),
    ];
    let (verdict, reason) = grade(&conds, 1, &[rf, rb, nf, nb]);
    Claim {
        id: "backlash_foot",
        control: "`wg-flexible`, the same joints without backlash, for `wg-backlash`: the `_flex` values",
        figures: vec![17],
        title: "Foot trajectory with backlash",
        paper: "With backlash the foot trajectory following degrades and several rebounds occur.",
        ours: false,
        runs: vec!["wg-backlash".into(), "wg-flexible".into()],
        measures: ms.list,
        differences: ms.differences,
        rule: "three conditions: foot_rms_backlash > foot_rms_flex; rebounds_backlash > rebounds_flex; rebounds_backlash >= rebounds_flex + 2 (several rebounds the walk without backlash does not have). Reproduced if all hold, partly if 1 or 2, not otherwise".into(),
        verdict,
        reason,
        model_note: "Rebound = foot 1 losing contact more than 50 ms away from a planned lift-off (contact latched per MODEL.md section 6); a foot that lands early and bounces before its planned support counts.",
        verdict_doubled: None,
    }
}

/// Least-squares slope of ln y against ln x.
fn log_slope(x: &[f64], y: &[f64]) -> f64 {
    let (lx, ly): (Vec<f64>, Vec<f64>) = x.iter().zip(y).map(|(a, b)| (a.ln(), b.ln())).unzip();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// Beyond the figures: the in-air inertial torque grows as the transfer
/// time t_T = (1 - beta) T shrinks, roughly as 1 / t_T^2 (the same stroke in
/// less time: accelerations scale as 1 / t_T^2). `runs` are WG at each of
/// [`TT_BETAS`], in that order.
pub fn transfer_time(runs: &[&Done], twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    let (mut tts, mut taus) = (Vec::new(), Vec::new());
    for (beta, d) in TT_BETAS.iter().zip(runs) {
        let tag = format!("b{:03.0}", beta * 100.0);
        let c = d.cfg.legs[0];
        let tt = ms.put(
            format!("t_transfer_{tag}"),
            f64::from((1.0 - c.duty_factor) * c.step_length / c.body_velocity),
            "s",
            format!("transfer time t_T, WG beta {beta}"),
        );
        let tau = ms.put(
            format!("tau_i_air_p90_{tag}"),
            d.air_p90(LegCol::TauI1),
            "N m",
            format!("90th percentile of abs(tau_11I) while foot 1 is in the air, WG beta {beta}"),
        );
        tts.push(tt);
        taus.push(tau);
    }
    let slope = ms.put(
        "tau_i_air_slope",
        log_slope(&tts, &taus),
        "",
        "least-squares slope of ln tau_i_air_p90 against ln t_T over the four duty factors (1 / t_T^2: -2)",
    );
    let conds = [
        (
            (-2.5..=-1.5).contains(&slope),
            "slope within -2 +- 0.5 (roughly 1 / t_T^2)",
        ),
        (
            slope < 0.0,
            "the in-air inertial torque grows as t_T shrinks",
        ),
    ];
    let mut values = tts.clone();
    values.extend(&taus);
    values.push(slope);
    let (verdict, reason) = grade(&conds, 1, &values);
    Claim {
        id: "transfer_time",
        control: "none: one gait over four duty factors, the slope judged against the 1 / t_T^2 scaling",
        figures: vec![],
        title: "In-air inertial torque against the transfer time (WG, four duty factors)",
        paper: "Shorter transfer times (higher duty factors) need higher accelerations, so the inertial torque grows (Section V on Figs 7-8; roughly as 1 / t_T^2).",
        ours: false,
        runs: runs.iter().map(|d| base_name(d).to_string()).collect(),
        measures: ms.list,
        differences: ms.differences,
        rule: "reproduced if -2.5 <= tau_i_air_slope <= -1.5 (and so < 0); partly if only tau_i_air_slope < 0; not otherwise".into(),
        verdict,
        reason,
        model_note: "t_T = (1 - beta) L_S / V_F with the same stroke and clearance at every beta (MODEL.md section 3); tau_11I is the hip row of H q'', so it includes the hip's coupling to the body, which does not scale with t_T.",
        verdict_doubled: None,
    }
}

/// Beyond the figures: the fewest feet on the ground in each gait, planned
/// and logged. `runs` are (gait, run) at beta 0.5.
pub fn support(runs: &[(&str, &Done)], twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    let mut values = Vec::new();
    let (mut all_met, mut short_ok) = (true, true);
    for (gait, d) in runs {
        let n = d.cfg.legs.len();
        let t = col(d, Col::T);
        let count = |c: LegCol| -> Vec<f64> {
            (0..t.len())
                .map(|k| (1..=n).map(|i| legc(d, i, c)[k]).sum())
                .collect()
        };
        // After the first 0.1 s: the feet settle onto the ground from the start pose.
        let settle = t.iter().position(|x| *x >= t[0] + 0.1).unwrap_or(0);
        let min = |v: Vec<f64>| v[settle..].iter().copied().fold(f64::INFINITY, f64::min);
        let planned = ms.put(
            format!("support_min_planned_{gait}"),
            min(count(LegCol::SupportD)),
            "",
            format!(
                "fewest legs the plan has in support at once, {}",
                gait.to_uppercase()
            ),
        );
        let logged = ms.put(
            format!("support_min_{gait}"),
            min(count(LegCol::Contact)),
            "",
            format!(
                "fewest feet logged on the ground at once (after 0.1 s), {}",
                gait.to_uppercase()
            ),
        );
        let on_ground = count(LegCol::Contact);
        let below = on_ground[settle..].iter().filter(|c| **c < planned).count();
        let share = ms.put(
            format!("support_short_share_{gait}"),
            below as f64 / (on_ground.len() - settle).max(1) as f64,
            "",
            format!("share of the logged ticks (after 0.1 s) with fewer feet on the ground than the planned minimum, {}", gait.to_uppercase()),
        );
        values.extend([planned, logged, share]);
        all_met &= logged >= planned;
        short_ok &= share <= 0.05;
    }
    let (verdict, reason) = if values.iter().any(|v| !v.is_finite()) {
        (Verdict::Not, "a measurement is missing".to_string())
    } else if all_met {
        (
            Verdict::Reproduced,
            "every gait keeps at least its planned support".to_string(),
        )
    } else if short_ok {
        (
            Verdict::Partly,
            "some gait drops below its planned support, but in at most 5 % of its ticks"
                .to_string(),
        )
    } else {
        (
            Verdict::Not,
            "some gait is below its planned support in more than 5 % of its ticks".to_string(),
        )
    };
    Claim {
        id: "support",
        control: "the plan: each gait's logged support against its own planned support",
        figures: vec![],
        title: "The fewest feet on the ground, per gait (beta 0.5)",
        paper: "Each of the six periodic gaits keeps at least the feet on the ground its own plan has in support at every instant (beta = 0.5), so the body is always carried. The paper makes no such claim; this is the project's check of its planner and plant.",
        ours: true,
        runs: runs.iter().map(|(_, d)| base_name(d).to_string()).collect(),
        measures: ms.list,
        differences: ms.differences,
        rule: "reproduced if support_min_GAIT >= support_min_planned_GAIT for every gait; partly if not, but support_short_share_GAIT <= 0.05 for every gait; not otherwise".into(),
        verdict,
        reason,
        model_note: "Support is the plan's phase (support_d); contact is the plant's latched foot contact (MODEL.md section 6). The first 0.1 s, while the feet settle from the start pose, is left out.",
        verdict_doubled: None,
    }
}

/// The authors' two figures of merit of a selection walk: the world-frame
/// hip error against eq. (3) [m] and the energy per distance [J/m].
fn merit(d: &Done) -> (f64, f64) {
    (
        d.summary.tracking.hip_world_rms_m,
        d.summary.energy_per_distance_j_per_m,
    )
}

/// Each clean selection walk's K_c2 and score: its world hip error and its
/// energy per distance, each relative to the best of the candidates, summed
/// (2 if one walk is best at both); walks without both measures are left out.
pub fn kc2_scores(selection: &[Done]) -> Vec<(f64, f64)> {
    let clean: Vec<(f64, (f64, f64))> = selection
        .iter()
        .filter(|d| d.invalid().is_none())
        .map(|d| (f64::from(d.cfg.legs[0].k_c2), merit(d)))
        .filter(|(_, (h, e))| h.is_finite() && e.is_finite() && *h > 0.0 && *e > 0.0)
        .collect();
    let best_h = clean.iter().map(|c| c.1 .0).fold(f64::INFINITY, f64::min);
    let best_e = clean.iter().map(|c| c.1 .1).fold(f64::INFINITY, f64::min);
    clean
        .into_iter()
        .map(|(k, (h, e))| (k, h / best_h + e / best_e))
        .collect()
}

/// The K_c2 of the selection walk with the lowest score ([`kc2_scores`]),
/// the lower gain on a tie, and that score; `None` if no walk has one.
pub fn choose_kc2(selection: &[Done]) -> Option<(f64, f64)> {
    kc2_scores(selection)
        .into_iter()
        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)))
}

/// A run's experiment name without the convergence twin's suffix.
fn base_name(d: &Done) -> &str {
    let n = d.exp.name.as_str();
    n.strip_suffix(super::experiments::DOUBLED_SUFFIX)
        .unwrap_or(n)
}

/// Section V.1 / ref. 23: force feedback with a saturating actuator on several soils.
pub fn force_feedback(runs: &[&Done], selection: &[Done], twin: Option<&Claim>) -> Claim {
    let mut ms = Ms::new(twin);
    // Only the selection walks that completed cleanly take part (and are printed).
    for d in selection.iter().filter(|d| d.invalid().is_none()) {
        let k = d.cfg.legs[0].k_c2;
        let (hip, energy) = merit(d);
        ms.put(
            format!("kc2_select_hip_world_rms_{k}"),
            hip,
            "m",
            format!(
                "world-frame hip error against eq. (3), RMS, of the selection walk with K_c2 = {k} (EPFC 0.35, compact clay)"
            ),
        );
        ms.put(
            format!("kc2_select_j_per_m_{k}"),
            energy,
            "J/m",
            format!("energy per distance of the selection walk with K_c2 = {k}"),
        );
        ms.put(
            format!("kc2_select_foot_rms_{k}"),
            d.summary.tracking.foot_rms_m,
            "m",
            "foot error relative to the hip, RMS, of that walk (printed, not in the choice)",
        );
    }
    for (k, score) in kc2_scores(selection) {
        ms.put(
            format!("kc2_select_score_{k}"),
            score,
            "",
            format!(
                "K_c2 = {k}: its hip error over the candidates' best plus its J/m over theirs (2: best at both)"
            ),
        );
    }
    let chosen = choose_kc2(selection).map_or(f64::NAN, |c| c.0);
    ms.put(
        "kc2_chosen",
        chosen,
        "",
        "K_c2 of every judged run: the selection walk's with the lowest score",
    );
    // Per soil, the authors' figures of merit (their companion papers): the
    // hip trajectory error in the world frame against eq. (3) and the mean
    // absolute energy per distance travelled; the world foot error and the
    // project's own hip-relative foot error printed beside them.
    let mut conds: Vec<(bool, String)> = Vec::new();
    let mut values = Vec::new();
    let mut saturated = 0.0;
    let mut excluded = Vec::new();
    let mut better = [0usize; 4];
    let mut soils_judged = 0usize;
    for soil in FF_SOILS {
        let invalid: Vec<String> = [true, false]
            .iter()
            .filter_map(|&on| {
                let name = ff_name(soil, on);
                let d = runs.iter().find(|d| base_name(d) == name)?;
                d.invalid().map(|why| format!("`{}`: {why}", d.exp.name))
            })
            .collect();
        if !invalid.is_empty() {
            excluded.push(format!("{soil} ({})", invalid.join("; ")));
            continue;
        }
        soils_judged += 1;
        for on in [true, false] {
            let name = ff_name(soil, on);
            let d = runs.iter().find(|d| base_name(d) == name);
            let s = |k: fn(&Summary) -> f64| d.map_or(f64::NAN, |d| k(&d.summary));
            let tag = if on { "on" } else { "off" };
            let ff = if on { "with" } else { "without" };
            values.push(ms.put(
                format!("hip_world_rms_{tag}_{soil}"),
                s(|s| s.tracking.hip_world_rms_m),
                "m",
                format!("hip error against eq. (3) in the world frame, RMS over all legs, {ff} force feedback, {soil}"),
            ));
            ms.put(
                format!("foot_world_rms_{tag}_{soil}"),
                s(|s| s.tracking.foot_world_rms_m),
                "m",
                format!("foot error in the world frame, RMS, {ff}, {soil}"),
            );
            values.push(ms.put(
                format!("jpm_{tag}_{soil}"),
                s(|s| s.energy_per_distance_j_per_m),
                "J/m",
                format!("mean absolute energy per distance travelled, {ff}, {soil}"),
            ));
            ms.put(
                format!("foot_rms_{tag}_{soil}"),
                s(|s| s.tracking.foot_rms_m),
                "m",
                format!("foot error relative to its hip, RMS (the project's measure, not judged), {ff}, {soil}"),
            );
            ms.put(
                format!("distance_{tag}_{soil}"),
                s(|s| s.distance_m),
                "m",
                format!("distance walked (planned 3 m), {ff}, {soil}"),
            );
            saturated += ms.put(
                format!("saturated_{tag}_{soil}"),
                s(|s| s.saturated_ticks as f64),
                "",
                format!("ticks with a saturated joint, {ff}, {soil}"),
            );
        }
        let lower = |ms: &mut Ms, m: &str| {
            ms.exceeds(
                &format!("{m}_off_{soil}"),
                1.0,
                &format!("{m}_on_{soil}"),
                true,
            )
        };
        let held = [
            lower(&mut ms, "hip_world_rms"),
            lower(&mut ms, "jpm"),
            lower(&mut ms, "foot_world_rms"),
            lower(&mut ms, "foot_rms"),
        ];
        for (b, h) in better.iter_mut().zip(held) {
            *b += usize::from(h);
        }
        conds.push((
            held[0],
            format!("lower world hip error with force feedback on {soil}"),
        ));
        conds.push((
            held[1],
            format!("lower energy per distance with force feedback on {soil}"),
        ));
    }
    let as_ref: Vec<(bool, &str)> = conds.iter().map(|(h, s)| (*h, s.as_str())).collect();
    let (mut verdict, mut reason) = grade(&as_ref, 1, &values);
    reason = format!(
        "{reason}; by measure, force feedback is better on {} of {soils_judged} soils in world hip error, {} in J/m, {} in world foot error (not judged) and {} in the project's hip-relative foot error (not judged)",
        better[0], better[1], better[2], better[3]
    );
    if saturated <= 0.0 {
        verdict = Verdict::Not;
        reason = format!("the weaker actuator never saturated; {reason}");
    }
    if conds.is_empty() {
        verdict = Verdict::Invalid;
        reason = "no soil has two valid runs".into();
    }
    if !excluded.is_empty() {
        reason = format!(
            "{reason}; soils left out because a run did not complete cleanly: {}",
            excluded.join(", ")
        );
    }
    Claim {
        id: "force_feedback",
        control: "per soil, the same walk with force feedback off (`ff-SOIL-off`) for the one with it on: the `_off_` values",
        figures: vec![],
        title: "Force feedback, weak actuator, several soils",
        paper: "Force feedback (the cascade G_c1, G_c2) is superior with non-ideal actuators that saturate and with variable ground (ref. 23).",
        ours: false,
        runs: FF_SOILS
            .iter()
            .flat_map(|s| [ff_name(s, true), ff_name(s, false)])
            .collect(),
        measures: ms.list,
        differences: ms.differences,
        rule: format!(
            "by the authors' figures of merit, per soil: hip_world_rms_on_SOIL < hip_world_rms_off_SOIL and jpm_on_SOIL < jpm_off_SOIL; reproduced if both hold on every soil and some run saturates (tau_max = {FF_TORQUE_MAX_NM} N m), partly if one holds on at least one soil and some run saturates, not otherwise (the world foot error and the hip-relative foot error are printed, not judged)"
        ),
        verdict,
        reason,
        model_note: "The cascade's form tau_C = G_c1(e) - K_c2 J^T F is this project's choice (docs/MODEL.md section 7.3); the paper gives neither it nor K_c2. K_c2 is chosen on other walks than the judged ones: EPFC at beta 0.35 on compact clay (the kc2-select runs), by the authors' two figures of merit, each relative to the best candidate's, summed (the lowest score); every judged run uses it, the figures' walks too (the cascade is on in them, as in Fig. 3). The verdict uses the authors' own figures of merit (the world-frame hip error against eq. 3 and the energy per distance, docs/MODEL.md section 8); a difference counts only beyond its change with the plant rate doubled. The legs are told the foot force averaged over the control period (section 7.4). Default walk otherwise: WG 0.5, backlash joints, non-linear ground with the soil's damping converted by eq. (13). Concrete and wood run with the contact implicit at a 100 kHz plant rate and 4 N per Sensor force count (their landings pass the 1 N field), both runs of each soil alike.",
        verdict_doubled: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_print_with_four_digits_and_read_back() {
        assert_eq!(print_value(123.456), "123.5");
        assert_eq!(print_value(0.012346), "0.01235");
        assert_eq!(print_value(12345.6), "12346");
        assert_eq!(print_value(0.0), "0");
        assert_eq!(print_value(266.0), "266");
        assert_eq!(print_value(-2.0e-5), "-2.000e-5");
        assert_eq!(print_value(f64::NAN), "NaN");
    }

    #[test]
    fn grading_counts_conditions() {
        let c = [(true, "a"), (false, "b"), (true, "c")];
        assert_eq!(grade(&c, 2, &[1.0]).0, Verdict::Partly);
        assert_eq!(grade(&c, 3, &[1.0]).0, Verdict::Not);
        assert_eq!(grade(&c[..1], 1, &[1.0]).0, Verdict::Reproduced);
        assert_eq!(grade(&c[..1], 1, &[f64::NAN]).0, Verdict::Not);
    }
}
