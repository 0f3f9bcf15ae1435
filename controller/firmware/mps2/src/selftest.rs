//! Firmware self-test under QEMU: the Pade coefficients against Table III,
//! the f32 math error bounds on a grid against libm's f64, and a run of
//! controller ticks against the torques the host (x86-64) build computed.
//! Exits through semihosting: status 0 if every check passed, 1 otherwise.

use crate::reference;
use controller::math;
use cortex_m_semihosting::{debug, hprintln};
use firmware_arm::meter::{self, SysTickMeter};

/// Bound of sin/cos for |x| <= 1000 (controller::math docs) [absolute].
const SIN_COS_BOUND: f64 = 1e-6;
/// Bound of atan2 [absolute, rad].
const ATAN2_BOUND: f64 = 1e-6;
/// sqrt is correctly rounded: no root may differ from the f64 root rounded to f32.
const SQRT_BOUND: f64 = 0.0;
/// Agreement of the computed Pade coefficients with Table III's 9-decimal values.
const PADE_BOUND: f64 = 5e-10;

/// The self-test's `main` on `machine`: prints each check and the
/// profile, then exits QEMU (status 0 if every check passed).
pub fn run(machine: &crate::Machine) -> ! {
    hprintln!("selftest on {} ({})", machine.name, machine.cpu);
    let mut failed = 0u32;
    let mut check = |name: &str, ok: bool, detail: f64| {
        hprintln!(
            "selftest {} {} ({:e})",
            if ok { "ok  " } else { "FAIL" },
            name,
            detail
        );
        if !ok {
            failed += 1;
        }
    };
    let e = pade_error();
    check("pade [4/4] alpha=0.5 vs Table III", e <= PADE_BOUND, e);
    let e = sin_cos_error();
    check("sin/cos |x| <= 1000", e <= SIN_COS_BOUND, e);
    let e = atan2_error();
    check("atan2 on a 201x201 grid", e <= ATAN2_BOUND, e);
    let e = sqrt_error();
    check(
        "sqrt correctly rounded (roots that differ)",
        e <= SQRT_BOUND,
        e,
    );
    let bad = tick_mismatches();
    check(
        "64 controller ticks bit-identical to the host build",
        bad == 0,
        f64::from(bad),
    );
    profile();
    if failed == 0 {
        hprintln!("selftest: all checks passed");
        debug::exit(debug::EXIT_SUCCESS);
    } else {
        hprintln!("selftest: {} check(s) failed", failed);
        debug::exit(debug::EXIT_FAILURE);
    }
    #[allow(clippy::empty_loop)]
    loop {}
}

/// Largest |computed - Table III| over a_k and b_k (infinite if the order is refused).
fn pade_error() -> f64 {
    let Ok(t) = controller::pade(0.5, 4) else {
        return f64::INFINITY;
    };
    let (a, b) = (reference::TABLE_III_A, reference::TABLE_III_B);
    if t.a().len() != a.len() || t.b().len() != b.len() {
        return f64::INFINITY;
    }
    let diff = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| libm::fabs(p - q))
            .fold(0.0, f64::max)
    };
    diff(t.a(), &a).max(diff(t.b(), &b))
}

fn sin_cos_error() -> f64 {
    let mut worst = 0.0f64;
    // A step incommensurate with pi over the whole range, and a fine one near 0.
    let grids: [(f32, f32, u32); 2] = [(-1000.0, 0.049_317, 40_555), (-7.0, 0.000_713, 19_636)];
    for (start, step, n) in grids {
        for i in 0..n {
            let x = start + step * i as f32;
            let (s, c) = math::sin_cos(x);
            let xd = f64::from(x);
            worst = worst
                .max(libm::fabs(f64::from(s) - libm::sin(xd)))
                .max(libm::fabs(f64::from(c) - libm::cos(xd)));
        }
    }
    worst
}

fn atan2_error() -> f64 {
    let mut worst = 0.0f64;
    for i in 0..=200 {
        for j in 0..=200 {
            let y = -2.0 + 0.02 * i as f32;
            let x = -2.0 + 0.02 * j as f32;
            let r = libm::atan2(f64::from(y), f64::from(x));
            worst = worst.max(libm::fabs(f64::from(math::atan2(y, x)) - r));
        }
    }
    worst
}

/// Roots that are not the f64 root rounded to f32 (the correctly rounded
/// one: f64 has more than 2 * 24 + 2 bits, so the double rounding is innocuous).
fn sqrt_error() -> f64 {
    let mut wrong = 0u32;
    let mut x = 1e-30f32;
    while x < 1e30 {
        let want = libm::sqrt(f64::from(x)) as f32;
        wrong += u32::from(math::sqrt(x).to_bits() != want.to_bits());
        x *= 1.013;
    }
    f64::from(wrong)
}

/// Ticks whose torque bits differ from the host build's.
fn tick_mismatches() -> u32 {
    let mut cfg = controller::LegConfig::paper_default(2, 6);
    cfg.force_feedback = true;
    let Ok(mut ctl) = controller::LegController::<4>::new(cfg) else {
        return u32::MAX;
    };
    ctl.start();
    let mut bad = 0;
    for (k, (x, want)) in reference::TICK_INPUTS
        .iter()
        .zip(reference::TICK_TAU_BITS.iter())
        .enumerate()
    {
        let sample = controller::Sample {
            tick: k as u32,
            theta: [x[0], x[1]],
            foot_force: [x[2], x[3]],
        };
        let o = ctl.tick(k as u32, Some(&sample));
        if [o.tau[0].to_bits(), o.tau[1].to_bits()] != *want {
            bad += 1;
        }
    }
    bad
}

/// Prints what one leg's tick costs, part by part (SysTick, calibrated).
fn profile() {
    let Some(mut core) = cortex_m::Peripherals::take() else {
        return;
    };
    meter::start(&mut core.SYST);
    let cal = meter::calibrate();
    let _ = firmware_core::profile::print::<SysTickMeter>(
        &mut Semihosting,
        &cal,
        &reference::TICK_INPUTS,
    );
}

/// Semihosting stdout as a `core::fmt::Write` sink.
struct Semihosting;

impl core::fmt::Write for Semihosting {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        cortex_m_semihosting::hprint!("{}", s);
        Ok(())
    }
}
