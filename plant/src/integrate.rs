//! Fixed-step integration (RK2 by default, RK4) with hybrid events at step boundaries.
//!
//! One step: (re)evaluate k1 where the held torque changed; the Runge-Kutta stages; the
//! guard on the candidate state; then one evaluation at the candidate state that runs the
//! events (contact latch/release, backlash impacts/engagement), fills the outputs and the
//! energies, and gives k1 of the next step. Nothing is committed unless all checks pass.
//! Legs are evaluated N at a time (`block.rs`), one SIMD lane each; `dispatch.rs` picks N.

use crate::block::{kinematics, rhs, BlockMode, Heun, Out};
use crate::blocks::{Blocks, Core};
use crate::body::Body;
use crate::boundary::candidates;
use crate::guard::{check_block, Divergence, Quantity};
use crate::lanes::Cache;
use crate::leg::events;
use crate::model::Integrator;
use crate::simd::F;
use crate::state::BlockState;
use crate::state::{E, NS, Q, V};

/// The rest offset of the edges between consecutive pairs (`Body::new`'s ladder; 0 without any).
pub(crate) fn ladder_rest(body: &Body) -> f64 {
    body.edges
        .iter()
        .find(|e| e.j == e.i + 2)
        .map_or(0.0, |e| e.rest[0])
}

/// Eq. (10) on the hips of `states` into `f` (per pair of legs, per axis); returns the body-damper power.
///
/// The ladder of `Body::new`: the rung inside each pair, and each pair to the next one on both
/// sides at once (rest offset one stroke pitch). Accumulation order and the power sum follow the
/// edge list of `Body::forces`, so the results are the same bits.
#[inline(always)]
fn body_forces<const N: usize>(
    body: &Body,
    rest: f64,
    states: &[BlockState<N>],
    f: &mut [[F<2>; 2]],
) -> f64 {
    let (k, b) = (body.stiffness, body.damping);
    // Field j of pair i (lanes 2i, 2i + 1 of the legs).
    let get = |i: usize, j: usize| {
        let (blk, o) = (2 * i / N, 2 * i % N);
        let x = &states[blk][j].0;
        F([x[o], x[o + 1]])
    };
    let swap = |x: F<2>| F([x.0[1], x.0[0]]);
    let zero = F::splat(0.0);
    let mut power = 0.0;
    for x in f.iter_mut() {
        *x = [zero; 2];
    }
    for i in 0..f.len() {
        let mut pw = [zero; 2];
        for a in 0..2 {
            let (q, v) = (get(i, Q + a), get(i, V + a));
            let dv = v - swap(v);
            let fa = (q - swap(q) - 0.0) * -k[a] - dv * b[a];
            f[i][a] += fa;
            pw[a] = dv * b[a] * dv;
        }
        power += pw[0].0[0];
        power += pw[1].0[0];
        if i + 1 < f.len() {
            let r = [rest, 0.0];
            for a in 0..2 {
                let dv = get(i, V + a) - get(i + 1, V + a);
                let fa = (get(i, Q + a) - get(i + 1, Q + a) - r[a]) * -k[a] - dv * b[a];
                f[i][a] += fa;
                f[i + 1][a] -= fa;
                pw[a] = dv * b[a] * dv;
            }
            for l in 0..2 {
                power += pw[0].0[l];
                power += pw[1].0[l];
            }
        }
    }
    power
}

/// The body forces of block `b` from the per-pair forces (a padding half mirrors the pair before it).
#[inline(always)]
fn block_force<const N: usize>(f: &[[F<2>; 2]], b: usize) -> [F<N>; 2] {
    let mut out = [F::<N>::splat(0.0); 2];
    for h in 0..N / 2 {
        let i = (b * N / 2 + h).min(f.len() - 1);
        for a in 0..2 {
            out[a].0[2 * h] = f[i][a].0[0];
            out[a].0[2 * h + 1] = f[i][a].0[1];
        }
    }
    out
}

