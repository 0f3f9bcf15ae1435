//! The plant: a validated [`Model`] plus the evolving data and the per-step outputs.

use crate::block::Consts;
use crate::blocks::Core;
use crate::body::Body;
use crate::dispatch::{Dispatch, Engine};
use crate::energy::Energy;
use crate::guard::Divergence;
use crate::joint::saturate;
use crate::leg::{LegOutputs, Params};
use crate::model::Model;
use crate::state::{initial_state, LegInit, LegMode, NS};
use std::fmt;
use std::sync::OnceLock;

/// Why a plant cannot start.
#[derive(Debug, Clone, PartialEq)]
pub enum InitError {
    /// The number of initial conditions differs from the model's leg count.
    LegCount {
        /// Legs of the model.
        expected: usize,
        /// Initial conditions given.
        given: usize,
    },
    /// An initial value is NaN or infinite.
    NonFinite {
        /// Leg index, 0-based.
        leg: usize,
        /// Field of [`LegInit`].
        field: &'static str,
    },
    /// The model's leg count is not even (legs are simulated in left/right pairs).
    OddLegs {
        /// Legs of the model.
        legs: usize,
    },
    /// A foot starts deeper below y = 0 than `plant.max_penetration_m`.
    Penetration {
        /// Leg index, 0-based.
        leg: usize,
        /// Depth below y = 0 [m].
        depth: f64,
    },
}

impl fmt::Display for InitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::LegCount { expected, given } => {
                write!(f, "the model has {expected} legs but {given} initial conditions were given")
            }
            Self::OddLegs { legs } => write!(f, "robot.legs = {legs} is odd: an even count is required"),
            Self::NonFinite { leg, field } => write!(f, "leg {}: initial {field} is not finite", leg + 1),
            Self::Penetration { leg, depth } => write!(
                f,
                "leg {}: the foot starts {depth} m below the ground, beyond plant.max_penetration_m",
                leg + 1
            ),
        }
    }
}

impl std::error::Error for InitError {}

/// Runs `$body` with `$b` bound to the engine's blocks, whatever their width (not for the hot path).
macro_rules! with_blocks {
    ($e:expr, $b:ident => $body:expr) => {
        match $e {
            Engine::Sse2($b) => $body,
            Engine::Avx2($b, _) => $body,
            Engine::Avx2x8($b, _) => $body,
            Engine::Avx2x12($b, _) => $body,
        }
    };
}

/// The simulated robot.
#[derive(Debug, Clone)]
pub struct Plant {
    pub(crate) core: Core,
    pub(crate) engine: Engine,
    /// Outputs and energies of the current state, built on first use after each step.
    pub(crate) out: OnceLock<Vec<LegOutputs>>,
    pub(crate) energy: OnceLock<Energy>,
    /// Per leg, the command the last step ran with, kept when a new one is
    /// set before the outputs were built (they report the one it ran with).
    ran: Vec<Option<Ran>>,
}

/// A command as the outputs report it: tau_C, tau_M, the eq. (7) clamp.
type Ran = ([f64; 2], [f64; 2], [bool; 2]);

impl Plant {
    /// Starts the plant from one [`LegInit`] per leg (motor and output angles = link angles).
    ///
    /// A foot already below y = 0 starts in contact, its touchdown point latched at its x.
    /// Steps on the widest SIMD path of this CPU ([`Dispatch::detect`]).
    pub fn new(model: Model, init: &[LegInit]) -> Result<Plant, InitError> {
        Plant::with_dispatch(model, init, Dispatch::detect())
    }

