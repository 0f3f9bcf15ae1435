//! The run configuration: one TOML document whose sections and keys are
//! those of `reference/paper-tables.toml` wherever they overlap, plus the
//! plant's `[plant]` section and the host's `[run]` section.
//!
//! The plant parses and validates `[robot]`, `[joint]`, `[ground]`,
//! `[[soil]]` and `[plant]`; this module parses `[locomotion]`,
//! `[controller]`, `[pade]` and `[run]`, and builds one controller
//! configuration per leg.

use crate::error::HilError;
use crate::overrides::Override;
use crate::section::Section;
use controller::config::{Gait, JointGains, LegConfig, Recovery, SafeOutput, Trajectory};
use std::path::Path;
use toml::{Table, Value};

/// The sections this module owns (the plant is told they are foreign).
pub const HOST_SECTIONS: &[&str] = &["locomotion", "controller", "pade", "run", "faults", "qemu"];

/// How the plant and the controllers are paced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The plant waits for every command of tick k before it advances.
    Lockstep,
    /// The plant advances with the wall clock at the control rate.
    Realtime,
}

/// What the plant applies for a leg whose command for a tick did not arrive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MissingCommand {
    /// Keep applying the last command received (zero-order hold).
    Hold,
    /// Apply zero torque.
    Zero,
}

/// Which link carries the frames.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TransportKind {
    /// Plant and controllers in one process, frames through a queue.
    Inproc,
    /// A pseudo-terminal pair created by `hil`, serial framing.
    Pty,
    /// A serial device at the path, serial framing.
    Serial(String),
    /// A SocketCAN interface (vcan0, can0).
    Can(String),
    /// The firmware image on an emulated Cortex-M4F (qemu-system-arm), serial framing over its UART.
    Qemu,
}

impl TransportKind {
    /// Parses `inproc | pty | qemu | serial:PATH | can:IFACE`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "inproc" => Ok(Self::Inproc),
            "pty" => Ok(Self::Pty),
            "qemu" => Ok(Self::Qemu),
            _ => {
                if let Some(p) = s.strip_prefix("serial:").filter(|p| !p.is_empty()) {
                    Ok(Self::Serial(p.to_string()))
                } else if let Some(i) = s.strip_prefix("can:").filter(|i| !i.is_empty()) {
                    Ok(Self::Can(i.to_string()))
                } else {
                    Err(format!(
                        "transport {s:?}: allowed inproc, pty, qemu, serial:PATH, can:IFACE"
                    ))
                }
            }
        }
    }

    /// The name written in logs (`inproc`, `pty`, `serial:/dev/..`, `can:vcan0`).
    pub fn name(&self) -> String {
        match self {
            Self::Inproc => "inproc".into(),
            Self::Pty => "pty".into(),
            Self::Serial(p) => format!("serial:{p}"),
            Self::Can(i) => format!("can:{i}"),
            Self::Qemu => "qemu".into(),
        }
    }
}

/// Settings of the host program itself (`[run]`).
#[derive(Debug, Clone)]
pub struct RunSettings {
    /// Simulated duration [s].
    pub duration_s: f64,
    /// Lockstep or real time.
    pub mode: Mode,
    /// The transport.
    pub transport: TransportKind,
    /// How long the plant waits for a command in lockstep before it gives up [s].
    pub lockstep_timeout_s: f64,
    /// The missing-command policy (`run.missing_command`, default hold).
    pub missing_command: MissingCommand,
    /// With faults injected: how long lockstep waits for one tick's command
    /// before it applies the missing-command policy [s].
    pub command_timeout_s: f64,
    /// Real time only: `SCHED_FIFO` priority of the loop and the controller
    /// process (`run.rt_priority`, 1-99; 0, the default, keeps normal
    /// scheduling).
    pub rt_priority: u8,
    /// Real time only: the CPU the plant's loop and the controller process
    /// are pinned to, both on the same one (`run.cpu`; absent or -1, the
    /// default: not pinned). See `hil rt-host` for preparing that CPU.
    pub cpu: Option<usize>,
    /// Real time only: the nice value of the plant's loop and the
    /// controller process (`run.nice`, -20..19, default 0). With both
    /// spinning on one prepared CPU, 10 lets the kernel worker that moves
    /// their PTY bytes run at once instead of queueing behind them.
    pub nice: i8,
    /// Real time only: how the plant waits for a tick, and how serial links
    /// (pty, serial:PATH) wait for bytes on both sides (`run.wait`, default
    /// spin). CAN and qemu links block for replies either way.
    pub wait: Wait,
}

