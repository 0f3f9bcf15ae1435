//! One FMU instance, in safe Rust: the FMI state machine (instantiated,
//! initialization, step, terminated, error), the parameters as overrides
//! of the packaged configuration, the inputs, the plant and its outputs.
//! The FMI 2.0 and 3.0 functions (`fmi2.rs`, `fmi3.rs`) only translate
//! their arguments to these calls and the errors to their statuses.
//!
//! The plant is built as `hil run` builds it ([`hil_engine::config::build`],
//! [`hil_engine::run::initial_plant`]) and stepped as a `hil run` tick steps
//! it (the torque commands set, then whole plant steps), so the same
//! torques at the same times give the same bits.

use crate::vars::{self, Role, Type, Var};
use hil_engine::config::overrides::{KeyPath, Override};
use hil_engine::config::{self, RunConfig};
use plant::config::Param;
use plant::Plant;
use std::collections::HashMap;
use std::fmt;

/// Where the instance is in FMI's state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After instantiation (or a reset): parameters may be set.
    Instantiated,
    /// Between Enter- and ExitInitializationMode.
    Initialization,
    /// Stepping (FMI 2.0's slave initialized, FMI 3.0's step mode).
    Step,
    /// After Terminate.
    Terminated,
    /// After an error: only FreeInstance and Reset are allowed.
    Error,
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Phase::Instantiated => "instantiated",
            Phase::Initialization => "initialization mode",
            Phase::Step => "step mode",
            Phase::Terminated => "terminated",
            Phase::Error => "error (after a failed call: reset or free the instance)",
        })
    }
}

/// What went wrong in a call, in words for the FMI logger.
#[derive(Debug, Clone, PartialEq)]
pub enum FmuError {
    /// No variable has this value reference (or not of the type asked).
    UnknownVariable {
        /// The value reference.
        vr: u32,
        /// The type the call asked for.
        ty: Type,
    },
    /// A value that cannot be set: the variable and why.
    BadValue {
        /// The variable's name.
        name: String,
        /// Why.
        reason: String,
    },
    /// A call the current phase does not allow.
    NotNow {
        /// What was asked.
        what: String,
        /// The phase the instance is in.
        phase: Phase,
        /// When it is allowed.
        allowed: &'static str,
    },
    /// A parameter value the configuration refuses (the message names the key).
    Parameter(String),
    /// A communication step the plant cannot take.
    BadStep(String),
    /// The plant diverged.
    Diverged(String),
    /// The packaged configuration does not build (a broken FMU).
    Config(String),
}

impl fmt::Display for FmuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FmuError::UnknownVariable { vr, ty } => {
                write!(f, "no {ty:?} variable has value reference {vr}")
            }
            FmuError::BadValue { name, reason } => write!(f, "{name}: {reason}"),
            FmuError::NotNow {
                what,
                phase,
                allowed,
            } => write!(f, "{what}: not allowed in {phase}; {allowed}"),
            FmuError::Parameter(m) => write!(f, "parameter refused: {m}"),
            FmuError::BadStep(m) | FmuError::Diverged(m) | FmuError::Config(m) => f.write_str(m),
        }
    }
}

/// What the plant's stepping keeps (a snapshot is a clone of it).
#[derive(Debug, Clone)]
struct Sim {
    plant: Plant,
    /// The torque commands [N m] per leg (hip, knee), as last set.
    tau: Vec<[f64; 2]>,
    /// Plant steps taken.
    steps: u64,
    /// The plant diverged.
    faulted: bool,
}

/// A saved state (`GetFMUState`): everything that evolves.
#[derive(Debug, Clone)]
pub struct Snapshot {
    phase: Phase,
    overrides: Vec<(String, toml::Value)>,
    cfg: RunConfig,
    sim: Option<Sim>,
    tau: Vec<[f64; 2]>,
}

/// One FMU instance.
#[derive(Debug)]
pub struct Instance {
    /// The packaged configuration (`resources/config.toml`).
    base: toml::Table,
    /// The parameters set, as `--set` overrides of `base`, in order.
    overrides: Vec<(String, toml::Value)>,
    /// `base` with `overrides`, built.
    cfg: RunConfig,
    vars: Vec<Var>,
    by_vr: HashMap<u32, usize>,
    phase: Phase,
    /// The torque commands set before the plant exists.
    tau: Vec<[f64; 2]>,
    sim: Option<Sim>,
}

