//! memory.x and the linker scripts (cortex-m-rt's link.x, defmt's defmt.x),
//! and the leg this image serves: `HIL_LEG` (1..=127, default 1).
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    std::fs::write(out.join("memory.x"), include_bytes!("memory.x")).expect("write memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    println!("cargo:rustc-link-arg-bins=-Tdefmt.x");
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-env-changed=HIL_LEG");
    let leg = std::env::var("HIL_LEG").unwrap_or_else(|_| "1".into());
    let n: u8 = match leg.trim().parse() {
        Ok(n) if (1..=127).contains(&n) => n,
        _ => panic!("HIL_LEG={leg:?}: expected a leg node number 1..=127"),
    };
    std::fs::write(
        out.join("leg.rs"),
        format!("/// The leg this image serves (HIL_LEG).\npub const LEG: u8 = {n};\n"),
    )
    .expect("write leg.rs");
}
