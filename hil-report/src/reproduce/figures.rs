//! The pictures: one per figure 4-17 of the paper (same quantities, units;
//! leg 1, hip joint), and the force-feedback comparison.

use super::experiments::{ff_name, Done, FF_SOILS, FF_TORQUE_MAX_NM};
use super::metrics;
use crate::plot::{Figure, Panel, Series};
use controller::config::LegConfig;
use controller::kinematics::joint_reference_with_acceleration;
use controller::trajectory::Planner;
use hil_engine::log::columns::{Col, LegCol};

/// Window of the planned-trajectory figures: one gait cycle [s].
pub const PLANNED_WINDOW: (f64, f64) = (0.0, 1.0);
/// Window of the simulated figures: two gait cycles [s].
pub const SIMULATED_WINDOW: (f64, f64) = (0.0, 2.0);

/// Leg 1's planned foot y and hip angle, with their first two derivatives, at 2 kHz.
#[derive(Debug, Clone, Default)]
pub struct Planned {
    /// Time [s].
    pub t: Vec<f64>,
    /// y_1Fd [m], its velocity [m/s] and acceleration [m/s^2].
    pub foot_y: [Vec<f64>; 3],
    /// theta_11d [rad], its velocity [rad/s] and acceleration [rad/s^2].
    pub theta: [Vec<f64>; 3],
    /// |planned foot velocity| [m/s].
    pub foot_speed: Vec<f64>,
    /// 1 in planned support.
    pub support: Vec<f64>,
}

/// Samples the planner (eq. 1-3) and inverse kinematics (4) of `cfg` over [0, T].
pub fn planned(cfg: &LegConfig) -> Planned {
    let planner = Planner::new(cfg);
    let ticks = (PLANNED_WINDOW.1 * f64::from(cfg.control_rate_hz)).round() as u32;
    let mut p = Planned::default();
    for k in 0..=ticks {
        let plan = planner.at_tick(k);
        let Ok((r, theta_ddot)) = joint_reference_with_acceleration(&plan, cfg.link_lengths) else {
            continue;
        };
        p.t.push(f64::from(k) / f64::from(cfg.control_rate_hz));
        p.foot_y[0].push(f64::from(plan.foot.p[1]));
        p.foot_y[1].push(f64::from(plan.foot.v[1]));
        p.foot_y[2].push(f64::from(plan.foot.a[1]));
        p.theta[0].push(f64::from(r.theta[0]));
        p.theta[1].push(f64::from(r.theta_dot[0]));
        p.theta[2].push(f64::from(theta_ddot[0]));
        p.foot_speed
            .push(f64::from(plan.foot.v[0]).hypot(f64::from(plan.foot.v[1])));
        p.support.push(f64::from(u8::from(
            plan.phase == controller::trajectory::Phase::Support,
        )));
    }
    p
}

fn fig(title: String, window: (f64, f64), panels: Vec<Panel>) -> Figure {
    Figure {
        title,
        x_label: "t [s]".into(),
        x_range: Some(window),
        panels,
    }
}

fn col(d: &Done, c: Col) -> &[f64] {
    d.ticks.get(c).unwrap_or(&[])
}

fn legc(d: &Done, leg: usize, c: LegCol) -> &[f64] {
    d.ticks.of_leg(leg, c).unwrap_or(&[])
}

fn one(label: &str, y_label: &str, t: &[f64], y: &[f64]) -> Panel {
    Panel::new(y_label, vec![Series::new(label, t, y)])
}

/// Figs 4 and 5: planned y_1F, its velocity and acceleration.
pub fn foot_planned(p: &Planned, case: &str) -> Figure {
    fig(
        format!("Planned foot 1 height, velocity and acceleration ({case})"),
        PLANNED_WINDOW,
        vec![
            one("y1F", "y1F [m]", &p.t, &p.foot_y[0]),
            one("dy1F/dt", "dy1F/dt [m/s]", &p.t, &p.foot_y[1]),
            one("d²y1F/dt²", "d²y1F/dt² [m/s²]", &p.t, &p.foot_y[2]),
        ],
    )
}

/// Fig. 6: planned theta_11, its velocity and acceleration.
pub fn joint_planned(p: &Planned, case: &str) -> Figure {
    fig(
        format!("Planned leg 1 hip joint position, velocity and acceleration ({case})"),
        PLANNED_WINDOW,
        vec![
            one("θ11", "θ11 [rad]", &p.t, &p.theta[0]),
            one("dθ11/dt", "dθ11/dt [rad/s]", &p.t, &p.theta[1]),
            one("d²θ11/dt²", "d²θ11/dt² [rad/s²]", &p.t, &p.theta[2]),
        ],
    )
}

/// Figs 7, 8, 12, 15: leg-1 hip torque terms (inertial, Coriolis, gravity).
pub fn torque_terms(d: &Done, case: &str) -> Figure {
    let t = col(d, Col::T);
    fig(
        format!("Leg 1 hip joint torque terms ({case})"),
        SIMULATED_WINDOW,
        vec![
            one("τ11I inertial", "τ11I [N m]", t, legc(d, 1, LegCol::TauI1)),
            one(
                "τ11C centrifugal/Coriolis",
                "τ11C [N m]",
                t,
                legc(d, 1, LegCol::TauC1),
            ),
            one(
                "τ11G gravitational",
                "τ11G [N m]",
                t,
                legc(d, 1, LegCol::TauG1),
            ),
        ],
    )
}

