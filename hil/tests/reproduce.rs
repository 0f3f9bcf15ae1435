//! `hil reproduce` writes every figure and a REPRODUCTION.md whose verdicts
//! follow from the numbers printed beside them, and whose numbers are the
//! run's own (recomputed here from runs/*/ticks.csv and summary.json).

mod common;

use std::collections::HashMap;
use std::path::Path;

/// One `## ...` section of the report: its measures and verdict.
#[derive(Debug, Clone)]
struct Section {
    title: String,
    values: HashMap<String, f64>,
    verdict: String,
    /// The same numbers with the plant at twice its rate, and that verdict.
    values_doubled: HashMap<String, f64>,
    verdict_doubled: String,
}

fn parse(md: &str) -> Vec<Section> {
    let mut out: Vec<Section> = Vec::new();
    for line in md.lines() {
        if let Some(title) = line.strip_prefix("## ") {
            out.push(Section {
                title: title.to_string(),
                values: HashMap::new(),
                verdict: String::new(),
                values_doubled: HashMap::new(),
                verdict_doubled: String::new(),
            });
            continue;
        }
        let Some(sec) = out.last_mut() else { continue };
        if line.starts_with("| key | value | at ") && line.ends_with(" kHz | change | what |") {
            sec.verdict = "?".into(); // a claim section: its measure rows follow
            continue;
        }
        if sec.verdict.is_empty() {
            continue;
        }
        if let Some(rest) = line.strip_prefix("| `") {
            let (key, rest) = rest.split_once("` | ").expect("key cell");
            let cells: Vec<&str> = rest.split(" | ").collect();
            let number = |value: &str| -> f64 {
                value
                    .split(' ')
                    .next()
                    .unwrap()
                    .parse()
                    .unwrap_or_else(|_| panic!("{key}: {value:?} is not a number"))
            };
            sec.values.insert(key.to_string(), number(cells[0]));
            sec.values_doubled.insert(key.to_string(), number(cells[1]));
        }
        if let Some(rest) = line.strip_prefix("Verdict: **") {
            sec.verdict = rest.split("**").next().unwrap().to_string();
        }
        if let Some(rest) = line.strip_prefix("At ") {
            if let Some((_, v)) = rest.split_once(" kHz, by the same rule: ") {
                sec.verdict_doubled = v.to_string();
            }
        }
    }
    out
}

fn verdict(all: bool, partly: bool) -> &'static str {
    if all {
        "reproduced"
    } else if partly {
        "partly"
    } else {
        "not reproduced"
    }
}

