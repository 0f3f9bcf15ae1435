//! The plant's data: the lane-independent part (`Core`) and the per-block SIMD state (`Blocks<N>`).
//!
//! Leg `g` is lane `g % N` of block `g / N`. When N does not divide the leg count (N = 8 with
//! n = 6, ...) the last block's upper lanes pad: they mirror the last pair (same state, modes
//! and forces, so the same bits) and are never read back.

use crate::block::{energy, Aux, BlockMode, Consts, Extra, Kin};
use crate::body::Body;
use crate::energy::{Dissipated, Energy};
use crate::lanes::Cache;
use crate::leg::{LegOutputs, Params};
use crate::model::{EncoderSide, Integrator, JointLevel, Model};
use crate::simd::F;
use crate::state::BlockState;
use crate::state::{LegMode, LegState, E, M, MV, NS, Q, V};

/// The leg lane `g` holds: itself, or for a padding lane the same side of the last pair.
#[inline(always)]
fn mirror(n: usize, g: usize) -> usize {
    if g < n {
        g
    } else {
        n - 2 + g % 2
    }
}

/// Everything of the plant that does not depend on the lane width.
#[derive(Debug, Clone)]
pub(crate) struct Core {
    pub(crate) model: Model,
    pub(crate) params: Params,
    pub(crate) consts: Consts,
    pub(crate) body: Body,
    /// Rest offset of the ladder's edges between pairs (`integrate::ladder_rest`).
    pub(crate) body_rest: f64,
    pub(crate) integrator: Integrator,
    pub(crate) dt: f64,
    pub(crate) tau_max: f64,
    /// Body-damper power at the current state and at the candidate [W].
    pub(crate) body_power: f64,
    pub(crate) body_power_next: f64,
    /// Body-damper dissipation so far [J].
    pub(crate) body_diss: f64,
    pub(crate) mode: Vec<LegMode>,
    /// Modes after the events of the candidate step, valid for the legs in `touched`.
    pub(crate) mode_next: Vec<LegMode>,
    pub(crate) touched: Vec<usize>,
    pub(crate) dirty: Vec<bool>,
    pub(crate) any_dirty: bool,
    pub(crate) steps: u64,
    /// (Sub)steps committed: one per plant step plus one per backlash gap closure located.
    pub(crate) substeps: u64,
    /// Flows of the free backlash gears over one plant step and over `flows_h` seconds
    /// (`joint::GearFlows`, per joint; the latter for the parts of a step cut at a closure).
    pub(crate) flows_dt: [crate::joint::GearFlows; 2],
    pub(crate) flows: [crate::joint::GearFlows; 2],
    pub(crate) flows_h: f64,
    /// (leg, joint) of the gears whose gap closure ends the current (sub)step.
    pub(crate) hits: Vec<(usize, usize)>,
    /// Leg modes and body energies at the start of a step that is being cut (restored on divergence).
    pub(crate) saved_mode: Vec<LegMode>,
    pub(crate) saved_body: [f64; 2],
}

/// The integrated state and its by-products, N legs per block.
#[derive(Debug, Clone)]
pub(crate) struct Blocks<const N: usize> {
    /// Number of legs (the lanes beyond it pad).
    pub(crate) legs: usize,
    /// Current state.
    pub(crate) state: Vec<BlockState<N>>,
    /// Candidate next state.
    pub(crate) next: Vec<BlockState<N>>,
    /// Stage state scratch.
    pub(crate) tmp: Vec<BlockState<N>>,
    /// Stage derivatives; k[0] is the derivative at `state` (valid unless dirty).
    pub(crate) k: [Vec<BlockState<N>>; 4],
    /// Body forces per pair of legs at the current state and scratch.
    pub(crate) f_body: Vec<[F<2>; 2]>,
    pub(crate) f_tmp: Vec<[F<2>; 2]>,
    /// Leg modes as lane vectors, per block.
    pub(crate) mode: Vec<BlockMode<N>>,
    /// Lane modes after the events, valid where `remode` is set.
    pub(crate) mode_next: Vec<BlockMode<N>>,
    pub(crate) remode: Vec<bool>,
    /// Kinematics and torque terms of the last evaluation (the outputs are built from them).
    pub(crate) aux: Vec<Aux<N>>,
    pub(crate) aux_next: Vec<Aux<N>>,
    /// Reference angles and depths of the lane kernels, per block (caches of pure values).
    pub(crate) cache: Vec<Cache<N>>,
    /// The start of a step that is being cut at gap closures: state, k1, lane modes, by-products
    /// and body forces, restored if a later part of the step diverges.
    pub(crate) saved: Saved<N>,
}

