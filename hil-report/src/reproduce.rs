//! `hil reproduce --out DIR`: every experiment of Section V through the real
//! lockstep path, one picture per figure 4-17 (PNG and SVG), the
//! force-feedback comparison, and REPRODUCTION.md with the paper's claim,
//! this run's numbers and a verdict per figure.

pub mod claims;
pub mod events;
pub mod experiments;
pub mod figures;
pub mod metrics;
pub mod report;
pub mod sensitivity;

use crate::plot::{self, Figure};
use claims::Claim;
use experiments::{Done, Experiment};
use hil_engine::HilError;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to reproduce.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproduceOptions {
    /// Output folder (REPRODUCTION.md, the pictures, runs/).
    pub out: PathBuf,
    /// Threads running experiments in parallel (at least 1).
    pub threads: usize,
}

/// A picture written by the command.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureFile {
    /// The paper's figure number (`None`: a picture beyond the figures).
    pub number: Option<u8>,
    /// File stem under the output folder (`.png` and `.svg`).
    pub stem: &'static str,
    /// The claim a picture beyond the paper's figures illustrates (its id).
    pub claim: Option<&'static str>,
}

/// What the command produced.
#[derive(Debug)]
pub struct Reproduction {
    /// The claims with their numbers and verdicts.
    pub claims: Vec<Claim>,
    /// The event times the paper's text names, ours beside them.
    pub events: Vec<events::EventTime>,
    /// The pictures.
    pub figures: Vec<FigureFile>,
    /// Path of REPRODUCTION.md.
    pub report: PathBuf,
    /// Wall time of the experiments [s].
    pub runs_wall_s: f64,
    /// Wall time of the whole command [s].
    pub total_wall_s: f64,
}

fn find<'a>(runs: &'a [Done], name: &str) -> Result<&'a Done, HilError> {
    runs.iter()
        .find(|d| d.exp.name == name)
        .ok_or_else(|| HilError::RunFailed(format!("experiment {name} missing")))
}

/// The runs one set of claims rests on: the paper's experiments and the
/// force-feedback walks, at one plant rate (their names end in `suffix`).
struct RunSet<'a> {
    /// What the run names end in (`""` or [`experiments::DOUBLED_SUFFIX`]).
    suffix: &'static str,
    wg: &'a Done,
    epfc: &'a Done,
    sine: &'a Done,
    printed: &'a Done,
    lin: &'a Done,
    flex: &'a Done,
    bl: &'a Done,
    ff: Vec<&'a Done>,
    /// WG at each duty factor of the transfer-time study.
    tt: Vec<&'a Done>,
    /// Every gait at beta 0.5.
    gaits: Vec<(&'static str, &'a Done)>,
}

impl<'a> RunSet<'a> {
    fn of(runs: &'a [Done], suffix: &'static str) -> Result<Self, HilError> {
        let get = |name: &str| find(runs, &format!("{name}{suffix}"));
        let ff = runs
            .iter()
            .filter(|d| {
                d.exp.name.starts_with("ff-")
                    && d.exp.name.ends_with(suffix)
                    && (!suffix.is_empty() || !d.exp.name.ends_with(experiments::DOUBLED_SUFFIX))
            })
            .collect();
        Ok(Self {
            suffix,
            wg: get("wg-ideal")?,
            epfc: get("epfc-ideal")?,
            sine: get("wg-sine-ideal")?,
            printed: get("wg-sine-printed-ideal")?,
            lin: get("wg-linear-ideal")?,
            flex: get("wg-flexible")?,
            bl: get("wg-backlash")?,
            ff,
            tt: experiments::TT_BETAS
                .iter()
                .map(|b| get(&experiments::gait_name("wg", *b)))
                .collect::<Result<_, _>>()?,
            gaits: controller::config::Gait::NAMES
                .iter()
                .map(|g| Ok((*g, get(&experiments::gait_name(g, 0.5))?)))
                .collect::<Result<_, HilError>>()?,
        })
    }

