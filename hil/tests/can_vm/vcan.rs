//! The SocketCAN HIL over virtual CAN: plant and controllers as two
//! processes on six interfaces, vcan0 to vcan5 (one bus per leg, the
//! layout of `--transport can:vcan0,...,vcan5`), lockstep, must give the
//! in-process log bit for bit; bus.log names each frame's interface.
//!
//! Route: where the running kernel can create vcan interfaces the test runs
//! natively; where it cannot (this project's CI kernels have no CAN at all)
//! it boots the small VM of `tests/vm` (Debian's stock kernel with the CAN
//! modules) and runs the same command there: this package's own `hil`
//! binary, the one the other tests run, with its libraries copied into the
//! guest. It prints the route it took and is never skipped.

use std::path::Path;
use std::process::Command;

const VM: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/vm");
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// One interface per leg.
const TRANSPORT: &str = "can:vcan0,vcan1,vcan2,vcan3,vcan4,vcan5";

/// bus.log of a six-bus run: every leg's frames on its own interface, the
/// plant's Sync on all six (candump -l lines, replayable by canplayer).
fn check_bus_log(log: &Path) {
    let text = std::fs::read_to_string(log).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
    let mut syncs = [0usize; 6];
    for line in text.lines() {
        let mut f = line.split_whitespace();
        let (_t, iface, frame) = (f.next().unwrap(), f.next().unwrap(), f.next().unwrap());
        let bus: usize = iface
            .strip_prefix("vcan")
            .and_then(|b| b.parse().ok())
            .filter(|b| *b < 6)
            .unwrap_or_else(|| panic!("interface {iface:?} in {line}"));
        let id = u16::from_str_radix(frame.split('#').next().unwrap(), 16).unwrap();
        match protocol::id::unpack(id) {
            Ok((protocol::Function::Sync, _)) => syncs[bus] += 1,
            Ok((_, leg)) if leg > 0 => assert_eq!(usize::from(leg), bus + 1, "{line}"),
            _ => {}
        }
    }
    assert_eq!(syncs, [6000; 6], "a Sync per tick on every bus");
}

/// bus.log's lines from 1 s on, the interfaces named can0..can5: after the
/// handshake's backlog (how often the plant repeats the configuration
/// depends on how soon the controllers answer) every frame and its bit
/// timing are the same over every link.
fn walk_lines(log: &Path) -> Vec<String> {
    std::fs::read_to_string(log)
        .unwrap_or_else(|e| panic!("{}: {e}", log.display()))
        .lines()
        .filter(|l| l[1..l.find(')').unwrap()].parse::<f64>().unwrap() >= 1.0)
        .map(|l| l.replacen(" vcan", " can", 1))
        .collect()
}

/// The joint laws (`controller.law`): each walks over vcan.
const LAWS: &[&str] = controller::config::Law::NAMES;

/// SHA-256 of ticks.csv of the default walk with `law`, run in-process
/// through the library.
fn inproc_hash(out: &Path, law: &str) -> String {
    let mut doc = toml::Table::new();
    let mut c = toml::Table::new();
    c.insert("law".into(), toml::Value::String(law.into()));
    doc.insert("controller".into(), toml::Value::Table(c));
    let cfg = hil_engine::config::build(doc).expect("default config");
    let opts = hil_engine::run::RunOptions {
        force: false,
        phases: false,
        extra_logs: Vec::new(),
        bus_profile: None,
        out: out.to_path_buf(),
        progress: None,
        spawn_controllers: true,
        controller_exe: None,
        stop: None,
        notify: None,
    };
    let o = hil_engine::run::run(&cfg, &opts).expect("in-process run");
    assert!(o.failure.is_none(), "{:?}", o.failure);
    o.summary.log_sha256.clone()
}

/// The guest's script (busybox sh): every law's walk over `$1`, one run
/// folder each under /out.
const VM_SCRIPT: &str = "set -e\nfor law in $LAWS; do hil run --quiet --transport \"$1\" --out /out/run-$law --set controller.law=$law; done\n";

/// bus.log over vcan equals the in-process one from 1 s on, else the first
/// lines that differ.
fn same_bus_log(vcan: &Path, inproc: &Path, law: &str) {
    let (vm, host) = (walk_lines(vcan), walk_lines(inproc));
    assert!(vm.len() > 60_000, "{law}: {} lines", vm.len());
    let first = vm.iter().zip(&host).position(|(a, b)| a != b);
    assert!(
        vm == host,
        "{law}: bus.log over vcan differs from in-process after 1 s ({} and {} lines): first at line {first:?}:\n{}",
        vm.len(),
        host.len(),
        first.map_or(String::new(), |i| {
            let to = (i + 6).min(vm.len()).min(host.len());
            format!("vcan:\n{}\nin-process:\n{}", vm[i..to].join("\n"), host[i..to].join("\n"))
        })
    );
}

