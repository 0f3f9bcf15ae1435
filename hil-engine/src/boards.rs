//! `hil firmware boards` and `hil firmware build --board NAME`: the board
//! images of `controller/firmware/boards/*` without knowing target triples.
//!
//! The board list is the folder list: each board crate describes itself in
//! its Cargo.toml (`[package.metadata.board]`: chip, link, runner, bin), its
//! `.cargo/config.toml` names the target, its `memory.x` the memory. A new
//! board (another QEMU machine, a RISC-V one) is a new folder.

use crate::error::HilError;
use crate::transport::firmware::{tail, workspace_dir};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What `hil firmware build` builds.
#[derive(Debug, Clone, Default)]
pub struct BuildRequest {
    /// The board (see [`boards`]).
    pub board: String,
    /// The leg a one-leg board serves (HIL_LEG, 1..=127).
    pub leg: Option<u8>,
    /// Cargo features of the board crate, e.g. free-running.
    pub features: Option<String>,
}

/// One board crate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Board {
    /// The folder name (`mps2-an386`, `stm32g474`, ...).
    pub name: String,
    /// Its folder.
    pub dir: PathBuf,
    /// The Rust target triple (`.cargo/config.toml` `[build] target`).
    pub target: String,
    /// The chip or machine.
    pub chip: String,
    /// The link to the plant.
    pub link: String,
    /// How `cargo run` runs it.
    pub runner: String,
    /// The binary to build.
    pub bin: String,
    /// Flash [bytes] (memory.x).
    pub flash_bytes: u64,
    /// RAM [bytes] (memory.x).
    pub ram_bytes: u64,
}