    /// Every claim on these runs; a verdict rests only on runs that
    /// completed cleanly (force feedback leaves out the soils with an
    /// invalid run itself).
    fn claims(
        &self,
        runs: &[Done],
        selection: &[Done],
        twins: Option<&[Claim]>,
    ) -> Vec<claims::Claim> {
        let leg = |d: &Done| d.cfg.legs[0];
        let t_transfer = |d: &Done| {
            let c = leg(d);
            f64::from((1.0 - c.duty_factor) * c.step_length / c.body_velocity)
        };
        let fc = f64::from(leg(self.wg).foot_clearance);
        let (p_wg, p_epfc) = (
            figures::planned(&leg(self.wg)),
            figures::planned(&leg(self.epfc)),
        );
        // The twin of claim k (the same list, in the same order).
        let tw = |k: usize| twins.and_then(|t| t.get(k));
        let mut claims = vec![
            claims::foot_planning(
                &p_wg,
                &p_epfc,
                [t_transfer(self.wg), t_transfer(self.epfc)],
                tw(0),
            ),
            claims::joint_planning(&p_wg, tw(1)),
            claims::torque_gait(self.wg, self.epfc, tw(2)),
            claims::fx_trajectory(self.wg, self.printed, self.sine, tw(3)),
            claims::ground_model(self.lin, self.wg, fc, tw(4)),
            claims::flexible(self.flex, self.wg, tw(5)),
            claims::flexible_foot(self.flex, fc, tw(6)),
            claims::backlash(self.bl, self.flex, tw(7)),
            claims::backlash_foot(self.bl, self.flex, tw(8)),
            claims::force_feedback(&self.ff, selection, tw(9)),
            claims::transfer_time(&self.tt, tw(10)),
            claims::support(&self.gaits, tw(11)),
        ];
        for c in &mut claims {
            for r in &mut c.runs {
                r.push_str(self.suffix);
            }
        }
        for c in claims.iter_mut().filter(|c| c.id != "force_feedback") {
            let bad: Vec<String> = c
                .runs
                .iter()
                .filter_map(|r| {
                    let d = runs.iter().find(|d| d.exp.name == *r)?;
                    d.invalid().map(|why| format!("`{r}` {why}"))
                })
                .collect();
            if !bad.is_empty() {
                c.verdict = claims::Verdict::Invalid;
                c.reason = format!("no verdict: {}", bad.join("; "));
            }
        }
        claims
    }
}

/// The judged experiments, all with feedback gain `k_c2`: Section V's, the
/// force-feedback walks, the gaits, each again at twice the plant rate
/// (the convergence check: each claim is computed on both sets), and the
/// sensitivity study of Figs 15-17 (its own rate axis: no twins), with
/// that study's points.
fn judged(k_c2: f64) -> (Vec<Experiment>, Vec<sensitivity::Point>) {
    let mut exps = experiments::paper_experiments();
    exps.extend(experiments::ff_experiments(k_c2));
    exps.extend(experiments::gait_experiments());
    let doubled: Vec<Experiment> = exps.iter().map(experiments::doubled).collect();
    exps.extend(doubled);
    let (sens_exps, sens_points) = sensitivity::experiments();
    exps.extend(sens_exps);
    // One K_c2 for every judged run: the figures' walks have the cascade
    // on (the paper's Fig. 3) and so take the chosen gain as well.
    for e in &mut exps {
        e.set
            .retain(|(sec, key, _)| !(*sec == "controller" && *key == "k_c2"));
        e.set.push(("controller", "k_c2", toml::Value::Float(k_c2)));
    }
    (exps, sens_points)
}

/// Every run `hil reproduce` makes (the K_c2 selection and the judged
/// runs) and about how many bytes their logs take in `runs/` (ticks.csv,
/// bus.log, plant.csv), told before they run.
pub fn expected_logs() -> Result<(usize, u64), HilError> {
    let mut exps = experiments::kc2_selection();
    // The chosen gain does not change a run's length.
    exps.extend(judged(experiments::KC2_CANDIDATES[0]).0);
    let mut bytes = 0;
    for e in &exps {
        bytes += e
            .config()?
            .expected_log_sizes()
            .iter()
            .map(|(_, b)| b)
            .sum::<u64>();
    }
    Ok((exps.len(), bytes))
}

