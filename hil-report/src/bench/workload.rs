//! The measured workloads, of `hil bench`:
//! a standing plant of n legs and a hexapod's leg controllers fed samples.

use controller::{joint_reference, LegConfig, LegController, Sample};
use plant::{GroundModel, Integrator, JointLevel, LegInit, Model, Param, Plant};

/// Why a workload could not be set up (a bad leg count or model key).
#[derive(Debug, Clone, PartialEq)]
pub struct WorkloadError(pub String);

impl std::fmt::Display for WorkloadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "bench workload: {}", self.0)
    }
}

/// Inverse kinematics of the two-link leg (eq. 4), knee bent backwards.
fn ik(l1: f64, l2: f64, rel: [f64; 2]) -> [f64; 2] {
    let d2 = rel[0] * rel[0] + rel[1] * rel[1];
    let c2 = ((d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let t2 = -c2.acos();
    let phi = rel[0].atan2(-rel[1]);
    [phi - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos()), t2]
}

/// The paper's full model for `n` legs: backlash joints (eq. 7-9),
/// non-linear compact-clay ground (eq. 12), RK2 at 20 kHz.
pub fn full_model(n: usize) -> Result<Model, WorkloadError> {
    let mut m = Model::paper_default();
    let legs = i64::try_from(n).map_err(|_| WorkloadError(format!("{n} legs")))?;
    let sets: [(&str, Param); 4] = [
        ("robot.legs", legs.into()),
        ("plant.integrator", "rk2".into()),
        ("plant.joint_level", "backlash".into()),
        ("plant.ground_model", "nonlinear".into()),
    ];
    for (k, v) in sets {
        m.set(k, v)
            .map_err(|e| WorkloadError(format!("{k}: {e}")))?;
    }
    let p = &m.plant;
    if p.integrator != Integrator::Rk2
        || p.joint_level != JointLevel::Backlash
        || p.ground_model != GroundModel::NonLinear
    {
        return Err(WorkloadError(
            "the model did not take rk2/backlash/nonlinear".into(),
        ));
    }
    Ok(m)
}

/// A plant of `n` legs standing on its feet, loaded by its weight, each
/// joint holding the static torque `g(q) - J^T F` (eq. 5-6) for that load.
pub fn standing_plant(n: usize) -> Result<Plant, WorkloadError> {
    let m = full_model(n)?;
    let ch = plant::dynamics::Chain::new(&m);
    let weight = ch.mass * m.plant.gravity_mps2;
    let sink = weight / m.ground.stiffness[1];
    let theta = ik(0.5, 0.5, [0.0, -0.9 - sink]);
    let init: Vec<LegInit> = (0..n)
        .map(|i| LegInit {
            hip: [-((i / 2) as f64), 0.9],
            hip_vel: [0.0; 2],
            theta,
            theta_dot: [0.0; 2],
        })
        .collect();
    let mut p = Plant::new(m, &init).map_err(|e| WorkloadError(format!("initial state: {e}")))?;
    let q = [0.0, 0.0, theta[0], theta[1]];
    let g = ch.gravity(&q);
    let jf = ch.foot_jacobian(&q);
    for leg in 0..n {
        p.set_torque_command(leg, [g[2] - jf[1][2] * weight, g[3] - jf[1][3] * weight]);
    }
    Ok(p)
}

/// Six leg controllers of the paper's hexapod (Table IV gains, wave gait),
/// started, with one sample per leg and tick: the reference one tick late.
pub struct ControllerWorkload {
    /// One controller per leg (leg 1 first).
    pub legs: Vec<LegController<4>>,
    /// `samples[k][i]`: leg i's sample at tick k.
    pub samples: Vec<Vec<Sample>>,
}

impl ControllerWorkload {
    /// The hexapod's controllers and `ticks` ticks of samples.
    pub fn hexapod(ticks: u32) -> Result<Self, WorkloadError> {
        let n = 6u8;
        let cfgs: Vec<LegConfig> = (1..=n).map(|l| LegConfig::paper_default(l, n)).collect();
        let mut legs = Vec::with_capacity(cfgs.len());
        for c in &cfgs {
            let mut leg =
                LegController::<4>::new(*c).map_err(|e| WorkloadError(format!("{e:?}")))?;
            leg.start();
            legs.push(leg);
        }
        let mut samples = Vec::with_capacity(ticks as usize);
        for k in 0..ticks {
            let mut row = Vec::with_capacity(legs.len());
            for (leg, c) in legs.iter().zip(&cfgs) {
                let plan = leg.planner().at_tick(k.saturating_sub(1));
                let r = joint_reference(&plan, c.link_lengths)
                    .map_err(|e| WorkloadError(format!("leg {}: {e:?}", c.leg)))?;
                row.push(Sample {
                    tick: k,
                    theta: r.theta,
                    foot_force: [0.0, 150.0],
                });
            }
            samples.push(row);
        }
        Ok(Self { legs, samples })
    }

    /// Ticks every leg through every sample; returns a checksum of the torques.
    pub fn run(&mut self) -> f32 {
        for leg in &mut self.legs {
            leg.reset();
            leg.start();
        }
        let mut sum = 0.0f32;
        for (k, row) in self.samples.iter().enumerate() {
            for (leg, s) in self.legs.iter_mut().zip(row) {
                sum += leg.tick(k as u32, Some(s)).tau[0];
            }
        }
        sum
    }

    /// Ticks per leg in one [`run`](Self::run).
    pub fn ticks(&self) -> usize {
        self.samples.len()
    }
}
