//! One leg's right-hand side: joints (7-9), ground (11-12), dynamics (6); outputs as a by-product.

use crate::dynamics::{Chain, Trig};
use crate::ground::{contact_force, spring_energy};
use crate::joint::{gear_event, rates, JointParams, JointRates};
use crate::model::{EncoderSide, GroundParams, JointLevel, Model};
use crate::state::{Gear, LegMode, LegState, E, M, MV, NS, Q, T, TV, V};

/// What the sensors and the logs see of one leg after a step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LegOutputs {
    /// Link (true) angles [rad].
    pub theta: [f64; 2],
    /// Link rates [rad/s].
    pub theta_dot: [f64; 2],
    /// Link accelerations [rad/s^2].
    pub theta_ddot: [f64; 2],
    /// Motor angles (= link for ideal joints) [rad].
    pub motor: [f64; 2],
    /// Motor rates [rad/s].
    pub motor_dot: [f64; 2],
    /// What the joint sensor reports (link or motor side).
    pub encoder: [f64; 2],
    /// Hip position [m].
    pub hip: [f64; 2],
    /// Hip velocity [m/s].
    pub hip_vel: [f64; 2],
    /// Hip acceleration [m/s^2].
    pub hip_acc: [f64; 2],
    /// Foot position [m].
    pub foot: [f64; 2],
    /// Foot velocity [m/s].
    pub foot_vel: [f64; 2],
    /// Force of the ground on the foot, world frame [N].
    pub ground_force: [f64; 2],
    /// Foot in contact.
    pub contact: bool,
    /// Commanded torque tau_C [N m].
    pub tau_cmd: [f64; 2],
    /// Applied motor torque tau_m, eq. (7) [N m].
    pub tau_motor: [f64; 2],
    /// Eq. (7) clamp active.
    pub saturated: [bool; 2],
    /// Joint rows of H q'' [N m].
    pub tau_inertial: [f64; 2],
    /// Joint rows of c(q, q') [N m].
    pub tau_coriolis: [f64; 2],
    /// Joint rows of g(q) [N m].
    pub tau_gravity: [f64; 2],
    /// Cumulative backlash impacts.
    pub backlash_impacts: [u64; 2],
}

/// Constants the evaluation needs, copied out of the model once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// The chain.
    pub chain: Chain,
    /// Hip and knee joints.
    pub joints: [JointParams; 2],
    /// Ground used by the run.
    pub ground: GroundParams,
    /// Joint level.
    pub level: JointLevel,
    /// Encoder side.
    pub encoder: EncoderSide,
    /// Engagement speed of the backlash gear [rad/s].
    pub engage_speed: f64,
    /// Step 1 / f_sr [s].
    pub dt: f64,
}

impl Params {
    /// From a validated model.
    pub fn new(model: &Model) -> Params {
        Params {
            chain: Chain::new(model),
            joints: [JointParams::new(model, 0), JointParams::new(model, 1)],
            ground: model.ground_params(),
            level: model.plant.joint_level,
            encoder: model.plant.encoder,
            engage_speed: model.plant.backlash_engage_speed_rad_s,
            dt: model.dt(),
        }
    }
}

/// Per-leg stored energies at the evaluated state [J].
#[derive(Debug, Clone, Copy, Default)]
pub struct LegEnergy {
    /// Kinetic (chain + motors + outputs).
    pub kinetic: f64,
    /// Gravity potential.
    pub gravity: f64,
    /// Transmission springs.
    pub transmissions: f64,
    /// Ground springs.
    pub ground: f64,
}

/// Stored energy of the gear pair (kinetic of motor/output, transmission spring) [J].
fn gear_energy(p: &JointParams, th: f64, mv: f64, t: f64, tv: f64) -> f64 {
    0.5 * (p.j_m * mv * mv + p.j_t * tv * tv) + 0.5 * p.k_t * (t - th) * (t - th)
}

