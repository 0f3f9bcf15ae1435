//! The self-test's cost profile: what one leg's tick costs, part by part,
//! in instructions (SysTick under `-icount shift=0`, calibrated), over a
//! vector of samples fed to leg 1 (in transfer over the first half cycle)
//! and leg 2 (in support). The last line times the whole node as the
//! lockstep engine does (Sync and Sensor frame in, Command frame out), so
//! the per-leg figure of a walk can be checked in seconds.

use crate::meter::{elapsed, Calibration, Histogram, Meter};
use controller::node::{leg_config, leg_params, Node, NodeSettings};
use controller::{joint_reference, GaitClock, LegConfig, LegController, Sample};
use core::fmt::Write;
use core::hint::black_box;
use protocol::{
    CommandRepr, FaultCode, Message, NodeState, SensorRepr, StatusByte, SyncRepr, PLANT,
};

/// Bins of each part's histogram (one SysTick count each).
const BINS: usize = 1024;

/// The legs the profile runs (paper defaults, force feedback on).
const LEGS: [u8; 2] = [1, 2];

/// The parts timed, in print order.
#[derive(Default)]
struct Parts {
    plan: Histogram<BINS>,
    jref: Histogram<BINS>,
    tick: Histogram<BINS>,
    parse: Histogram<BINS>,
    emit: Histogram<BINS>,
    node: Histogram<BINS>,
    clock_whole: Histogram<BINS>,
    clock_general: Histogram<BINS>,
    sqrt: Histogram<BINS>,
    sqrtf: Histogram<BINS>,
    sin_cos: Histogram<BINS>,
    atan2: Histogram<BINS>,
    mul8: Histogram<BINS>,
    add8: Histogram<BINS>,
    div8: Histogram<BINS>,
}

/// Writes the profile of `inputs` (theta1, theta2, force_x, force_y per
/// tick), measured on meter `M`, to `out`: one line per part.
pub fn print<M: Meter>(
    out: &mut dyn Write,
    cal: &Calibration,
    inputs: &[[f32; 4]],
) -> core::fmt::Result {
    let mut p = Parts::default();
    for leg in LEGS {
        run::<M>(&mut p, leg, inputs);
    }
    clocks::<M>(&mut p, inputs.len() as u32);
    math::<M>(&mut p, inputs);
    for (name, h) in [
        ("GaitClock::at, 2,000 ticks per cycle", &p.clock_whole),
        ("GaitClock::at, V_F = 0.3 (not whole)", &p.clock_general),
        ("Planner::at_tick", &p.plan),
        ("joint_reference", &p.jref),
        ("LegController::tick", &p.tick),
        ("Message::parse_addressed(sensor)", &p.parse),
        ("Message::emit(command)", &p.emit),
        ("Node::handle(sync + sensor)", &p.node),
        ("controller::math::sqrt", &p.sqrt),
        ("libm::sqrtf", &p.sqrtf),
        ("controller::math::sin_cos", &p.sin_cos),
        ("controller::math::atan2", &p.atan2),
        ("8 f32 multiplies", &p.mul8),
        ("8 f32 additions", &p.add8),
        ("8 f32 divisions", &p.div8),
    ] {
        writeln!(
            out,
            "profile {}: median {} max {} instructions over {} ticks (resolution {} instructions)",
            name,
            cal.instructions_of(h.median()),
            cal.instructions_of(h.max()),
            h.len(),
            cal.instructions_of(1)
        )?;
    }
    Ok(())
}

