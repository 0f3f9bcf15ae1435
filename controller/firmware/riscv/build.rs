//! Puts link.x (the linker script; the board's memory.x gives it MEMORY)
//! on the linker path of every image that uses this crate.
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    std::fs::write(out.join("link.x"), include_bytes!("link.x")).expect("write link.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=link.x");
    println!("cargo:rerun-if-changed=build.rs");
}