/// Runs everything and writes the report; fails only if a run cannot start or a file cannot be written.
pub fn reproduce(opts: &ReproduceOptions) -> Result<Reproduction, HilError> {
    let started = Instant::now();
    std::fs::create_dir_all(&opts.out)
        .map_err(|e| HilError::io(format!("creating {}", opts.out.display()), e))?;
    // K_c2 first, on walks that are not judged (an invalid selection stops
    // the command: the judged walks would have no gain).
    let selection = experiments::run_all(&experiments::kc2_selection(), &opts.out, opts.threads)?;
    let (k_c2, _) = claims::choose_kc2(&selection).ok_or_else(|| {
        HilError::RunFailed(format!(
            "no K_c2 selection walk completed cleanly: {}",
            selection
                .iter()
                .filter_map(|d| d.invalid().map(|w| format!("{}: {w}", d.exp.name)))
                .collect::<Vec<_>>()
                .join("; ")
        ))
    })?;
    let (exps, sens_points) = judged(k_c2);
    let runs = experiments::run_all(&exps, &opts.out, opts.threads)?;
    let runs_wall_s = started.elapsed().as_secs_f64();
    let sens = sensitivity::rows(&sens_points, &runs)?;

    let base = RunSet::of(&runs, "")?;
    let twin = RunSet::of(&runs, experiments::DOUBLED_SUFFIX)?;
    let (wg, epfc, sine, printed, lin, flex, bl) = (
        base.wg,
        base.epfc,
        base.sine,
        base.printed,
        base.lin,
        base.flex,
        base.bl,
    );
    let ff = base.ff.clone();
    let p_wg = figures::planned(&base.wg.cfg.legs[0]);
    let p_epfc = figures::planned(&base.epfc.cfg.legs[0]);

    let ideal = "WG, β = 0.5, ideal joints";
    let pictures: Vec<(Option<u8>, Option<&'static str>, &'static str, Figure)> = vec![
        (
            Some(4),
            None,
            "fig04-foot-planned-wg",
            figures::foot_planned(&p_wg, "WG, β = 0.5"),
        ),
        (
            Some(5),
            None,
            "fig05-foot-planned-epfc",
            figures::foot_planned(&p_epfc, "EPFC, β = 0.35"),
        ),
        (
            Some(6),
            None,
            "fig06-joint-planned-wg",
            figures::joint_planned(&p_wg, "WG, β = 0.5"),
        ),
        (
            Some(7),
            None,
            "fig07-torque-terms-wg",
            figures::torque_terms(wg, ideal),
        ),
        (
            Some(8),
            None,
            "fig08-torque-terms-epfc",
            figures::torque_terms(epfc, "EPFC, β = 0.35, ideal joints"),
        ),
        (
            Some(9),
            None,
            "fig09-fx-cycloid-sine",
            figures::fx_cycloid_sine(wg, printed, sine),
        ),
        (
            Some(10),
            None,
            "fig10-ground-linear",
            figures::ground(lin, "linear ground (11), compact clay, ideal joints"),
        ),
        (
            Some(11),
            None,
            "fig11-ground-nonlinear",
            figures::ground(wg, "non-linear ground (12), ideal joints"),
        ),
        (
            Some(12),
            None,
            "fig12-torque-terms-flexible",
            figures::torque_terms(flex, "WG, β = 0.5, friction and flexibility"),
        ),
        (
            Some(13),
            None,
            "fig13-joint-flexible",
            figures::joint_resulting(flex, "WG, β = 0.5, friction and flexibility"),
        ),
        (
            Some(14),
            None,
            "fig14-foot-flexible",
            figures::foot_resulting(flex, "WG, β = 0.5, friction and flexibility"),
        ),
        (
            Some(15),
            None,
            "fig15-torque-terms-backlash",
            figures::torque_terms(bl, "WG, β = 0.5, friction, flexibility and backlash"),
        ),
        (
            Some(16),
            None,
            "fig16-joint-backlash",
            figures::joint_resulting(bl, "WG, β = 0.5, friction, flexibility and backlash"),
        ),
        (
            Some(17),
            None,
            "fig17-foot-backlash",
            figures::foot_resulting(bl, "WG, β = 0.5, friction, flexibility and backlash"),
        ),
        (
            None,
            Some("force_feedback"),
            "force-feedback",
            figures::force_feedback(&ff),
        ),
        (
            None,
            Some("transfer_time"),
            "transfer-time",
            figures::transfer_time(&base.tt),
        ),
        (
            None,
            Some("backlash"),
            "sensitivity-gap",
            sensitivity::figure(&sens),
        ),
    ];
    let files = write_pictures(&pictures, &opts.out, opts.threads)?;

    // The twins first (their rules without the tolerance: they have no
    // twin), then each claim judging its differences against its twin's.
    let twins = twin.claims(&runs, &selection, None);
    let mut claims = base.claims(&runs, &selection, Some(&twins));
    for (c, t) in claims.iter_mut().zip(&twins) {
        c.set_doubled(t);
    }
    // The verdicts of Figs 15-17 say where their picture does appear.
    let (chat, reb) = sensitivity::findings(&sens);
    for c in &mut claims {
        let found = match c.id {
            "backlash" => &chat,
            "backlash_foot" => &reb,
            _ => continue,
        };
        c.reason = format!(
            "{}; the sensitivity study finds the paper's picture {found}",
            c.reason
        );
    }
    let info = report::RunInfo {
        runs_wall_s,
        total_wall_s: started.elapsed().as_secs_f64(),
        threads: opts.threads,
        rates_hz: [
            base.wg.cfg.model.plant.rate_hz,
            twin.wg.cfg.model.plant.rate_hz,
        ],
    };
    let event_times = events::paper_events(wg, epfc, flex);
    // The selection walks first in the runs table, then the judged ones.
    let listed: Vec<&Done> = selection.iter().chain(&runs).collect();
    let md = report::markdown(&claims, &event_times, &files, &listed, &sens, &info);
    let path = opts.out.join("REPRODUCTION.md");
    std::fs::write(&path, md).map_err(|e| HilError::io(path.display().to_string(), e))?;
    let js = serde_json::to_string_pretty(&report::json(
        &claims,
        &event_times,
        &files,
        &listed,
        &sens,
        &info,
    ))
    .map_err(|e| HilError::RunFailed(format!("reproduction.json: {e}")))?;
    let jp = opts.out.join("reproduction.json");
    std::fs::write(&jp, js + "\n").map_err(|e| HilError::io(jp.display().to_string(), e))?;
    Ok(Reproduction {
        claims,
        events: event_times,
        figures: files,
        report: path,
        runs_wall_s,
        total_wall_s: started.elapsed().as_secs_f64(),
    })
}

/// Writes every picture as PNG and SVG, on `threads` threads.
fn write_pictures(
    pictures: &[(Option<u8>, Option<&'static str>, &'static str, Figure)],
    out: &Path,
    threads: usize,
) -> Result<Vec<FigureFile>, HilError> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let errors = std::sync::Mutex::new(Vec::<String>::new());
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, pictures.len().max(1)) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some((_, _, stem, fig)) = pictures.get(i) else {
                    break;
                };
                if let Err(e) = plot::write_png_svg(fig, &out.join(stem)) {
                    if let Ok(mut g) = errors.lock() {
                        g.push(e.to_string());
                    }
                }
            });
        }
    });
    let errors = errors.into_inner().unwrap_or_default();
    if !errors.is_empty() {
        return Err(HilError::RunFailed(errors.join("; ")));
    }
    Ok(pictures
        .iter()
        .map(|(number, claim, stem, _)| FigureFile {
            number: *number,
            stem,
            claim: *claim,
        })
        .collect())
}
