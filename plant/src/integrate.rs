//! Fixed-step integration (RK2 by default, RK4) with hybrid events at step boundaries.
//!
//! One step: (re)evaluate k1 where the held torque changed; the Runge-Kutta stages; the
//! guard on the candidate state; then one evaluation at the candidate state that runs the
//! events (contact latch/release, backlash impacts/engagement), fills the outputs and the
//! energies, and gives k1 of the next step. Nothing is committed unless all checks pass.
//! Legs are evaluated two at a time (`pair.rs`), one SIMD lane each.

use crate::body::Body;
use crate::energy::{Dissipated, Energy};
use crate::guard::{check_pair, Divergence, Quantity};
use crate::lanes::F2;
use crate::leg::{events, LegOutputs, Params};
use crate::model::{EncoderSide, Integrator, JointLevel};
use crate::pair::{energy, kinematics, rhs, Aux, Consts, Extra, Kin, PairMode, PairState};
use crate::plant::Plant;
use crate::state::{LegMode, E, M, MV, NS, Q, V};
use std::sync::OnceLock;

/// Eq. (10) on the hips of `states` into `f` (per pair, per axis); returns the body-damper power.
///
/// The ladder of `Body::new`: the rung inside each pair, and each pair to the next one on both
/// sides at once (rest offset one stroke pitch). Accumulation order and the power sum follow the
/// edge list of `Body::forces`, so the results are the same bits.
#[inline(always)]
fn body_forces(body: &Body, states: &[PairState], f: &mut [[F2; 2]]) -> f64 {
    let (k, b) = (body.stiffness, body.damping);
    let rest = body
        .edges
        .iter()
        .find(|e| e.j == e.i + 2)
        .map_or(0.0, |e| e.rest[0]);
    let swap = |x: F2| {
        let a = x.to_array();
        F2::new([a[1], a[0]])
    };
    let zero = F2::splat(0.0);
    let mut power = 0.0;
    for x in f.iter_mut() {
        *x = [zero; 2];
    }
    for i in 0..states.len() {
        let s = &states[i];
        let mut pw = [zero; 2];
        for a in 0..2 {
            let dv = s[V + a] - swap(s[V + a]);
            let fa = (s[Q + a] - swap(s[Q + a]) - 0.0) * -k[a] - dv * b[a];
            f[i][a] += fa;
            pw[a] = dv * b[a] * dv;
        }
        power += pw[0].as_array_ref()[0];
        power += pw[1].as_array_ref()[0];
        if let Some(t) = states.get(i + 1) {
            let r = [rest, 0.0];
            for a in 0..2 {
                let dv = s[V + a] - t[V + a];
                let fa = (s[Q + a] - t[Q + a] - r[a]) * -k[a] - dv * b[a];
                f[i][a] += fa;
                f[i + 1][a] -= fa;
                pw[a] = dv * b[a] * dv;
            }
            for l in 0..2 {
                power += pw[0].as_array_ref()[l];
                power += pw[1].as_array_ref()[l];
            }
        }
    }
    power
}

/// The body forces of pair `i`.
#[inline(always)]
fn pair_force(f: &[[F2; 2]], i: usize) -> [F2; 2] {
    f[i]
}

/// Evaluates the right-hand side of every pair at `states` into `k`; returns the body-damper power.
#[inline(always)]
fn stage(
    p: &Params,
    c: &Consts,
    body: &Body,
    states: &[PairState],
    pm: &[PairMode],
    f: &mut [[F2; 2]],
    k: &mut [PairState],
) -> f64 {
    let power = body_forces(body, states, f);
    for (i, ((s, m), k)) in states.iter().zip(pm).zip(k.iter_mut()).enumerate() {
        let kin = kinematics(&p.chain, s);
        *k = rhs(p, c, s, m, pair_force(f, i), &kin).0;
    }
    power
}

/// `dst = base + h * k` for every pair.
#[inline(always)]
fn axpy(dst: &mut [PairState], base: &[PairState], h: f64, k: &[PairState]) {
    for ((d, b), k) in dst.iter_mut().zip(base).zip(k) {
        for j in 0..NS {
            d[j] = b[j] + k[j] * h;
        }
    }
}

