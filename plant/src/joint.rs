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

/// Contact torque between motor and output while engaged (positive pushes the output forward).
#[inline]
pub fn contact_torque(p: &JointParams, tau_m: f64, mv: f64, tau_t: f64) -> f64 {
    (p.j_t * (tau_m - p.b_m * mv) + p.j_m * tau_t) * p.inv_j_sum
}

/// Outcome of the step-boundary gear check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearEvent {
    /// New gear mode.
    pub gear: Gear,
    /// An impact happened.
    pub impact: bool,
}

/// Step-boundary backlash logic on the gap theta_m - theta_T and the speeds (mv, tv); `tau_t` is the link-side transmission torque.
///
/// Free with the gap closed (detected at the step boundary, so up to one step's relative travel
/// late; positions are left as they are, so an impact changes velocities only and its energy
/// loss is exactly (1 - epsilon^2) mu v_rel^2 / 2): an impact (9b, 9c) if approaching; the pair engages (plastic, common velocity)
/// when the rebound is slower than `engage_speed` or than what the free relative acceleration
/// undoes within one step `dt` (no Zeno chatter). Engaged: separate when the contact torque
/// changes sign.
#[allow(clippy::too_many_arguments)]
pub fn gear_event(
    p: &JointParams,
    gear: Gear,
    tau_m: f64,
    tau_t: f64,
    engage_speed: f64,
    dt: f64,
    gap: f64,
    mv: &mut f64,
    tv: &mut f64,
) -> GearEvent {
    match gear {
        Gear::Engaged(side) => {
            let lambda = contact_torque(p, tau_m, *mv, tau_t);
            let gear = if lambda * f64::from(side) < 0.0 {
                Gear::Free
            } else {
                gear
            };
            GearEvent {
                gear,
                impact: false,
            }
        }
        Gear::Free => {
            if gap.abs() < p.half_gap {
                return GearEvent {
                    gear,
                    impact: false,
                };
            }
            let side: f64 = if gap > 0.0 { 1.0 } else { -1.0 };
            let rel = *mv - *tv;
            if rel * side <= 0.0 {
                // Already separating (the step after an impact): nothing to do.
                return GearEvent {
                    gear,
                    impact: false,
                };
            }
            let (vm, vt) = impact(p, *mv, *tv);
            // Relative acceleration of the free pair; a rebound it undoes within one step ends engaged.
            let a_rel = (tau_m - p.b_m * *mv) * p.inv_j_m + tau_t * p.inv_j_t;
            let closing_acc = (a_rel * side).max(0.0);
            if (vm - vt).abs() < engage_speed.max(closing_acc * dt) {
                let v = (p.j_m * *mv + p.j_t * *tv) * p.inv_j_sum;
                *mv = v;
                *tv = v;
                GearEvent {
                    gear: Gear::Engaged(side as i8),
                    impact: true,
                }
            } else {
                *mv = vm;
                *tv = vt;
                GearEvent { gear, impact: true }
            }
        }
    }
}
