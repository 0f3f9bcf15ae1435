//! The firmware image for the qemu transport: where it comes from, how big
//! it is, and the figures it reports at the end of a run.
//!
//! The emulated machines ([`MACHINES`], chosen by `qemu.machine`): each is
//! a board crate of the firmware workspace built for its own target.
//!
//! Lookup, first match wins: the config key `qemu.firmware` (an ELF path),
//! the environment variable `HIL_FIRMWARE`, or, when this binary runs from a
//! source checkout, an image built with cargo from the machine's board crate
//! `controller/firmware/boards/NAME` (`cargo build --release --target
//! TARGET`, into `controller/firmware/target/`; needs `rustup target add
//! TARGET`). An installed `hil` far from its sources needs one of the first
//! two (and `qemu.machine` naming the machine the image was built for).

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::process::Command;

/// One emulated machine the firmware runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QemuMachine {
    /// QEMU's machine name (`-machine`), also the board crate's folder.
    pub name: &'static str,
    /// The emulator program.
    pub program: &'static str,
    /// Debian's package of the emulator.
    pub package: &'static str,
    /// QEMU's CPU model (`-cpu`).
    pub cpu: &'static str,
    /// The processor, for people.
    pub processor: &'static str,
    /// The Rust target triple the board crate builds for.
    pub target: &'static str,
    /// Whether the processor has a floating-point unit for f32.
    pub fpu: bool,
    /// Most instructions one leg's tick may take (the budget of its class).
    pub budget: u32,
    /// Extra emulator arguments of this machine.
    pub args: &'static [&'static str],
}

/// The budget of a processor with an f32 FPU (M4F, M33) [instructions per
/// leg per tick]: a 100 MHz part then spends under 0.02 ms of 0.5 ms.
pub const BUDGET_FPU: u32 = 2000;
/// The budget of a processor without one (M3, rv32imac) [instructions per
/// leg per tick]: a 72 MHz part then spends under 0.21 ms of 0.5 ms.
pub const BUDGET_SOFT_FLOAT: u32 = 15_000;

/// Every machine `--transport qemu` runs (`qemu.machine`); the first is the default.
pub const MACHINES: &[QemuMachine] = &[
    QemuMachine {
        name: "mps2-an386",
        program: "qemu-system-arm",
        package: "qemu-system-arm",
        cpu: "cortex-m4",
        processor: "Cortex-M4F (FPv4-SP)",
        target: "thumbv7em-none-eabihf",
        fpu: true,
        budget: BUDGET_FPU,
        args: &[],
    },
    QemuMachine {
        name: "mps2-an385",
        program: "qemu-system-arm",
        package: "qemu-system-arm",
        cpu: "cortex-m3",
        processor: "Cortex-M3 (no FPU)",
        target: "thumbv7m-none-eabi",
        fpu: false,
        budget: BUDGET_SOFT_FLOAT,
        args: &[],
    },
    QemuMachine {
        name: "mps2-an505",
        program: "qemu-system-arm",
        package: "qemu-system-arm",
        cpu: "cortex-m33",
        processor: "Cortex-M33 (FPv5-SP), secure state",
        target: "thumbv8m.main-none-eabihf",
        fpu: true,
        budget: BUDGET_FPU,
        args: &[],
    },
    QemuMachine {
        name: "virt",
        program: "qemu-system-riscv32",
        package: "qemu-system-misc",
        cpu: "rv32",
        processor: "RISC-V rv32imac (the image uses no F or D), machine mode",
        target: "riscv32imac-unknown-none-elf",
        fpu: false,
        budget: BUDGET_SOFT_FLOAT,
        // No firmware (OpenSBI): the reset vector jumps to the image, in machine mode.
        args: &["-bios", "none"],
    },
];

/// The machines' names, in the order of [`MACHINES`] (the config's choices).
pub const MACHINE_NAMES: &[&str] = &{
    let mut names = [""; MACHINES.len()];
    let mut i = 0;
    while i < names.len() {
        names[i] = MACHINES[i].name;
        i += 1;
    }
    names
};

/// The default machine (`mps2-an386`).
pub fn default_machine() -> &'static QemuMachine {
    &MACHINES[0]
}