impl Instance {
    /// An instance of the configuration `text` (`resources/config.toml`).
    pub fn new(text: &str) -> Result<Self, FmuError> {
        let base: toml::Table = text
            .parse()
            .map_err(|e| FmuError::Config(format!("resources/config.toml: {e}")))?;
        let cfg = config::build(base.clone())
            .map_err(|e| FmuError::Config(format!("resources/config.toml: {e}")))?;
        let legs = cfg.model.n_legs();
        let vars = vars::variables(legs);
        let by_vr = vars.iter().enumerate().map(|(i, v)| (v.vr, i)).collect();
        Ok(Self {
            base,
            overrides: Vec::new(),
            cfg,
            vars,
            by_vr,
            phase: Phase::Instantiated,
            tau: vec![[0.0; 2]; legs],
            sim: None,
        })
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The configuration as built from the package and the parameters set.
    pub fn config(&self) -> &RunConfig {
        &self.cfg
    }

    /// Marks the instance failed (only reset and free are allowed after it).
    pub fn fail(&mut self) {
        self.phase = Phase::Error;
    }

    fn var(&self, vr: u32, ty: Type) -> Result<&Var, FmuError> {
        self.by_vr
            .get(&vr)
            .map(|&i| &self.vars[i])
            .filter(|v| v.ty() == ty)
            .ok_or(FmuError::UnknownVariable { vr, ty })
    }

    fn usable(&self, what: &str) -> Result<(), FmuError> {
        match self.phase {
            Phase::Error => Err(FmuError::NotNow {
                what: what.into(),
                phase: self.phase,
                allowed: "reset or free the instance",
            }),
            _ => Ok(()),
        }
    }

    /// Enters initialization mode: the plant is built from the parameters set.
    pub fn enter_initialization(&mut self) -> Result<(), FmuError> {
        if self.phase != Phase::Instantiated {
            return Err(self.not_now(
                "EnterInitializationMode",
                "once, after instantiation or a reset",
            ));
        }
        self.build_sim()?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// Leaves initialization mode: the parameters are fixed from here on.
    pub fn exit_initialization(&mut self) -> Result<(), FmuError> {
        if self.phase != Phase::Initialization {
            return Err(self.not_now("ExitInitializationMode", "after EnterInitializationMode"));
        }
        self.phase = Phase::Step;
        Ok(())
    }

    /// Terminates the simulation.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        match self.phase {
            Phase::Step | Phase::Initialization => {
                self.phase = Phase::Terminated;
                Ok(())
            }
            _ => Err(self.not_now("Terminate", "in initialization or step mode")),
        }
    }

    /// Back to the state after instantiation, every parameter at its start value.
    pub fn reset(&mut self) -> Result<(), FmuError> {
        self.overrides.clear();
        self.cfg = config::build(self.base.clone())
            .map_err(|e| FmuError::Config(format!("resources/config.toml: {e}")))?;
        self.tau.iter_mut().for_each(|t| *t = [0.0; 2]);
        self.sim = None;
        self.phase = Phase::Instantiated;
        Ok(())
    }

    fn not_now(&self, what: &str, allowed: &'static str) -> FmuError {
        FmuError::NotNow {
            what: what.into(),
            phase: self.phase,
            allowed,
        }
    }

    fn build_sim(&mut self) -> Result<(), FmuError> {
        let plant = hil_engine::run::initial_plant(&self.cfg)
            .map_err(|e| FmuError::Config(format!("the plant's initial state: {e}")))?;
        self.sim = Some(Sim {
            plant,
            tau: self.tau.clone(),
            steps: 0,
            faulted: false,
        });
        Ok(())
    }

    /// Sets real variables: inputs at any time before termination, real
    /// parameters before initialization ends.
    pub fn set_real(&mut self, vr: u32, x: f64) -> Result<(), FmuError> {
        self.usable("a set")?;
        let v = self.var(vr, Type::Real)?.clone();
        match v.role {
            Role::Input { leg, joint } => {
                if !x.is_finite() {
                    return Err(FmuError::BadValue {
                        name: v.name,
                        reason: format!("{x} is not a finite torque"),
                    });
                }
                self.tau[leg][joint] = x;
                if let Some(s) = &mut self.sim {
                    s.tau[leg][joint] = x;
                }
                Ok(())
            }
            Role::RealParam { .. } => self.set_parameter(&v, toml::Value::Float(x)),
            _ => Err(FmuError::BadValue {
                name: v.name,
                reason: "an output: it cannot be set".into(),
            }),
        }
    }