/// How a real-time run waits for the next tick and for replies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wait {
    /// Busy-wait for the tick; serial links poll without blocking. Two cores
    /// spin, but no sleeping CPU has to be woken (on a VM that wake-up alone
    /// costs 100s of us).
    Spin,
    /// Sleep until 200 us before a tick and block in poll for replies.
    Sleep,
}

/// Everything a run needs, validated.
#[derive(Debug, Clone)]
pub struct RunConfig {
    /// The merged document (defaults are implicit), as given plus overrides.
    pub doc: Table,
    /// The plant's model.
    pub model: plant::Model,
    /// One controller configuration per leg, leg 1 first.
    pub legs: Vec<LegConfig>,
    /// Host settings.
    pub run: RunSettings,
    /// Fault injection (`[faults]`; all off by default).
    pub faults: crate::faults::FaultConfig,
    /// The emulated firmware (`[qemu]`, used by `--transport qemu`).
    pub qemu: QemuSettings,
}

/// Settings of `--transport qemu` (`[qemu]`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QemuSettings {
    /// The firmware ELF image to run (`qemu.firmware`, a path; relative to
    /// the current folder). Absent: `HIL_FIRMWARE`, else built from the
    /// source tree when there is one.
    pub firmware: Option<std::path::PathBuf>,
    /// The emulated machine (`qemu.machine`, one of
    /// `transport::firmware::MACHINES`; default `mps2-an386`).
    pub machine: &'static crate::transport::firmware::QemuMachine,
}

impl Default for QemuSettings {
    fn default() -> Self {
        Self {
            firmware: None,
            machine: crate::transport::firmware::default_machine(),
        }
    }
}

fn qemu_settings(doc: &Table) -> Result<QemuSettings, HilError> {
    let mut q = Section::open(doc, "qemu")?;
    let firmware = q.string("firmware", "")?;
    let machine = q.string(
        "machine",
        crate::transport::firmware::default_machine().name,
    )?;
    q.finish()?;
    let machine = crate::transport::firmware::machine(&machine).map_err(HilError::BadInput)?;
    if firmware.is_empty() {
        return Ok(QemuSettings {
            firmware: None,
            machine,
        });
    }
    let path = std::path::PathBuf::from(&firmware);
    if !path.is_file() {
        return Err(HilError::BadInput(format!(
            "qemu.firmware = {firmware:?}: no such file (an ELF image of the firmware; build one with `hil firmware build` in a source checkout)"
        )));
    }
    let path = std::path::absolute(&path).unwrap_or(path);
    Ok(QemuSettings {
        firmware: Some(path),
        machine,
    })
}

impl RunConfig {
    /// Number of control ticks of the run.
    pub fn ticks(&self) -> u32 {
        (self.run.duration_s * self.control_rate_hz()).round() as u32
    }

    /// The control rate f_sc [Hz].
    pub fn control_rate_hz(&self) -> f64 {
        f64::from(self.legs[0].control_rate_hz)
    }

    /// Plant steps per control tick (10 for the paper).
    pub fn steps_per_tick(&self) -> u32 {
        (1.0 / (self.model.dt() * self.control_rate_hz())).round() as u32
    }
}

/// Reads a config file (TOML) into a table.
pub fn load_file(path: &Path) -> Result<Table, HilError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| HilError::BadInput(format!("--config {}: {e}", path.display())))?;
    text.parse::<Table>()
        .map_err(|e| HilError::BadInput(format!("--config {}: {e}", path.display())))
}

/// Applies overrides in order (later ones win).
pub fn apply_overrides(doc: &mut Table, overrides: &[Override]) -> Result<(), HilError> {
    overrides.iter().try_for_each(|o| o.apply(doc))
}

