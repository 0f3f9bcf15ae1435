//! Joint actuators and transmissions, eq. (7-9), three levels of detail.

use crate::model::{JointLevel, Model};
use crate::state::Gear;

/// Constants of one joint (hip or knee).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointParams {
    /// Motor inertia J_m [kg m^2].
    pub j_m: f64,
    /// Motor friction B_m [N m s/rad].
    pub b_m: f64,
    /// Transmission stiffness K_T [N m/rad].
    pub k_t: f64,
    /// Transmission damping B_T [N m s/rad].
    pub b_t: f64,
    /// Transmission output inertia J_T [kg m^2].
    pub j_t: f64,
    /// Half the dead-zone width, h/2 [rad].
    pub half_gap: f64,
    /// Where the gear counts as at a wall: |theta_m - theta_T| >= h/2 (1 - 1e-9) [rad] (the motor
    /// angle is put on the wall at each contact; the margin absorbs its rounding).
    pub wall: f64,
    /// Restitution epsilon.
    pub restitution: f64,
    /// 1 / J_m.
    pub inv_j_m: f64,
    /// 1 / J_T.
    pub inv_j_t: f64,
    /// 1 / (J_m + J_T).
    pub inv_j_sum: f64,
}

impl JointParams {
    /// Joint `j` (0 hip, 1 knee) of `model`.
    pub fn new(model: &Model, j: usize) -> JointParams {
        let p = &model.joint;
        let (j_m, j_t) = (p.motor_inertia[j], p.transmission_inertia[j]);
        JointParams {
            j_m,
            b_m: p.motor_friction[j],
            k_t: p.transmission_stiffness[j],
            b_t: p.transmission_damping[j],
            j_t,
            half_gap: 0.5 * p.backlash_rad[j],
            wall: 0.5 * p.backlash_rad[j] * (1.0 - 1e-9),
            restitution: p.restitution[j],
            inv_j_m: 1.0 / j_m,
            inv_j_t: 1.0 / j_t,
            inv_j_sum: 1.0 / (j_m + j_t),
        }
    }
}

/// Eq. (7): tau_m = clamp(tau_C, -tau_max, tau_max); a non-finite command gives 0.
#[inline]
pub fn saturate(tau_c: f64, tau_max: f64) -> (f64, bool) {
    if !tau_c.is_finite() {
        return (0.0, true);
    }
    let t = tau_c.clamp(-tau_max, tau_max);
    (t, t != tau_c)
}

/// Rates of one joint's actuator side for one evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct JointRates {
    /// Torque on the link [N m].
    pub tau_link: f64,
    /// Motor acceleration theta_m''.
    pub motor_acc: f64,
    /// Transmission output acceleration theta_T''.
    pub trans_acc: f64,
    /// Motor friction power B_m theta_m'^2 [W].
    pub p_motor: f64,
    /// Transmission damper power [W].
    pub p_trans: f64,
    /// Actuator power tau_m times the driven speed [W].
    pub p_act: f64,
}

/// Actuator-side rates for `level`: link angle/speed `th, thd`, motor `m, mv`, output `t, tv`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn rates(
    level: JointLevel,
    p: &JointParams,
    gear: Gear,
    tau_m: f64,
    th: f64,
    thd: f64,
    m: f64,
    mv: f64,
    t: f64,
    tv: f64,
) -> JointRates {
    match level {
        JointLevel::Ideal => JointRates {
            tau_link: tau_m,
            p_act: tau_m * thd,
            ..JointRates::default()
        },
        JointLevel::Flexible => {
            // Eq. (8): J_m m'' + B_m m' + tau_T = tau_m, tau_T = K_T (m - th) + B_T (m' - th').
            let dv = mv - thd;
            let tau_t = p.k_t * (m - th) + p.b_t * dv;
            JointRates {
                tau_link: tau_t,
                motor_acc: (tau_m - p.b_m * mv - tau_t) * p.inv_j_m,
                trans_acc: 0.0,
                p_motor: p.b_m * mv * mv,
                p_trans: p.b_t * dv * dv,
                p_act: tau_m * mv,
            }
        }
        JointLevel::Backlash => {
            // Eq. (9): the output T drives the link through K_T, B_T; the gap passes torque only engaged.
            let dv = tv - thd;
            let tau_t = p.k_t * (t - th) + p.b_t * dv;
            let drive = tau_m - p.b_m * mv;
            let (ma, ta) = match gear {
                Gear::Free => (drive * p.inv_j_m, -tau_t * p.inv_j_t),
                Gear::Engaged(_) => {
                    let a = (drive - tau_t) * p.inv_j_sum;
                    (a, a)
                }
            };
            JointRates {
                tau_link: tau_t,
                motor_acc: ma,
                trans_acc: ta,
                p_motor: p.b_m * mv * mv,
                p_trans: p.b_t * dv * dv,
                p_act: tau_m * mv,
            }
        }
    }
}

