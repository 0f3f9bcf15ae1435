//! The plant: a validated [`Model`] plus the evolving data and the per-step outputs.

use crate::body::Body;
use crate::energy::Energy;
use crate::joint::saturate;
use crate::leg::{LegEnergy, LegOutputs, Params};
use crate::model::{Integrator, Model};
use crate::state::{initial_state, LegInit, LegMode, LegState};
use std::fmt;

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
    pub(crate) body: Body,
    pub(crate) integrator: Integrator,
    pub(crate) dt: f64,
    pub(crate) tau_max: f64,
    /// Current state, one per leg.
    pub(crate) state: Vec<LegState>,
    /// Candidate next state.
    pub(crate) next: Vec<LegState>,
    /// Stage state scratch.
    pub(crate) tmp: Vec<LegState>,
    /// Stage derivatives; k[0] is the derivative at `state` (valid unless `dirty`).
    pub(crate) k: [Vec<LegState>; 4],
    /// Body-damper power per stage [W].
    pub(crate) body_power: [f64; 4],
    pub(crate) body_power_next: f64,
    /// Body-damper dissipation so far [J].
    pub(crate) body_diss: f64,
    /// Body forces at the current state and scratch.
    pub(crate) f_body: Vec<[f64; 2]>,
    pub(crate) f_tmp: Vec<[f64; 2]>,
    pub(crate) mode: Vec<LegMode>,
    pub(crate) mode_next: Vec<LegMode>,
    pub(crate) dirty: Vec<bool>,
    pub(crate) any_dirty: bool,
    pub(crate) out: Vec<LegOutputs>,
    pub(crate) out_next: Vec<LegOutputs>,
    pub(crate) leg_energy: Vec<LegEnergy>,
    pub(crate) energy: Energy,
    pub(crate) steps: u64,
}

impl Plant {
    /// Starts the plant from one [`LegInit`] per leg (motor and output angles = link angles).
    ///
    /// A foot already below y = 0 starts in contact, its touchdown point latched at its x.
    pub fn new(model: Model, init: &[LegInit]) -> Result<Plant, InitError> {
        let n = model.n_legs();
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
        let state: Vec<LegState> = init.iter().map(initial_state).collect();
        let zero = vec![[0.0; crate::state::NS]; n];
        let mut p = Plant {
            params: Params::new(&model),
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
            f_body: vec![[0.0; 2]; n],
            f_tmp: vec![[0.0; 2]; n],
            mode: vec![LegMode::new(); n],
            mode_next: vec![LegMode::new(); n],
            dirty: vec![false; n],
            any_dirty: false,
            out: vec![LegOutputs::default(); n],
            out_next: vec![LegOutputs::default(); n],
            leg_energy: vec![LegEnergy::default(); n],
            energy: Energy::default(),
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
        p.energy = p.total_energy(&p.mode, &p.state, p.body_diss);
        Ok(p)
    }

    /// Sets the torque command tau_C of `leg` (0-based), held until changed; eq. (7) is applied inside.
    ///
    /// An out-of-range leg index is ignored; a non-finite command is applied as 0 and flagged saturated.
    pub fn set_torque_command(&mut self, leg: usize, tau: [f64; 2]) {
        let Some(m) = self.mode.get_mut(leg) else {
            return;
        };
        if m.cmd == tau {
            return;
        }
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
        &self.out[leg]
    }

    /// Outputs of all legs.
    pub fn legs(&self) -> &[LegOutputs] {
        &self.out
    }

    /// Energies at the end of the last step.
    pub fn energy(&self) -> &Energy {
        &self.energy
    }

    /// Backlash gear modes of `leg` (for tests and logs).
    pub fn gear(&self, leg: usize) -> [crate::state::Gear; 2] {
        self.mode[leg].gear
    }

    /// Transmission output angles and speeds of `leg` (level 3; for tests and logs).
    pub fn transmission(&self, leg: usize) -> ([f64; 2], [f64; 2]) {
        use crate::state::{T, TV};
        let s = &self.state[leg];
        ([s[T], s[T + 1]], [s[TV], s[TV + 1]])
    }

    /// Total mass of the robot [kg].
    pub fn total_mass(&self) -> f64 {
        self.params.chain.mass * self.model.n_legs() as f64
    }

    /// Centre of mass position [m] and velocity [m/s] of the whole robot.
    pub fn centre_of_mass(&self) -> ([f64; 2], [f64; 2]) {
        let ch = &self.params.chain;
        let (mut p, mut v) = ([0.0; 2], [0.0; 2]);
        for s in &self.state {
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