/// Step-boundary events of one leg: backlash impacts/engagement and ground latch/release.
///
/// Needs the foot height and velocity, so it takes the already computed `trig`.
#[inline(always)]
fn events(p: &Params, s: &mut LegState, mode: &mut LegMode, foot: [f64; 2], foot_vel: [f64; 2]) {
    if p.level == JointLevel::Backlash {
        for j in 0..2 {
            let jp = &p.joints[j];
            let th = s[Q + 2 + j];
            let thd = s[V + 2 + j];
            let tau_t = jp.k_t * (s[T + j] - th) + jp.b_t * (s[TV + j] - thd);
            let gap_open = (s[M + j] - s[T + j]).abs() < jp.half_gap;
            if gap_open && mode.gear[j] == Gear::Free {
                continue;
            }
            let before = gear_energy(jp, th, s[MV + j], s[T + j], s[TV + j]);
            let (mut mv, mut tv) = (s[MV + j], s[TV + j]);
            let gap = s[M + j] - s[T + j];
            let ev = gear_event(
                jp,
                mode.gear[j],
                mode.tau_m[j],
                tau_t,
                p.engage_speed,
                p.dt,
                gap,
                &mut mv,
                &mut tv,
            );
            (s[MV + j], s[TV + j]) = (mv, tv);
            let t = s[T + j];
            mode.gear[j] = ev.gear;
            if ev.impact {
                mode.impacts[j] += 1;
            }
            mode.event_loss[0] += before - gear_energy(jp, th, mv, t, tv);
        }
    }
    let g = &p.ground;
    if !mode.contact && foot[1] < 0.0 {
        mode.contact = true;
        mode.anchor = [foot[0], 0.0];
        mode.event_loss[1] -= spring_energy(g, foot, mode.anchor);
    } else if mode.contact && foot[1] > 0.0 {
        mode.contact = false;
        mode.event_loss[1] += spring_energy(g, foot, mode.anchor);
    }
    if let (true, Some(mu)) = (mode.contact, g.coulomb) {
        let (f, spring) = contact_force(g, foot, foot_vel, mode.anchor);
        let limit = mu * f[1].max(0.0);
        if spring[0].abs() > limit {
            // Slide the anchor so that the horizontal spring carries exactly the limit.
            let before = spring_energy(g, foot, mode.anchor);
            mode.anchor[0] = foot[0] + spring[0].signum() * limit / g.stiffness[0];
            mode.event_loss[2] += before - spring_energy(g, foot, mode.anchor);
        }
    }
}

