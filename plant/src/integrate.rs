//! Fixed-step integration (RK2 by default, RK4) with hybrid events at step boundaries.
//!
//! One step: (re)evaluate k1 where the held torque changed; the Runge-Kutta stages; the
//! guard on the candidate state; then one evaluation at the candidate state that runs the
//! events (contact latch/release, backlash impacts/engagement), fills the outputs and the
//! energies, and gives k1 of the next step. Nothing is committed unless all checks pass.

use crate::body::Body;
use crate::energy::{Dissipated, Energy};
use crate::guard::{check, Divergence, Quantity};
use crate::leg::{eval, LegEnergy, LegOutputs, Params};
use crate::model::Integrator;
use crate::plant::Plant;
use crate::state::{LegMode, LegState, E, NS};

/// Evaluates the right-hand side of every leg at `states` into `k`; returns the body-damper power.
#[inline(always)]
fn stage(
    p: &Params,
    body: &Body,
    states: &mut [LegState],
    modes: &mut [LegMode],
    f: &mut [[f64; 2]],
    k: &mut [LegState],
) -> f64 {
    let power = body.forces(
        |i| ([states[i][0], states[i][1]], [states[i][4], states[i][5]]),
        f,
    );
    let mut out = LegOutputs::default();
    let mut en = LegEnergy::default();
    for (((s, m), f), k) in states
        .iter_mut()
        .zip(modes.iter_mut())
        .zip(f.iter())
        .zip(k.iter_mut())
    {
        *k = eval::<false>(p, s, m, *f, &mut out, &mut en);
    }
    power
}

/// `dst = base + h * k` for every leg.
#[inline(always)]
fn axpy(dst: &mut [LegState], base: &[LegState], h: f64, k: &[LegState]) {
    for ((d, b), k) in dst.iter_mut().zip(base).zip(k) {
        for j in 0..NS {
            d[j] = b[j] + h * k[j];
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
            body,
            state,
            next,
            tmp,
            k,
            f_tmp,
            mode,
            ..
        } = self;
        let [k1, k2, k3, k4] = k;
        let body_diss_next = match self.integrator {
            Integrator::Rk2 => {
                axpy(tmp, state, dt, k1);
                let p2 = stage(params, body, tmp, mode, f_tmp, k2);
                let h = 0.5 * dt;
                for (((n, s), a), b) in next
                    .iter_mut()
                    .zip(state.iter())
                    .zip(k1.iter())
                    .zip(k2.iter())
                {
                    for j in 0..NS {
                        n[j] = s[j] + h * (a[j] + b[j]);
                    }
                }
                self.body_diss + 0.5 * dt * (self.body_power[0] + p2)
            }
            Integrator::Rk4 => {
                axpy(tmp, state, 0.5 * dt, k1);
                let p2 = stage(params, body, tmp, mode, f_tmp, k2);
                axpy(tmp, state, 0.5 * dt, k2);
                let p3 = stage(params, body, tmp, mode, f_tmp, k3);
                axpy(tmp, state, dt, k3);
                let p4 = stage(params, body, tmp, mode, f_tmp, k4);
                let h = dt / 6.0;
                for ((((n, s), a), b), (c, d)) in next
                    .iter_mut()
                    .zip(state.iter())
                    .zip(k1.iter())
                    .zip(k2.iter())
                    .zip(k3.iter().zip(k4.iter()))
                {
                    for j in 0..NS {
                        n[j] = s[j] + h * (a[j] + 2.0 * (b[j] + c[j]) + d[j]);
                    }
                }
                self.body_diss + h * (self.body_power[0] + 2.0 * (p2 + p3) + p4)
            }
        };
        let max_speed = self.model.plant.guard.max_joint_speed_rad_s;
        for (leg, s) in self.next.iter().enumerate() {
            check(s, max_speed, self.steps, leg)?;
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
        self.energy = self.total_energy(&self.mode, &self.state, self.body_diss);
        Ok(())
    }

    /// Recomputes k1 for legs whose held torque changed since the last evaluation.
    fn refresh_dirty(&mut self) {
        let mut out = LegOutputs::default();
        let mut en = LegEnergy::default();
        for i in 0..self.state.len() {
            if self.dirty[i] {
                self.k[0][i] = eval::<false>(
                    &self.params,
                    &mut self.state[i],
                    &mut self.mode[i],
                    self.f_body[i],
                    &mut out,
                    &mut en,
                );
                self.dirty[i] = false;
            }
        }
        self.any_dirty = false;
    }

    /// Evaluation at `next` with events, outputs, energies and k1 of the next step.
    pub(crate) fn finish_eval(&mut self) -> Result<(), Divergence> {
        let Plant {
            params,
            body,
            next,
            k,
            f_tmp,
            mode_next,
            out_next,
            leg_energy,
            ..
        } = self;
        self.body_power_next = body.forces(
            |i| ([next[i][0], next[i][1]], [next[i][4], next[i][5]]),
            f_tmp,
        );
        let bound = self.model.plant.guard.max_penetration_m;
        for i in 0..next.len() {
            k[0][i] = eval::<true>(
                params,
                &mut next[i],
                &mut mode_next[i],
                f_tmp[i],
                &mut out_next[i],
                &mut leg_energy[i],
            );
            let depth = -out_next[i].foot[1];
            if depth > bound {
                return Err(Divergence {
                    step: self.steps,
                    leg: i,
                    quantity: Quantity::Penetration,
                    value: depth,
                    bound,
                });
            }
        }
        Ok(())
    }

    /// Makes the candidate state current.
    pub(crate) fn commit(&mut self) {
        std::mem::swap(&mut self.state, &mut self.next);
        std::mem::swap(&mut self.mode, &mut self.mode_next);
        std::mem::swap(&mut self.out, &mut self.out_next);
        std::mem::swap(&mut self.f_body, &mut self.f_tmp);
        self.body_power[0] = self.body_power_next;
    }

    /// Sums the stored, dissipated and supplied energies.
    pub(crate) fn total_energy(
        &self,
        modes: &[LegMode],
        states: &[LegState],
        body_diss: f64,
    ) -> Energy {
        let mut e = Energy {
            body_springs: self.body.energy(|i| [states[i][0], states[i][1]]),
            ..Energy::default()
        };
        let mut d = Dissipated {
            body_dampers: body_diss,
            ..Dissipated::default()
        };
        for ((le, m), s) in self.leg_energy.iter().zip(modes).zip(states) {
            e.kinetic += le.kinetic;
            e.gravity += le.gravity;
            e.transmissions += le.transmissions;
            e.ground_springs += le.ground;
            d.motor_friction += s[E];
            d.transmission_dampers += s[E + 1];
            d.ground_dampers += s[E + 2];
            e.actuator_work += s[E + 3];
            d.backlash_impacts += m.event_loss[0];
            d.ground_events += m.event_loss[1];
            d.coulomb_slip += m.event_loss[2];
        }
        e.dissipated = d;
        e
    }
}
