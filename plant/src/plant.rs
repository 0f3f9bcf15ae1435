//! The plant: a validated [`Model`] plus the evolving data and the per-step outputs.

use crate::body::Body;
use crate::energy::Energy;
use crate::joint::saturate;
use crate::lanes::F2;
use crate::leg::{LegOutputs, Params};
use crate::model::{Integrator, Model};
use crate::pair::{Aux, Consts, PairMode, PairState};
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

/// The simulated robot.
#[derive(Debug, Clone)]
pub struct Plant {
    pub(crate) model: Model,
    pub(crate) params: Params,
    pub(crate) consts: Consts,
    pub(crate) body: Body,
    pub(crate) integrator: Integrator,
    pub(crate) dt: f64,
    pub(crate) tau_max: f64,
    /// Current state, one per pair of legs (legs 2i and 2i + 1 in the lanes).
    pub(crate) state: Vec<PairState>,
    /// Candidate next state.
    pub(crate) next: Vec<PairState>,
    /// Stage state scratch.
    pub(crate) tmp: Vec<PairState>,
    /// Stage derivatives; k[0] is the derivative at `state` (valid unless `dirty`).
    pub(crate) k: [Vec<PairState>; 4],
    /// Body-damper power per stage [W].
    pub(crate) body_power: [f64; 4],
    pub(crate) body_power_next: f64,
    /// Body-damper dissipation so far [J].
    pub(crate) body_diss: f64,
    /// Body forces at the current state and scratch.
    pub(crate) f_body: Vec<[F2; 2]>,
    pub(crate) f_tmp: Vec<[F2; 2]>,
    pub(crate) mode: Vec<LegMode>,
    pub(crate) mode_next: Vec<LegMode>,
    /// `mode` as lane vectors, per pair.
    pub(crate) pair_mode: Vec<PairMode>,
    pub(crate) pair_mode_next: Vec<PairMode>,
    pub(crate) dirty: Vec<bool>,
    pub(crate) any_dirty: bool,
    /// Kinematics and torque terms of the last evaluation, per pair (the outputs are built from them).
    pub(crate) aux: Vec<Aux>,
    pub(crate) aux_next: Vec<Aux>,
    /// Outputs and energies of the current state, built on first use after each step.
    pub(crate) out: OnceLock<Vec<LegOutputs>>,
    pub(crate) energy: OnceLock<Energy>,
    pub(crate) steps: u64,
}

impl Plant {
    /// Starts the plant from one [`LegInit`] per leg (motor and output angles = link angles).
    ///
    /// A foot already below y = 0 starts in contact, its touchdown point latched at its x.
    pub fn new(model: Model, init: &[LegInit]) -> Result<Plant, InitError> {
        let n = model.n_legs();
        if n % 2 != 0 {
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
        let state: Vec<PairState> = legs
            .chunks_exact(2)
            .map(|ab| std::array::from_fn(|j| F2::new([ab[0][j], ab[1][j]])))
            .collect();
        let zero = vec![[F2::splat(0.0); NS]; n / 2];
        let params = Params::new(&model);
        let pm = PairMode::new(&LegMode::new(), &LegMode::new());
        let mut p = Plant {
            consts: Consts::new(&params.chain),
            params,
            body: Body::new(&model),
            integrator: model.plant.integrator,
            dt: model.dt(),
            tau_max: model.joint.torque_max_nm,
            model,
            next: state.clone(),
            tmp: state.clone(),
            state,
            k: [zero.clone(), zero.clone(), zero.clone(), zero],
            body_power: [0.0; 4],
            body_power_next: 0.0,
            body_diss: 0.0,
            f_body: vec![[F2::splat(0.0); 2]; n / 2],
            f_tmp: vec![[F2::splat(0.0); 2]; n / 2],
            mode: vec![LegMode::new(); n],
            mode_next: vec![LegMode::new(); n],
            pair_mode: vec![pm; n / 2],
            pair_mode_next: vec![pm; n / 2],
            dirty: vec![false; n],
            any_dirty: false,
            aux: vec![Aux::default(); n / 2],
            aux_next: vec![Aux::default(); n / 2],
            out: OnceLock::new(),
            energy: OnceLock::new(),
            steps: 0,
        };
        // Evaluate at t = 0: latches initial contacts, fills outputs, energy and k[0].
        p.next.clone_from(&p.state);
        p.finish_eval().map_err(|d| InitError::Penetration {
            leg: d.leg,
            depth: d.value,
        })?;
        p.commit();
        // Ground energy latched at t = 0 is stored, not an event loss.
        for m in &mut p.mode {
            m.event_loss = [0.0; 3];
        }
        p.energy = OnceLock::new();
        Ok(p)
    }

    /// Sets the torque command tau_C of `leg` (0-based), held until changed; eq. (7) is applied inside.
    ///
    /// An out-of-range leg index is ignored; a non-finite command is applied as 0 and flagged saturated.
    pub fn set_torque_command(&mut self, leg: usize, tau: [f64; 2]) {
        let Some(m) = self.mode.get(leg) else {
            return;
        };
        if m.cmd == tau {
            return;
        }
        // The outputs of the last step report the command it ran with: build them first.
        self.out.get_or_init(|| crate::integrate::outputs(self));
        let m = &mut self.mode[leg];
        m.cmd = tau;
        for (j, t) in tau.iter().enumerate() {
            (m.tau_m[j], m.saturated[j]) = saturate(*t, self.tau_max);
        }
        self.dirty[leg] = true;
        self.any_dirty = true;
    }

    /// Simulated time steps / f_sr [s].
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The constant model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Outputs of `leg` (0-based) at the end of the last step. Panics if `leg >= n`.
    pub fn leg(&self, leg: usize) -> &LegOutputs {
        &self.legs()[leg]
    }

    /// Outputs of all legs.
    pub fn legs(&self) -> &[LegOutputs] {
        self.out.get_or_init(|| crate::integrate::outputs(self))
    }

    /// Energies at the end of the last step.
    pub fn energy(&self) -> &Energy {
        self.energy.get_or_init(|| self.total_energy())
    }

    /// Backlash gear modes of `leg` (for tests and logs).
    pub fn gear(&self, leg: usize) -> [crate::state::Gear; 2] {
        self.mode[leg].gear
    }

    /// Transmission output angles and speeds of `leg` (level 3; for tests and logs).
    pub fn transmission(&self, leg: usize) -> ([f64; 2], [f64; 2]) {
        use crate::state::{T, TV};
        let at = |j: usize| self.state[leg / 2][j].as_array_ref()[leg % 2];
        ([at(T), at(T + 1)], [at(TV), at(TV + 1)])
    }

    /// Total mass of the robot [kg].
    pub fn total_mass(&self) -> f64 {
        self.params.chain.mass * self.model.n_legs() as f64
    }

    /// Centre of mass position [m] and velocity [m/s] of the whole robot.
    pub fn centre_of_mass(&self) -> ([f64; 2], [f64; 2]) {
        let ch = &self.params.chain;
        let (mut p, mut v) = ([0.0; 2], [0.0; 2]);
        for leg in 0..self.model.n_legs() {
            let s: [f64; NS] =
                std::array::from_fn(|j| self.state[leg / 2][j].as_array_ref()[leg % 2]);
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
