//! The FMU file: a zip archive (stored, not compressed) of
//! modelDescription.xml, the shared library under `binaries/<platform>/`,
//! and `resources/` with the configuration the instance builds its plant
//! from and the token that ties the binary's instances to this description.

use crate::vars;
use crate::xml::{self, Description, Fmi};
use hil_engine::config::RunConfig;
use std::path::{Path, PathBuf};

/// The shared library's file name as cargo builds it.
pub const LIBRARY: &str = "libhil_fmu.so";

/// The environment variable that names the shared library explicitly.
pub const LIBRARY_ENV: &str = "HIL_FMU_LIBRARY";

/// The FMU's shared library: `$HIL_FMU_LIBRARY`, else beside the running
/// program (cargo puts it there, or in `deps/` when `hil` was built).
pub fn find_library() -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os(LIBRARY_ENV) {
        let p = PathBuf::from(p);
        return if p.is_file() {
            Ok(p)
        } else {
            Err(format!("{LIBRARY_ENV}={}: no such file", p.display()))
        };
    }
    let exe = std::env::current_exe().map_err(|e| format!("where this program is: {e}"))?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let tried = [dir.join(LIBRARY), dir.join("deps").join(LIBRARY)];
    // Both exist after `cargo build -p hil-fmu` then `-p hil`: the newer
    // is the one built from the same sources as this program.
    let modified = |p: &PathBuf| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    tried.iter().filter(|p| p.is_file()).max_by_key(|p| modified(p)).cloned().ok_or_else(|| {
        format!(
            "the FMU's shared library {LIBRARY} is not beside this program (looked for {} and {}): build it with `cargo build --release -p hil-fmu`, or name it with {LIBRARY_ENV}",
            tried[0].display(),
            tried[1].display()
        )
    })
}

/// A token that changes with everything the binary's instances must agree
/// on: the standard, the configuration's text and the variables.
pub fn token(fmi: Fmi, config: &str, legs: usize) -> String {
    // FNV-1a 128-bit would do; two 64-bit FNV-1a passes with different
    // seeds give the GUID's 128 bits from the same bytes.
    let text = format!(
        "{fmi:?}\n{}\n{config}\n{}",
        env!("CARGO_PKG_VERSION"),
        vars::variables(legs)
            .iter()
            .map(|v| format!("{} {}", v.vr, v.name))
            .collect::<Vec<_>>()
            .join("\n")
    );
    let fnv = |seed: u64| {
        text.bytes().fold(seed, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x8422_2325_cbf2_9ce4));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// Writes the FMU of `cfg` for `fmi` to `out`, with the library `lib`;
/// `tool` is the generation tool's name and source identity.
pub fn write_fmu(
    fmi: Fmi,
    cfg: &RunConfig,
    lib: &Path,
    tool: &str,
    out: &Path,
) -> Result<u64, String> {
    let config =
        toml::to_string(&cfg.doc).map_err(|e| format!("the configuration as TOML: {e}"))?;
    let config = format!(
        "# The configuration this FMU's plant is built from (hil fmu); its\n# parameters are set on top of it.\n{config}"
    );
    let legs = cfg.model.n_legs();
    let token = token(fmi, &config, legs);
    let vars = vars::variables(legs);
    let desc = xml::model_description(
        fmi,
        &Description {
            cfg,
            token: &token,
            tool,
        },
        &vars,
    );
    let binary = std::fs::read(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
    let files: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), desc.into_bytes()),
        (
            format!("binaries/{}/{}.so", fmi.platform(), xml::MODEL_IDENTIFIER),
            binary,
        ),
        ("resources/config.toml".into(), config.into_bytes()),
        ("resources/token".into(), format!("{token}\n").into_bytes()),
    ];
    let zip = stored_zip(&files);
    let tmp = out.with_extension("fmu.part");
    std::fs::write(&tmp, &zip).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, out).map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(zip.len() as u64)
}

/// A zip archive of `files` (name, bytes), each stored (method 0), with
/// its CRC-32, local headers and the central directory (PKWARE APPNOTE 4.3).
pub fn stored_zip(files: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    // 1980-01-01 00:00, the zip epoch: the archive does not depend on the clock.
    let (time, date) = (0u16, (1u16 << 5) | 1);
    for (name, data) in files {
        let crc = crc32fast::hash(data);
        let offset = out.len() as u32;
        let size = data.len() as u32;
        let n = name.len() as u16;
        let header = |sig: u32, central: bool, buf: &mut Vec<u8>| {
            buf.extend_from_slice(&sig.to_le_bytes());
            if central {
                buf.extend_from_slice(&((3u16 << 8) | 20).to_le_bytes()); // made by: Unix, 2.0
            }
            buf.extend_from_slice(&20u16.to_le_bytes()); // needed: 2.0
            buf.extend_from_slice(&0u16.to_le_bytes()); // flags
            buf.extend_from_slice(&0u16.to_le_bytes()); // stored
            buf.extend_from_slice(&time.to_le_bytes());
            buf.extend_from_slice(&date.to_le_bytes());
            buf.extend_from_slice(&crc.to_le_bytes());
            buf.extend_from_slice(&size.to_le_bytes());
            buf.extend_from_slice(&size.to_le_bytes());
            buf.extend_from_slice(&n.to_le_bytes());
            buf.extend_from_slice(&0u16.to_le_bytes()); // extra
            if central {
                buf.extend_from_slice(&0u16.to_le_bytes()); // comment
                buf.extend_from_slice(&0u16.to_le_bytes()); // disk
                buf.extend_from_slice(&0u16.to_le_bytes()); // internal attributes
                let mode: u32 = if name.ends_with(".so") {
                    0o100755
                } else {
                    0o100644
                };
                buf.extend_from_slice(&(mode << 16).to_le_bytes()); // external: unix mode
                buf.extend_from_slice(&offset.to_le_bytes());
            }
            buf.extend_from_slice(name.as_bytes());
        };
        header(0x0403_4b50, false, &mut out);
        out.extend_from_slice(data);
        header(0x0201_4b50, true, &mut central);
    }
    let cd_offset = out.len() as u32;
    let cd_size = central.len() as u32;
    out.extend_from_slice(&central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes()); // this disk
    out.extend_from_slice(&0u16.to_le_bytes()); // the directory's disk
    out.extend_from_slice(&(files.len() as u16).to_le_bytes());
    out.extend_from_slice(&(files.len() as u16).to_le_bytes());
    out.extend_from_slice(&cd_size.to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes()); // comment
    out
}