impl Plant {
    /// Advances one step of 1 / f_sr; on divergence the state of the previous step stays.
    pub fn step(&mut self) -> Result<(), Divergence> {
        if self.any_dirty {
            self.refresh_dirty();
        }
        let dt = self.dt;
        let Plant {
            params,
            consts,
            body,
            state,
            next,
            tmp,
            k,
            f_tmp,
            pair_mode,
            ..
        } = self;
        let [k1, k2, k3, k4] = k;
        let body_diss_next = match self.integrator {
            Integrator::Rk2 => {
                axpy(tmp, state, dt, k1);
                let p2 = stage(params, consts, body, tmp, pair_mode, f_tmp, k2);
                let h = 0.5 * dt;
                for (((n, s), a), b) in next
                    .iter_mut()
                    .zip(state.iter())
                    .zip(k1.iter())
                    .zip(k2.iter())
                {
                    for j in 0..NS {
                        n[j] = s[j] + (a[j] + b[j]) * h;
                    }
                }
                self.body_diss + 0.5 * dt * (self.body_power[0] + p2)
            }
            Integrator::Rk4 => {
                axpy(tmp, state, 0.5 * dt, k1);
                let p2 = stage(params, consts, body, tmp, pair_mode, f_tmp, k2);
                axpy(tmp, state, 0.5 * dt, k2);
                let p3 = stage(params, consts, body, tmp, pair_mode, f_tmp, k3);
                axpy(tmp, state, dt, k3);
                let p4 = stage(params, consts, body, tmp, pair_mode, f_tmp, k4);
                let h = dt / 6.0;
                for ((((n, s), a), b), (c, d)) in next
                    .iter_mut()
                    .zip(state.iter())
                    .zip(k1.iter())
                    .zip(k2.iter())
                    .zip(k3.iter().zip(k4.iter()))
                {
                    for j in 0..NS {
                        n[j] = s[j] + (a[j] + (b[j] + c[j]) * 2.0 + d[j]) * h;
                    }
                }
                self.body_diss + h * (self.body_power[0] + 2.0 * (p2 + p3) + p4)
            }
        };
        let max_speed = self.model.plant.guard.max_joint_speed_rad_s;
        for (i, s) in self.next.iter().enumerate() {
            check_pair(s, max_speed, self.steps, 2 * i)?;
        }
        self.mode_next.copy_from_slice(&self.mode);
        if let Err(e) = self.finish_eval() {
            // k[0] was overwritten by the failed evaluation: recompute it if stepping resumes.
            self.dirty.iter_mut().for_each(|d| *d = true);
            self.any_dirty = true;
            return Err(e);
        }
        self.body_diss = body_diss_next;
        self.commit();
        self.steps += 1;
        Ok(())
    }

    /// Recomputes k1 for pairs whose held torque changed since the last evaluation.
    fn refresh_dirty(&mut self) {
        for i in 0..self.state.len() {
            if self.dirty[2 * i] || self.dirty[2 * i + 1] {
                let pm = PairMode::new(&self.mode[2 * i], &self.mode[2 * i + 1]);
                self.pair_mode[i] = pm;
                let s = &self.state[i];
                let kin = kinematics(&self.params.chain, s);
                let fb = pair_force(&self.f_body, i);
                self.k[0][i] = rhs(&self.params, &self.consts, s, &pm, fb, &kin).0;
                self.dirty[2 * i] = false;
                self.dirty[2 * i + 1] = false;
            }
        }
        self.any_dirty = false;
    }