/// Validates the document and builds the run configuration.
pub fn build(mut doc: Table) -> Result<RunConfig, HilError> {
    let original = doc.clone();
    // The paper lists the plant rate under [controller]; hand it to the plant.
    let plant_rate = controller_plant_rate(&doc)?;
    if let Some(rate) = plant_rate {
        let plant = doc
            .entry("plant".to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        if let Value::Table(p) = plant {
            if let Some(own) = p.get("rate_hz") {
                if own.as_float().or(own.as_integer().map(|i| i as f64)) != Some(rate) {
                    return Err(HilError::BadInput(format!(
                        "controller.plant_rate_hz = {rate} and plant.rate_hz = {own} disagree: give one"
                    )));
                }
            }
            p.insert("rate_hz".into(), Value::Float(rate));
        }
    }
    let text = toml::to_string(&doc)
        .map_err(|e| HilError::BadInput(format!("config cannot be re-serialised: {e}")))?;
    let model = plant::Model::from_toml_str(&text, HOST_SECTIONS)
        .map_err(|e| HilError::BadInput(e.to_string()))?;
    let legs = leg_configs(&doc, &model)?;
    let run = run_settings(&doc)?;
    check_rates(&model, &legs)?;
    check_stability(&model, &legs)?;
    let faults = crate::faults::parse(&doc, legs.len(), f64::from(legs[0].control_rate_hz))?;
    if faults.reset.is_some() && run.transport != TransportKind::Inproc {
        return Err(HilError::BadInput(format!(
            "faults.reset_leg: resetting a controller needs --transport inproc (over {} the host cannot power-cycle the controller)",
            run.transport.name()
        )));
    }
    let qemu = qemu_settings(&doc)?;
    Ok(RunConfig {
        doc: original,
        model,
        legs,
        run,
        faults,
        qemu,
    })
}

fn controller_plant_rate(doc: &Table) -> Result<Option<f64>, HilError> {
    let Some(Value::Table(c)) = doc.get("controller") else {
        return Ok(None);
    };
    match c.get("plant_rate_hz") {
        None => Ok(None),
        Some(v) => match v.as_float().or(v.as_integer().map(|i| i as f64)) {
            Some(x) if x.is_finite() && x > 0.0 && x <= 1.0e7 => Ok(Some(x)),
            _ => Err(HilError::BadInput(format!(
                "controller.plant_rate_hz = {v}: allowed a number in (0, 1e7]"
            ))),
        },
    }
}

fn check_rates(model: &plant::Model, legs: &[LegConfig]) -> Result<(), HilError> {
    let ratio = 1.0 / (model.dt() * f64::from(legs[0].control_rate_hz));
    if (ratio - ratio.round()).abs() > 1e-9 || ratio.round() < 1.0 {
        return Err(HilError::BadInput(format!(
            "controller.control_rate_hz = {} must divide the plant rate {} Hz into a whole number of steps (the paper: 20000 / 2000 = 10)",
            legs[0].control_rate_hz,
            1.0 / model.dt()
        )));
    }
    Ok(())
}

/// Refuses a plant rate below the explicit integrator's stability limit
/// estimated from the model (`plant::stable_rate_estimate`): the stiff soils
/// of Table II (concrete, wood) need far more than 20 kHz. The project
/// refuses rather than sub-stepping silently; the message gives the rate.
fn check_stability(model: &plant::Model, legs: &[LegConfig]) -> Result<(), HilError> {
    let est = plant::stability::rate_estimate(model);
    let rate = 1.0 / model.dt();
    if rate >= est.rate_hz {
        return Ok(());
    }
    let f_sc = f64::from(legs[0].control_rate_hz);
    let needed = (est.rate_hz / f_sc).ceil() * f_sc;
    Err(HilError::BadInput(format!(
        "plant rate {rate} Hz is below the stability limit of the explicit integrator for this model: about {:.0} Hz, set by the {} (soil {}); use --set controller.plant_rate_hz={needed} (a multiple of the {f_sc} Hz control rate) or a softer soil",
        est.rate_hz,
        est.limiting,
        model.plant.soil.as_deref().unwrap_or("from [ground]"),
    )))
}

fn gait_of(s: &str) -> Gait {
    Gait::parse(s).expect("word() only lets the listed gaits through")
}

/// Reads `[locomotion]`, `[controller]`, `[pade]` and the geometry of
/// `[robot]`/`[joint]` (already validated by the plant) into leg configs.
fn leg_configs(doc: &Table, model: &plant::Model) -> Result<Vec<LegConfig>, HilError> {
    let n = model.n_legs();
    let n_u8 = u8::try_from(n)
        .ok()
        .filter(|&n| n <= protocol::MAX_LEGS)
        .ok_or_else(|| {
            HilError::BadInput(format!(
                "robot.legs = {n}: the bus layout addresses at most {} legs",
                protocol::MAX_LEGS
            ))
        })?;
    let base = LegConfig::paper_default(1, n_u8);

    let mut loc = Section::open(doc, "locomotion")?;
    let duty_factor = loc.number("duty_factor", base.duty_factor.into(), 0.0, 1.0, true)?;
    let step_length = loc.number("step_length_m", base.step_length.into(), 0.0, 100.0, true)?;
    let body_height = loc.number("body_height_m", base.body_height.into(), 0.0, 100.0, true)?;
    let foot_clearance = loc.number(
        "foot_clearance_m",
        base.foot_clearance.into(),
        0.0,
        100.0,
        false,
    )?;
    let body_velocity = loc.number(
        "body_velocity_mps",
        base.body_velocity.into(),
        0.0,
        100.0,
        true,
    )?;
    let gait = loc.word(
        "gait",
        "wg",
        &["wg", "ephc", "epfc", "bw", "bephc", "bepfc"],
    )?;
    let trajectory = loc.word("trajectory", "cycloid", &["cycloid", "sine"])?;
    loc.finish()?;

    let mut c = Section::open(doc, "controller")?;
    let kp = c.pair(
        "kp",
        [base.gains[0].kp.into(), base.gains[1].kp.into()],
        0.0,
        1e9,
    )?;
    let k_alpha = c.pair(
        "k_alpha",
        [base.gains[0].k_alpha.into(), base.gains[1].k_alpha.into()],
        0.0,
        1e9,
    )?;
    let alpha = c.pair(
        "alpha",
        [base.gains[0].alpha.into(), base.gains[1].alpha.into()],
        0.0,
        1.0,
    )?;
    for (j, a) in alpha.iter().enumerate() {
        if *a <= 0.0 || *a >= 1.0 {
            return Err(HilError::BadInput(format!(
                "controller.alpha[{j}] = {a}: allowed a number in (0, 1)"
            )));
        }
    }
    let control_rate_hz = c.number(
        "control_rate_hz",
        base.control_rate_hz.into(),
        1.0,
        1e6,
        false,
    )?;
    let _plant_rate = c.number("plant_rate_hz", 20000.0, 0.0, 1e7, true)?; // handed to the plant
                                                                           // The paper's default experiment runs the cascade with force feedback.
    let force_feedback = c.flag("force_feedback", true)?;
    let k_c2 = c.number("k_c2", base.k_c2.into(), 0.0, 1e6, false)?;
    let watchdog_ticks = c.integer("watchdog_ticks", base.watchdog_ticks.into(), 1, 65535)?;
    let safe = c.word("safe_output", "zero", &["zero", "damping"])?;
    let safe_kd = c.pair("safe_damping", [50.0, 10.0], 0.0, 1e6)?;
    let recovery = c.word("recovery", "latched", &["latched", "auto"])?;
    let recovery_samples = c.integer("recovery_samples", 100, 1, 65535)?;
    c.finish()?;

    check_pade_section(doc, alpha)?;

    let robot = doc.get("robot").and_then(Value::as_table);
    let get = |sec: Option<&Table>, key: &str, default: f32| -> f32 {
        sec.and_then(|t| t.get(key))
            .and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
            .map_or(default, |x| x as f32)
    };
    let link = get(robot, "link_length_m", base.link_lengths[0]);
    let stroke_pitch = get(robot, "stroke_pitch_m", base.stroke_pitch);
    let foot_offset = get(robot, "foot_offset_m", base.foot_offset);
    let joint = doc.get("joint").and_then(Value::as_table);
    let torque_max = get(joint, "torque_max_nm", base.torque_max);

    let mut out = Vec::with_capacity(n);
    for leg in 1..=n_u8 {
        let cfg = LegConfig {
            leg,
            n_legs: n_u8,
            gait: gait_of(&gait),
            trajectory: if trajectory == "sine" {
                Trajectory::Sine
            } else {
                Trajectory::Cycloid
            },
            duty_factor: duty_factor as f32,
            step_length: step_length as f32,
            body_height: body_height as f32,
            foot_clearance: foot_clearance as f32,
            body_velocity: body_velocity as f32,
            stroke_pitch,
            foot_offset,
            link_lengths: [link, link],
            gains: [0, 1].map(|j| JointGains {
                kp: kp[j] as f32,
                k_alpha: k_alpha[j] as f32,
                alpha: alpha[j] as f32,
            }),
            torque_max,
            force_feedback,
            k_c2: k_c2 as f32,
            control_rate_hz: control_rate_hz as f32,
            watchdog_ticks: watchdog_ticks as u16,
            safe_output: if safe == "damping" {
                SafeOutput::Damping {
                    kd: [safe_kd[0] as f32, safe_kd[1] as f32],
                }
            } else {
                SafeOutput::Zero
            },
            recovery: if recovery == "auto" {
                Recovery::AutoAfter(recovery_samples as u16)
            } else {
                Recovery::Latched
            },
        };
        cfg.validate()
            .map_err(|e| HilError::BadInput(format!("leg {leg}: {e}")))?;
        out.push(cfg);
    }
    Ok(out)
}

/// `[pade]` is reference data: if given, it must equal what the controller
/// computes for the configured alpha (order 4), to 1e-9.
fn check_pade_section(doc: &Table, alpha: [f64; 2]) -> Result<(), HilError> {
    let Some(p) = doc.get("pade") else {
        return Ok(());
    };
    let p = p
        .as_table()
        .ok_or_else(|| HilError::BadInput("`pade` must be a section".into()))?;
    let table = controller::pade::pade(alpha[0], 4)
        .map_err(|e| HilError::BadInput(format!("controller.alpha: {e}")))?;
    for (name, want) in [("a", table.a()), ("b", table.b())] {
        let Some(v) = p.get(name) else { continue };
        let given: Vec<f64> = v
            .as_array()
            .map(|arr| {
                arr.iter()
                    .filter_map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)))
                    .collect()
            })
            .unwrap_or_default();
        let same = given.len() == want.len()
            && given
                .iter()
                .zip(want.iter())
                .all(|(g, w)| (g - w).abs() < 1e-9);
        if !same {
            return Err(HilError::BadInput(format!(
                "pade.{name} = {v} is not the [4/4] Pade approximant for alpha = {}: expected {want:?} (the coefficients are computed, not configured)",
                alpha[0]
            )));
        }
    }
    for k in p.keys() {
        if k != "a" && k != "b" {
            return Err(HilError::BadInput(format!(
                "pade.{k}: unknown key; the keys of [pade] are a, b"
            )));
        }
    }
    Ok(())
}