/// Eq. (9b, 9c) with the inertia pair (J_m, J_T): velocities after an impact.
///
/// Momentum J_m v_m + J_T v_T is conserved; the relative velocity reverses times epsilon.
#[inline]
pub fn impact(p: &JointParams, v_m: f64, v_t: f64) -> (f64, f64) {
    let (jm, jt, e) = (p.j_m, p.j_t, p.restitution);
    let v_t_new = (v_t * (jt - e * jm) + v_m * jm * (1.0 + e)) * p.inv_j_sum;
    let v_m_new = (v_t * jt * (1.0 + e) + v_m * (jm - e * jt)) * p.inv_j_sum;
    (v_m_new, v_t_new)
}

/// Eq. (9b, 9c) as an impulse: the generalized impulse P [N m s] the motor (J_m) passes to the
/// link-side body (inertia `j_b`) when they collide at relative speed `rel` = v_m - v_b with
/// restitution `e`: P = (1 + e) rel J_m j_b / (J_m + j_b). The motor's speed changes by -P / J_m,
/// the link side's by P / j_b; momentum is conserved, the relative speed becomes -e rel and the
/// kinetic energy falls by exactly (1 - e^2) mu rel^2 / 2, mu = J_m j_b / (J_m + j_b).
#[inline]
pub fn impact_impulse(j_m: f64, j_b: f64, e: f64, rel: f64) -> f64 {
    (1.0 + e) * rel * (j_m * j_b / (j_m + j_b))
}

/// Contact torque between motor and output while engaged (positive pushes the output forward).
#[inline]
pub fn contact_torque(p: &JointParams, tau_m: f64, mv: f64, tau_t: f64) -> f64 {
    (p.j_t * (tau_m - p.b_m * mv) + p.j_m * tau_t) * p.inv_j_sum
}

/// Outcome of the gear check at a (sub)step boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearEvent {
    /// New gear mode.
    pub gear: Gear,
    /// An impact happened.
    pub impact: bool,
    /// Generalized impulse passed from the motor to the link side [N m s] (0 without contact):
    /// the caller applies P / j_b to the output (done here) and, for the link pair, to the chain.
    pub impulse: f64,
    /// The gear is in contact at a wall (impact or engagement): the motor angle belongs on it,
    /// theta_m = theta_T + side h/2 (side +1 or -1; 0 when not in contact).
    pub wall_side: f64,
}

