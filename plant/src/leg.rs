//! One leg's outputs, constants and step-boundary events (7-9, 11-12); the right-hand side is in `block.rs`.

use crate::dynamics::{Chain, Trig};
use crate::ground::{contact_force, spring_energy};
use crate::joint::{gear_event, JointParams};
use crate::model::{EncoderSide, GroundParams, ImpactInertia, JointLevel, Model};
use crate::state::{BlockState, Gear, LegMode, M, MV, Q, T, TV, V};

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
    /// The inertia pair of the backlash impacts, eq. (9b, 9c).
    pub impact_inertia: ImpactInertia,
    /// Step 1 / f_sr [s].
    pub dt: f64,
    /// The ground force is stepped implicitly (`block::ground_implicit`, `plant.contact_solver`).
    pub implicit_contact: bool,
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
            impact_inertia: model.joint.impact_inertia,
            dt: model.dt(),
            implicit_contact: crate::stability::implicit_contact(model),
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

/// Events of leg `lane` of a block at a (sub)step boundary: backlash impacts/engagement (`hit[j]`:
/// the step was cut at joint j's gap closure), ground latch/release.
///
/// Returns whether a mode, the anchor or a speed changed. Needs the foot height and velocity.
/// Not inlined: called only where `boundary::candidates` flags a leg, and kept out of the AVX2
/// code (valgrind 3.19, used for the instruction counts, cannot decode one VEX move LLVM emits here).
#[inline(never)]
pub fn events<const N: usize>(
    p: &Params,
    ps: &mut BlockState<N>,
    lane: usize,
    mode: &mut LegMode,
    foot: [f64; 2],
    foot_vel: [f64; 2],
    hit: [bool; 2],
) -> bool {
    let at = |ps: &BlockState<N>, i: usize| ps[i].0[lane];
    let mut changed = false;
    if p.level == JointLevel::Backlash {
        for j in 0..2 {
            let jp = &p.joints[j];
            let (m, t) = (at(ps, M + j), at(ps, T + j));
            let gap = m - t;
            if !hit[j] && gap.abs() < jp.wall && mode.gear[j] == Gear::Free {
                continue;
            }
            let (th, thd) = (at(ps, Q + 2 + j), at(ps, V + 2 + j));
            let (mv0, tv0) = (at(ps, MV + j), at(ps, TV + j));
            let tau_t = jp.k_t * (t - th) + jp.b_t * (tv0 - thd);
            // The link-side inertia of the pair and, for the link, the chain's response.
            let q: [f64; 4] = std::array::from_fn(|i| at(ps, Q + i));
            let v0: [f64; 4] = std::array::from_fn(|i| at(ps, V + i));
            let link = p.impact_inertia == ImpactInertia::Link && mode.gear[j] == Gear::Free;
            let (j_b, column, trig) = if link {
                let trig = Trig::new(q[2], q[3]);
                let mut e = [0.0; 4];
                e[2 + j] = 1.0;
                let col = p.chain.mobility(&trig, &e);
                (jp.j_t + 1.0 / col[2 + j], col, Some(trig))
            } else {
                (jp.j_t, [0.0; 4], None)
            };
            let (mut mv, mut tv) = (mv0, tv0);
            let ev = gear_event(
                jp,
                mode.gear[j],
                mode.tau_m[j],
                tau_t,
                p.engage_speed,
                j_b,
                hit[j],
                gap,
                &mut mv,
                &mut tv,
            );
            changed |= ev.gear != mode.gear[j];
            mode.gear[j] = ev.gear;
            if ev.impact {
                mode.impacts[j] += 1;
            }
            if ev.wall_side != 0.0 {
                // Energy-neutral (the motor angle enters no force or energy): the gap is closed.
                ps[M + j].0[lane] = t + ev.wall_side * jp.half_gap;
                changed = true;
            }
            if mv != mv0 || tv != tv0 {
                // Speeds changed (impact or engagement): book the kinetic energy lost.
                let mut before = gear_energy(jp, th, mv0, t, tv0);
                let mut after = gear_energy(jp, th, mv, t, tv);
                if let Some(trig) = trig {
                    // The output moves with the link: the chain takes the impulse through H^-1,
                    // scaled by 1 / (1 + J_T (H^-1)_jj) (the output's share of the joint inertia).
                    let k = ev.impulse / (1.0 + jp.j_t * column[2 + j]);
                    let v1: [f64; 4] = std::array::from_fn(|i| v0[i] + column[i] * k);
                    // The output follows the link's change exactly (one rigid body in the impact).
                    tv = tv0 + (v1[2 + j] - v0[2 + j]);
                    if ev.gear != Gear::Free {
                        mv = tv;
                    }
                    after = gear_energy(jp, th, mv, t, tv);
                    before += p.chain.kinetic_trig(&trig, &v0);
                    after += p.chain.kinetic_trig(&trig, &v1);
                    for (i, x) in v1.iter().enumerate() {
                        ps[V + i].0[lane] = *x;
                    }
                }
                mode.event_loss[0] += before - after;
                ps[MV + j].0[lane] = mv;
                ps[TV + j].0[lane] = tv;
                changed = true;
            }
        }
    }
    let g = &p.ground;
    if !mode.contact && foot[1] < 0.0 {
        mode.contact = true;
        mode.anchor = [foot[0], 0.0];
        mode.event_loss[1] -= spring_energy(g, foot, mode.anchor);
        changed = true;
    } else if mode.contact && foot[1] > 0.0 {
        mode.contact = false;
        mode.event_loss[1] += spring_energy(g, foot, mode.anchor);
        changed = true;
    }
    if let (true, Some(mu)) = (mode.contact, g.coulomb) {
        let (f, spring) = contact_force(g, foot, foot_vel, mode.anchor);
        let limit = mu * f[1].max(0.0);
        if spring[0].abs() > limit {
            // Slide the anchor so that the horizontal spring carries exactly the limit.
            let before = spring_energy(g, foot, mode.anchor);
            mode.anchor[0] = foot[0] + spring[0].signum() * limit / g.stiffness[0];
            mode.event_loss[2] += before - spring_energy(g, foot, mode.anchor);
            changed = true;
        }
    }
    changed
}
