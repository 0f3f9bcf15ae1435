//! REPRODUCTION.md (for people) and reproduction.json (for programs).

use super::claims::{self, Claim, Verdict};
use super::events::EventTime;
use super::experiments::{Done, FF_SOILS, FF_TORQUE_MAX_NM};
use super::sensitivity::{self, Row};
use super::FigureFile;
use serde_json::{json, Value};
use std::fmt::Write as _;

/// What the report says about the whole command.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// Wall time of the experiments [s].
    pub runs_wall_s: f64,
    /// Wall time of the whole command up to the report [s].
    pub total_wall_s: f64,
    /// Threads used.
    pub threads: usize,
    /// The plant rates of the runs and of their convergence twins [Hz].
    pub rates_hz: [f64; 2],
}

/// The change from `a` to `b`: relative in % where `a` is not 0, else absolute.
fn change(a: f64, b: f64) -> String {
    if !a.is_finite() || !b.is_finite() {
        "-".into()
    } else if a == b {
        "0".into()
    } else if a != 0.0 {
        format!("{:+.2} %", 100.0 * (b - a) / a.abs())
    } else {
        format!("{:+}", b - a)
    }
}

fn verdict_of<'a>(claims: &'a [Claim], f: &FigureFile) -> Option<&'a Claim> {
    claims.iter().find(|c| match (f.claim, f.number) {
        (Some(id), _) => c.id == id,
        (None, Some(n)) => c.figures.contains(&n),
        (None, None) => false,
    })
}

