//! canprobe: proof payload for the tests/vm harness.
//!
//! `canprobe [IFACE]` sends one CAN frame on IFACE (default vcan0) from one
//! socket and receives it on a second socket bound to the same interface;
//! exit 0 only if the received frame matches. Other modes exercise the
//! harness: `--exit N`, `--sleep SECONDS`, `--write FILE BYTES`, and
//! `--can-core` (exit 0 if an AF_CAN raw socket opens, 1 if not).
#![forbid(unsafe_code)]

mod args;
mod probe;

use std::process::ExitCode;

use args::Mode;

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mode = match args::parse(&argv) {
        Ok(mode) => mode,
        Err(e) => {
            eprintln!("canprobe: {e}");
            return ExitCode::from(2);
        }
    };
    match mode {
        Mode::Probe { iface } => match probe::round_trip(&iface) {
            Ok(report) => {
                println!("canprobe: {report}");
                println!("canprobe: MATCH");
                ExitCode::SUCCESS
            }
            Err(e) => {
                println!("canprobe: FAIL {e}");
                ExitCode::from(1)
            }
        },
        Mode::CanCore => match probe::can_core() {
            Ok(()) => {
                println!("canprobe: CAN core present (AF_CAN raw socket opened)");
                ExitCode::SUCCESS
            }
            Err(e) => {
                println!("canprobe: no CAN core: {e}");
                ExitCode::from(1)
            }
        },
        Mode::Exit { code } => {
            println!("canprobe: exiting with code {code}");
            ExitCode::from(code)
        }
        Mode::Sleep { seconds } => {
            println!("canprobe: sleeping {seconds} s");
            std::thread::sleep(std::time::Duration::from_secs(seconds));
            ExitCode::SUCCESS
        }
        Mode::Write { path, bytes } => match write_pattern(&path, bytes) {
            Ok(()) => {
                println!("canprobe: wrote {bytes} bytes to {path}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                println!("canprobe: FAIL writing {path}: {e}");
                ExitCode::from(1)
            }
        },
    }
}

/// Writes exactly `bytes` bytes of deterministic CSV-like lines to `path`.
fn write_pattern(path: &str, bytes: u64) -> std::io::Result<()> {
    use std::io::Write;
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut written = 0u64;
    let mut line = 0u64;
    while written < bytes {
        let text = format!("{line},{}\n", line.wrapping_mul(2_654_435_761) % 1_000_003);
        let remaining = usize::try_from(bytes - written).unwrap_or(usize::MAX);
        let take = text.len().min(remaining);
        out.write_all(&text.as_bytes()[..take])?;
        written += take as u64;
        line += 1;
    }
    out.flush()
}