    /// Sets a word parameter (a number written as text is taken as the number).
    pub fn set_string(&mut self, vr: u32, s: &str) -> Result<(), FmuError> {
        self.usable("a set")?;
        let v = self.var(vr, Type::String)?.clone();
        self.set_parameter(&v, config::overrides::parse_value(s))
    }

    /// Sets a boolean: every boolean is an output.
    pub fn set_boolean(&mut self, vr: u32) -> Result<(), FmuError> {
        let v = self.var(vr, Type::Boolean)?;
        Err(FmuError::BadValue {
            name: v.name.clone(),
            reason: "an output: it cannot be set".into(),
        })
    }

    fn set_parameter(&mut self, v: &Var, value: toml::Value) -> Result<(), FmuError> {
        match self.phase {
            Phase::Instantiated | Phase::Initialization => {}
            _ => {
                return Err(FmuError::NotNow {
                    what: format!("setting the fixed parameter {}", v.name),
                    phase: self.phase,
                    allowed: "a fixed parameter is set before ExitInitializationMode",
                })
            }
        }
        let mut overrides = self.overrides.clone();
        overrides.retain(|(n, _)| *n != v.name);
        overrides.push((v.name.clone(), value));
        let cfg = self.build_with(&overrides).map_err(FmuError::Parameter)?;
        self.overrides = overrides;
        self.cfg = cfg;
        if self.phase == Phase::Initialization {
            self.build_sim()?;
        }
        Ok(())
    }

    fn build_with(&self, overrides: &[(String, toml::Value)]) -> Result<RunConfig, String> {
        let mut doc = self.base.clone();
        for (name, value) in overrides {
            let path = KeyPath::parse(name, "the FMU parameter").map_err(|e| e.to_string())?;
            Override {
                path,
                value: value.clone(),
            }
            .apply(&mut doc)
            .map_err(|e| e.to_string())?;
        }
        config::build(doc).map_err(|e| e.to_string())
    }

    /// A real variable's value.
    pub fn get_real(&mut self, vr: u32) -> Result<f64, FmuError> {
        self.usable("a get")?;
        let v = self.var(vr, Type::Real)?;
        match v.role {
            Role::Time => Ok(self.time()),
            Role::Input { leg, joint } => Ok(self.tau[leg][joint]),
            Role::RealParam { key, element } => match (key.get(&self.cfg.model), element) {
                (Param::Pair(p), Some(e)) => Ok(p[e]),
                (Param::Number(x), None) => Ok(x),
                (Param::Integer(i), None) => Ok(i as f64),
                (p, _) => Err(FmuError::BadValue {
                    name: v.name.clone(),
                    reason: format!("internal: the key's value {p} is not a number"),
                }),
            },
            Role::TotalMass => Ok(match &self.sim {
                Some(s) => s.plant.total_mass(),
                None => hil_engine::run::initial_plant(&self.cfg)
                    .map(|p| p.total_mass())
                    .map_err(|e| FmuError::Config(e.to_string()))?,
            }),
            role => {
                let name = v.name.clone();
                let s = self.sim.as_ref().ok_or_else(|| FmuError::NotNow {
                    what: format!("reading the output {name}"),
                    phase: Phase::Instantiated,
                    allowed: "outputs exist from EnterInitializationMode on",
                })?;
                Ok(output(&s.plant, role))
            }
        }
    }

    /// A boolean variable's value.
    pub fn get_boolean(&mut self, vr: u32) -> Result<bool, FmuError> {
        self.usable("a get")?;
        let v = self.var(vr, Type::Boolean)?;
        let name = v.name.clone();
        let role = v.role;
        let s = self.sim.as_ref().ok_or_else(|| FmuError::NotNow {
            what: format!("reading the output {name}"),
            phase: Phase::Instantiated,
            allowed: "outputs exist from EnterInitializationMode on",
        })?;
        Ok(match role {
            Role::Contact { leg } => s.plant.leg(leg).contact,
            Role::Status { which: 0 } => s.faulted,
            Role::Status { .. } => vars::body(&s.plant)[1] < self.cfg.run.min_body_height_m,
            _ => false,
        })
    }

