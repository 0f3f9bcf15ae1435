//! The right-hand side of eq. (6-12) for the N legs of a block at once, one SIMD lane per leg.
//!
//! Every lane performs the same IEEE operations, in the same order, as a scalar evaluation of
//! one leg would (the lane kernels are checked bit for bit in `lanes.rs`): the blocking changes
//! speed, not results (N = 2 with SSE2, N = 4 with AVX2, see `dispatch.rs`). Modes that differ between the legs (contact, gear engagement) are lane masks;
//! settings common to the run (joint level, ground law) are ordinary branches.

use crate::dynamics::Chain;
use crate::lanes::{
    binomial_rows, pow_cached, sin_cos_cached, splat, PowRef, Tables, TrigRef, TABLES, W,
};
use crate::leg::{LegEnergy, Params};
use crate::model::GroundParams;
use crate::model::{GroundModel, JointLevel};
use crate::simd::F;
use crate::state::{BlockState, Gear, LegMode, E, M, MV, Q, T, TV, V};

/// Discrete data of a block as lane vectors, rebuilt whenever a mode or command changes.
#[derive(Debug, Clone, Copy)]
pub struct BlockMode<const N: usize> {
    /// Foot in contact (lane mask).
    pub contact: F<N>,
    /// Touchdown points x_F0, y_F0.
    pub anchor: [F<N>; 2],
    /// Applied motor torques tau_m, hip and knee.
    pub tau_m: [F<N>; 2],
    /// Backlash gear engaged (lane mask), hip and knee.
    pub engaged: [F<N>; 2],
    /// Contact side of an engaged gear (+1, -1; 0 when free), hip and knee.
    pub side: [F<N>; 2],
}

impl<const N: usize> BlockMode<N> {
    /// From the scalar modes of the block's legs (lane l is leg `legs[l]`).
    #[inline(always)]
    pub fn new(m: [&LegMode; N]) -> BlockMode<N> {
        let eng = |j: usize| F::mask(m.map(|m| matches!(m.gear[j], Gear::Engaged(_))));
        let side = |j: usize| {
            F(m.map(|m| match m.gear[j] {
                Gear::Engaged(s) => f64::from(s),
                Gear::Free => 0.0,
            }))
        };
        BlockMode {
            contact: F::mask(m.map(|m| m.contact)),
            anchor: [F(m.map(|m| m.anchor[0])), F(m.map(|m| m.anchor[1]))],
            tau_m: [F(m.map(|m| m.tau_m[0])), F(m.map(|m| m.tau_m[1]))],
            engaged: [eng(0), eng(1)],
            side: [side(0), side(1)],
        }
    }
}

/// Scalar constants of the solve, with the parts of the Schur complement that do not depend on q.
#[derive(Debug, Clone, Copy)]
pub struct Consts {
    inv_m: f64,
    /// S11 = s11_0 + s11_c cos theta2, with I1 + I2 - (A^2 + B^2)/M and 2 D - 2 A B / M.
    s11_0: f64,
    s11_c: f64,
    /// S12 = s12_0 + s12_c cos theta2, with I2 - B^2/M and D - A B / M.
    s12_0: f64,
    s12_c: f64,
    s22: f64,
    g_mass: f64,
    g_b: f64,
    /// Coefficient rows of the lane kernels (`lanes::TABLES`).
    tables: &'static Tables,
    /// Binomial rows of the ground exponents (`lanes::pow_cached`).
    binom: [[[f64; W]; 6]; 2],
}

impl Consts {
    /// From the chain and the ground.
    pub fn new(ch: &Chain, g: &GroundParams) -> Consts {
        let (a, b) = (ch.a, ch.b);
        let inv_m = 1.0 / ch.mass;
        Consts {
            inv_m,
            s11_0: ch.i1 + ch.i2 - (a * a + b * b) * inv_m,
            s11_c: 2.0 * ch.d - 2.0 * a * b * inv_m,
            s12_0: ch.i2 - b * b * inv_m,
            s12_c: ch.d - a * b * inv_m,
            s22: ch.i2 - b * b * inv_m,
            g_mass: ch.gravity * ch.mass,
            g_b: ch.gravity * b,
            tables: &TABLES,
            binom: g.exponent.map(binomial_rows),
        }
    }
}