/// Figs 13, 16: resulting theta_11, its velocity and acceleration (planned overlaid).
pub fn joint_resulting(d: &Done, case: &str) -> Figure {
    let t = col(d, Col::T);
    fig(
        format!("Resulting leg 1 hip joint position, velocity and acceleration ({case})"),
        SIMULATED_WINDOW,
        vec![
            Panel::new(
                "θ11 [rad]",
                vec![
                    Series::new("θ11", t, legc(d, 1, LegCol::Theta1)),
                    Series::new("θ11d planned", t, legc(d, 1, LegCol::Theta1D)),
                ],
            ),
            one(
                "dθ11/dt",
                "dθ11/dt [rad/s]",
                t,
                legc(d, 1, LegCol::Theta1Dot),
            ),
            one(
                "d²θ11/dt²",
                "d²θ11/dt² [rad/s²]",
                t,
                legc(d, 1, LegCol::Theta1Ddot),
            ),
        ],
    )
}

/// Figs 14, 17: Cartesian foot position x_1F, y_1F (planned overlaid).
pub fn foot_resulting(d: &Done, case: &str) -> Figure {
    let t = col(d, Col::T);
    let pair = |c: LegCol, planned: LegCol, y: &str| {
        Panel::new(
            format!("{y} [m]"),
            vec![
                Series::new(y, t, legc(d, 1, c)),
                Series::new(format!("{y}d planned"), t, legc(d, 1, planned)),
            ],
        )
    };
    fig(
        format!("Cartesian foot 1 position ({case})"),
        SIMULATED_WINDOW,
        vec![
            pair(LegCol::FootX, LegCol::FootXD, "x1F"),
            pair(LegCol::FootY, LegCol::FootYD, "y1F"),
        ],
    )
}

/// Fig. 9: f_1xF for the cycloid and the sinusoid, both readings of (1b).
pub fn fx_cycloid_sine(cyc: &Done, printed: &Done, sine_a: &Done) -> Figure {
    let runs = [
        ("cycloid (1a)", cyc),
        ("sinusoid (1b), printed x (B)", printed),
        ("sinusoid (1b), cycloid's x (A)", sine_a),
    ];
    let panel = |y_label: &str, c: LegCol| {
        Panel::new(
            y_label,
            runs.iter()
                .map(|(label, d)| Series::new(*label, col(d, Col::T), legc(d, 1, c)))
                .collect(),
        )
    };
    fig(
        "Ground reaction force f1xF: cycloidal vs sinusoidal foot trajectory (WG, β = 0.5, ideal joints)".into(),
        SIMULATED_WINDOW,
        vec![panel("f1xF [N]", LegCol::Fx), panel("y1F [m]", LegCol::FootY)],
    )
}

/// Figs 10, 11: y_1F and f_1yF for one ground model.
pub fn ground(d: &Done, case: &str) -> Figure {
    let t = col(d, Col::T);
    fig(
        format!("Foot 1 height and vertical ground force ({case})"),
        SIMULATED_WINDOW,
        vec![
            one("y1F", "y1F [m]", t, legc(d, 1, LegCol::FootY)),
            one("f1yF", "f1yF [N]", t, legc(d, 1, LegCol::Fy)),
        ],
    )
}

/// Leg-1 foot tracking error |P_1F - P_1Fd| [m] of a run.
pub fn foot_error(d: &Done) -> Vec<f64> {
    metrics::distance(
        legc(d, 1, LegCol::FootX),
        legc(d, 1, LegCol::FootY),
        legc(d, 1, LegCol::FootXD),
        legc(d, 1, LegCol::FootYD),
    )
}

/// The force-feedback figure: leg-1 foot tracking error with and without, per soil.
pub fn force_feedback(runs: &[&Done]) -> Figure {
    let find = |n: &str| runs.iter().find(|d| d.exp.name == n);
    let panels = FF_SOILS
        .iter()
        .filter_map(|soil| {
            let on = find(&ff_name(soil, true))?;
            let off = find(&ff_name(soil, false))?;
            Some(Panel::new(
                format!("{soil}: |P1F-P1Fd| [m]"),
                vec![
                    Series::new("with force feedback", col(on, Col::T), &foot_error(on)),
                    Series::new("without", col(off, Col::T), &foot_error(off)),
                ],
            ))
        })
        .collect();
    Figure {
        title: format!(
            "Leg 1 foot tracking error with and without force feedback (τmax = {FF_TORQUE_MAX_NM} N m)"
        ),
        x_label: "t [s]".into(),
        x_range: None,
        panels,
    }
}

/// In-air inertial torque (90th percentile of abs(tau_11I)) against t_T,
/// with the 1 / t_T^2 law through the middle point.
pub fn transfer_time(runs: &[&Done]) -> Figure {
    let tt: Vec<f64> = runs
        .iter()
        .map(|d| {
            let c = d.cfg.legs[0];
            f64::from((1.0 - c.duty_factor) * c.step_length / c.body_velocity)
        })
        .collect();
    let tau: Vec<f64> = runs.iter().map(|d| d.air_p90(LegCol::TauI1)).collect();
    // Sorted by t_T, so the lines run left to right.
    let mut pts: Vec<(f64, f64)> = tt.iter().copied().zip(tau.iter().copied()).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
    let mid = pts.len() / 2;
    let k = pts.get(mid).map_or(f64::NAN, |p| p.1 * p.0 * p.0);
    let law: Vec<f64> = x.iter().map(|t| k / (t * t)).collect();
    Figure {
        title: "In-air inertial hip torque against the transfer time t_T (WG, beta 0.35-0.8)"
            .into(),
        x_label: "t_T [s]".into(),
        x_range: None,
        panels: vec![Panel::new(
            "tau_11I, 90th pct in air [N m]",
            vec![
                Series::new("measured", &x, &y),
                Series::new("k / t_T^2 through the middle point", &x, &law),
            ],
        )],
    }
}
