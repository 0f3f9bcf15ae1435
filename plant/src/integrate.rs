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
use crate::boundary::{candidates, closure_candidates};
use crate::guard::{check_block, Divergence, Quantity};
use crate::joint::{gap_closure, GearFlows};
use crate::kernels::Kernels;
use crate::lanes::splat;
use crate::lanes::Cache;
use crate::leg::events;
use crate::leg::Params;
use crate::model::{ImpactInertia, Integrator, JointLevel};
use crate::simd::F;
use crate::state::{BlockState, E, M, MV, NS, Q, T, TV, V};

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
///
/// `HOT`: the stage every step takes (RK2's), with the kinematics and eq. (6) inlined; the
/// other stages call them (`kernels`), so that the step's code stays small.
#[inline(always)]
fn stage<const N: usize, const HOT: bool, O: Out<N>>(
    core: &Core,
    states: &[BlockState<N>],
    bm: &[BlockMode<N>],
    cache: &mut [Cache<N>],
    f: &mut [[F<2>; 2]],
    k: impl Iterator<Item = O>,
    kn: impl Kernels<N>,
) -> f64 {
    let power = body_forces(&core.body, core.body_rest, states, f);
    for (i, (((s, m), k), tr)) in states
        .iter()
        .zip(bm)
        .zip(k)
        .zip(cache.iter_mut())
        .enumerate()
    {
        if HOT {
            let kin = kinematics(&core.params.chain, &core.consts, s, &mut tr.trig);
            let fb = block_force(f, i);
            rhs(&core.params, &core.consts, s, m, fb, &kin, &mut tr.pow, k);
        } else {
            kn.stage(
                &core.params,
                &core.consts,
                s,
                m,
                block_force(f, i),
                &mut tr.trig,
                &mut tr.pow,
                k,
            );
        }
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

/// ETD2RK's first stage for the free backlash gears of a block (`joint::GearFlows`): their motor
/// and output fields of the stage state `tmp` become the exact flow over `h` from `s0` of their
/// own linear dynamics, with the forcing held at its start.
#[inline(always)]
fn gear_stage<const N: usize>(
    p: &Params,
    fl: &[GearFlows; 2],
    s0: &BlockState<N>,
    pm: &BlockMode<N>,
    tmp: &mut BlockState<N>,
) {
    for j in 0..2 {
        let (jp, f) = (&p.joints[j], &fl[j]);
        let free = pm.engaged[j].not();
        if !free.any() {
            continue;
        }
        let (m, mv, t, tv) = (s0[M + j], s0[MV + j], s0[T + j], s0[TV + j]);
        let link = s0[Q + 2 + j] * jp.k_t + s0[V + 2 + j] * jp.b_t;
        let (mo, ou) = (&f.motor, &f.output);
        let n_m = pm.tau_m[j] * jp.inv_j_m;
        let n_t = link * jp.inv_j_t;
        let m1 = m + mv * mo.e[0][1] + n_m * mo.p1[0];
        let mv1 = mv * mo.e[1][1] + n_m * mo.p1[1];
        let t1 = t * ou.e[0][0] + tv * ou.e[0][1] + n_t * ou.p1[0];
        let tv1 = t * ou.e[1][0] + tv * ou.e[1][1] + n_t * ou.p1[1];
        tmp[M + j] = free.blend(m1, tmp[M + j]);
        tmp[MV + j] = free.blend(mv1, tmp[MV + j]);
        tmp[T + j] = free.blend(t1, tmp[T + j]);
        tmp[TV + j] = free.blend(tv1, tmp[TV + j]);
    }
}

/// ETD2RK's second stage for the free backlash gears of a block: the output takes the correction
/// for the forcing's change over the step (the motor's forcing is constant: its stage is exact),
/// and the gears' energy quadratures are replaced by exact or balanced values: actuator work
/// tau_m (theta_m1 - theta_m0); motor friction from the motor's own balance; transmission
/// damping from the output's balance with the link work of the Heun stages, so that the ledger
/// closes however coarsely the step resolves the gear.
#[inline(always)]
fn gear_finish<const N: usize>(
    p: &Params,
    fl: &[GearFlows; 2],
    h: f64,
    s0: &BlockState<N>,
    pm: &BlockMode<N>,
    tmp: &BlockState<N>,
    s1: &mut BlockState<N>,
) {
    let half = 0.5 * h;
    let zero = splat::<N>(0.0);
    for j in 0..2 {
        let (jp, f) = (&p.joints[j], &fl[j]);
        let free = pm.engaged[j].not();
        if !free.any() {
            continue;
        }
        let link = |s: &BlockState<N>| s[Q + 2 + j] * jp.k_t + s[V + 2 + j] * jp.b_t;
        let dl = link(tmp) - link(s0);
        let tau_m = pm.tau_m[j];
        // What Heun booked for this gear over the stages.
        let (mv0, mvs) = (s0[MV + j], tmp[MV + j]);
        let heun_act = (mv0 + mvs) * tau_m * half;
        let heun_mot = (mv0 * mv0 + mvs * mvs) * jp.b_m * half;
        let rel = |s: &BlockState<N>, t: F<N>, tv: F<N>| (t - s[Q + 2 + j], tv - s[V + 2 + j]);
        let (e0, w0) = rel(s0, s0[T + j], s0[TV + j]);
        let (es, ws) = rel(tmp, tmp[T + j], tmp[TV + j]);
        let heun_tr = (w0 * w0 + ws * ws) * jp.b_t * half;
        let torque = |e: F<N>, w: F<N>| e * jp.k_t + w * jp.b_t;
        let to_link = (torque(e0, w0) * s0[V + 2 + j] + torque(es, ws) * tmp[V + 2 + j]) * half;
        let motor_ke = |v: F<N>| v * v * (0.5 * jp.j_m);
        let stored = |e: F<N>, tv: F<N>| (tv * tv * jp.j_t + e * e * jp.k_t) * 0.5;
        let ou = &f.output;
        let dn = dl * jp.inv_j_t;
        let t1 = tmp[T + j] + dn * ou.p2[0];
        let tv1 = tmp[TV + j] + dn * ou.p2[1];
        let (m1, mv1) = (tmp[M + j], tmp[MV + j]);
        let work = (m1 - s0[M + j]) * tau_m;
        // The free motor's flow is exact: its friction from its own balance.
        let mot = work - (motor_ke(mv1) - motor_ke(mv0));
        let (e1, _) = rel(s1, t1, tv1);
        let tr = stored(e0, s0[TV + j]) - stored(e1, tv1) - to_link;
        s1[M + j] = free.blend(m1, s1[M + j]);
        s1[MV + j] = free.blend(mv1, s1[MV + j]);
        s1[T + j] = free.blend(t1, s1[T + j]);
        s1[TV + j] = free.blend(tv1, s1[TV + j]);
        s1[E] += free.blend(mot - heun_mot, zero);
        s1[E + 1] += free.blend(tr - heun_tr, zero);
        s1[E + 3] += free.blend(work - heun_act, zero);
    }
}

/// The Runge-Kutta stages of a (sub)step of `h` seconds from `state` (whose derivative is `k[0]`)
/// into `next`; returns the body-damper dissipation at its end. `HOT`: the trial of every step
/// (RK2's stage inlined, see `stage`), not a re-trial up to a located closure.
#[inline(always)]
fn trial<const N: usize, const HOT: bool>(
    core: &mut Core,
    bl: &mut Blocks<N>,
    h: f64,
    kn: impl Kernels<N>,
) -> f64 {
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
    match core.integrator {
        Integrator::Rk2 => {
            axpy(tmp, state, h, k1);
            // Free backlash gears take the exact flow of their own dynamics (ETD2RK).
            let etd = core.params.level == JointLevel::Backlash;
            if etd {
                if h != core.dt && core.flows_h != h {
                    core.flows_h = h;
                    core.flows = core.params.joints.map(|j| GearFlows::new(&j, h));
                }
                let fl = if h == core.dt {
                    &core.flows_dt
                } else {
                    &core.flows
                };
                for ((t, s), m) in tmp.iter_mut().zip(state.iter()).zip(mode.iter()) {
                    gear_stage(&core.params, fl, s, m, t);
                }
            }
            let half = 0.5 * h;
            // The second stage goes straight into `next`.
            let heun =
                next.iter_mut()
                    .zip(state.iter())
                    .zip(k1.iter())
                    .map(|((next, state), k1)| Heun {
                        next,
                        state,
                        k1,
                        h: half,
                    });
            let p2 = stage::<N, HOT, _>(core, tmp, mode, cache, f_tmp, heun, kn);
            if etd {
                let fl = if h == core.dt {
                    &core.flows_dt
                } else {
                    &core.flows
                };
                let blocks = next
                    .iter_mut()
                    .zip(state.iter())
                    .zip(mode.iter())
                    .zip(tmp.iter());
                for (((n, s), m), t) in blocks {
                    gear_finish(&core.params, fl, h, s, m, t, n);
                }
            }
            core.body_diss + 0.5 * h * (core.body_power + p2)
        }
        Integrator::Rk4 => {
            axpy(tmp, state, 0.5 * h, k1);
            let p2 = stage::<N, false, _>(core, tmp, mode, cache, f_tmp, k2.iter_mut(), kn);
            axpy(tmp, state, 0.5 * h, k2);
            let p3 = stage::<N, false, _>(core, tmp, mode, cache, f_tmp, k3.iter_mut(), kn);
            axpy(tmp, state, h, k3);
            let p4 = stage::<N, false, _>(core, tmp, mode, cache, f_tmp, k4.iter_mut(), kn);
            let h6 = h / 6.0;
            for ((((n, s), a), b), (c, d)) in next
                .iter_mut()
                .zip(state.iter())
                .zip(k1.iter())
                .zip(k2.iter())
                .zip(k3.iter().zip(k4.iter()))
            {
                for j in 0..NS {
                    n[j] = s[j] + (a[j] + (b[j] + c[j]) * 2.0 + d[j]) * h6;
                }
            }
            core.body_diss + h6 * (core.body_power + 2.0 * (p2 + p3) + p4)
        }
    }
}

/// Sub-steps one plant step may take at backlash gap closures; beyond, the rest of the step is
/// taken whole with its events at its end (the behaviour before closures were located).
pub(crate) const MAX_SUBSTEPS: u32 = 256;

/// The earliest gap closure of a free gear in the trial from `state` to `next` over `h`: its
/// fraction of `h`, with the (leg, joint) closing then in `core.hits`.
#[inline(always)]
fn first_closure<const N: usize>(core: &mut Core, bl: &Blocks<N>, h: f64) -> Option<f64> {
    let mut first: Option<f64> = None;
    core.hits.clear();
    for i in 0..bl.state.len() {
        let (s0, s1, pm) = (&bl.state[i], &bl.next[i], &bl.mode[i]);
        if pm.engaged[0].and(pm.engaged[1]).all() {
            continue;
        }
        let maybe = closure_candidates(&core.params, s0, s1, pm, h);
        if !(maybe[0].any() || maybe[1].any()) {
            continue;
        }
        for (j, mj) in maybe.iter().enumerate() {
            for l in (0..bl.lanes(i)).filter(|&l| mj.lane(l)) {
                let g = |s: &BlockState<N>, a: usize, b: usize| s[a].0[l] - s[b].0[l];
                let Some(x) = gap_closure(
                    g(s0, M + j, T + j),
                    g(s0, MV + j, TV + j),
                    g(s1, M + j, T + j),
                    g(s1, MV + j, TV + j),
                    h,
                    core.params.joints[j].wall,
                ) else {
                    continue;
                };
                let leg = N * i + l;
                match first {
                    Some(f) if x > f => {}
                    Some(f) if x == f => core.hits.push((leg, j)),
                    _ => {
                        first = Some(x);
                        core.hits.clear();
                        core.hits.push((leg, j));
                    }
                }
            }
        }
    }
    first
}

/// How far a located closure may end from the wall, relative to h/2.
const CLOSURE_TOL: f64 = 1e-6;

/// Where the gears of `core.hits` end the trial relative to their wall: the largest
/// (|gap| - wall) / (h/2), positive beyond the wall.
#[inline(never)]
fn closure_miss<const N: usize>(core: &Core, bl: &Blocks<N>) -> f64 {
    core.hits
        .iter()
        .map(|&(leg, j)| {
            let s = &bl.next[leg / N];
            let gap = s[M + j].0[leg % N] - s[T + j].0[leg % N];
            let jp = &core.params.joints[j];
            (gap.abs() - jp.wall) / jp.half_gap
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The divergence guard on every block of the candidate state.
#[inline(always)]
fn guard<const N: usize>(core: &Core, bl: &Blocks<N>) -> Result<(), Divergence> {
    let max_speed = core.model.plant.guard.max_joint_speed_rad_s;
    for (i, s) in bl.next.iter().enumerate() {
        check_block(s, max_speed, core.steps, N * i, bl.lanes(i))?;
    }
    Ok(())
}

/// Advances one step of 1 / f_sr; on divergence the state of the previous step stays.
///
/// With backlash, a step whose trial closes a free gear's gap is cut at the earliest closure
/// (`joint::gap_closure`): the stages are redone up to it, the impact (or engagement) applied
/// there, and the rest of the step taken the same way, up to `MAX_SUBSTEPS` cuts.
#[inline(always)]
pub(crate) fn step<const N: usize>(
    core: &mut Core,
    bl: &mut Blocks<N>,
    kn: impl Kernels<N>,
) -> Result<(), Divergence> {
    if core.any_dirty {
        refresh_dirty(core, bl, kn);
    }
    let locate = core.params.level == JointLevel::Backlash;
    let mut left = core.dt;
    let mut cuts = 0;
    loop {
        let mut diss = trial::<N, true>(core, bl, left, kn);
        let mut h = left;
        let mut r = guard(core, bl);
        core.hits.clear();
        if r.is_ok() && locate && cuts < MAX_SUBSTEPS {
            if let Some(mut s) = first_closure(core, bl, left) {
                if cuts == 0 {
                    bl.save(core);
                }
                cuts += 1;
                // Redo the stages up to the closure; where the gap then ends beyond the wall,
                // locate again within the shorter step; short of it, take the step without the
                // impact (the next one finds the closure closer).
                let mut tries = 0;
                while s < 1.0 - 1e-12 && r.is_ok() {
                    h *= s;
                    diss = trial::<N, false>(core, bl, h, kn);
                    r = guard(core, bl);
                    let miss = closure_miss(core, bl);
                    if miss > CLOSURE_TOL && tries < 8 {
                        tries += 1;
                        match first_closure(core, bl, h) {
                            Some(x) => s = x,
                            None => break,
                        }
                    } else {
                        if miss < -CLOSURE_TOL {
                            core.hits.clear();
                        }
                        break;
                    }
                }
            }
        }
        // No closure here: it would not inherit the AVX2 target feature of the entry point.
        if r.is_ok() {
            r = finish_eval(core, bl, kn);
        }
        core.hits.clear();
        if let Err(e) = r {
            if cuts > 0 {
                bl.restore(core);
            }
            // k[0] was overwritten by the failed evaluation: recompute it if stepping resumes.
            core.dirty.iter_mut().for_each(|d| *d = true);
            core.any_dirty = true;
            return Err(e);
        }
        core.body_diss = diss;
        commit(core, bl);
        core.substeps += 1;
        if h == left {
            break;
        }
        left -= h;
    }
    core.steps += 1;
    Ok(())
}

/// Recomputes k1 for blocks whose held torque changed since the last evaluation.
#[inline(always)]
fn refresh_dirty<const N: usize>(core: &mut Core, bl: &mut Blocks<N>, kn: impl Kernels<N>) {
    for i in 0..bl.state.len() {
        let legs = N * i..N * i + bl.lanes(i);
        if core.dirty[legs.clone()].iter().any(|d| *d) {
            let pm = Blocks::block_mode(bl.legs, &core.mode, i);
            bl.mode[i] = pm;
            // The kinematics are found again from the state: the same bits as those of its
            // last evaluation (a lane's sine does not depend on the cache).
            let fb = block_force(&bl.f_body, i);
            let cache = &mut bl.cache[i];
            kn.stage(
                &core.params,
                &core.consts,
                &bl.state[i],
                &pm,
                fb,
                &mut cache.trig,
                &mut cache.pow,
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
    kn: impl Kernels<N>,
) -> Result<(), Divergence> {
    core.body_power_next = body_forces(&core.body, core.body_rest, &bl.next, &mut bl.f_tmp);
    core.touched.clear();
    bl.remode.fill(false);
    let bound = core.model.plant.guard.max_penetration_m;
    let params = &core.params;
    // A link-pair impact changes the chain's speeds: then kinematics, body forces and k1 again.
    let link_pair = params.impact_inertia == ImpactInertia::Link;
    let mut chain_moved = false;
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
        // Gears whose gap closure ends this (sub)step (`first_closure`).
        let hits = &core.hits;
        if maybe.any() || hits.iter().any(|&(g, _)| g / N == i) {
            let hit = |l: usize| [0, 1].map(|j| hits.contains(&(N * i + l, j)));
            // Candidates of the step: legs whose modes `commit` takes from `mode_next`.
            for g in N * i..N * i + lanes {
                core.mode_next[g] = core.mode[g];
                core.touched.push(g);
            }
            for l in (0..lanes).filter(|&l| maybe.lane(l) || hit(l).contains(&true)) {
                let (foot, foot_vel) = (
                    [kin.foot[0].0[l], kin.foot[1].0[l]],
                    [kin.foot_vel[0].0[l], kin.foot_vel[1].0[l]],
                );
                let mode = &mut core.mode_next[N * i + l];
                changed |= events(params, s, l, mode, foot, foot_vel, hit(l));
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
            if link_pair {
                aux.kin = kn.kinematics(&params.chain, &core.consts, s, &mut bl.cache[i].trig);
                chain_moved = true;
            }
        }
        if !chain_moved {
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
                &aux.kin,
                &mut bl.cache[i].pow,
                &mut bl.k[0][i],
            );
        }
    }
    if chain_moved {
        // Hip speeds may have changed: the body forces, then every block's k1.
        core.body_power_next = body_forces(&core.body, core.body_rest, &bl.next, &mut bl.f_tmp);
        for i in 0..bl.next.len() {
            let fb = block_force(&bl.f_tmp, i);
            let aux = &mut bl.aux_next[i];
            aux.extra = kn.rhs(
                params,
                &core.consts,
                &bl.next[i],
                if bl.remode[i] {
                    &bl.mode_next[i]
                } else {
                    &bl.mode[i]
                },
                fb,
                &aux.kin,
                &mut bl.cache[i].pow,
                &mut bl.k[0][i],
            );
        }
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