/// The machine called `name`, or an error listing the machines.
pub fn machine(name: &str) -> Result<&'static QemuMachine, String> {
    MACHINES.iter().find(|m| m.name == name).ok_or_else(|| {
        let names: Vec<&str> = MACHINES.iter().map(|m| m.name).collect();
        format!(
            "qemu.machine = {name:?}: no such machine; the machines are {}",
            names.join(", ")
        )
    })
}

/// A machine's board crate folder in this repository.
pub fn crate_dir(m: &QemuMachine) -> PathBuf {
    workspace_dir().join("boards").join(m.name)
}

/// The firmware workspace (all boards; one target/ folder).
pub fn workspace_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../controller/firmware")
}

/// Whether the firmware's sources are where this binary was built from.
pub fn source_tree(m: &QemuMachine) -> bool {
    crate_dir(m).join("Cargo.toml").is_file()
}

/// The lockstep image for `m`: `configured` (`qemu.firmware`), `HIL_FIRMWARE`, or
/// built from the source tree.
pub fn lockstep_image(configured: Option<&Path>, m: &QemuMachine) -> Result<PathBuf, String> {
    if let Some(p) = configured {
        return Ok(p.to_path_buf());
    }
    match std::env::var_os("HIL_FIRMWARE") {
        Some(p) if !p.is_empty() => {
            let p = PathBuf::from(p);
            if p.is_file() {
                Ok(p)
            } else {
                Err(format!("HIL_FIRMWARE={}: no such file", p.display()))
            }
        }
        _ if source_tree(m) => build(m, "controller-firmware"),
        _ => Err(format!(
            "no firmware image: this hil runs away from its source tree ({} is gone), so it cannot build one; give an ELF image with --set qemu.firmware=PATH (or HIL_FIRMWARE=PATH); in a source checkout `hil firmware build --board {}` builds it into controller/firmware/target/{}/release/controller-firmware",
            crate_dir(m).display(),
            m.name,
            m.target
        )),
    }
}

/// Builds binary `bin` of machine `m`'s board crate (release) and returns its path.
pub fn build(m: &QemuMachine, bin: &str) -> Result<PathBuf, String> {
    let dir = crate_dir(m);
    let target = m.target;
    let target_dir = workspace_dir().join("target");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(&cargo)
        .args([
            "build",
            "--release",
            "--quiet",
            "--target",
            target,
            "--bin",
            bin,
        ])
        .arg("--manifest-path")
        .arg(dir.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(&target_dir)
        .output()
        .map_err(|e| format!("building the firmware: cannot run {cargo:?}: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let missing_target = err.contains("target may not be installed")
            || err.contains("can't find crate for `core`");
        let hint = if missing_target {
            format!("the Rust target {target} is not installed: run `rustup target add {target}` (or ./dev setup)\n")
        } else {
            String::new()
        };
        return Err(format!(
            "building the firmware ({}) failed: {hint}{}",
            dir.display(),
            tail(&err, 20)
        ));
    }
    Ok(target_dir.join(target).join("release").join(bin))
}

/// Flash and RAM of an image, as `size` (Berkeley) counts them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct ImageSizes {
    /// Allocated read-only sections (vector table, code, constants) [bytes].
    pub text_bytes: u64,
    /// Initialised writable data (in flash and in RAM) [bytes].
    pub data_bytes: u64,
    /// Zero-initialised and uninitialised statics [bytes].
    pub bss_bytes: u64,
}

/// Reads the section headers of a 32-bit little-endian ELF file.
pub fn image_sizes(path: &Path) -> Result<ImageSizes, String> {
    let b = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    elf32_sizes(&b).ok_or_else(|| format!("{}: not a 32-bit little-endian ELF", path.display()))
}

fn elf32_sizes(b: &[u8]) -> Option<ImageSizes> {
    let u16_at = |o: usize| Some(u16::from_le_bytes(b.get(o..o + 2)?.try_into().ok()?));
    let u32_at = |o: usize| Some(u32::from_le_bytes(b.get(o..o + 4)?.try_into().ok()?));
    if b.get(..6)? != b"\x7fELF\x01\x01" {
        return None;
    }
    let shoff = u32_at(0x20)? as usize;
    let shentsize = usize::from(u16_at(0x2E)?);
    let shnum = usize::from(u16_at(0x30)?);
    let mut s = ImageSizes::default();
    for i in 0..shnum {
        let h = shoff + i * shentsize;
        let (kind, flags, size) = (u32_at(h + 4)?, u32_at(h + 8)?, u64::from(u32_at(h + 20)?));
        const WRITE: u32 = 1;
        const ALLOC: u32 = 2;
        const NOBITS: u32 = 8;
        if flags & ALLOC == 0 {
            continue;
        }
        match (flags & WRITE != 0, kind == NOBITS) {
            (false, _) => s.text_bytes += size,
            (true, false) => s.data_bytes += size,
            (true, true) => s.bss_bytes += size,
        }
    }
    Some(s)
}

/// One leg's instruction counts per controller tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LegCounts {
    /// Leg number (1-based).
    pub leg: u8,
    /// Controller ticks counted.
    pub ticks: u64,
    /// Median instructions per tick.
    pub median: u64,
    /// Most instructions in one tick.
    pub max: u64,
}