/// The verdict the printed numbers give, by the rule printed in the report.
fn expected(sec: &Section, foot_clearance: f64) -> &'static str {
    let v = |k: &str| -> f64 {
        *sec.values
            .get(k)
            .unwrap_or_else(|| panic!("{}: no {k}", sec.title))
    };
    if sec.values.values().any(|x| !x.is_finite()) {
        return "not reproduced";
    }
    let count = |c: &[bool]| c.iter().filter(|b| **b).count();
    let has = |k: &str| sec.values.contains_key(k);
    // a > f b (strict) or a >= f b, the difference counting only where it
    // exceeds its change with the plant rate doubled (the report's rule);
    // a section without twin numbers compares plainly.
    let exceeds = |a: &str, f: f64, b: &str, strict: bool| -> bool {
        let d = v(a) - f * v(b);
        let change = match (sec.values_doubled.get(a), sec.values_doubled.get(b)) {
            (Some(a2), Some(b2)) => (a2 - f * b2 - d).abs(),
            _ => 0.0,
        };
        if !(change.is_finite() && d.is_finite()) {
            return false;
        }
        if strict {
            d > change
        } else {
            d >= change
        }
    };
    if has("y_peak_wg") {
        let same = (v("y_peak_epfc") - v("y_peak_wg")).abs() <= 0.01 * v("y_peak_wg");
        let (a, b) = (
            exceeds("vy_peak_wg", 1.0, "vy_peak_epfc", true),
            exceeds("ay_peak_wg", 1.0, "ay_peak_epfc", true),
        );
        verdict(same && a && b, same && (a || b))
    } else if has("foot_speed_event_ratio") {
        let c = [
            v("foot_speed_event_ratio") <= 0.02,
            v("dtheta11_step_ratio") <= 0.05,
        ];
        verdict(count(&c) == 2, count(&c) == 1)
    } else if has("tau_i_air_p90_wg") {
        let c = [
            exceeds("tau_i_air_p90_wg", 1.0, "tau_i_air_p90_epfc", true),
            exceeds("tau_c_air_p90_wg", 1.0, "tau_c_air_p90_epfc", true),
            (v("tau_g_mean_epfc") / v("tau_g_mean_wg") - 1.0).abs() <= 0.25,
            v("tau_i_spike_ratio_wg") >= 2.0,
            v("tau_i_spike_ratio_epfc") >= 2.0,
        ];
        verdict(count(&c) == 5, count(&c) >= 3)
    } else if has("fx_td_cycloid") {
        // The rule judges the printed sinusoid (reading B); reading A is printed beside it.
        let c = [
            exceeds("fx_td_sine_printed", 1.0, "fx_td_cycloid", true),
            exceeds("fx_lo_sine_printed", 1.0, "fx_lo_cycloid", true),
        ];
        verdict(count(&c) == 2, count(&c) == 1)
    } else if has("fy_min_linear") {
        let c = [
            v("fy_min_linear") < 0.0,
            v("fy_min_nonlinear") >= 0.0,
            exceeds("first_ratio_linear", 1.0, "first_ratio_nonlinear", true),
            v("y_rms_diff_ratio") <= 0.1,
        ];
        verdict(count(&c) == 4, count(&c) >= 2)
    } else if has("tau_i_diff_ratio") {
        let c = [
            v("tau_i_diff_ratio") <= 0.25,
            v("theta11_err_ratio") <= 0.05,
            v("tau_i_spike_ratio_flex") >= 2.0,
            v("ddtheta_spike_ratio_flex") >= 2.0,
        ];
        verdict(count(&c) == 4, count(&c) >= 2)
    } else if has("rebound_height_flex") {
        let c = [
            v("rebounds_flex") >= 1.0,
            v("rebound_height_flex") <= 0.1 * foot_clearance,
        ];
        verdict(count(&c) == 2, count(&c) == 1)
    } else if has("impacts_backlash") {
        let n = v("impacts_backlash") > 0.0;
        let a = exceeds("ddtheta_rms_backlash", 1.2, "ddtheta_rms_flex", false);
        let s = exceeds("tau_i_step_backlash", 1.2, "tau_i_step_flex", false);
        verdict(n && a && s, n && (a || s))
    } else if has("foot_rms_backlash") {
        let c = [
            exceeds("foot_rms_backlash", 1.0, "foot_rms_flex", true),
            exceeds("rebounds_backlash", 1.0, "rebounds_flex", true),
            v("rebounds_backlash") >= v("rebounds_flex") + 2.0,
        ];
        verdict(count(&c) == 3, count(&c) >= 1)
    } else if has("foot_rms_on_sand") {
        let soils: Vec<&str> = sec
            .values
            .keys()
            .filter_map(|k| k.strip_prefix("hip_world_rms_on_"))
            .collect();
        assert!(soils.len() >= 3, "at least three soils: {soils:?}");
        // The authors' measures: world hip error and energy per distance.
        let held: Vec<bool> = soils
            .iter()
            .flat_map(|s| {
                ["hip_world_rms", "jpm"]
                    .map(|m| exceeds(&format!("{m}_off_{s}"), 1.0, &format!("{m}_on_{s}"), true))
            })
            .collect();
        let saturated = soils.iter().any(|s| {
            v(&format!("saturated_on_{s}")) > 0.0 || v(&format!("saturated_off_{s}")) > 0.0
        });
        verdict(
            saturated && held.iter().all(|h| *h),
            saturated && held.iter().any(|h| *h),
        )
    } else if has("tau_i_air_slope") {
        // The slope recomputed here from the printed points.
        let tags: Vec<&str> = sec
            .values
            .keys()
            .filter_map(|k| k.strip_prefix("tau_i_air_p90_b"))
            .collect();
        assert_eq!(tags.len(), 4, "four duty factors: {tags:?}");
        let pts: Vec<(f64, f64)> = tags
            .iter()
            .map(|t| {
                (
                    v(&format!("t_transfer_b{t}")).ln(),
                    v(&format!("tau_i_air_p90_b{t}")).ln(),
                )
            })
            .collect();
        let n = pts.len() as f64;
        let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
        let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
        let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        assert!(
            (slope - v("tau_i_air_slope")).abs() < 5e-3,
            "slope {slope} vs printed {}",
            v("tau_i_air_slope")
        );
        let s = v("tau_i_air_slope");
        verdict((-2.5..=-1.5).contains(&s), s < 0.0)
    } else if has("support_min_planned_wg") {
        let gaits: Vec<&str> = sec
            .values
            .keys()
            .filter_map(|k| k.strip_prefix("support_min_planned_"))
            .collect();
        assert_eq!(gaits.len(), 6, "six gaits: {gaits:?}");
        let met = gaits
            .iter()
            .all(|g| v(&format!("support_min_{g}")) >= v(&format!("support_min_planned_{g}")));
        let short = gaits
            .iter()
            .all(|g| v(&format!("support_short_share_{g}")) <= 0.05);
        verdict(met, short)
    } else {
        panic!("unknown section {:?}", sec.title)
    }
}