/// Link trigonometry and foot kinematics of a block.
#[derive(Debug, Clone, Copy, Default)]
pub struct Kin<const N: usize> {
    /// sin, cos of theta1, theta2, theta1 + theta2.
    pub s1: F<N>,
    /// cos theta1.
    pub c1: F<N>,
    /// sin theta2.
    pub s2: F<N>,
    /// cos theta2.
    pub c2: F<N>,
    /// sin(theta1 + theta2).
    pub s12: F<N>,
    /// cos(theta1 + theta2).
    pub c12: F<N>,
    /// Foot position [m].
    pub foot: [F<N>; 2],
    /// Foot velocity [m/s].
    pub foot_vel: [F<N>; 2],
    /// Joint columns of J_F.
    pub jac: [[F<N>; 2]; 2],
}

/// Foot position, velocity and J_F of every leg (MODEL.md section 2); `trig` caches the
/// reference angles of the link angles theta1, theta2 (`lanes::sin_cos_cached`).
#[inline(always)]
pub fn kinematics<const N: usize>(
    ch: &Chain,
    k: &Consts,
    s: &BlockState<N>,
    trig: &mut [TrigRef<N>; 2],
) -> Kin<N> {
    let (s1, c1) = sin_cos_cached(s[Q + 2], &mut trig[0], k.tables);
    let (s2, c2) = sin_cos_cached(s[Q + 3], &mut trig[1], k.tables);
    let s12 = s1 * c2 + c1 * s2;
    let c12 = c1 * c2 - s1 * s2;
    let (l1, l2) = (ch.l[0], ch.l[1]);
    let rel = [s1 * l1 + s12 * l2, -(c1 * l1 + c12 * l2)];
    let jac = [
        [c1 * l1 + c12 * l2, c12 * l2],
        [s1 * l1 + s12 * l2, s12 * l2],
    ];
    let (w1, w2) = (s[V + 2], s[V + 3]);
    Kin {
        s1,
        c1,
        s2,
        c2,
        s12,
        c12,
        foot: [s[Q] + rel[0], s[Q + 1] + rel[1]],
        foot_vel: [
            s[V] + jac[0][0] * w1 + jac[0][1] * w2,
            s[V + 1] + jac[1][0] * w1 + jac[1][1] * w2,
        ],
        jac,
    }
}

/// By-products of one evaluation that the outputs need (Figs 7, 8, 12, 15).
#[derive(Debug, Clone, Copy, Default)]
pub struct Extra<const N: usize> {
    /// Ground force on the foot.
    pub fg: [F<N>; 2],
    /// q''.
    pub qdd: [F<N>; 4],
    /// Joint rows of c.
    pub coriolis: [F<N>; 2],
    /// Joint rows of g.
    pub gravity: [F<N>; 2],
    /// Joint rows of H q''.
    pub inertial: [F<N>; 2],
}

/// What the outputs and energies of a block are built from, kept from the end-of-step evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct Aux<const N: usize> {
    /// Kinematics at the state.
    pub kin: Kin<N>,
    /// Torque terms and ground forces.
    pub extra: Extra<N>,
}

/// Eq. (7-9): actuator-side rates of one joint for every leg: (tau_link, motor_acc, trans_acc, p_motor, p_trans, p_act).
#[inline(always)]
fn rates<const N: usize>(p: &Params, j: usize, s: &BlockState<N>, pm: &BlockMode<N>) -> [F<N>; 6] {
    let jp = &p.joints[j];
    let tau_m = pm.tau_m[j];
    let (th, thd, mv) = (s[Q + 2 + j], s[V + 2 + j], s[MV + j]);
    let zero = splat(0.0);
    match p.level {
        JointLevel::Ideal => [tau_m, zero, zero, zero, zero, tau_m * thd],
        JointLevel::Flexible => {
            let dv = mv - thd;
            let tau_t = (s[M + j] - th) * jp.k_t + dv * jp.b_t;
            let acc = (tau_m - mv * jp.b_m - tau_t) * jp.inv_j_m;
            [
                tau_t,
                acc,
                zero,
                mv * jp.b_m * mv,
                dv * jp.b_t * dv,
                tau_m * mv,
            ]
        }
        JointLevel::Backlash => {
            let dv = s[TV + j] - thd;
            let tau_t = (s[T + j] - th) * jp.k_t + dv * jp.b_t;
            let drive = tau_m - mv * jp.b_m;
            let a = (drive - tau_t) * jp.inv_j_sum;
            let eng = pm.engaged[j];
            let ma = eng.blend(a, drive * jp.inv_j_m);
            let ta = eng.blend(a, -tau_t * jp.inv_j_t);
            [
                tau_t,
                ma,
                ta,
                mv * jp.b_m * mv,
                dv * jp.b_t * dv,
                tau_m * mv,
            ]
        }
    }
}