/// Backlash logic of one gear at a (sub)step boundary, eq. (9b, 9c); `tau_t` is the link-side
/// transmission torque, `gap` = theta_m - theta_T, `j_b` the link-side inertia of the impact pair
/// (J_T, or J_T plus the link's, see `joint.impact_inertia`), `hit` that the step was cut at this
/// gear's gap closure (`gap_closure`).
///
/// Free at the wall (`hit`, or |gap| >= the wall) and approaching: an impact; the pair engages
/// (plastic: common velocity) when the rebound would be slower than `engage_speed`, a physical
/// threshold independent of the step (no Zeno chatter: the rebounds of a pair pressed together
/// shrink geometrically, each one located in time, until they fall below it). A closing slower
/// than `engage_speed` engages without counting as an impact. Engaged: separate when the contact
/// torque changes sign. Free inside the dead zone, or separating: nothing.
#[allow(clippy::too_many_arguments)]
pub fn gear_event(
    p: &JointParams,
    gear: Gear,
    tau_m: f64,
    tau_t: f64,
    engage_speed: f64,
    j_b: f64,
    hit: bool,
    gap: f64,
    mv: &mut f64,
    tv: &mut f64,
) -> GearEvent {
    let none = |gear| GearEvent {
        gear,
        impact: false,
        impulse: 0.0,
        wall_side: 0.0,
    };
    match gear {
        Gear::Engaged(side) => {
            let lambda = contact_torque(p, tau_m, *mv, tau_t);
            if lambda * f64::from(side) < 0.0 {
                none(Gear::Free)
            } else {
                none(gear)
            }
        }
        Gear::Free => {
            if !hit && gap.abs() < p.wall {
                return none(gear);
            }
            let rel = *mv - *tv;
            // The wall the gap is at; a zero gap (h = 0) closes on the side it moves to.
            let side: f64 = if gap > 0.0 || (gap == 0.0 && rel > 0.0) {
                1.0
            } else {
                -1.0
            };
            if rel * side <= 0.0 {
                // Separating (the step after an impact) or at rest against the wall.
                return none(gear);
            }
            let (e, gear) = if p.restitution * rel.abs() < engage_speed {
                (0.0, Gear::Engaged(side as i8))
            } else {
                (p.restitution, gear)
            };
            let impulse = impact_impulse(p.j_m, j_b, e, rel);
            *mv -= impulse * p.inv_j_m;
            *tv += impulse / j_b;
            if e == 0.0 {
                // Plastic: exactly one speed (the rounding of the two updates may differ).
                *mv = *tv;
            }
            GearEvent {
                gear,
                // A closing slower than the engagement speed is a (re-)engagement, not an impact:
                // a pair whose contact torque hovers about zero touches and parts at ever smaller
                // speeds, a count no step could converge.
                impact: rel.abs() >= engage_speed,
                impulse,
                wall_side: side,
            }
        }
    }
}

/// First closure of the gap within a (sub)step: the fraction s in (0, 1] of the step at which
/// |gap| first reaches `wall` from inside while growing, or `None`.
///
/// The gap theta_m - theta_T is interpolated by the cubic Hermite polynomial of its values
/// (`g0`, `g1`) and rates (`d0`, `d1` = theta_m' - theta_T') at the ends of the step of `h`
/// seconds: in Bernstein form its control points are g0, g0 + h d0 / 3, g1 - h d1 / 3, g1. If
/// none of the last three reaches the wall the curve cannot cross it outward (variation
/// diminishing: at most one sign change, the inward one from a start at the wall). Otherwise
/// the cubic is split at its extrema and each rising piece is bisected (60 halvings).
pub fn gap_closure(g0: f64, d0: f64, g1: f64, d1: f64, h: f64, wall: f64) -> Option<f64> {
    let b = [g0, g0 + d0 * h / 3.0, g1 - d1 * h / 3.0, g1];
    let mut first: Option<f64> = None;
    for side in [1.0, -1.0] {
        let f = b.map(|x| side * x - wall);
        if f[1] < 0.0 && f[2] < 0.0 && f[3] < 0.0 {
            continue;
        }
        let at = |s: f64| {
            let u = 1.0 - s;
            f[0] * u * u * u + 3.0 * f[1] * s * u * u + 3.0 * f[2] * s * s * u + f[3] * s * s * s
        };
        // f'(s) / 3 = qa s^2 + qb s + qc.
        let (a, bb, c) = (f[1] - f[0], f[2] - f[1], f[3] - f[2]);
        let (qa, qb, qc) = (a - 2.0 * bb + c, 2.0 * (bb - a), a);
        let mut cuts = [0.0, 1.0, 1.0, 1.0];
        let mut n = 1;
        let mut push = |s: f64| {
            if s > 0.0 && s < 1.0 {
                cuts[n] = s;
                n += 1;
            }
        };
        if qa.abs() > 1e-300 {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc > 0.0 {
                let sq = disc.sqrt();
                // The stable pair of roots of the quadratic.
                let q = -0.5 * (qb + qb.signum() * sq);
                let (r1, r2) = (q / qa, if q != 0.0 { qc / q } else { 0.0 });
                let (lo, hi) = if r1 < r2 { (r1, r2) } else { (r2, r1) };
                push(lo);
                push(hi);
            }
        } else if qb != 0.0 {
            push(-qc / qb);
        }
        cuts[n] = 1.0;
        for k in 0..n {
            let (mut lo, mut hi) = (cuts[k], cuts[k + 1]);
            if !(at(lo) < 0.0 && at(hi) >= 0.0) {
                continue;
            }
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if at(mid) < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            first = Some(first.map_or(hi, |s: f64| s.min(hi)));
            break;
        }
    }
    first
}