    /// A word parameter's value as text (a number as its shortest text).
    pub fn get_string(&mut self, vr: u32) -> Result<String, FmuError> {
        self.usable("a get")?;
        let v = self.var(vr, Type::String)?;
        match v.role {
            Role::WordParam { key } => Ok(match key.get(&self.cfg.model) {
                Param::Word(w) => w,
                p => p.to_string(),
            }),
            _ => Err(FmuError::UnknownVariable {
                vr,
                ty: Type::String,
            }),
        }
    }

    /// Advances the plant from `t` [s] by `h` [s]: the torque commands set
    /// are applied, then h * f_sr plant steps (a whole number) are taken.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuError> {
        if self.phase != Phase::Step {
            return Err(self.not_now("DoStep", "after ExitInitializationMode"));
        }
        let rate = self.cfg.model.plant.rate_hz;
        let n = h * rate;
        let whole = n.round();
        if !(h.is_finite() && whole >= 1.0 && (n - whole).abs() <= 1e-6 * whole.max(1.0)) {
            return Err(FmuError::BadStep(format!(
                "communication step size {h} s is not a whole number of plant steps (1/f_sr = {} s at plant.rate_hz = {rate} Hz)",
                1.0 / rate
            )));
        }
        let s = self
            .sim
            .as_mut()
            .ok_or_else(|| FmuError::Config("internal: no plant".into()))?;
        let now = s.steps as f64 / rate;
        if (t - now).abs() > 0.5 / rate {
            return Err(FmuError::BadStep(format!(
                "current communication point {t} s is not the FMU's time {now} s"
            )));
        }
        for (i, tau) in s.tau.iter().enumerate() {
            s.plant.set_torque_command(i, *tau);
        }
        for _ in 0..whole as u64 {
            if let Err(d) = s.plant.step() {
                s.faulted = true;
                let at = s.plant.time();
                self.phase = Phase::Error;
                return Err(FmuError::Diverged(format!(
                    "the plant diverged at t = {at:.6} s: {d}"
                )));
            }
            s.steps += 1;
        }
        Ok(())
    }

    /// The FMU's time [s] (plant steps / f_sr).
    pub fn time(&self) -> f64 {
        self.sim
            .as_ref()
            .map_or(0.0, |s| s.steps as f64 / self.cfg.model.plant.rate_hz)
    }

    /// Everything that evolves, for `SetFMUState`.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            phase: self.phase,
            overrides: self.overrides.clone(),
            cfg: self.cfg.clone(),
            sim: self.sim.clone(),
            tau: self.tau.clone(),
        }
    }

    /// Restores a snapshot.
    pub fn restore(&mut self, s: &Snapshot) {
        self.phase = s.phase;
        self.overrides = s.overrides.clone();
        self.cfg = s.cfg.clone();
        self.sim = s.sim.clone();
        self.tau = s.tau.clone();
    }
}

/// A real output of the plant.
fn output(p: &Plant, role: Role) -> f64 {
    match role {
        Role::LegOutput { leg, which } => (vars::LEG_OUTPUTS[which].1)(p.leg(leg)),
        Role::BodyOutput { which } => (vars::BODY_OUTPUTS[which].1)(p),
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vr(i: &Instance, name: &str) -> u32 {
        i.vars.iter().find(|v| v.name == name).unwrap().vr
    }

    #[test]
    fn a_step_that_is_not_whole_plant_steps_and_a_late_parameter_are_refused() {
        let mut i = Instance::new("").unwrap();
        let gap = vr(&i, "joint.backlash_rad[0]");
        assert!(
            matches!(i.set_real(gap, 7.0), Err(FmuError::Parameter(_))),
            "out of range"
        );
        i.set_real(gap, 0.01).unwrap();
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        let e = i.set_real(gap, 0.02).unwrap_err();
        assert!(e.to_string().contains("joint.backlash_rad[0]"), "{e}");
        assert!(matches!(i.do_step(0.0, 0.7e-4), Err(FmuError::BadStep(_))));
        i.do_step(0.0, 0.5e-3).unwrap();
        assert!((i.time() - 0.5e-3).abs() < 1e-15);
    }
}