/// The parts of eq. (11) or (12) on every foot: the spring force -K (p_F - p_F0) and the damping
/// coefficients B (B'_F depth^v for eq. 12) per axis.
#[inline(always)]
fn ground_law<const N: usize>(
    p: &Params,
    k: &Consts,
    kin: &Kin<N>,
    pm: &BlockMode<N>,
    pow: &mut [PowRef<N>; 2],
) -> ([F<N>; 2], [F<N>; 2]) {
    let g = &p.ground;
    let fp = kin.foot;
    let dx = fp[0] - pm.anchor[0];
    let dy = fp[1] - pm.anchor[1];
    let spring = [dx * -g.stiffness[0], dy * -g.stiffness[1]];
    let (bx, by) = match g.model {
        GroundModel::Linear => (splat(g.damping[0]), splat(g.damping[1])),
        GroundModel::NonLinear => {
            let depth = (-dy).fast_max(splat(0.0));
            let [px, py] = pow;
            let bx = if g.exponent[0] == 1.0 {
                depth
            } else {
                pow_cached(depth, g.exponent[0], &k.binom[0], px, k.tables)
            };
            let by = if g.exponent[1] == 1.0 {
                depth
            } else {
                pow_cached(depth, g.exponent[1], &k.binom[1], py, k.tables)
            };
            (bx * g.damping[0], by * g.damping[1])
        }
    };
    (spring, [bx, by])
}

/// The Coulomb limit (if any), the damper power and the contact mask on a foot force `f`:
/// (force, power of the ground dampers), zero where not in contact.
#[inline(always)]
fn ground_finish<const N: usize>(
    p: &Params,
    kin: &Kin<N>,
    pm: &BlockMode<N>,
    spring: [F<N>; 2],
    mut f: [F<N>; 2],
) -> ([F<N>; 2], F<N>) {
    let fv = kin.foot_vel;
    if let Some(mu) = p.ground.coulomb {
        let limit = f[1].fast_max(splat(0.0)) * mu;
        f[0] = f[0].fast_max(-limit).fast_min(limit);
    }
    let power = (spring[0] - f[0]) * fv[0] + (spring[1] - f[1]) * fv[1];
    let zero = splat(0.0);
    (
        [pm.contact.blend(f[0], zero), pm.contact.blend(f[1], zero)],
        pm.contact.blend(power, zero),
    )
}

/// Eq. (11) or (12) on every foot: (force, power of the ground dampers), zero where not in contact.
#[inline(always)]
fn ground<const N: usize>(
    p: &Params,
    k: &Consts,
    kin: &Kin<N>,
    pm: &BlockMode<N>,
    pow: &mut [PowRef<N>; 2],
) -> ([F<N>; 2], F<N>) {
    let (spring, [bx, by]) = ground_law(p, k, kin, pm, pow);
    let fv = kin.foot_vel;
    let f = [spring[0] - bx * fv[0], spring[1] - by * fv[1]];
    ground_finish(p, kin, pm, spring, f)
}

