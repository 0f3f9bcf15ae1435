//! Test helpers: a small f64 inverse kinematics and standard initial states.
#![allow(dead_code)]

use plant::{LegInit, Model, Plant};

/// Forward-knee IK (MODEL.md section 2): link angles placing the foot at `rel` = foot - hip.
pub fn ik(l1: f64, l2: f64, rel: [f64; 2]) -> [f64; 2] {
    let d2 = rel[0] * rel[0] + rel[1] * rel[1];
    let c2 = ((d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let t2 = -c2.acos();
    // Angle of the hip-foot line from the downward vertical.
    let phi = rel[0].atan2(-rel[1]);
    let t1 = phi - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos());
    [t1, t2]
}

/// Foot - hip from the link angles.
pub fn fk(l1: f64, l2: f64, t: [f64; 2]) -> [f64; 2] {
    [
        l1 * t[0].sin() + l2 * (t[0] + t[1]).sin(),
        -(l1 * t[0].cos() + l2 * (t[0] + t[1]).cos()),
    ]
}

/// Nominal hips (pair k at x = -k S_P, y = height), feet at `foot_dx` ahead of the hip, `foot_y`.
pub fn stance(model: &Model, height: f64, foot_dx: f64, foot_y: f64) -> Vec<LegInit> {
    let [l1, l2] = model.robot.link_length_m;
    (0..model.n_legs())
        .map(|i| {
            let k = (i / 2) as f64;
            let hip = [-k * model.robot.stroke_pitch_m, height];
            LegInit {
                hip,
                hip_vel: [0.0; 2],
                theta: ik(l1, l2, [foot_dx, foot_y - height]),
                theta_dot: [0.0; 2],
            }
        })
        .collect()
}

/// Legs swinging high above the ground with varied joint rates.
pub fn flying(model: &Model, height: f64) -> Vec<LegInit> {
    (0..model.n_legs())
        .map(|i| {
            let k = (i / 2) as f64;
            let s = i as f64;
            LegInit {
                hip: [-k * model.robot.stroke_pitch_m, height],
                hip_vel: [0.3 - 0.1 * s, 0.2],
                theta: [0.3 + 0.1 * s, -0.6 - 0.05 * s],
                theta_dot: [2.0 - 0.5 * s, -3.0 + 0.7 * s],
            }
        })
        .collect()
}

pub fn plant(model: Model, init: &[LegInit]) -> Plant {
    Plant::new(model, init).expect("valid initial state")
}

/// Run for `seconds`, panicking on divergence.
pub fn run(p: &mut Plant, seconds: f64) {
    let n = (seconds / p.model().dt()).round() as u64;
    for _ in 0..n {
        p.step().expect("no divergence");
    }
}