fn hash_of(path: &Path) -> String {
    use sha2::{Digest, Sha256};
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Why run-in-vm.sh failed, one distinct message per exit code.
fn vm_failure(code: Option<i32>, stderr: &str) -> String {
    let what = match code {
        Some(1) => "the HIL run inside the VM failed (payload exit status non-zero)",
        Some(2) => "the VM harness was called wrongly or not prepared",
        Some(3) => "CAN setup failed in the guest (a module or vcan0)",
        Some(4) => "no verdict line from the guest: kernel panic or crash",
        Some(5) => "timeout: the VM did not finish in time",
        Some(6) => "files returned from the guest do not match its manifest",
        _ => "the VM harness failed in an unexpected way",
    };
    let tail: Vec<&str> = stderr.lines().rev().take(25).collect();
    let tail: Vec<&str> = tail.into_iter().rev().collect();
    format!("{what} (exit {code:?}):\n{}", tail.join("\n"))
}

#[test]
fn vcan_lockstep_two_processes_match_the_inproc_log() {
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join("vcan");
    let _ = std::fs::remove_dir_all(&scratch);
    std::fs::create_dir_all(&scratch).unwrap();
    let want: Vec<String> = LAWS
        .iter()
        .map(|law| inproc_hash(&scratch.join(format!("inproc-{law}")), law))
        .collect();

    let probe = Command::new("sh")
        .arg(format!("{VM}/host-can.sh"))
        .output()
        .expect("sh runs");
    let native = probe.status.success();
    let bin = Path::new(env!("CARGO_BIN_EXE_hil"));
    // Where each law's run folder is.
    let runs: Vec<std::path::PathBuf> = if native {
        eprintln!("vcan route: native (this kernel has vcan)");
        for i in 0..6 {
            let dev = format!("vcan{i}");
            let _ = Command::new("ip")
                .args(["link", "add", "dev", &dev, "type", "vcan"])
                .status();
            let _ = Command::new("ip")
                .args(["link", "set", "up", &dev])
                .status();
        }
        LAWS.iter()
            .map(|law| {
                let out = scratch.join(format!("native-{law}"));
                let o = Command::new(bin)
                    .args(["run", "--quiet", "--transport", TRANSPORT, "--out"])
                    .arg(&out)
                    .args(["--set", &format!("controller.law={law}")])
                    .output()
                    .unwrap();
                assert!(
                    o.status.success(),
                    "hil {law} over {TRANSPORT} failed: {}",
                    String::from_utf8_lossy(&o.stderr)
                );
                out
            })
            .collect()
    } else {
        eprintln!(
            "vcan route: vm (this kernel has no CAN: {})",
            String::from_utf8_lossy(&probe.stdout)
                .lines()
                .filter(|l| l.starts_with("vcan") || l.starts_with("can-"))
                .collect::<Vec<_>>()
                .join("; ")
        );
        let prep = Command::new("bash")
            .arg(format!("{VM}/prepare.sh"))
            .output()
            .expect("bash runs");
        assert!(
            prep.status.success(),
            "preparing the VM failed:\n{}",
            String::from_utf8_lossy(&prep.stderr)
        );
        let share = scratch.join("vm");
        std::fs::create_dir_all(&share).unwrap();
        let script = scratch.join("walks.sh");
        std::fs::write(&script, format!("LAWS='{}'\n{VM_SCRIPT}", LAWS.join(" "))).unwrap();
        let o = Command::new("bash")
            .arg(format!("{VM}/run-in-vm.sh"))
            .arg(bin)
            .arg(TRANSPORT)
            .env("VM_SCRIPT", &script)
            .env("VM_OUT_HOST", &share)
            .env("VM_TIMEOUT", "900")
            .output()
            .expect("bash runs");
        let stderr = String::from_utf8_lossy(&o.stderr);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{}",
            vm_failure(o.status.code(), &stderr)
        );
        assert_eq!(
            stdout.matches("completed 6000 ticks").count(),
            LAWS.len(),
            "every law's run in the VM completed: {stdout}"
        );
        LAWS.iter()
            .map(|law| {
                let run = share.join(format!("run-{law}"));
                let controller_log = std::fs::read_to_string(run.join("controller.log"))
                    .expect("the controller process wrote its log");
                assert!(
                    controller_log.contains(TRANSPORT),
                    "{law}: the controllers ran as a second process on {TRANSPORT}: {controller_log}"
                );
                run
            })
            .collect()
    };
    let mut got = Vec::new();
    for ((law, run), want) in LAWS.iter().zip(&runs).zip(&want) {
        check_bus_log(&run.join("bus.log"));
        same_bus_log(
            &run.join("bus.log"),
            &scratch.join(format!("inproc-{law}/bus.log")),
            law,
        );
        let h = hash_of(&run.join("ticks.csv"));
        eprintln!("{law}: inproc {want}\n{law}: vcan   {h}");
        got.push(h);
    }
    // .ci/run prints this, so the route taken shows in CI's log too.
    let route = if native { "native" } else { "vm" };
    let _ = std::fs::write(
        format!("{ROOT}/target/vcan-route.txt"),
        format!(
            "vcan test route: {route}; laws {}; ticks.csv equal to in-process for each: {}\n",
            LAWS.join(", "),
            got == want
        ),
    );
    assert_eq!(
        got, want,
        "the vcan lockstep logs differ from the in-process logs ({LAWS:?})"
    );
}