/// The right-hand side of one leg; with `OUT` also runs the step-boundary events and fills outputs.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn eval<const OUT: bool>(
    p: &Params,
    s: &mut LegState,
    mode: &mut LegMode,
    f_body: [f64; 2],
    out: &mut LegOutputs,
    energy: &mut LegEnergy,
) -> LegState {
    let ch = &p.chain;
    let trig = Trig::new(s[Q + 2], s[Q + 3]);
    let rel = ch.foot_rel(&trig);
    let jac = ch.leg_jacobian(&trig);
    let foot = [s[Q] + rel[0], s[Q + 1] + rel[1]];
    let foot_vel = [
        s[V] + jac[0][0] * s[V + 2] + jac[0][1] * s[V + 3],
        s[V + 1] + jac[1][0] * s[V + 2] + jac[1][1] * s[V + 3],
    ];
    if OUT {
        events(p, s, mode, foot, foot_vel);
    }
    let mut d = [0.0; NS];
    let mut jr = [JointRates::default(); 2];
    for j in 0..2 {
        jr[j] = rates(
            p.level,
            &p.joints[j],
            mode.gear[j],
            mode.tau_m[j],
            s[Q + 2 + j],
            s[V + 2 + j],
            s[M + j],
            s[MV + j],
            s[T + j],
            s[TV + j],
        );
    }
    let (mut fg, mut p_ground) = ([0.0; 2], 0.0);
    if mode.contact {
        let (f, spring) = contact_force(&p.ground, foot, foot_vel, mode.anchor);
        fg = f;
        p_ground = (spring[0] - f[0]) * foot_vel[0] + (spring[1] - f[1]) * foot_vel[1];
    }
    let force = [
        f_body[0] + fg[0],
        f_body[1] + fg[1],
        jr[0].tau_link + jac[0][0] * fg[0] + jac[1][0] * fg[1],
        jr[1].tau_link + jac[0][1] * fg[0] + jac[1][1] * fg[1],
    ];
    let v = [s[V], s[V + 1], s[V + 2], s[V + 3]];
    let sol = ch.solve(&trig, &v, &force);
    d[Q..Q + 4].copy_from_slice(&v);
    d[V..V + 4].copy_from_slice(&sol.qdd);
    match p.level {
        JointLevel::Ideal => {}
        JointLevel::Flexible => {
            for j in 0..2 {
                d[M + j] = s[MV + j];
                d[MV + j] = jr[j].motor_acc;
            }
        }
        JointLevel::Backlash => {
            for j in 0..2 {
                d[M + j] = s[MV + j];
                d[MV + j] = jr[j].motor_acc;
                d[T + j] = s[TV + j];
                d[TV + j] = jr[j].trans_acc;
            }
        }
    }
    d[E] = jr[0].p_motor + jr[1].p_motor;
    d[E + 1] = jr[0].p_trans + jr[1].p_trans;
    d[E + 2] = p_ground;
    d[E + 3] = jr[0].p_act + jr[1].p_act;
    if OUT {
        fill(p, s, mode, &trig, foot, foot_vel, fg, &sol, out, energy);
    }
    d
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn fill(
    p: &Params,
    s: &LegState,
    mode: &LegMode,
    trig: &Trig,
    foot: [f64; 2],
    foot_vel: [f64; 2],
    fg: [f64; 2],
    sol: &crate::dynamics::Solved,
    out: &mut LegOutputs,
    en: &mut LegEnergy,
) {
    let th = [s[Q + 2], s[Q + 3]];
    let thd = [s[V + 2], s[V + 3]];
    let (motor, motor_dot) = match p.level {
        JointLevel::Ideal => (th, thd),
        _ => ([s[M], s[M + 1]], [s[MV], s[MV + 1]]),
    };
    *out = LegOutputs {
        theta: th,
        theta_dot: thd,
        theta_ddot: [sol.qdd[2], sol.qdd[3]],
        motor,
        motor_dot,
        encoder: match p.encoder {
            EncoderSide::Link => th,
            EncoderSide::Motor => motor,
        },
        hip: [s[Q], s[Q + 1]],
        hip_vel: [s[V], s[V + 1]],
        hip_acc: [sol.qdd[0], sol.qdd[1]],
        foot,
        foot_vel,
        ground_force: fg,
        contact: mode.contact,
        tau_cmd: mode.cmd,
        tau_motor: mode.tau_m,
        saturated: mode.saturated,
        tau_inertial: sol.tau_inertial,
        tau_coriolis: sol.tau_coriolis,
        tau_gravity: sol.tau_gravity,
        backlash_impacts: mode.impacts,
    };
    let v = [s[V], s[V + 1], s[V + 2], s[V + 3]];
    let q = [s[Q], s[Q + 1], s[Q + 2], s[Q + 3]];
    let mut kinetic = p.chain.kinetic_trig(trig, &v);
    let mut trans = 0.0;
    for j in 0..2 {
        let jp = &p.joints[j];
        match p.level {
            JointLevel::Ideal => {}
            JointLevel::Flexible => {
                kinetic += 0.5 * jp.j_m * s[MV + j] * s[MV + j];
                trans += 0.5 * jp.k_t * (s[M + j] - th[j]) * (s[M + j] - th[j]);
            }
            JointLevel::Backlash => {
                kinetic += 0.5 * (jp.j_m * s[MV + j] * s[MV + j] + jp.j_t * s[TV + j] * s[TV + j]);
                trans += 0.5 * jp.k_t * (s[T + j] - th[j]) * (s[T + j] - th[j]);
            }
        }
    }
    *en = LegEnergy {
        kinetic,
        gravity: p.chain.potential_trig(trig, &q),
        transmissions: trans,
        ground: if mode.contact {
            spring_energy(&p.ground, foot, mode.anchor)
        } else {
            0.0
        },
    };
}