/// The exact flow over a step of `h` of y' = A y + e2 n (y = [angle, speed], n a forcing on the
/// speed), as used by ETD2RK (Cox and Matthews 2002): y(h) = E y0 + p1 n0 when n is constant,
/// and the second stage adds p2 (n_end - n0) when n varies linearly over the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flow2 {
    /// E = exp(A h).
    pub e: [[f64; 2]; 2],
    /// h phi_1(A h) e2.
    pub p1: [f64; 2],
    /// h phi_2(A h) e2.
    pub p2: [f64; 2],
}

type M2 = [[f64; 2]; 2];

fn mul2(a: &M2, b: &M2) -> M2 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j]))
}

/// The coefficients 1/k!, 1/(k+1)!, 1/(k+2)! of the series of exp, phi_1 and phi_2 for k =
/// 0..TERMS, each from the one before by one division (as a loop would find them, so the same
/// bits), found once at compile time rather than at every call.
const fn series_factors<const TERMS: usize>() -> [[f64; 3]; TERMS] {
    let mut t = [[0.0; 3]; TERMS];
    let mut f = [1.0, 1.0, 0.5];
    let mut k = 0;
    while k < TERMS {
        t[k] = f;
        let kf = k as f64;
        f = [f[0] / (kf + 1.0), f[1] / (kf + 2.0), f[2] / (kf + 3.0)];
        k += 1;
    }
    t
}

/// The scalar series' coefficients (`C::phis`: |z|^18 / 18! < 1e-21 at |z| < 1/2).
const PHI_SERIES: [[f64; 3]; 18] = series_factors();

/// The matrix series' coefficients (`Flow2::taylor`, k = 0..=20).
const TAYLOR_SERIES: [[f64; 3]; 21] = series_factors();

/// A complex number for the eigenvalues of a 2x2 flow (plain IEEE operations).
#[derive(Debug, Clone, Copy)]
struct C(f64, f64);

impl C {
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    fn abs(self) -> f64 {
        // Not `hypot` (libm): a branch on it must not depend on the platform.
        (self.0 * self.0 + self.1 * self.1).sqrt()
    }
    fn exp(self) -> C {
        let r = crate::fastmath::exp(self.0);
        let (s, c) = crate::fastmath::sin_cos(self.1);
        C(r * c, r * s)
    }
    /// (exp z, phi_1 z, phi_2 z): series below |z| = 1/2, else phi_1 = (e^z - 1)/z, phi_2 = (phi_1 - 1)/z.
    fn phis(self) -> [C; 3] {
        if self.abs() < 0.5 {
            // Sum z^k / (k + i)! for i = 0, 1, 2 (PHI_SERIES).
            let mut out = [C(0.0, 0.0); 3];
            let mut pow = C(1.0, 0.0);
            for f in PHI_SERIES {
                for (o, fi) in out.iter_mut().zip(f) {
                    *o = o.add(C(pow.0 * fi, pow.1 * fi));
                }
                pow = pow.mul(self);
            }
            return out;
        }
        let e = self.exp();
        let p1 = e.sub(C(1.0, 0.0)).div(self);
        let p2 = p1.sub(C(1.0, 0.0)).div(self);
        [e, p1, p2]
    }
}