    /// As [`Plant::new`] on the given SIMD path (same results on every path). Panics if the CPU
    /// cannot run `dispatch` (see [`Dispatch::available`]).
    pub fn with_dispatch(
        model: Model,
        init: &[LegInit],
        dispatch: Dispatch,
    ) -> Result<Plant, InitError> {
        let n = model.n_legs();
        if !n.is_multiple_of(2) {
            return Err(InitError::OddLegs { legs: n });
        }
        if init.len() != n {
            return Err(InitError::LegCount {
                expected: n,
                given: init.len(),
            });
        }
        for (leg, li) in init.iter().enumerate() {
            for (field, v) in [
                ("hip", li.hip),
                ("hip_vel", li.hip_vel),
                ("theta", li.theta),
                ("theta_dot", li.theta_dot),
            ] {
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(InitError::NonFinite { leg, field });
                }
            }
        }
        let legs: Vec<_> = init.iter().map(initial_state).collect();
        let params = Params::new(&model);
        let params_dt = model.dt();
        let flows = params
            .joints
            .map(|j| crate::joint::GearFlows::new(&j, params_dt));
        let mode = vec![LegMode::new(); n];
        let engine = Engine::new(dispatch, &legs, &mode);
        let mut p = Plant {
            core: Core {
                consts: Consts::new(&params.chain, &params.ground),
                params,
                body_rest: crate::integrate::ladder_rest(&Body::new(&model)),
                body: Body::new(&model),
                integrator: model.plant.integrator,
                dt: model.dt(),
                tau_max: model.joint.torque_max_nm,
                model,
                body_power: 0.0,
                body_power_next: 0.0,
                body_diss: 0.0,
                mode_next: mode.clone(),
                touched: Vec::with_capacity(n),
                mode,
                dirty: vec![false; n],
                any_dirty: false,
                steps: 0,
                substeps: 0,
                flows_dt: flows,
                flows,
                flows_h: params_dt,
                hits: Vec::new(),
                saved_mode: Vec::new(),
                saved_body: [0.0; 2],
            },
            engine,
            out: OnceLock::new(),
            ran: vec![None; init.len()],
            energy: OnceLock::new(),
        };
        // Evaluate at t = 0: latches initial contacts, fills outputs, energy and k[0].
        let Plant { core, engine, .. } = &mut p;
        with_blocks!(engine, b => b.next.clone_from(&b.state));
        engine
            .finish_eval(core)
            .map_err(|d| InitError::Penetration {
                leg: d.leg,
                depth: d.value,
            })?;
        with_blocks!(engine, b => crate::integrate::commit(core, b));
        // Ground energy latched at t = 0 is stored, not an event loss.
        for m in &mut p.core.mode {
            m.event_loss = [0.0; 3];
        }
        Ok(p)
    }

    /// The SIMD path stepping this plant.
    pub fn dispatch(&self) -> Dispatch {
        self.engine.dispatch()
    }

    /// Advances one step of 1 / f_sr; on divergence the state of the previous step stays.
    pub fn step(&mut self) -> Result<(), Divergence> {
        self.engine.step(&mut self.core)?;
        self.out = OnceLock::new();
        self.energy = OnceLock::new();
        self.ran.iter_mut().for_each(|r| *r = None);
        Ok(())
    }

    /// Sets the torque command tau_C of `leg` (0-based), held until changed; eq. (7) is applied inside.
    ///
    /// An out-of-range leg index is ignored; a non-finite command is applied as 0 and flagged saturated.
    pub fn set_torque_command(&mut self, leg: usize, tau: [f64; 2]) {
        let Some(m) = self.core.mode.get(leg) else {
            return;
        };
        if m.cmd == tau {
            return;
        }
        // The outputs of the last step report the command it ran with.
        if self.out.get().is_none() && self.ran[leg].is_none() {
            self.ran[leg] = Some((m.cmd, m.tau_m, m.saturated));
        }
        let tau_max = self.core.tau_max;
        let m = &mut self.core.mode[leg];
        m.cmd = tau;
        for (j, t) in tau.iter().enumerate() {
            (m.tau_m[j], m.saturated[j]) = saturate(*t, tau_max);
        }
        self.core.dirty[leg] = true;
        self.core.any_dirty = true;
    }

    /// Simulated time steps / f_sr [s].
    pub fn time(&self) -> f64 {
        self.core.steps as f64 * self.core.dt
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.core.steps
    }

    /// Sub-steps taken: one per step plus one per backlash gap closure the steps were cut at.
    pub fn substeps(&self) -> u64 {
        self.core.substeps
    }

    /// The constant model.
    pub fn model(&self) -> &Model {
        &self.core.model
    }

    /// Outputs of `leg` (0-based) at the end of the last step. Panics if `leg >= n`.
    pub fn leg(&self, leg: usize) -> &LegOutputs {
        &self.legs()[leg]
    }

    /// Leg `leg`'s joint sensor now: the encoder angles [rad] and their
    /// rates [rad/s] (hip, knee; `plant.encoder` says which side), without
    /// building the outputs (an actuator's own loop reads it every step).
    pub fn encoder(&self, leg: usize) -> ([f64; 2], [f64; 2]) {
        with_blocks!(&self.engine, b => b.encoder(&self.core, leg))
    }

    /// Leg `leg`'s ground force on the foot now [N] (x, y; eq. 11-13), the
    /// outputs' `ground_force` without building them (a force sensor reads
    /// it every step).
    #[inline]
    pub fn ground_force(&self, leg: usize) -> [f64; 2] {
        with_blocks!(&self.engine, b => b.ground_force(leg))
    }

    /// Outputs of all legs.
    pub fn legs(&self) -> &[LegOutputs] {
        self.out.get_or_init(|| {
            let mut out = with_blocks!(&self.engine, b => b.outputs(&self.core));
            for (o, r) in out.iter_mut().zip(&self.ran) {
                if let Some((cmd, tau_m, saturated)) = *r {
                    (o.tau_cmd, o.tau_motor, o.saturated) = (cmd, tau_m, saturated);
                }
            }
            out
        })
    }

    /// Energies at the end of the last step.
    pub fn energy(&self) -> &Energy {
        self.energy
            .get_or_init(|| with_blocks!(&self.engine, b => b.total_energy(&self.core)))
    }

    /// Backlash gear modes of `leg` (for tests and logs).
    pub fn gear(&self, leg: usize) -> [crate::state::Gear; 2] {
        self.core.mode[leg].gear
    }

    /// Field `j` of leg `leg`'s integrated state.
    fn at(&self, leg: usize, j: usize) -> f64 {
        with_blocks!(&self.engine, b => b.at(leg, j))
    }

    /// Transmission output angles and speeds of `leg` (level 3; for tests and logs).
    pub fn transmission(&self, leg: usize) -> ([f64; 2], [f64; 2]) {
        use crate::state::{T, TV};
        let at = |j: usize| self.at(leg, j);
        ([at(T), at(T + 1)], [at(TV), at(TV + 1)])
    }

    /// Total mass of the robot [kg].
    pub fn total_mass(&self) -> f64 {
        self.core.params.chain.mass * self.core.model.n_legs() as f64
    }

    /// Centre of mass position [m] and velocity [m/s] of the whole robot.
    pub fn centre_of_mass(&self) -> ([f64; 2], [f64; 2]) {
        let ch = &self.core.params.chain;
        let (mut p, mut v) = ([0.0; 2], [0.0; 2]);
        for leg in 0..self.core.model.n_legs() {
            let s: [f64; NS] = std::array::from_fn(|j| self.at(leg, j));
            let t = crate::dynamics::Trig::new(s[2], s[3]);
            let (w1, w) = (s[6], s[6] + s[7]);
            p[0] += ch.mass * s[0] + ch.a * t.s1 + ch.b * t.s12;
            p[1] += ch.mass * s[1] - ch.a * t.c1 - ch.b * t.c12;
            v[0] += ch.mass * s[4] + ch.a * t.c1 * w1 + ch.b * t.c12 * w;
            v[1] += ch.mass * s[5] + ch.a * t.s1 * w1 + ch.b * t.s12 * w;
        }
        let mt = self.total_mass();
        (p.map(|x| x / mt), v.map(|x| x / mt))
    }
}