/// Eq. (11) or (12) stepped by linearly implicit (backward) Euler over h = 1 / f_sr: the force
/// F = -K (d + h v+) - B v+ with the foot's velocity at the end of the step v+ = v + h (a_0 + W F),
/// where a_0 is the foot's acceleration without the ground force (`free`, of `q''` without it)
/// and W = J_F H^-1 J_F^T its mobility (`unit`: H^-1 J_F^T per axis), so
/// (I + h C W) F = -K d - C (v + h a_0), C = B + h K. Stable for any K and B (the stiff mode's
/// roots tend to (-1 +- i sqrt 3) / (2 h)); at rest (v = 0, a_0 + W F = 0) it is -K d exactly.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn ground_implicit<const N: usize>(
    p: &Params,
    k: &Consts,
    kin: &Kin<N>,
    pm: &BlockMode<N>,
    pow: &mut [PowRef<N>; 2],
    free: &[F<N>; 4],
    unit: &[[F<N>; 4]; 2],
) -> ([F<N>; 2], F<N>) {
    let (spring, b) = ground_law(p, k, kin, pm, pow);
    let (fv, jac) = (kin.foot_vel, &kin.jac);
    let h = p.dt;
    // Foot rows of a generalized vector: J_F x.
    let foot = |x: &[F<N>; 4]| {
        [
            x[0] + jac[0][0] * x[2] + jac[0][1] * x[3],
            x[1] + jac[1][0] * x[2] + jac[1][1] * x[3],
        ]
    };
    let a0 = foot(free);
    let (wx, wy) = (foot(&unit[0]), foot(&unit[1]));
    let c = [
        b[0] + p.ground.stiffness[0] * h,
        b[1] + p.ground.stiffness[1] * h,
    ];
    let rhs = [
        spring[0] - c[0] * (fv[0] + a0[0] * h),
        spring[1] - c[1] * (fv[1] + a0[1] * h),
    ];
    // A = I + h C W (W's column i is the foot's response to a unit force along axis i).
    let one = splat(1.0);
    let (a00, a01) = (one + c[0] * wx[0] * h, c[0] * wy[0] * h);
    let (a10, a11) = (c[1] * wx[1] * h, one + c[1] * wy[1] * h);
    let inv_det = one / (a00 * a11 - a01 * a10);
    let f = [
        (a11 * rhs[0] - a01 * rhs[1]) * inv_det,
        (a00 * rhs[1] - a10 * rhs[0]) * inv_det,
    ];
    ground_finish(p, kin, pm, spring, f)
}

/// The hip-block Schur complement of H at a pose (`dynamics::Chain::solve`): H^-1 r by the
/// hip block M I and the 2x2 joint block.
struct Schur<const N: usize> {
    cx: [F<N>; 2],
    cy: [F<N>; 2],
    s11: F<N>,
    s12: F<N>,
    s22: F<N>,
    inv_det: F<N>,
    inv_m: f64,
}

impl<const N: usize> Schur<N> {
    #[inline(always)]
    fn new(ch: &Chain, k: &Consts, kin: &Kin<N>) -> Schur<N> {
        let (a, b) = (ch.a, ch.b);
        let (cx1, cx2) = (kin.c1 * a + kin.c12 * b, kin.c12 * b);
        let (cy1, cy2) = (kin.s1 * a + kin.s12 * b, kin.s12 * b);
        let s11 = kin.c2 * k.s11_c + k.s11_0;
        let s12 = kin.c2 * k.s12_c + k.s12_0;
        let s22 = splat(k.s22);
        let inv_det = splat(1.0) / (s11 * s22 - s12 * s12);
        Schur {
            cx: [cx1, cx2],
            cy: [cy1, cy2],
            s11,
            s12,
            s22,
            inv_det,
            inv_m: k.inv_m,
        }
    }

    /// H^-1 r.
    #[inline(always)]
    fn solve(&self, r: &[F<N>; 4]) -> [F<N>; 4] {
        let ([cx1, cx2], [cy1, cy2]) = (self.cx, self.cy);
        let (s11, s12, s22, inv_det, inv_m) =
            (self.s11, self.s12, self.s22, self.inv_det, self.inv_m);
        let r1 = r[2] - (cx1 * r[0] + cy1 * r[1]) * inv_m;
        let r2 = r[3] - (cx2 * r[0] + cy2 * r[1]) * inv_m;
        let t1dd = (r1 * s22 - s12 * r2) * inv_det;
        let t2dd = (s11 * r2 - s12 * r1) * inv_det;
        let xdd = (r[0] - cx1 * t1dd - cx2 * t2dd) * inv_m;
        let ydd = (r[1] - cy1 * t1dd - cy2 * t2dd) * inv_m;
        [xdd, ydd, t1dd, t2dd]
    }
}