/// What a qemu run reports about the firmware (summary.json's `firmware`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FirmwareFigures {
    /// The image that ran.
    pub image: String,
    /// QEMU's machine (`qemu.machine`).
    pub machine: String,
    /// The processor (QEMU's CPU model and what it has).
    pub cpu: String,
    /// The Rust target the image was built for.
    pub target: String,
    /// Whether the processor has an f32 FPU.
    pub fpu: bool,
    /// Median instructions per leg per controller tick (all legs pooled).
    pub instructions_per_tick_median: u64,
    /// Most instructions of one leg in one controller tick.
    pub instructions_per_tick_max: u64,
    /// The budget they are held against.
    pub instructions_budget_per_tick: u32,
    /// Max within the budget.
    pub within_budget: bool,
    /// Per leg.
    pub per_leg: Vec<LegCounts>,
    /// Median instructions per sensor batch (all six legs plus encoding the reply).
    pub instructions_per_batch_median: u64,
    /// Most instructions of one batch.
    pub instructions_per_batch_max: u64,
    /// Instructions per meter count measured at boot (the counts' resolution): SysTick on the Arm machines, minstret / 32 on RISC-V.
    pub instructions_per_systick_count: f64,
    /// Flash: text + data [bytes].
    pub flash_bytes: u64,
    /// Text (vector table, code, constants) [bytes].
    pub text_bytes: u64,
    /// Data [bytes].
    pub data_bytes: u64,
    /// Bss [bytes].
    pub bss_bytes: u64,
    /// Static RAM: data + bss (the stack is extra) [bytes].
    pub ram_bytes: u64,
    /// Most stack used, painted at reset and scanned at the end [bytes].
    pub stack_high_water_bytes: u64,
    /// Batches the firmware handled.
    pub batches: u64,
}

/// Parses the firmware's `firmware-report key=value ...` line (see the
/// firmware's report.rs) from machine `m` and adds the image's sizes.
pub fn parse_report(
    output: &str,
    image: &Path,
    sizes: ImageSizes,
    m: &QemuMachine,
) -> Result<FirmwareFigures, String> {
    let line = output
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix("firmware-report "))
        .ok_or("the firmware printed no report line")?;
    let get = |k: &str| -> Result<u64, String> {
        line.split_whitespace()
            .find_map(|kv| kv.strip_prefix(k)?.strip_prefix('='))
            .ok_or_else(|| format!("the firmware report has no {k}"))?
            .parse()
            .map_err(|e| format!("firmware report {k}: {e}"))
    };
    let per_leg = (1..=6u8)
        .map(|l| {
            Ok(LegCounts {
                leg: l,
                ticks: get(&format!("leg{l}_ticks"))?,
                median: get(&format!("leg{l}_median"))?,
                max: get(&format!("leg{l}_max"))?,
            })
        })
        .collect::<Result<Vec<_>, String>>()?
        .into_iter()
        .filter(|c| c.ticks > 0)
        .collect();
    let max = get("leg_max")?;
    let counts = get("calib_counts")?.max(1);
    Ok(FirmwareFigures {
        image: image.display().to_string(),
        machine: m.name.into(),
        cpu: format!("{} ({})", m.cpu, m.processor),
        // An image may say what built it (a firmware not built here:
        // contrib/c-firmware); otherwise the machine's Rust target.
        target: line
            .split_whitespace()
            .find_map(|kv| kv.strip_prefix("target="))
            .unwrap_or(m.target)
            .into(),
        fpu: m.fpu,
        instructions_per_tick_median: get("leg_median")?,
        instructions_per_tick_max: max,
        instructions_budget_per_tick: m.budget,
        within_budget: max <= u64::from(m.budget),
        per_leg,
        instructions_per_batch_median: get("batch_median")?,
        instructions_per_batch_max: get("batch_max")?,
        instructions_per_systick_count: get("calib_instructions")? as f64 / counts as f64,
        flash_bytes: sizes.text_bytes + sizes.data_bytes,
        text_bytes: sizes.text_bytes,
        data_bytes: sizes.data_bytes,
        bss_bytes: sizes.bss_bytes,
        ram_bytes: sizes.data_bytes + sizes.bss_bytes,
        stack_high_water_bytes: get("stack_high_water_bytes")?,
        batches: get("batches")?,
    })
}

