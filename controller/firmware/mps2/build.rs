//! Writes the self-test's reference data into OUT_DIR: Table III's Pade
//! coefficients (read from reference/paper-tables.toml) and a controller
//! tick vector computed by the host (x86-64) build of the controller. (Each
//! board's own build script gives the linker its memory.x.)
use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    println!("cargo:rerun-if-changed=build.rs");
    let tables = "../../../reference/paper-tables.toml";
    println!("cargo:rerun-if-changed={tables}");
    let text = std::fs::read_to_string(tables).expect("read reference/paper-tables.toml");
    let (a, b) = table_iii(&text);
    let mut src = String::new();
    writeln!(src, "/// Table III, a_k (reference/paper-tables.toml).").unwrap();
    writeln!(src, "pub const TABLE_III_A: [f64; {}] = {a:?};", a.len()).unwrap();
    writeln!(src, "/// Table III, b_k (reference/paper-tables.toml).").unwrap();
    writeln!(src, "pub const TABLE_III_B: [f64; {}] = {b:?};", b.len()).unwrap();
    let (inputs, taus) = tick_vector();
    writeln!(
        src,
        "/// Self-test samples: (theta1, theta2, force_x, force_y) per tick."
    )
    .unwrap();
    writeln!(
        src,
        "pub const TICK_INPUTS: [[f32; 4]; {}] = {inputs:?};",
        inputs.len()
    )
    .unwrap();
    writeln!(src, "/// The host build's torque bits for those samples (leg 2, paper defaults, force feedback on).").unwrap();
    writeln!(
        src,
        "pub const TICK_TAU_BITS: [[u32; 2]; {}] = {taus:?};",
        taus.len()
    )
    .unwrap();
    std::fs::write(out.join("reference.rs"), src).expect("write reference.rs");
}

/// The `a` and `b` arrays of the `[pade]` section.
fn table_iii(text: &str) -> (Vec<f64>, Vec<f64>) {
    let section = text
        .split("\n[")
        .find(|s| s.starts_with("pade]"))
        .expect("paper-tables.toml has a [pade] section");
    let array = |key: &str| -> Vec<f64> {
        let line = section
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{key} =")))
            .unwrap_or_else(|| panic!("[pade] has no {key}"));
        let inner = line.split('[').nth(1).and_then(|s| s.split(']').next());
        inner
            .expect("an array")
            .split(',')
            .map(|v| v.trim().parse::<f64>().expect("a number"))
            .collect()
    };
    (array("a"), array("b"))
}

/// Deterministic samples near the stance pose and the host controller's torques.
#[allow(clippy::type_complexity)]
fn tick_vector() -> (Vec<[f32; 4]>, Vec<[u32; 2]>) {
    let mut cfg = controller::LegConfig::paper_default(2, 6);
    cfg.force_feedback = true;
    let mut ctl = controller::LegController::<4>::new(cfg).expect("paper default is valid");
    ctl.start();
    let mut inputs = Vec::new();
    let mut taus = Vec::new();
    for k in 0..64u32 {
        let s = k as f32 * 0.37;
        let x = [
            0.15 + 0.05 * s.sin(),
            -0.6 + 0.04 * (1.3 * s).cos(),
            5.0 * s.cos(),
            if k % 16 < 8 {
                180.0 + 20.0 * s.sin()
            } else {
                0.0
            },
        ];
        let sample = controller::Sample {
            tick: k,
            theta: [x[0], x[1]],
            foot_force: [x[2], x[3]],
        };
        let o = ctl.tick(k, Some(&sample));
        inputs.push(x);
        taus.push([o.tau[0].to_bits(), o.tau[1].to_bits()]);
    }
    (inputs, taus)
}