/// Where [`rhs`] puts the derivative of field `j`.
pub trait Out<const N: usize> {
    /// Takes the derivative `v` of field `j`.
    fn set(&mut self, j: usize, v: F<N>);
}

/// The derivative itself.
impl<const N: usize> Out<N> for &mut BlockState<N> {
    #[inline(always)]
    fn set(&mut self, j: usize, v: F<N>) {
        self[j] = v;
    }
}

/// The last stage of Heun's method: `next = state + (k1 + v) h`, without storing the stage derivative.
pub struct Heun<'a, const N: usize> {
    /// Where the new state goes.
    pub next: &'a mut BlockState<N>,
    /// The state at the start of the step.
    pub state: &'a BlockState<N>,
    /// Its derivative.
    pub k1: &'a BlockState<N>,
    /// Half the step.
    pub h: f64,
}

impl<const N: usize> Out<N> for Heun<'_, N> {
    #[inline(always)]
    fn set(&mut self, j: usize, v: F<N>) {
        self.next[j] = self.state[j] + (self.k1[j] + v) * self.h;
    }
}

/// Eq. (6): the state derivative `d` of every leg and the torque terms; `f_body` is eq. (10) on each hip.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn rhs<const N: usize>(
    p: &Params,
    k: &Consts,
    s: &BlockState<N>,
    pm: &BlockMode<N>,
    f_body: [F<N>; 2],
    kin: &Kin<N>,
    pow: &mut [PowRef<N>; 2],
    mut d: impl Out<N>,
) -> Extra<N> {
    let ch = &p.chain;
    let jr = [rates(p, 0, s, pm), rates(p, 1, s, pm)];
    let jac = &kin.jac;
    // c(q, q') and g(q) of eq. (6).
    let (a, b, dd) = (ch.a, ch.b, ch.d);
    let (v2, v3) = (s[V + 2], s[V + 3]);
    let w = v2 + v3;
    let (w1s, ws) = (v2 * v2, w * w);
    let c = [
        -(kin.s1 * a * w1s + kin.s12 * b * ws),
        kin.c1 * a * w1s + kin.c12 * b * ws,
        kin.s2 * -dd * v3 * (v2 * 2.0 + v3),
        kin.s2 * dd * w1s,
    ];
    let g2 = (kin.s1 * a + kin.s12 * b) * ch.gravity;
    let g3 = kin.s12 * k.g_b;
    let schur = Schur::new(ch, k, kin);
    let (fg, p_ground, r, [xdd, ydd, t1dd, t2dd]) = if p.implicit_contact {
        // q'' without the ground force, and H^-1 J_F^T per axis (`ground_implicit`).
        let r0 = [
            f_body[0] - c[0] - 0.0,
            f_body[1] - c[1] - k.g_mass,
            jr[0][0] - c[2] - g2,
            jr[1][0] - c[3] - g3,
        ];
        let free = schur.solve(&r0);
        let (zero, one) = (splat(0.0), splat(1.0));
        let unit = [
            schur.solve(&[one, zero, jac[0][0], jac[0][1]]),
            schur.solve(&[zero, one, jac[1][0], jac[1][1]]),
        ];
        let (fg, p_ground) = ground_implicit(p, k, kin, pm, pow, &free, &unit);
        let r = [
            r0[0] + fg[0],
            r0[1] + fg[1],
            r0[2] + jac[0][0] * fg[0] + jac[1][0] * fg[1],
            r0[3] + jac[0][1] * fg[0] + jac[1][1] * fg[1],
        ];
        let qdd: [F<N>; 4] =
            std::array::from_fn(|i| free[i] + unit[0][i] * fg[0] + unit[1][i] * fg[1]);
        (fg, p_ground, r, qdd)
    } else {
        let (fg, p_ground) = ground(p, k, kin, pm, pow);
        let force = [
            f_body[0] + fg[0],
            f_body[1] + fg[1],
            jr[0][0] + jac[0][0] * fg[0] + jac[1][0] * fg[1],
            jr[1][0] + jac[0][1] * fg[0] + jac[1][1] * fg[1],
        ];
        let r = [
            force[0] - c[0] - 0.0,
            force[1] - c[1] - k.g_mass,
            force[2] - c[2] - g2,
            force[3] - c[3] - g3,
        ];
        (fg, p_ground, r, schur.solve(&r))
    };
    for i in 0..4 {
        d.set(Q + i, s[V + i]);
    }
    for (i, x) in [xdd, ydd, t1dd, t2dd].into_iter().enumerate() {
        d.set(V + i, x);
    }
    let zero = splat(0.0);
    for j in 0..2 {
        let (dm, dmv, dt, dtv) = match p.level {
            JointLevel::Ideal => (zero, zero, zero, zero),
            JointLevel::Flexible => (s[MV + j], jr[j][1], zero, zero),
            JointLevel::Backlash => (s[MV + j], jr[j][1], s[TV + j], jr[j][2]),
        };
        d.set(M + j, dm);
        d.set(MV + j, dmv);
        d.set(T + j, dt);
        d.set(TV + j, dtv);
    }
    d.set(E, jr[0][3] + jr[1][3]);
    d.set(E + 1, jr[0][4] + jr[1][4]);
    d.set(E + 2, p_ground);
    d.set(E + 3, jr[0][5] + jr[1][5]);
    Extra {
        fg,
        qdd: [xdd, ydd, t1dd, t2dd],
        coriolis: [c[2], c[3]],
        gravity: [g2, g3],
        inertial: [r[2], r[3]],
    }
}