/// What `Blocks::save` keeps (the buffers are reused from step to step).
#[derive(Debug, Clone, Default)]
pub(crate) struct Saved<const N: usize> {
    state: Vec<BlockState<N>>,
    k1: Vec<BlockState<N>>,
    mode: Vec<BlockMode<N>>,
    aux: Vec<Aux<N>>,
    f_body: Vec<[F<2>; 2]>,
}

impl<const N: usize> Blocks<N> {
    /// From one state per leg (an even number) and the leg modes.
    pub(crate) fn new(legs: &[LegState], mode: &[LegMode]) -> Blocks<N> {
        let n = legs.len();
        let nb = n.div_ceil(N);
        let state: Vec<BlockState<N>> = (0..nb)
            .map(|b| {
                std::array::from_fn(|j| F(std::array::from_fn(|l| legs[mirror(n, N * b + l)][j])))
            })
            .collect();
        let zero = vec![[F::splat(0.0); NS]; nb];
        let mut bl = Blocks {
            legs: n,
            next: state.clone(),
            tmp: state.clone(),
            state,
            k: [zero.clone(), zero.clone(), zero.clone(), zero],
            f_body: vec![[F::splat(0.0); 2]; n / 2],
            f_tmp: vec![[F::splat(0.0); 2]; n / 2],
            mode: Vec::with_capacity(nb),
            mode_next: Vec::new(),
            remode: vec![false; nb],
            aux: vec![Aux::default(); nb],
            aux_next: vec![Aux::default(); nb],
            cache: vec![Cache::default(); nb],
            saved: Saved::default(),
        };
        bl.mode = (0..nb).map(|b| Self::block_mode(n, mode, b)).collect();
        bl.mode_next.clone_from(&bl.mode);
        bl
    }

    /// Keeps the current state (and its by-products) in `saved`, with the leg modes in `core`.
    pub(crate) fn save(&mut self, core: &mut Core) {
        let s = &mut self.saved;
        s.state.clone_from(&self.state);
        s.k1.clone_from(&self.k[0]);
        s.mode.clone_from(&self.mode);
        s.aux.clone_from(&self.aux);
        s.f_body.clone_from(&self.f_body);
        core.saved_mode.clone_from(&core.mode);
        core.saved_body = [core.body_power, core.body_diss];
    }

    /// Goes back to what `save` kept.
    pub(crate) fn restore(&mut self, core: &mut Core) {
        let s = &self.saved;
        self.state.clone_from(&s.state);
        self.k[0].clone_from(&s.k1);
        self.mode.clone_from(&s.mode);
        self.aux.clone_from(&s.aux);
        self.f_body.clone_from(&s.f_body);
        core.mode.clone_from(&core.saved_mode);
        [core.body_power, core.body_diss] = core.saved_body;
    }

    /// Real legs in block `b`.
    #[inline(always)]
    pub(crate) fn lanes(&self, b: usize) -> usize {
        (self.legs - N * b).min(N)
    }

    /// The lane modes of block `b` from the leg modes (padding lanes mirror).
    #[inline(always)]
    pub(crate) fn block_mode(n: usize, mode: &[LegMode], b: usize) -> BlockMode<N> {
        BlockMode::new(std::array::from_fn(|l| {
            let g = N * b + l;
            &mode[mirror(n, g)]
        }))
    }

    /// Field `j` of leg `leg` in the current state.
    #[inline(always)]
    pub(crate) fn at(&self, leg: usize, j: usize) -> f64 {
        self.state[leg / N][j].0[leg % N]
    }