impl Flow2 {
    /// The flow of `a` over `h`. With distinct eigenvalues lambda_1, lambda_2 of A (|lambda_1 -
    /// lambda_2| h >= 1e-3) each function f of A h is alpha_0 I + alpha_1 A h with alpha_1 =
    /// (f(mu_1) - f(mu_2)) / (mu_1 - mu_2), alpha_0 = (mu_1 f(mu_2) - mu_2 f(mu_1)) / (mu_1 - mu_2),
    /// mu = lambda h (Sylvester). Otherwise (near-critical damping, tiny steps) Taylor series of
    /// exp, phi_1, phi_2 at A h / 2^s with |A h / 2^s| <= 1/2, then s doublings: exp(2Z) =
    /// exp(Z)^2, phi_1(2Z) = phi_1(Z) (exp(Z) + I) / 2, phi_2(2Z) = (2 phi_2(Z) + phi_1(Z)^2) / 4.
    /// Plain IEEE operations and the `fastmath` kernels (no libm): the same bits on every processor.
    pub fn new(a: M2, h: f64) -> Flow2 {
        let half_tr = 0.5 * (a[0][0] + a[1][1]);
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let disc = half_tr * half_tr - det;
        let (l1, l2) = if disc >= 0.0 {
            let r = disc.sqrt();
            (C(half_tr + r, 0.0), C(half_tr - r, 0.0))
        } else {
            let r = (-disc).sqrt();
            (C(half_tr, r), C(half_tr, -r))
        };
        let (m1, m2) = (C(l1.0 * h, l1.1 * h), C(l2.0 * h, l2.1 * h));
        let z: M2 = a.map(|r| r.map(|x| x * h));
        let [e, p1, p2] = if m1.sub(m2).abs() >= 1e-3 {
            let (f1, f2) = (m1.phis(), m2.phis());
            let dm = m1.sub(m2);
            std::array::from_fn(|i| {
                let a1 = f1[i].sub(f2[i]).div(dm).0;
                let a0 = m1.mul(f2[i]).sub(m2.mul(f1[i])).div(dm).0;
                std::array::from_fn(|r| {
                    std::array::from_fn(|c| a1 * z[r][c] + if r == c { a0 } else { 0.0 })
                })
            })
        } else {
            Flow2::taylor(z)
        };
        Flow2 {
            e,
            p1: [p1[0][1] * h, p1[1][1] * h],
            p2: [p2[0][1] * h, p2[1][1] * h],
        }
    }

    /// exp, phi_1, phi_2 of `z` by scaled Taylor series and doublings (see `new`), on the balanced
    /// D^-1 z D, D = diag(1, d), |z'_01| = |z'_10| (an angle-speed matrix is far from balanced:
    /// its norm in SI units is not the size of its eigenvalues).
    fn taylor(z: M2) -> [M2; 3] {
        let d = if z[0][1] != 0.0 && z[1][0] != 0.0 {
            (z[1][0] / z[0][1]).abs().sqrt()
        } else {
            1.0
        };
        let mut z = [[z[0][0], z[0][1] * d], [z[1][0] / d, z[1][1]]];
        let norm = |m: &M2| (m[0][0].abs() + m[0][1].abs()).max(m[1][0].abs() + m[1][1].abs());
        let mut s = 0;
        while norm(&z) > 0.5 && s < 60 {
            z = z.map(|r| r.map(|x| x * 0.5));
            s += 1;
        }
        let eye: M2 = [[1.0, 0.0], [0.0, 1.0]];
        let (mut e, mut p1, mut p2) = ([[0.0; 2]; 2], [[0.0; 2]; 2], [[0.0; 2]; 2]);
        let mut pow = eye;
        for f in TAYLOR_SERIES {
            for i in 0..2 {
                for j in 0..2 {
                    e[i][j] += pow[i][j] * f[0];
                    p1[i][j] += pow[i][j] * f[1];
                    p2[i][j] += pow[i][j] * f[2];
                }
            }
            pow = mul2(&pow, &z);
        }
        for _ in 0..s {
            let q = mul2(&p1, &p1);
            p2 =
                std::array::from_fn(|i| std::array::from_fn(|j| (2.0 * p2[i][j] + q[i][j]) * 0.25));
            let ei: M2 = std::array::from_fn(|i| std::array::from_fn(|j| e[i][j] + eye[i][j]));
            p1 = mul2(&p1, &ei).map(|r| r.map(|x| x * 0.5));
            e = mul2(&e, &e);
        }
        [e, p1, p2].map(|m| [[m[0][0], m[0][1] / d], [m[1][0] * d, m[1][1]]])
    }
}