/// Stored energies of every leg at the evaluated state.
#[inline(always)]
pub fn energy<const N: usize>(
    p: &Params,
    s: &BlockState<N>,
    kin: &Kin<N>,
    pm: &BlockMode<N>,
) -> [LegEnergy; N] {
    let ch = &p.chain;
    let (v0, v1, w1) = (s[V], s[V + 1], s[V + 2]);
    let w = w1 + s[V + 3];
    let px = kin.c1 * ch.a * w1 + kin.c12 * ch.b * w;
    let py = kin.s1 * ch.a * w1 + kin.s12 * ch.b * w;
    let mut kinetic = (v0 * v0 + v1 * v1) * (0.5 * ch.mass)
        + v0 * px
        + v1 * py
        + w1 * (0.5 * ch.i1) * w1
        + w * (0.5 * ch.i2) * w
        + kin.c2 * ch.d * w1 * w;
    let mut trans = splat(0.0);
    for j in 0..2 {
        let jp = &p.joints[j];
        let (th, mv) = (s[Q + 2 + j], s[MV + j]);
        match p.level {
            JointLevel::Ideal => {}
            JointLevel::Flexible => {
                kinetic += mv * (0.5 * jp.j_m) * mv;
                let e = s[M + j] - th;
                trans += e * (0.5 * jp.k_t) * e;
            }
            JointLevel::Backlash => {
                let tv = s[TV + j];
                kinetic += (mv * jp.j_m * mv + tv * jp.j_t * tv) * 0.5;
                let e = s[T + j] - th;
                trans += e * (0.5 * jp.k_t) * e;
            }
        }
    }
    let gravity = (s[Q + 1] * ch.mass - kin.c1 * ch.a - kin.c12 * ch.b) * ch.gravity;
    let g = &p.ground;
    let dx = kin.foot[0] - pm.anchor[0];
    let dy = kin.foot[1] - pm.anchor[1];
    let spring = (dx * g.stiffness[0] * dx + dy * g.stiffness[1] * dy) * 0.5;
    let ground = pm.contact.blend(spring, splat(0.0));
    std::array::from_fn(|l| LegEnergy {
        kinetic: kinetic.0[l],
        gravity: gravity.0[l],
        transmissions: trans.0[l],
        ground: ground.0[l],
    })
}