/// Times every part for `leg` over `inputs` (ticks 0, 1, ...).
fn run<M: Meter>(p: &mut Parts, leg: u8, inputs: &[[f32; 4]]) {
    let mut cfg = LegConfig::paper_default(leg, 6);
    cfg.force_feedback = true;
    let Ok(mut ctl) = LegController::<4>::new(cfg) else {
        return;
    };
    ctl.start();
    let Some(mut node) = configured_node(&cfg) else {
        return;
    };
    for (k, x) in inputs.iter().enumerate() {
        let k = k as u32;
        let sensor = Message::Sensor(SensorRepr::from_newtons(
            [Some(x[0]), Some(x[1])],
            [Some(x[2]), Some(x[3])],
            cfg.force_lsb,
            protocol::seq::seq4(k),
        ));
        let Ok(frame) = sensor.emit(leg) else { return };
        let t0 = M::now();
        let _ = black_box(Message::parse_addressed(black_box(&frame)));
        p.parse.record(elapsed::<M>(t0, M::now()));
        let t0 = M::now();
        let plan = black_box(ctl.planner().at_tick(black_box(k)));
        p.plan.record(elapsed::<M>(t0, M::now()));
        let t0 = M::now();
        let _ = black_box(joint_reference(black_box(&plan), cfg.link_lengths));
        p.jref.record(elapsed::<M>(t0, M::now()));
        let sample = Sample {
            tick: k,
            theta: [x[0], x[1]],
            foot_force: [x[2], x[3]],
        };
        let t0 = M::now();
        let o = black_box(ctl.tick(k, Some(black_box(&sample))));
        p.tick.record(elapsed::<M>(t0, M::now()));
        let cmd = Message::Command(CommandRepr {
            tau: [Some(o.tau[0]), Some(o.tau[1])],
            seq: protocol::seq::seq8(k),
            status: StatusByte {
                state: NodeState::Running,
                fault: FaultCode::None,
                saturated: o.saturated,
            },
        });
        let t0 = M::now();
        let _ = black_box(black_box(&cmd).emit(leg));
        p.emit.record(elapsed::<M>(t0, M::now()));
        let Ok(sync) = Message::Sync(SyncRepr::for_tick(k)).emit(PLANT) else {
            return;
        };
        let t0 = M::now();
        let _ = black_box(node.handle(black_box(&sync)));
        let _ = black_box(node.handle(black_box(&frame)));
        p.node.record(elapsed::<M>(t0, M::now()));
    }
}

/// Times the math functions and the f32 operations on the samples'
/// values (hardware instructions with an FPU, library calls without).
fn math<M: Meter>(p: &mut Parts, inputs: &[[f32; 4]]) {
    for x in inputs {
        let (a, b) = (x[0], x[1]);
        let r2 = a * a + b * b;
        let t0 = M::now();
        let _ = black_box(controller::math::sqrt(black_box(r2)));
        p.sqrt.record(elapsed::<M>(t0, M::now()));
        let t0 = M::now();
        let _ = black_box(libm::sqrtf(black_box(r2)));
        p.sqrtf.record(elapsed::<M>(t0, M::now()));
        let t0 = M::now();
        let _ = black_box(controller::math::sin_cos(black_box(a + b)));
        p.sin_cos.record(elapsed::<M>(t0, M::now()));
        let t0 = M::now();
        let _ = black_box(controller::math::atan2(black_box(a), black_box(b)));
        p.atan2.record(elapsed::<M>(t0, M::now()));
        let v = black_box([a, b, x[2], x[3], a + 1.0, b - 1.0, x[2] * 0.5, x[3] + 3.0]);
        let t0 = M::now();
        let mut acc = black_box(1.000_1f32);
        for &y in &v {
            acc *= y;
        }
        let _ = black_box(acc);
        p.mul8.record(elapsed::<M>(t0, M::now()));
        let t0 = M::now();
        let mut acc = black_box(0.1f32);
        for &y in &v {
            acc += y;
        }
        let _ = black_box(acc);
        p.add8.record(elapsed::<M>(t0, M::now()));
        let t0 = M::now();
        let mut acc = black_box(1.0e6f32);
        for &y in &v {
            acc /= y + 7.0;
        }
        let _ = black_box(acc);
        p.div8.record(elapsed::<M>(t0, M::now()));
    }
}

/// Times the gait clock of the paper's whole cycle and of one that is not whole.
fn clocks<M: Meter>(p: &mut Parts, ticks: u32) {
    let whole = GaitClock::new(1.0, 2000.0, 1.0, 0.5);
    let general = GaitClock::new(1.0, 2000.0, 0.3, 1.0 / 3.0);
    for k in 0..ticks {
        let k = k * 7919;
        for (clock, h) in [
            (&whole, &mut p.clock_whole),
            (&general, &mut p.clock_general),
        ] {
            let t0 = M::now();
            let _ = black_box(black_box(clock).at(black_box(k)));
            h.record(elapsed::<M>(t0, M::now()));
        }
    }
}

/// A node for `cfg.leg` configured through the config exchange, as the plant does it.
fn configured_node(cfg: &LegConfig) -> Option<Node> {
    let mut node = Node::new(cfg.leg, NodeSettings::default());
    for f in leg_params(cfg).to_frames(cfg.leg).ok()? {
        let _ = node.handle(&f);
    }
    let want = leg_config(&leg_params(cfg), &NodeSettings::default())?;
    (node.controller()?.config() == &want).then_some(node)
}