fn run_settings(doc: &Table) -> Result<RunSettings, HilError> {
    let mut r = Section::open(doc, "run")?;
    let duration_s = r.number("duration_s", 3.0, 0.0, 36000.0, true)?;
    let mode = match r
        .word("mode", "lockstep", &["lockstep", "realtime"])?
        .as_str()
    {
        "realtime" => Mode::Realtime,
        _ => Mode::Lockstep,
    };
    let t = r.string("transport", "inproc")?;
    let transport = TransportKind::parse(&t).map_err(|e| HilError::BadInput(format!("run.{e}")))?;
    let lockstep_timeout_s = r.number("lockstep_timeout_s", 5.0, 0.0, 3600.0, true)?;
    let missing_command = match r
        .word("missing_command", "hold", &["hold", "zero"])?
        .as_str()
    {
        "zero" => MissingCommand::Zero,
        _ => MissingCommand::Hold,
    };
    let command_timeout_s = r.number("command_timeout_s", 0.1, 0.0, 3600.0, true)?;
    let rt_priority = r.integer("rt_priority", 0, 0, 99)? as u8;
    let nice = r.integer("nice", 0, -20, 19)? as i8;
    let cpu = usize::try_from(r.integer("cpu", -1, -1, crate::affinity::MAX_CPUS as i64 - 1)?).ok();
    let wait = match r.word("wait", "spin", &["spin", "sleep"])?.as_str() {
        "sleep" => Wait::Sleep,
        _ => Wait::Spin,
    };
    if rt_priority > 0 && wait == Wait::Spin {
        return Err(HilError::BadInput(format!(
            "run.rt_priority = {rt_priority} needs run.wait = \"sleep\": a SCHED_FIFO thread that spins starves the kernel worker that moves the link's bytes and is throttled by the kernel for milliseconds"
        )));
    }
    r.finish()?;
    Ok(RunSettings {
        duration_s,
        mode,
        transport,
        lockstep_timeout_s,
        missing_command,
        command_timeout_s,
        rt_priority,
        cpu,
        nice,
        wait,
    })
}