    /// Evaluation at `next` with events, outputs, energies and k1 of the next step.
    pub(crate) fn finish_eval(&mut self) -> Result<(), Divergence> {
        let Plant {
            params,
            consts,
            body,
            next,
            k,
            f_tmp,
            mode_next,
            pair_mode,
            pair_mode_next,
            aux_next,
            ..
        } = self;
        self.body_power_next = body_forces(body, next, f_tmp);
        let bound = self.model.plant.guard.max_penetration_m;
        for i in 0..next.len() {
            let s = &mut next[i];
            let kin = kinematics(&params.chain, s);
            let (fa, fva) = (
                kin.foot.map(|x| x.to_array()),
                kin.foot_vel.map(|x| x.to_array()),
            );
            let mut changed = false;
            for l in 0..2 {
                let leg = 2 * i + l;
                let depth = -fa[1][l];
                if depth > bound {
                    return Err(Divergence {
                        step: self.steps,
                        leg,
                        quantity: Quantity::Penetration,
                        value: depth,
                        bound,
                    });
                }
                let foot = [fa[0][l], fa[1][l]];
                let foot_vel = [fva[0][l], fva[1][l]];
                changed |= events(params, s, l, &mut mode_next[leg], foot, foot_vel);
            }
            let pm = if changed {
                PairMode::new(&mode_next[2 * i], &mode_next[2 * i + 1])
            } else {
                pair_mode[i]
            };
            pair_mode_next[i] = pm;
            let (d, extra) = rhs(params, consts, s, &pm, pair_force(f_tmp, i), &kin);
            k[0][i] = d;
            aux_next[i] = Aux { kin, extra };
        }
        Ok(())
    }

    /// Makes the candidate state current.
    pub(crate) fn commit(&mut self) {
        std::mem::swap(&mut self.state, &mut self.next);
        std::mem::swap(&mut self.mode, &mut self.mode_next);
        std::mem::swap(&mut self.pair_mode, &mut self.pair_mode_next);
        std::mem::swap(&mut self.aux, &mut self.aux_next);
        self.out = OnceLock::new();
        self.energy = OnceLock::new();
        std::mem::swap(&mut self.f_body, &mut self.f_tmp);
        self.body_power[0] = self.body_power_next;
    }

    /// Sums the stored, dissipated and supplied energies at the current state.
    pub(crate) fn total_energy(&self) -> Energy {
        let states = &self.state;
        let body_diss = self.body_diss;
        let pos = |i: usize| {
            let (s, l) = (&states[i / 2], i % 2);
            [s[Q].as_array_ref()[l], s[Q + 1].as_array_ref()[l]]
        };
        let mut e = Energy {
            body_springs: self.body.energy(pos),
            ..Energy::default()
        };
        let mut d = Dissipated {
            body_dampers: body_diss,
            ..Dissipated::default()
        };
        let leg_energy = (0..states.len()).flat_map(|i| {
            let aux = &self.aux[i];
            energy(&self.params, &states[i], &aux.kin, &self.pair_mode[i])
        });
        for (le, m) in leg_energy.zip(&self.mode) {
            e.kinetic += le.kinetic;
            e.gravity += le.gravity;
            e.transmissions += le.transmissions;
            e.ground_springs += le.ground;
            d.backlash_impacts += m.event_loss[0];
            d.ground_events += m.event_loss[1];
            d.coulomb_slip += m.event_loss[2];
        }
        for (leg, _) in self.mode.iter().enumerate() {
            let (s, l) = (&states[leg / 2], leg % 2);
            let at = |j: usize| s[j].as_array_ref()[l];
            d.motor_friction += at(E);
            d.transmission_dampers += at(E + 1);
            d.ground_dampers += at(E + 2);
            e.actuator_work += at(E + 3);
        }
        e.dissipated = d;
        e
    }
}

/// The outputs of every leg at the current state of `p`.
pub(crate) fn outputs(p: &Plant) -> Vec<LegOutputs> {
    (0..p.mode.len())
        .map(|leg| {
            let (i, l) = (leg / 2, leg % 2);
            let aux = &p.aux[i];
            leg_outputs(
                &p.params,
                &p.state[i],
                l,
                &p.mode[leg],
                &aux.kin,
                &aux.extra,
            )
        })
        .collect()
}

/// The outputs of leg `l` of a pair at the evaluated state.
#[inline(always)]
fn leg_outputs(
    p: &Params,
    s: &PairState,
    l: usize,
    mode: &LegMode,
    kin: &Kin,
    x: &Extra,
) -> LegOutputs {
    let at = |j: usize| s[j].as_array_ref()[l];
    let lane = |v: F2| v.as_array_ref()[l];
    let pair = |v: [F2; 2]| [lane(v[0]), lane(v[1])];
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