/// Text safe inside a markdown table cell.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The markdown text.
pub fn markdown(
    claims: &[Claim],
    events: &[EventTime],
    figs: &[FigureFile],
    runs: &[&Done],
    sens: &[Row],
    info: &RunInfo,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Reproduction of Section V of Silva, Machado and Lopes (2005)\n"
    );
    let _ = writeln!(
        s,
        "Written by `hil reproduce`. {} experiments ran through the lockstep HIL path (`hil::run::run`, in-process transport, the controllers' firmware code on the far side of the bus) in {:.1} s on {} threads; the whole command took {:.1} s. Every number below is computed from this run's own logs (`runs/*/ticks.csv`, `runs/*/summary.json`) or, for Figs 4-6, from the controller's planner; every verdict follows from the printed numbers by the rule printed beside them. Numbers are printed with 4 significant digits, and the rules see the printed values.\n",
        runs.len(),
        info.runs_wall_s,
        info.threads,
        info.total_wall_s
    );
    let counts = [
        Verdict::Reproduced,
        Verdict::Partly,
        Verdict::Not,
        Verdict::Invalid,
    ]
    .map(|v| claims.iter().filter(|c| !c.ours && c.verdict == v).count());
    let ours = claims.iter().filter(|c| c.ours).count();
    let _ = writeln!(
        s,
        "The paper's claims: {} reproduced, {} partly, {} not reproduced, {} without a verdict (a run they rest on did not complete cleanly). Besides them, {ours} check(s) of this project's own expectations, which the paper does not state, are reported and not counted.\n",
        counts[0], counts[1], counts[2], counts[3]
    );
    let (f1, f2) = (info.rates_hz[0] / 1000.0, info.rates_hz[1] / 1000.0);
    let same = claims
        .iter()
        .filter(|c| c.verdict_doubled == Some(c.verdict))
        .count();
    let _ = writeln!(
        s,
        "Convergence: every experiment ran twice, with the plant at f_sr = {f1:.0} kHz and at {f2:.0} kHz (the `-2x` runs). Each table prints every number at both rates and the change; the verdict at {f2:.0} kHz, by the same rule, is beside each verdict. {same} of {} claims have the same verdict at both rates. A rule's comparison of two runs counts a difference only where it is larger than the change of that difference with the plant rate doubled (the verdicts at {f2:.0} kHz compare plainly).\n",
        claims.len()
    );
    let _ = write!(
        s,
        "## Summary\n\n| figure | picture | the paper's claim | verdict | at {f2:.0} kHz |\n|---|---|---|---|---|\n"
    );
    for f in figs {
        let Some(c) = verdict_of(claims, f) else {
            continue;
        };
        let label = f
            .number
            .map_or_else(|| f.stem.to_string(), |n| n.to_string());
        let _ = writeln!(
            s,
            "| {label} | [{0}.png]({0}.png) ([svg]({0}.svg)) | {1} | {2} | {3} |",
            f.stem,
            cell(c.paper),
            c.verdict,
            c.verdict_doubled.map_or("-".to_string(), |v| v.to_string())
        );
    }
    for c in claims.iter().filter(|c| {
        !figs
            .iter()
            .any(|f| verdict_of(std::slice::from_ref(c), f).is_some())
    }) {
        let claim = if c.ours {
            format!(
                "(not the paper's: the project's own expectation) {}",
                c.paper
            )
        } else {
            c.paper.to_string()
        };
        let _ = writeln!(
            s,
            "| - | (no picture: {}) | {} | {} | {} |",
            cell(c.title),
            cell(&claim),
            c.verdict,
            c.verdict_doubled.map_or("-".to_string(), |v| v.to_string())
        );
    }
    s.push_str("\n## Runs\n\n| run | what | status | faults | simulated [s] | distance [m] | foot RMS [m] | peak hip torque [N m] | saturated ticks | backlash impacts |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for d in runs {
        let sm = &d.summary;
        let num = |v: f64| format!("{v:.3}");
        let status = match d.invalid() {
            Some(why) => format!("invalid: {why}"),
            None => sm.status.name().to_string(),
        };
        let mut kinds: Vec<&str> = sm.problems.iter().map(|p| p.kind.as_str()).collect();
        kinds.dedup();
        let faults = if kinds.is_empty() {
            "0".to_string()
        } else {
            format!("{} ({})", sm.fault_count, kinds.join(", "))
        };
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            d.exp.name,
            cell(&d.exp.what),
            cell(&status),
            cell(&faults),
            num(sm.simulated_time_s),
            num(sm.distance_m),
            num(sm.tracking.foot_rms_m),
            Peak(sm.peak_torque_nm[0]),
            sm.saturated_ticks,
            sm.backlash_impacts
        );
    }
    s.push_str(&events_table(events));
    for c in claims {
        let figs_text = match c.figures.as_slice() {
            [] => "Beyond the figures".to_string(),
            [one] => format!("Fig. {one}"),
            many => format!(
                "Figs. {}",
                many.iter()
                    .map(u8::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        };
        let _ = writeln!(s, "\n## {figs_text}: {}\n", c.title);
        if c.ours {
            let _ = writeln!(
                s,
                "Not a claim of the paper: the project's own expectation, not counted above. {}\n",
                c.paper
            );
        } else {
            let _ = writeln!(s, "Paper: {}\n", c.paper);
        }
        let pics: Vec<String> = figs
            .iter()
            .filter(|f| verdict_of(std::slice::from_ref(c), f).is_some())
            .map(|f| format!("[{0}.png]({0}.png)", f.stem))
            .collect();
        let _ = writeln!(
            s,
            "Pictures: {}. Runs: {}.\n",
            if pics.is_empty() {
                "none".to_string()
            } else {
                pics.join(", ")
            },
            c.runs
                .iter()
                .map(|r| format!("`runs/{r}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(
            s,
            "| key | value | at {f2:.0} kHz | change | what |\n|---|---|---|---|---|"
        );
        for m in &c.measures {
            let unit = if m.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", m.unit)
            };
            let (twin, delta) = match m.doubled {
                Some(v) => (
                    format!("{}{unit}", claims::print_value(v)),
                    change(m.value, v),
                ),
                None => ("-".into(), "-".into()),
            };
            let _ = writeln!(
                s,
                "| `{}` | {}{unit} | {twin} | {delta} | {} |",
                m.key,
                m.text,
                cell(&m.what)
            );
        }
        let _ = writeln!(s, "\nControl: {}.\n", c.control);
        let _ = writeln!(s, "Rule: {}\n", c.rule);
        if !c.differences.is_empty() {
            let _ = writeln!(
                s,
                "A difference between two runs counts only if it exceeds its own change with the plant rate doubled ({f1:.0} to {f2:.0} kHz):\n"
            );
            for d in &c.differences {
                let _ = writeln!(s, "- {d}");
            }
            s.push('\n');
        }
        let _ = writeln!(s, "Verdict: **{}** ({})\n", c.verdict, c.reason);
        if let Some(v) = c.verdict_doubled {
            let _ = writeln!(s, "At {f2:.0} kHz, by the same rule: {v}\n");
        }
        let _ = writeln!(s, "This project's reading: {}", c.model_note);
        if c.id == "force_feedback" {
            s.push('\n');
            s.push_str(&ff_table(c));
        }
    }
    s.push_str(&sensitivity_table(sens));
    s
}

/// The sensitivity study of Figs 15-17, one row per point and plant rate.
fn sensitivity_table(rows: &[Row]) -> String {
    let (chat, reb) = sensitivity::findings(rows);
    let r2 = sensitivity::CHATTER_RATIO * sensitivity::CHATTER_RATIO;
    let (lo, hi) = (
        sensitivity::BAND_HZ.0 / 1000.0,
        sensitivity::BAND_HZ.1 / 1000.0,
    );
    let fine = sensitivity::FINE_RATE_HZ / 1000.0;
    let mut s = format!(
        "\n## Sensitivity of Figs 15-17 to the backlash model\n\nThe backlash walk (WG, beta 0.5) with one parameter changed at a time from Table I (**bold**: Table I), each against the same joints without backlash at the same motor friction and plant rate, each at the paper's 20 kHz plant rate and again at {fine:.0} kHz. Link acceleration and its energy in {lo:.0}-{hi:.0} kHz come from each run's `plant.csv` (leg 1's hip at every plant step; the band lies above the 2 kHz rows' Nyquist frequency and below the 20 kHz plant's, so every rate resolves it); the inertial-torque steps, foot RMS and rebounds from `ticks.csv`. \"chatter\" = acceleration RMS and torque steps each >= {} x the control's and the band energy >= {r2:.2} x; \"rebounds\" = foot RMS worse, more rebounds than the control, and at least 2.\n\nThe Figs 15-16 picture (chattering) appears {chat}. The Fig. 17 picture (several rebounds) appears {reb}.\n\n| parameter | value | f_sr | runs (with vs without backlash) | gear impacts | accel. RMS [rad/s^2] | {lo:.0}-{hi:.0} kHz energy [rad^2/s^3] | tau_11I step RMS [N m] | foot RMS [m] | rebounds | chatter | rebounds |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        sensitivity::CHATTER_RATIO,
    );
    let p = claims::print_value;
    let yes = |b: bool| if b { "yes" } else { "no" };
    let mark = |ok: bool| if ok { " ✓" } else { "" };
    for r in rows {
        let value = if r.point.table_i {
            format!("**{}**", r.point.value)
        } else {
            r.point.value.clone()
        };
        for fine_rate in [false, true] {
            let (Some((b, c)), Some((rb, rc))) = (r.at(fine_rate), r.point.runs(fine_rate)) else {
                continue;
            };
            let rate = match (fine_rate, r.point.axis) {
                (true, _) => format!("{fine:.0} kHz"),
                (false, "f_sr") => "-".to_string(),
                (false, _) => "20 kHz".to_string(),
            };
            let [a, h, t] = sensitivity::chatter(b, c);
            let (ch, re) = match &r.invalid {
                Some(why) => (format!("invalid: {}", cell(why)), String::new()),
                None => (
                    yes(r.chatters(fine_rate) == Some(true)).to_string(),
                    yes(r.rebounds_more(fine_rate) == Some(true)).to_string(),
                ),
            };
            let _ = writeln!(
                s,
                "| {} | {value} | {rate} | `{rb}` vs `{rc}` | {} | {}{} vs {} | {}{} vs {} | {}{} vs {} | {} vs {} | {} vs {} | {ch} | {re} |",
                r.point.axis,
                p(b.impacts),
                p(b.accel_rms),
                mark(a),
                p(c.accel_rms),
                p(b.high_band),
                mark(h),
                p(c.high_band),
                p(b.torque_step_rms),
                mark(t),
                p(c.torque_step_rms),
                p(b.foot_rms),
                p(c.foot_rms),
                b.rebounds,
                c.rebounds,
            );
        }
    }
    s.push_str("\n✓ marks a chatter condition that holds. Picture: [sensitivity-gap.png](sensitivity-gap.png).\n");
    s
}

/// The event times of the paper's text beside this run's.
fn events_table(events: &[EventTime]) -> String {
    let mut s = String::from(
        "\n## Event times: the paper's clock\n\nThe paper's text names the times of some events. The Section V runs put leg 1's touchdown at t = 0 (`locomotion.time_origin = \"touchdown\"`, docs/MODEL.md section 3.5), so leg 1 lifts off at t = beta T and is planned to land again at T = 1 s. With leg 1 lifting off at t = 0 instead (the default, eq. 1's example) every event below comes beta T earlier (0.5 s for WG 0.5, 0.35 s for EPFC 0.35). An event agrees when it lies in the window the paper's words allow (a rebound: when its interval overlaps the window).\n\n| figure | event | run | the paper | window [s] | this run [s] | agrees | how it is found |\n|---|---|---|---|---|---|---|---|\n",
    );
    for e in events {
        let _ = writeln!(
            s,
            "| {} | {} | `{}` | {} | {:.2} - {:.2} | {} | {} | {} |",
            e.figure,
            cell(e.event),
            e.run,
            cell(e.paper),
            e.window.0,
            e.window.1,
            e.found_text(),
            if e.agrees() { "yes" } else { "no" },
            cell(e.how)
        );
    }
    s
}

/// The force-feedback table, from the claim's printed measures: each cell
/// the value at the base rate, then with the plant at twice it.
fn ff_table(c: &Claim) -> String {
    let get = |k: String| {
        c.measures.iter().find(|m| m.key == k).map_or_else(
            // A measure the claim lacks is said, not hidden as a dash.
            || format!("(no `{k}`)"),
            |m| match m.doubled {
                Some(d) => format!("{} / {}", m.text, super::claims::print_value(d)),
                None => m.text.clone(),
            },
        )
    };
    let mut s = format!(
        "Weaker actuator: tau_max = {FF_TORQUE_MAX_NM} N m (Table I: 400 N m). Concrete and wood: implicit contact at 100 kHz, 4 N per force count; the other soils at 20 kHz, 1 N. Each cell: the value at that rate / with the plant at twice it. Judged: the world hip error and J/m.\n\n| soil | force feedback | world hip error [m] | world foot error [m] | energy per distance [J/m] | foot error relative to the hip [m] | distance [m] | saturated ticks |\n|---|---|---|---|---|---|---|---|\n"
    );
    for soil in FF_SOILS {
        for (on, tag) in [(true, "on"), (false, "off")] {
            let _ = writeln!(
                s,
                "| {soil} | {} | {} | {} | {} | {} | {} | {} |",
                if on { "with" } else { "without" },
                get(format!("hip_world_rms_{tag}_{soil}")),
                get(format!("foot_world_rms_{tag}_{soil}")),
                get(format!("jpm_{tag}_{soil}")),
                get(format!("foot_rms_{tag}_{soil}")),
                get(format!("distance_{tag}_{soil}")),
                get(format!("saturated_{tag}_{soil}")),
            );
        }
    }
    s
}

/// The same content as JSON.
pub fn json(
    claims: &[Claim],
    events: &[EventTime],
    figs: &[FigureFile],
    runs: &[&Done],
    sens: &[Row],
    info: &RunInfo,
) -> Value {
    let chatter = |c: &sensitivity::Chatter| json!({"accel_rms": c.accel_rms, "high_band_energy": c.high_band, "torque_step_rms": c.torque_step_rms, "foot_rms": c.foot_rms, "rebounds": c.rebounds, "impacts": c.impacts});
    json!({
        "runs_wall_s": info.runs_wall_s,
        "total_wall_s": info.total_wall_s,
        "threads": info.threads,
        "plant_rates_hz": info.rates_hz,
        "figures": figs.iter().map(|f| json!({"number": f.number, "claim": f.claim, "png": format!("{}.png", f.stem), "svg": format!("{}.svg", f.stem)})).collect::<Vec<_>>(),
        "events": events.iter().map(|e| json!({"figure": e.figure, "event": e.event, "run": e.run, "paper": e.paper, "window_s": [e.window.0, e.window.1], "found_s": [e.found.0, e.found.1], "agrees": e.agrees(), "how": e.how})).collect::<Vec<_>>(),
        "runs": runs.iter().map(|d| json!({"name": d.exp.name, "what": d.exp.what, "failure": d.failure, "summary": d.summary})).collect::<Vec<_>>(),
        "sensitivity": sens.iter().map(|r| json!({"parameter": r.point.axis, "value": r.point.value, "table_i": r.point.table_i, "run": r.point.run, "control_run": r.point.control, "backlash": chatter(&r.backlash), "control": chatter(&r.control), "fine_rate_hz": r.fine.map(|_| sensitivity::FINE_RATE_HZ), "fine": r.fine.as_ref().map(|(b, c)| json!({"backlash": chatter(b), "control": chatter(c)})), "chatter": r.chatters(false), "chatter_fine": r.chatters(true), "rebounds": r.rebounds_more(false), "rebounds_fine": r.rebounds_more(true), "invalid": r.invalid})).collect::<Vec<_>>(),
        "claims": claims.iter().map(|c| json!({
            "id": c.id,
            "figures": c.figures,
            "paper": c.paper,
            "source": if c.ours { "project" } else { "paper" },
            "runs": c.runs,
            "measures": c.measures.iter().map(|m| json!({"key": m.key, "value": m.value, "text": m.text, "unit": m.unit, "what": m.what, "value_doubled_rate": m.doubled})).collect::<Vec<_>>(),
            "control": c.control,
            "rule": c.rule,
            "verdict": c.verdict.to_string(),
            "verdict_doubled_rate": c.verdict_doubled.map(|v| v.to_string()),
            "differences": c.differences,
            "reason": c.reason,
            "reading": c.model_note,
        })).collect::<Vec<_>>(),
    })
}

/// A torque printed with one decimal.
struct Peak(f64);

impl std::fmt::Display for Peak {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.1}", self.0)
    }
}