/// Evaluates the right-hand side of every block at `states` into `k`; returns the body-damper power.
#[inline(always)]
fn stage<const N: usize, O: Out<N>>(
    core: &Core,
    states: &[BlockState<N>],
    bm: &[BlockMode<N>],
    cache: &mut [Cache<N>],
    f: &mut [[F<2>; 2]],
    k: impl Iterator<Item = O>,
) -> f64 {
    let power = body_forces(&core.body, core.body_rest, states, f);
    for (i, (((s, m), k), tr)) in states
        .iter()
        .zip(bm)
        .zip(k)
        .zip(cache.iter_mut())
        .enumerate()
    {
        let kin = kinematics(&core.params.chain, &core.consts, s, &mut tr.trig);
        rhs(
            &core.params,
            &core.consts,
            s,
            m,
            block_force(f, i),
            &kin,
            &mut tr.pow,
            k,
        );
    }
    power
}

/// `dst = base + h * k` for every block, but for the energy quadratures (no right-hand side reads them).
#[inline(always)]
fn axpy<const N: usize>(
    dst: &mut [BlockState<N>],
    base: &[BlockState<N>],
    h: f64,
    k: &[BlockState<N>],
) {
    for ((d, b), k) in dst.iter_mut().zip(base).zip(k) {
        for j in 0..E {
            d[j] = b[j] + k[j] * h;
        }
    }
}

/// Advances one step of 1 / f_sr; on divergence the state of the previous step stays.
#[inline(always)]
pub(crate) fn step<const N: usize>(core: &mut Core, bl: &mut Blocks<N>) -> Result<(), Divergence> {
    if core.any_dirty {
        refresh_dirty(core, bl);
    }
    let dt = core.dt;
    let Blocks {
        state,
        next,
        tmp,
        k,
        f_tmp,
        mode,
        cache,
        ..
    } = bl;
    let [k1, k2, k3, k4] = k;
    let body_diss_next = match core.integrator {
        Integrator::Rk2 => {
            axpy(tmp, state, dt, k1);
            let h = 0.5 * dt;
            // The second stage goes straight into `next`.
            let heun = next
                .iter_mut()
                .zip(state.iter())
                .zip(k1.iter())
                .map(|((next, state), k1)| Heun { next, state, k1, h });
            let p2 = stage(core, tmp, mode, cache, f_tmp, heun);
            core.body_diss + 0.5 * dt * (core.body_power + p2)
        }
        Integrator::Rk4 => {
            axpy(tmp, state, 0.5 * dt, k1);
            let p2 = stage(core, tmp, mode, cache, f_tmp, k2.iter_mut());
            axpy(tmp, state, 0.5 * dt, k2);
            let p3 = stage(core, tmp, mode, cache, f_tmp, k3.iter_mut());
            axpy(tmp, state, dt, k3);
            let p4 = stage(core, tmp, mode, cache, f_tmp, k4.iter_mut());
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
            core.body_diss + h * (core.body_power + 2.0 * (p2 + p3) + p4)
        }
    };
    let max_speed = core.model.plant.guard.max_joint_speed_rad_s;
    for (i, s) in bl.next.iter().enumerate() {
        check_block(s, max_speed, core.steps, N * i, bl.lanes(i))?;
    }
    if let Err(e) = finish_eval(core, bl) {
        // k[0] was overwritten by the failed evaluation: recompute it if stepping resumes.
        core.dirty.iter_mut().for_each(|d| *d = true);
        core.any_dirty = true;
        return Err(e);
    }
    core.body_diss = body_diss_next;
    commit(core, bl);
    core.steps += 1;
    Ok(())
}