/// The flows of a free backlash gear over `h`: the motor [theta_m, theta_m'] under its friction
/// (eq. 9a; forcing tau_m / J_m) and the transmission output [theta_T, theta_T'] on its spring and
/// damper to the link (forcing (K_T theta + B_T theta') / J_T).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearFlows {
    /// Motor flow.
    pub motor: Flow2,
    /// Output flow.
    pub output: Flow2,
}

impl GearFlows {
    /// For joint `p` over `h` seconds.
    pub fn new(p: &JointParams, h: f64) -> GearFlows {
        GearFlows {
            motor: Flow2::new([[0.0, 1.0], [0.0, -p.b_m * p.inv_j_m]], h),
            output: Flow2::new([[0.0, 1.0], [-p.k_t * p.inv_j_t, -p.b_t * p.inv_j_t]], h),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_flows_match_the_taylor_series() {
        // Under- and over-damped oscillators, near-critical damping, a motor, steps 1e-9..2e-4 s.
        let cases: [M2; 5] = [
            [[0.0, 1.0], [-3.2e8, -3.2e4]],
            [[0.0, 1.0], [-5.33e7, -5.33e3]],
            [[0.0, 1.0], [-1.0e6, -2.0e3 * (1.0 + 1e-7)]],
            [[0.0, 1.0], [-1.0e6, -1.0e5]],
            [[0.0, 1.0], [0.0, -1.6e4]],
        ];
        for a in cases {
            for h in [1e-9, 3.7e-7, 1e-5, 2.5e-5, 5e-5, 2e-4] {
                let f = Flow2::new(a, h);
                let [e, p1, p2] = Flow2::taylor(a.map(|r| r.map(|x| x * h)));
                let close = |x: f64, y: f64, scale: f64| (x - y).abs() <= 1e-12 * scale;
                for i in 0..2 {
                    for j in 0..2 {
                        let ok = close(f.e[i][j], e[i][j], e[i][j].abs() + 1e-3);
                        assert!(ok, "{a:?} {h}: e {:?} vs {:?}", f.e, e);
                    }
                    let s1 = p1[i][1].abs() * h + h * h;
                    let ok = close(f.p1[i], p1[i][1] * h, s1);
                    assert!(ok, "{a:?} {h} p1 {:?} vs {}", f.p1, p1[i][1] * h);
                    let s2 = p2[i][1].abs() * h + h * h;
                    let ok = close(f.p2[i], p2[i][1] * h, s2);
                    assert!(ok, "{a:?} {h} p2 {:?} vs {}", f.p2, p2[i][1] * h);
                }
            }
        }
    }

    #[test]
    fn the_motor_flow_is_exact() {
        // theta_m'' = -beta theta_m' + n: theta_m' = n / beta + (v0 - n / beta) e^(-beta t).
        let (beta, n, v0, h) = (1.6e4, 3.0e5, -2.0, 5e-5);
        let f = Flow2::new([[0.0, 1.0], [0.0, -beta]], h);
        let v = f.e[1][1] * v0 + f.p1[1] * n;
        let want = n / beta + (v0 - n / beta) * (-beta * h).exp();
        assert!((v - want).abs() < 1e-12 * want.abs(), "{v} {want}");
        let x = f.e[0][1] * v0 + f.p1[0] * n;
        let want_x = n / beta * h + (v0 - n / beta) * (1.0 - (-beta * h).exp()) / beta;
        assert!((x - want_x).abs() < 1e-12 * want_x.abs(), "{x} {want_x}");
    }
}