/// The last `n` lines of `text`.
pub fn tail(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_report_line_parses_and_is_held_against_the_budget() {
        let mut line = String::from("boot\nfirmware-report calib_instructions=2000000 calib_counts=50000 batches=7 encode_errors=0 stack_high_water_bytes=1234 stack_size_bytes=9");
        for l in 1..=6 {
            line += &format!(
                " leg{l}_ticks={} leg{l}_median={} leg{l}_max={}",
                10 * (l % 2),
                100 + l,
                3000 + l
            );
        }
        line += " leg_ticks=30 leg_median=102 leg_max=3005 batch_ticks=10 batch_median=900 batch_max=950\n";
        let sizes = ImageSizes {
            text_bytes: 10,
            data_bytes: 2,
            bss_bytes: 5,
        };
        let f = parse_report(&line, Path::new("img"), sizes, default_machine()).unwrap();
        assert_eq!(
            f.per_leg.iter().map(|c| c.leg).collect::<Vec<_>>(),
            [1, 3, 5]
        );
        assert_eq!(
            (f.instructions_per_tick_median, f.instructions_per_tick_max),
            (102, 3005)
        );
        assert!(!f.within_budget);
        assert_eq!(f.instructions_per_systick_count, 40.0);
        assert_eq!(
            (f.flash_bytes, f.ram_bytes, f.stack_high_water_bytes),
            (12, 7, 1234)
        );
        assert_eq!(f.instructions_budget_per_tick, BUDGET_FPU);
        assert_eq!(
            (f.machine.as_str(), f.target.as_str()),
            ("mps2-an386", "thumbv7em-none-eabihf")
        );
        let m3 = machine("mps2-an385").unwrap();
        let f3 = parse_report(&line, Path::new("img"), sizes, m3).unwrap();
        assert!(f3.within_budget && !f3.fpu, "3005 <= 15,000 on the M3");
        let m = default_machine();
        assert!(parse_report("no report", Path::new("img"), sizes, m).is_err());
        assert!(parse_report("firmware-report batches=x", Path::new("img"), sizes, m).is_err());
        let e = machine("mps2-an999").unwrap_err();
        assert!(e.contains("mps2-an385") && e.contains("mps2-an999"), "{e}");
    }

    #[test]
    fn elf_sections_are_sorted_like_size_does() {
        // A minimal ELF32 header with three section headers: .text (alloc,
        // exec), .data (alloc, write), .bss (alloc, write, nobits).
        let mut b = vec![0u8; 0x34];
        b[..6].copy_from_slice(b"\x7fELF\x01\x01");
        b[0x20..0x24].copy_from_slice(&0x34u32.to_le_bytes());
        b[0x2E..0x30].copy_from_slice(&40u16.to_le_bytes());
        b[0x30..0x32].copy_from_slice(&4u16.to_le_bytes());
        for (kind, flags, size) in [(1u32, 6u32, 100u32), (1, 3, 20), (8, 3, 300), (1, 0, 9999)] {
            let mut h = [0u8; 40];
            h[4..8].copy_from_slice(&kind.to_le_bytes());
            h[8..12].copy_from_slice(&flags.to_le_bytes());
            h[20..24].copy_from_slice(&size.to_le_bytes());
            b.extend_from_slice(&h);
        }
        let s = elf32_sizes(&b).unwrap();
        assert_eq!((s.text_bytes, s.data_bytes, s.bss_bytes), (100, 20, 300));
        assert!(elf32_sizes(&b[..10]).is_none());
    }
}