/// Column `name` of a run's ticks.csv, parsed here (not by hil).
fn column(dir: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse::<f64>().unwrap())
        .collect()
}

fn close(printed: f64, actual: f64, what: &str) {
    let tol = 1e-3 * actual.abs().max(1e-9);
    assert!(
        (printed - actual).abs() <= tol,
        "{what}: printed {printed}, the run's own number {actual}"
    );
}

#[test]
fn reproduce_writes_every_figure_and_verdicts_follow_from_the_numbers() {
    // From an empty folder, the output folder relative to it: what
    // reproduce needs is in the binary, nothing is read from the current
    // folder (CI's installed-binary step relies on this test for it).
    let cwd = common::scratch("reproduce-cwd");
    std::fs::create_dir_all(&cwd).unwrap();
    let dir = cwd.join("r");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hil"))
        .current_dir(&cwd)
        .args(["reproduce", "--out", "r"])
        .output()
        .expect("the hil binary runs");
    assert!(
        out.status.success(),
        "hil reproduce failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    for n in 4..=17 {
        let prefix = format!("fig{n:02}-");
        let stems: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|f| f.starts_with(&prefix) && f.ends_with(".png"))
            .collect();
        assert_eq!(stems.len(), 1, "one picture for figure {n}: {stems:?}");
        let png = std::fs::read(dir.join(&stems[0])).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{}", stems[0]);
        let svg = dir.join(stems[0].replace(".png", ".svg"));
        let svg = std::fs::read_to_string(&svg).unwrap();
        assert!(svg.contains("t [s]"), "{}: time axis labelled", stems[0]);
    }
    assert!(dir.join("force-feedback.png").is_file());

    let md = std::fs::read_to_string(dir.join("REPRODUCTION.md")).unwrap();
    let tables: toml::Table = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../reference/paper-tables.toml"),
    )
    .unwrap()
    .parse()
    .unwrap();
    let fc = tables["locomotion"]["foot_clearance_m"].as_float().unwrap();
    let sections: Vec<Section> = parse(&md)
        .into_iter()
        .filter(|s| !s.verdict.is_empty())
        .inspect(|s| assert_ne!(s.verdict, "?", "{:?} has no verdict line", s.title))
        .collect();
    assert_eq!(
        sections.len(),
        12,
        "claims: {:?}",
        sections.iter().map(|s| &s.title).collect::<Vec<_>>()
    );
    for s in &sections {
        assert_eq!(
            s.verdict,
            expected(s, fc),
            "section {:?}: {:?}",
            s.title,
            s.values
        );
        // The convergence twin: the verdict at twice the plant rate follows
        // from the numbers at that rate by the same rule.
        let twin = Section {
            values: s.values_doubled.clone(),
            verdict: s.verdict_doubled.clone(),
            values_doubled: HashMap::new(),
            ..s.clone()
        };
        assert_eq!(
            twin.verdict,
            expected(&twin, fc),
            "section {:?} at twice the plant rate: {:?}",
            s.title,
            twin.values
        );
    }
    // Fig. 9: eq. (1b) as printed, mapped onto the transfer, plans the
    // foot at 1 m/s horizontally at both contacts (Table I's values), and
    // the verdict does not change with the plant rate doubled.
    let fig9 = sections
        .iter()
        .find(|s| s.values.contains_key("vx_td_plan_sine_printed"))
        .expect("the Fig. 9 section");
    for k in ["vx_lo_plan_sine_printed", "vx_td_plan_sine_printed"] {
        let v = fig9.values[k];
        assert!((v - 1.0).abs() <= 0.01, "{k} = {v} m/s");
    }
    assert_eq!(
        fig9.verdict, fig9.verdict_doubled,
        "Fig. 9's verdict at 20 and 40 kHz: {:?} {:?}",
        fig9.values, fig9.values_doubled
    );
    // Every figure of the summary carries its section's verdict.
    for n in 4..=17u8 {
        let row = md
            .lines()
            .find(|l| l.starts_with(&format!("| {n} | ")))
            .unwrap_or_else(|| panic!("summary row for figure {n}"));
        let sec = sections
            .iter()
            .find(|s| {
                let nums = s.title.split(':').next().unwrap();
                nums.trim_start_matches("Figs. ")
                    .trim_start_matches("Fig. ")
                    .split(", ")
                    .any(|x| x == n.to_string())
            })
            .unwrap_or_else(|| panic!("section for figure {n}"));
        assert!(
            row.trim_end()
                .ends_with(&format!("| {} | {} |", sec.verdict, sec.verdict_doubled)),
            "{row}"
        );
    }

    // The printed numbers are the run's own.
    let get = |k: &str| {
        sections
            .iter()
            .find_map(|s| s.values.get(k).copied())
            .unwrap_or_else(|| panic!("no {k}"))
    };
    let runs = dir.join("runs");
    let imp = column(&runs.join("wg-backlash"), "leg1_impacts1");
    close(
        get("impacts_backlash"),
        imp.last().unwrap() - imp[0],
        "leg-1 hip impacts",
    );
    // K_c2 is the selection walks' best by the authors' two figures of
    // merit (each over the candidates' best, summed), recomputed here from
    // the printed measures, and every judged run (a figure's walk too) ran
    // with it.
    let ff = sections
        .iter()
        .find(|s| s.values.contains_key("kc2_chosen"))
        .expect("the force-feedback section");
    let of = |prefix: &str| -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = ff
            .values
            .iter()
            .filter_map(|(k, v)| Some((k.strip_prefix(prefix)?.parse::<f64>().ok()?, *v)))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    let (hips, energies) = (of("kc2_select_hip_world_rms_"), of("kc2_select_j_per_m_"));
    assert!(hips.len() >= 3, "selection walks printed: {hips:?}");
    assert_eq!(
        hips.iter().map(|h| h.0).collect::<Vec<_>>(),
        energies.iter().map(|e| e.0).collect::<Vec<_>>()
    );
    let min = |v: &[(f64, f64)]| v.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    let (bh, be) = (min(&hips), min(&energies));
    let scores: Vec<(f64, f64)> = hips
        .iter()
        .zip(&energies)
        .map(|(h, e)| (h.0, h.1 / bh + e.1 / be))
        .collect();
    for (k, score) in &scores {
        close(
            ff.values[&format!("kc2_select_score_{k}")],
            *score,
            "a selection walk's score",
        );
    }
    let best = scores
        .iter()
        .copied()
        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)))
        .unwrap();
    assert_eq!(
        ff.values["kc2_chosen"], best.0,
        "K_c2 is the selection's best"
    );
    // The force-feedback table has every measure the verdict and the
    // reader need, per soil, with and without, at both rates.
    let md = std::fs::read_to_string(dir.join("REPRODUCTION.md")).unwrap();
    assert!(
        md.contains("| soil | force feedback | world hip error [m] | world foot error [m] | energy per distance [J/m] | foot error relative to the hip [m] | distance [m] | saturated ticks |"),
        "the force-feedback table's header"
    );
    assert!(
        !md.contains("(no `"),
        "a measure missing from the force-feedback table"
    );
    for run in ["wg-ideal", "wg-sine-printed-ideal", "wg-backlash-2x"] {
        let k: f64 = std::fs::read_to_string(runs.join(run).join("resolved.toml"))
            .unwrap()
            .parse::<toml::Table>()
            .unwrap()["controller"]["k_c2"]
            .as_float()
            .unwrap();
        assert_eq!(k, best.0, "{run} used the chosen K_c2");
    }
    let k_used: f64 = std::fs::read_to_string(runs.join("ff-sand-on/resolved.toml"))
        .unwrap()
        .parse::<toml::Table>()
        .unwrap()["controller"]["k_c2"]
        .as_float()
        .unwrap();
    assert_eq!(k_used, best.0, "the judged walk used the chosen K_c2");
    // Every soil of Table II is judged; the stiff two at 100 kHz with 4 N
    // per force count, completed with nothing saturated on the bus.
    // The soils from the reference tables, not from hil's own list.
    let soils: Vec<&str> = tables["soil"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(soils.len(), 7, "Table II's soils: {soils:?}");
    for soil in soils {
        for tag in ["on", "off"] {
            assert!(
                ff.values.contains_key(&format!("foot_rms_{tag}_{soil}")),
                "{soil} {tag} judged"
            );
        }
    }
    for soil in ["concrete", "wood"] {
        for tag in ["on", "off"] {
            let run = runs.join(format!("ff-{soil}-{tag}"));
            let r: toml::Table = std::fs::read_to_string(run.join("resolved.toml"))
                .unwrap()
                .parse()
                .unwrap();
            assert_eq!(
                r["plant"]["rate_hz"].as_float(),
                Some(100_000.0),
                "{soil} {tag}"
            );
            assert_eq!(
                r["controller"]["force_lsb_n"].as_integer(),
                Some(4),
                "{soil} {tag}"
            );
            let s = common::summary(&run);
            assert_eq!(s["status"], "completed", "{soil} {tag}");
            assert_eq!(s["bus"]["sensor_values_saturated"], 0, "{soil} {tag}");
        }
    }
    // The fewest feet on the ground in WG, and how often fewer than planned,
    // from the contact columns (after the first 0.1 s).
    let t = column(&runs.join("wg-ideal"), "t");
    let contact: Vec<Vec<f64>> = (1..=6)
        .map(|i| column(&runs.join("wg-ideal"), &format!("leg{i}_contact")))
        .collect();
    let settle = t.iter().position(|x| *x >= t[0] + 0.1).unwrap();
    let feet: Vec<f64> = (settle..t.len())
        .map(|k| contact.iter().map(|c| c[k]).sum())
        .collect();
    close(
        get("support_min_wg"),
        feet.iter().copied().fold(f64::INFINITY, f64::min),
        "fewest feet on the ground, WG",
    );
    close(
        get("support_short_share_wg"),
        feet.iter().filter(|f| **f < 3.0).count() as f64 / feet.len() as f64,
        "share of ticks with fewer than 3 feet, WG",
    );
    let imp2 = column(&runs.join("wg-backlash-2x"), "leg1_impacts1");
    let printed2 = sections
        .iter()
        .find_map(|s| s.values_doubled.get("impacts_backlash").copied())
        .unwrap();
    close(
        printed2,
        imp2.last().unwrap() - imp2[0],
        "leg-1 hip impacts at twice the plant rate",
    );
    let rate2: f64 = std::fs::read_to_string(runs.join("wg-backlash-2x/resolved.toml"))
        .unwrap()
        .parse::<toml::Table>()
        .unwrap()["plant"]["rate_hz"]
        .as_float()
        .unwrap();
    assert_eq!(rate2, 40_000.0, "the twin runs the plant at twice 20 kHz");
    let fy = column(&runs.join("wg-linear-ideal"), "leg1_fy");
    close(
        get("fy_min_linear"),
        fy.iter().copied().fold(f64::INFINITY, f64::min),
        "min f1yF linear",
    );
    for (run, key) in [
        ("wg-sine-ideal", "fx_peak_sine_a"),
        ("wg-sine-printed-ideal", "fx_peak_sine_printed"),
    ] {
        let fx = column(&runs.join(run), "leg1_fx");
        close(
            get(key),
            fx.iter().map(|x| x.abs()).fold(0.0, f64::max),
            &format!("peak f1xF {run}"),
        );
    }
    // The event times beside the paper's: leg 1's first touchdown on the
    // paper's clock (issue 20: within 0.93-0.97 s in the flexible walk),
    // recomputed here from the run's own contact column.
    let row = md
        .lines()
        .find(|l| l.starts_with("| 14 | leg 1 touches the ground | `wg-flexible` |"))
        .expect("event row: Fig. 14 first touchdown");
    let printed: f64 = row.split(" | ").nth(5).unwrap().parse().unwrap();
    let t = column(&runs.join("wg-flexible"), "t");
    let contact = column(&runs.join("wg-flexible"), "leg1_contact");
    let support = column(&runs.join("wg-flexible"), "leg1_support_d");
    // Past the middle of leg 1's first planned transfer (the feet settle at t = 0).
    let a = support
        .iter()
        .position(|s| *s < 0.5)
        .expect("a planned transfer");
    let b = (a..support.len())
        .find(|&k| support[k] > 0.5)
        .unwrap_or(t.len() - 1);
    let middle = 0.5 * (t[a] + t[b]);
    let first = (1..t.len())
        .find(|&k| t[k] > middle && contact[k] > 0.5 && contact[k - 1] < 0.5)
        .map(|k| t[k])
        .expect("leg 1 touches down");
    close(printed, first, "first touchdown of leg 1, flexible");
    assert!(
        (0.93..=0.97).contains(&first),
        "first touchdown at {first} s"
    );
    assert!(row.contains("| yes |"), "{row}");
    let ti = column(&runs.join("epfc-ideal"), "leg1_tau_i1");
    close(
        get("tau_i_peak_epfc"),
        ti.iter().map(|x| x.abs()).fold(0.0, f64::max),
        "peak tau_11I EPFC",
    );
    let tt = tables["locomotion"]["duty_factor"].as_float().unwrap();
    close(get("t_transfer_wg"), 1.0 - tt, "t_T for WG 0.5 (T = 1 s)");
    close(get("t_transfer_epfc"), 0.65, "t_T for EPFC 0.35 (T = 1 s)");
    for soil in ["sand", "peat"] {
        for tag in ["on", "off"] {
            let s = common::summary(&runs.join(format!("ff-{soil}-{tag}")));
            close(
                get(&format!("foot_rms_{tag}_{soil}")),
                s["tracking"]["foot_rms_m"].as_f64().unwrap(),
                &format!("foot RMS {soil} {tag}"),
            );
            close(
                get(&format!("saturated_{tag}_{soil}")).max(1e-9),
                s["saturated_ticks"].as_f64().unwrap().max(1e-9),
                &format!("saturated ticks {soil} {tag}"),
            );
        }
    }
    // The sensitivity study of Figs 15-17: its plant-rate logs hold every
    // plant step, its numbers are the logs' own, and every finding follows
    // from its numbers by the printed rule, at both plant rates.
    let plant_csv = |run: &str| {
        let text = std::fs::read_to_string(runs.join(run).join("plant.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let i = header.iter().position(|h| *h == "theta1_ddot").unwrap();
        lines
            .map(|l| l.split(',').nth(i).unwrap().parse::<f64>().unwrap())
            .collect::<Vec<f64>>()
    };
    for (run, rate) in [("wg-backlash", 20_000.0), ("wg-backlash-80khz", 80_000.0)] {
        let a = plant_csv(run);
        assert_eq!(
            a.len() as f64,
            2.0 * rate,
            "{run}: one plant.csv row per plant step of 2 s"
        );
    }
    let js: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("reproduction.json")).unwrap())
            .unwrap();
    let study = js["sensitivity"].as_array().expect("the sensitivity rows");
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"));
    let a = plant_csv("wg-backlash");
    let rms = (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt();
    let table_i = study
        .iter()
        .find(|r| r["parameter"] == "h" && r["table_i"] == true)
        .expect("Table I's gap point");
    close(
        f(&table_i["backlash"], "accel_rms"),
        rms,
        "link acceleration RMS from plant.csv",
    );
    let chatter = |b: &serde_json::Value, c: &serde_json::Value| {
        f(b, "accel_rms") >= 1.2 * f(c, "accel_rms")
            && f(b, "high_band_energy") >= 1.44 * f(c, "high_band_energy")
            && f(b, "torque_step_rms") >= 1.2 * f(c, "torque_step_rms")
    };
    let rebound = |b: &serde_json::Value, c: &serde_json::Value| {
        f(b, "foot_rms") > f(c, "foot_rms")
            && f(b, "rebounds") > f(c, "rebounds")
            && f(b, "rebounds") >= f(c, "rebounds") + 2.0
    };
    for axis in ["h", "B_m", "epsilon", "inertia pair", "f_sr"] {
        let marked = study
            .iter()
            .filter(|r| r["parameter"] == axis && r["table_i"] == true)
            .count();
        assert_eq!(marked, 1, "axis {axis} marks Table I once");
    }
    let mut appears = Vec::new();
    for r in study {
        assert!(
            r["invalid"].is_null(),
            "a sensitivity run did not complete: {r}"
        );
        assert_eq!(r["chatter"], chatter(&r["backlash"], &r["control"]), "{r}");
        assert_eq!(r["rebounds"], rebound(&r["backlash"], &r["control"]), "{r}");
        if r["parameter"] != "f_sr" {
            let fine = &r["fine"];
            assert_eq!(
                r["chatter_fine"],
                chatter(&fine["backlash"], &fine["control"]),
                "{r}"
            );
            assert_eq!(
                r["rebounds_fine"],
                rebound(&fine["backlash"], &fine["control"]),
                "{r}"
            );
            if r["chatter"] == true && r["table_i"] == false {
                appears.push(format!(
                    "{} = {}",
                    r["parameter"].as_str().unwrap(),
                    r["value"].as_str().unwrap()
                ));
            }
        }
    }
    // The Figs 15-16 verdict names where the picture appears.
    let bl = js["claims"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == "backlash")
        .unwrap();
    let reason = bl["reason"].as_str().unwrap();
    assert!(
        reason.contains("the sensitivity study finds the paper's picture"),
        "{reason}"
    );
    for p in &appears {
        assert!(reason.contains(p.as_str()), "{p} missing from {reason}");
    }
    assert!(dir.join("sensitivity-gap.png").is_file());
    // A check the paper does not make is the project's, reported apart and
    // not counted among the paper's claims.
    let claims = js["claims"].as_array().unwrap();
    let support = claims.iter().find(|c| c["id"] == "support").unwrap();
    assert_eq!(support["source"], "project", "{support}");
    assert!(claims
        .iter()
        .filter(|c| c["id"] != "support")
        .all(|c| c["source"] == "paper"));
    let counted = |v: &str| {
        claims
            .iter()
            .filter(|c| c["source"] == "paper" && c["verdict"] == v)
            .count()
    };
    let line = format!(
        "The paper's claims: {} reproduced, {} partly, {} not reproduced, {} without a verdict",
        counted("reproduced"),
        counted("partly"),
        counted("not reproduced"),
        counted("no verdict (invalid run)")
    );
    assert!(md.contains(&line), "{line} not in REPRODUCTION.md");
    assert!(md.contains("Not a claim of the paper: the project's own expectation"));
    // About 2 GB of logs (93 runs; plant.csv 0.5 GB of it): removed once checked.
    std::fs::remove_dir_all(&dir).ok();
}
