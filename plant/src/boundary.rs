//! Step-boundary events of a block: a lane-parallel test of which legs can have one, then the
//! scalar events of `leg.rs` (7-9, 11-12) on those legs only.

use crate::block::{BlockMode, Kin};
use crate::lanes::splat;
use crate::leg::Params;
use crate::model::JointLevel;
use crate::simd::F;
use crate::state::BlockState;
use crate::state::{M, MV, Q, T, TV, V};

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
            let inside = splat(jp.half_gap).gt((m - t).abs());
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
