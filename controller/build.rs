//! Sets `cfg(soft_float)` where f32 has no hardware (src/float.rs): Arm
//! targets with the soft-float ABI (thumbv6m, thumbv7m, thumbv8m.base,
//! thumbv7em-none-eabi), RISC-V without the F extension, or the feature
//! `soft-float` (which lets the host run the soft path against its FPU).
use std::env;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(soft_float)");
    let var = |k: &str| env::var(k).unwrap_or_default();
    let arch = var("CARGO_CFG_TARGET_ARCH");
    let features = var("CARGO_CFG_TARGET_FEATURE");
    let has = |f: &str| features.split(',').any(|x| x == f);
    let soft = match arch.as_str() {
        "arm" => var("CARGO_CFG_TARGET_ABI") != "eabihf",
        "riscv32" | "riscv64" => !has("f"),
        _ => false,
    };
    if soft || env::var_os("CARGO_FEATURE_SOFT_FLOAT").is_some() {
        println!("cargo::rustc-cfg=soft_float");
    }
    println!("cargo::rerun-if-changed=build.rs");
}