/// Recomputes k1 for blocks whose held torque changed since the last evaluation.
#[inline(always)]
fn refresh_dirty<const N: usize>(core: &mut Core, bl: &mut Blocks<N>) {
    for i in 0..bl.state.len() {
        let legs = N * i..N * i + bl.lanes(i);
        if core.dirty[legs.clone()].iter().any(|d| *d) {
            let pm = Blocks::block_mode(bl.legs, &core.mode, i);
            bl.mode[i] = pm;
            // The kinematics at the current state are those of its last evaluation.
            let fb = block_force(&bl.f_body, i);
            rhs(
                &core.params,
                &core.consts,
                &bl.state[i],
                &pm,
                fb,
                &bl.aux[i].kin,
                &mut bl.cache[i].pow,
                &mut bl.k[0][i],
            );
            core.dirty[legs].iter_mut().for_each(|d| *d = false);
        }
    }
    core.any_dirty = false;
}

/// Evaluation at `next` with events, outputs, energies and k1 of the next step.
#[inline(always)]
pub(crate) fn finish_eval<const N: usize>(
    core: &mut Core,
    bl: &mut Blocks<N>,
) -> Result<(), Divergence> {
    core.body_power_next = body_forces(&core.body, core.body_rest, &bl.next, &mut bl.f_tmp);
    core.touched.clear();
    bl.remode.fill(false);
    let bound = core.model.plant.guard.max_penetration_m;
    let params = &core.params;
    for i in 0..bl.next.len() {
        let lanes = bl.lanes(i);
        let s = &mut bl.next[i];
        let aux = &mut bl.aux_next[i];
        aux.kin = kinematics(&params.chain, &core.consts, s, &mut bl.cache[i].trig);
        let kin = &aux.kin;
        let depth = -kin.foot[1];
        if depth.gt(F::splat(bound)).any() {
            if let Some(l) = (0..lanes).find(|&l| depth.0[l] > bound) {
                return Err(Divergence {
                    step: core.steps,
                    leg: N * i + l,
                    quantity: Quantity::Penetration,
                    value: depth.0[l],
                    bound,
                });
            }
        }
        let maybe = candidates(params, s, &bl.mode[i], kin);
        let mut changed = false;
        if maybe.any() {
            // Candidates of the step: legs whose modes `commit` takes from `mode_next`.
            for g in N * i..N * i + lanes {
                core.mode_next[g] = core.mode[g];
                core.touched.push(g);
            }
            for l in (0..lanes).filter(|&l| maybe.lane(l)) {
                let (foot, foot_vel) = (
                    [kin.foot[0].0[l], kin.foot[1].0[l]],
                    [kin.foot_vel[0].0[l], kin.foot_vel[1].0[l]],
                );
                changed |= events(params, s, l, &mut core.mode_next[N * i + l], foot, foot_vel);
            }
        }
        if changed {
            // Padding lanes mirror the last pair (same state, same modes).
            for l in lanes..N {
                for x in s.iter_mut() {
                    x.0[l] = x.0[l - 2];
                }
            }
            bl.mode_next[i] = Blocks::block_mode(bl.legs, &core.mode_next, i);
            bl.remode[i] = true;
        }
        let fb = block_force(&bl.f_tmp, i);
        aux.extra = rhs(
            params,
            &core.consts,
            s,
            if changed {
                &bl.mode_next[i]
            } else {
                &bl.mode[i]
            },
            fb,
            kin,
            &mut bl.cache[i].pow,
            &mut bl.k[0][i],
        );
    }
    Ok(())
}

/// Makes the candidate state current.
#[inline(always)]
pub(crate) fn commit<const N: usize>(core: &mut Core, bl: &mut Blocks<N>) {
    std::mem::swap(&mut bl.state, &mut bl.next);
    for &g in &core.touched {
        core.mode[g] = core.mode_next[g];
    }
    for (i, r) in bl.remode.iter().enumerate() {
        if *r {
            bl.mode[i] = bl.mode_next[i];
        }
    }
    std::mem::swap(&mut bl.aux, &mut bl.aux_next);
    std::mem::swap(&mut bl.f_body, &mut bl.f_tmp);
    core.body_power = core.body_power_next;
}