/// Every board under `controller/firmware/boards`, by name.
pub fn boards() -> Result<Vec<Board>, HilError> {
    let root = workspace_dir().join("boards");
    let rd = std::fs::read_dir(&root).map_err(|e| HilError::io(root.display().to_string(), e))?;
    let mut out = Vec::new();
    for entry in rd.flatten() {
        let dir = entry.path();
        if dir.join("Cargo.toml").is_file() {
            out.push(board(&dir)?);
        }
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(out)
}

fn read(path: &Path) -> Result<String, HilError> {
    std::fs::read_to_string(path).map_err(|e| HilError::io(path.display().to_string(), e))
}

fn bad(path: &Path, what: &str) -> HilError {
    HilError::BadInput(format!("{}: {what}", path.display()))
}

/// Reads one board folder.
pub fn board(dir: &Path) -> Result<Board, HilError> {
    let manifest = dir.join("Cargo.toml");
    let doc: toml::Table = read(&manifest)?
        .parse()
        .map_err(|e| bad(&manifest, &format!("{e}")))?;
    let meta = doc
        .get("package")
        .and_then(|p| p.get("metadata"))
        .and_then(|m| m.get("board"))
        .ok_or_else(|| bad(&manifest, "no [package.metadata.board]"))?;
    let field = |k: &str| -> Result<String, HilError> {
        meta.get(k)
            .and_then(|v| v.as_str())
            .map(str::to_string)
            .ok_or_else(|| bad(&manifest, &format!("[package.metadata.board] has no {k}")))
    };
    let config = dir.join(".cargo/config.toml");
    let cfg: toml::Table = read(&config)?
        .parse()
        .map_err(|e| bad(&config, &format!("{e}")))?;
    let target = cfg
        .get("build")
        .and_then(|b| b.get("target"))
        .and_then(|t| t.as_str())
        .ok_or_else(|| bad(&config, "no [build] target"))?
        .to_string();
    let memx = dir.join("memory.x");
    let mem = read(&memx)?;
    let length = |region: &str| {
        memory_length(&mem, region).ok_or_else(|| bad(&memx, &format!("no {region} LENGTH")))
    };
    Ok(Board {
        name: dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        dir: dir.to_path_buf(),
        target,
        chip: field("chip")?,
        link: field("link")?,
        runner: field("runner")?,
        bin: field("bin")?,
        flash_bytes: length("FLASH")?,
        ram_bytes: length("RAM")?,
    })
}

/// The LENGTH of `region` in a linker script's MEMORY block (`512K`, `4M`, `0x1000`).
pub fn memory_length(script: &str, region: &str) -> Option<u64> {
    let line = script
        .lines()
        .find(|l| l.trim_start().starts_with(region) && l.contains("LENGTH"))?;
    let v = line
        .split("LENGTH")
        .nth(1)?
        .trim_start_matches([' ', '='])
        .trim();
    let v = v.trim_end_matches([',', ' ']);
    let (num, mult) = match v.chars().last()? {
        'K' | 'k' => (&v[..v.len() - 1], 1024),
        'M' | 'm' => (&v[..v.len() - 1], 1024 * 1024),
        _ => (v, 1),
    };
    let n = match num.strip_prefix("0x") {
        Some(h) => u64::from_str_radix(h, 16).ok()?,
        None => num.parse().ok()?,
    };
    Some(n * mult)
}

/// `b` bytes as whole MiB or KiB.
pub fn kib(b: u64) -> String {
    if b.is_multiple_of(1024 * 1024) {
        format!("{} MiB", b / (1024 * 1024))
    } else {
        format!("{} KiB", b / 1024)
    }
}

/// Builds a board's image; returns its path and the board.
pub fn build(a: &BuildRequest) -> Result<(PathBuf, Board), HilError> {
    let all = boards()?;
    let Some(b) = all.iter().find(|b| b.name == a.board).cloned() else {
        let names: Vec<&str> = all.iter().map(|b| b.name.as_str()).collect();
        return Err(HilError::BadInput(format!(
            "--board {:?}: no such board; the boards are {}",
            a.board,
            names.join(", ")
        )));
    };
    if let Some(leg) = a.leg {
        if !(1..=protocol::MAX_LEGS).contains(&leg) {
            return Err(HilError::BadInput(format!(
                "--leg {leg}: a leg node number is 1..={}",
                protocol::MAX_LEGS
            )));
        }
    }
    let target_dir = workspace_dir().join("target");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(&cargo);
    cmd.current_dir(&b.dir)
        .args(["build", "--release", "--bin", &b.bin, "--target", &b.target])
        .arg("--target-dir")
        .arg(&target_dir);
    if let Some(f) = &a.features {
        cmd.args(["--features", f]);
    }
    if let Some(leg) = a.leg {
        cmd.env("HIL_LEG", leg.to_string());
    }
    let out = cmd
        .output()
        .map_err(|e| HilError::RunFailed(format!("cannot run {cargo:?}: {e}")))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let hint = if err.contains("target may not be installed")
            || err.contains("can't find crate for `core`")
        {
            format!(
                "the Rust target {} is not installed: run `rustup target add {}`\n",
                b.target, b.target
            )
        } else {
            String::new()
        };
        return Err(HilError::RunFailed(format!(
            "building board {} failed: {hint}{}",
            b.name,
            tail(&err, 25)
        )));
    }
    Ok((target_dir.join(&b.target).join("release").join(&b.bin), b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_lengths_parse() {
        let m = "MEMORY\n{\n  FLASH : ORIGIN = 0x08000000, LENGTH = 512K\n  RAM   : ORIGIN = 0x20000000, LENGTH = 4M\n}\n";
        assert_eq!(memory_length(m, "FLASH"), Some(512 * 1024));
        assert_eq!(memory_length(m, "RAM"), Some(4 * 1024 * 1024));
        assert_eq!(memory_length(m, "CCM"), None);
        assert_eq!(
            memory_length("  RAM : ORIGIN = 0, LENGTH = 0x1000", "RAM"),
            Some(4096)
        );
    }

    #[test]
    fn every_board_folder_describes_itself() {
        let b = boards().unwrap();
        let names: Vec<&str> = b.iter().map(|b| b.name.as_str()).collect();
        for want in ["mps2-an386", "stm32f405", "stm32g474"] {
            assert!(names.contains(&want), "{names:?}");
        }
        for x in &b {
            assert!(x.flash_bytes > 0 && x.ram_bytes > 0, "{x:?}");
        }
        for x in b.iter().filter(|x| x.name.starts_with("stm32")) {
            assert_eq!(x.target, "thumbv7em-none-eabihf", "{}", x.name);
        }
        // Every emulated machine is a board whose target is the machine's.
        for m in crate::transport::firmware::MACHINES {
            let x = b.iter().find(|x| x.name == m.name);
            assert_eq!(x.map(|x| x.target.as_str()), Some(m.target), "{}", m.name);
        }
        let err = build(&BuildRequest {
            board: "nope".into(),
            leg: None,
            features: None,
        })
        .unwrap_err();
        assert!(err.to_string().contains("mps2-an386"), "{err}");
    }
}