    /// Stored, dissipated and supplied energies at the current state.
    pub(crate) fn total_energy(&self, core: &Core) -> Energy {
        let pos = |g: usize| [self.at(g, Q), self.at(g, Q + 1)];
        let mut e = Energy {
            body_springs: core.body.energy(pos),
            ..Energy::default()
        };
        let mut d = Dissipated {
            body_dampers: core.body_diss,
            ..Dissipated::default()
        };
        let leg_energy = (0..self.state.len()).flat_map(|i| {
            let aux = &self.aux[i];
            energy(&core.params, &self.state[i], &aux.kin, &self.mode[i])
                .into_iter()
                .take(self.lanes(i))
        });
        for (le, m) in leg_energy.zip(&core.mode) {
            e.kinetic += le.kinetic;
            e.gravity += le.gravity;
            e.transmissions += le.transmissions;
            e.ground_springs += le.ground;
            d.backlash_impacts += m.event_loss[0];
            d.ground_events += m.event_loss[1];
            d.coulomb_slip += m.event_loss[2];
        }
        for g in 0..core.mode.len() {
            d.motor_friction += self.at(g, E);
            d.transmission_dampers += self.at(g, E + 1);
            d.ground_dampers += self.at(g, E + 2);
            e.actuator_work += self.at(g, E + 3);
        }
        e.dissipated = d;
        e
    }

    /// Leg `g`'s joint sensor at the current state: the encoder angles
    /// [rad] and their rates [rad/s] (hip, knee), read from the state alone.
    pub(crate) fn encoder(&self, core: &Core, g: usize) -> ([f64; 2], [f64; 2]) {
        let s = &self.state[g / N];
        let at = |j: usize| s[j].0[g % N];
        match (core.params.encoder, core.params.level) {
            (EncoderSide::Motor, level) if level != JointLevel::Ideal => {
                ([at(M), at(M + 1)], [at(MV), at(MV + 1)])
            }
            _ => ([at(Q + 2), at(Q + 3)], [at(V + 2), at(V + 3)]),
        }
    }

    /// Leg `g`'s ground force on the foot [N] (x, y) at the current state,
    /// as its outputs give it, without building them.
    #[inline]
    pub(crate) fn ground_force(&self, g: usize) -> [f64; 2] {
        let fg = &self.aux[g / N].extra.fg;
        [fg[0].0[g % N], fg[1].0[g % N]]
    }

    /// The outputs of every leg at the current state.
    pub(crate) fn outputs(&self, core: &Core) -> Vec<LegOutputs> {
        (0..self.legs)
            .map(|g| {
                let aux = &self.aux[g / N];
                leg_outputs(
                    &core.params,
                    &self.state[g / N],
                    g % N,
                    &core.mode[g],
                    &aux.kin,
                    &aux.extra,
                )
            })
            .collect()
    }
}

/// The outputs of lane `l` of a block at the evaluated state.
fn leg_outputs<const N: usize>(
    p: &Params,
    s: &BlockState<N>,
    l: usize,
    mode: &LegMode,
    kin: &Kin<N>,
    x: &Extra<N>,
) -> LegOutputs {
    let at = |j: usize| s[j].0[l];
    let lane = |v: F<N>| v.0[l];
    let pair = |v: [F<N>; 2]| [lane(v[0]), lane(v[1])];
    let th = [at(Q + 2), at(Q + 3)];
    let thd = [at(V + 2), at(V + 3)];
    let (motor, motor_dot) = match p.level {
        JointLevel::Ideal => (th, thd),
        _ => ([at(M), at(M + 1)], [at(MV), at(MV + 1)]),
    };
    LegOutputs {
        theta: th,
        theta_dot: thd,
        theta_ddot: [lane(x.qdd[2]), lane(x.qdd[3])],
        motor,
        motor_dot,
        encoder: match p.encoder {
            EncoderSide::Link => th,
            EncoderSide::Motor => motor,
        },
        hip: [at(Q), at(Q + 1)],
        hip_vel: [at(V), at(V + 1)],
        hip_acc: [lane(x.qdd[0]), lane(x.qdd[1])],
        foot: pair(kin.foot),
        foot_vel: pair(kin.foot_vel),
        ground_force: pair(x.fg),
        contact: mode.contact,
        tau_cmd: mode.cmd,
        tau_motor: mode.tau_m,
        saturated: mode.saturated,
        tau_inertial: pair(x.inertial),
        tau_coriolis: pair(x.coriolis),
        tau_gravity: pair(x.gravity),
        backlash_impacts: mode.impacts,
    }
}
