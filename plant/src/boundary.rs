//! Step-boundary events of a block: a lane-parallel test of which legs can have one, then the
//! scalar events of `leg.rs` (7-9, 11-12) on those legs only.

use crate::block::{BlockMode, Kin};
use crate::lanes::splat;
use crate::leg::Params;
use crate::model::JointLevel;
use crate::simd::F;
use crate::state::BlockState;
use crate::state::{M, MV, Q, T, TV, V};

/// Lanes where joint j's free gear may close its gap within a step of `h` seconds from `s0` to
/// `s1`: the Bernstein control points of the gap's cubic Hermite interpolant beyond the start
/// (`joint::gap_closure`) reach the wall. A clear lane cannot close (engaged gears never do).
#[inline(always)]
pub fn closure_candidates<const N: usize>(
    p: &Params,
    s0: &BlockState<N>,
    s1: &BlockState<N>,
    pm: &BlockMode<N>,
    h: f64,
) -> [F<N>; 2] {
    let mut out = [F::splat(0.0); 2];
    for (j, o) in out.iter_mut().enumerate() {
        let wall = splat(p.joints[j].wall);
        let g0 = s0[M + j] - s0[T + j];
        let g1 = s1[M + j] - s1[T + j];
        let b1 = g0 + (s0[MV + j] - s0[TV + j]) * (h / 3.0);
        let b2 = g1 - (s1[MV + j] - s1[TV + j]) * (h / 3.0);
        let reach = b1.abs().fast_max(b2.abs()).fast_max(g1.abs());
        *o = reach.ge(wall).and(pm.engaged[j].not());
    }
    out
}

/// Lanes where `leg::events` may change something; a clear lane is certain to be left alone.
///
/// Per gear the same operations as `leg::events` and `joint::gear_event` decide: free inside the
/// dead zone, or engaged with a contact torque of its side, is no event; contact toggles when the
/// foot crosses y = 0; the Coulomb limit is checked on every leg in contact.
#[inline(always)]
pub fn candidates<const N: usize>(
    p: &Params,
    s: &BlockState<N>,
    pm: &BlockMode<N>,
    kin: &Kin<N>,
) -> F<N> {
    let zero = splat(0.0);
    let fy = kin.foot[1];
    let no_contact = pm.contact.not();
    let mut maybe = no_contact.and(zero.gt(fy)).or(pm.contact.and(fy.gt(zero)));
    if p.ground.coulomb.is_some() {
        maybe = maybe.or(pm.contact);
    }
    if p.level == JointLevel::Backlash {
        for j in 0..2 {
            let jp = &p.joints[j];
            let (m, t) = (s[M + j], s[T + j]);
            let inside = splat(jp.wall).gt((m - t).abs());
            let eng = pm.engaged[j];
            let (th, thd) = (s[Q + 2 + j], s[V + 2 + j]);
            let tau_t = (t - th) * jp.k_t + (s[TV + j] - thd) * jp.b_t;
            let drive = pm.tau_m[j] - s[MV + j] * jp.b_m;
            let lambda = (drive * jp.j_t + tau_t * jp.j_m) * jp.inv_j_sum;
            let releases = zero.gt(lambda * pm.side[j]);
            let quiet = inside.and(eng.not()).or(eng.and(releases.not()));
            maybe = maybe.or(quiet.not());
        }
    }
    maybe
}
