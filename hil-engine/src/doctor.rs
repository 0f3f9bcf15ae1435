//! `hil doctor`: what this machine offers the transports, said plainly.

use std::path::Path;
use std::process::Command;

/// One finding: a name, a yes/no/unknown answer and the evidence.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Finding {
    /// What was checked.
    pub what: &'static str,
    /// `yes`, `no` or `unknown`.
    pub answer: &'static str,
    /// How it was found, or what to do.
    pub detail: String,
}

fn finding(what: &'static str, answer: &'static str, detail: impl Into<String>) -> Finding {
    Finding {
        what,
        answer,
        detail: detail.into(),
    }
}

/// Whether the kernel has the CAN socket family (a raw CAN socket opens).
#[cfg(not(target_os = "linux"))]
pub fn can_sockets() -> Finding {
    finding(
        "CAN support (AF_CAN sockets)",
        "no",
        format!(
            "SocketCAN is Linux's; this host is {}",
            std::env::consts::OS
        ),
    )
}

/// Whether the kernel has the CAN socket family (a raw CAN socket opens).
#[cfg(target_os = "linux")]
pub fn can_sockets() -> Finding {
    use socketcan::Socket;
    match socketcan::CanSocket::open_iface(0) {
        Ok(_) => finding("CAN support (AF_CAN sockets)", "yes", "a raw CAN socket opened"),
        Err(e) if e.raw_os_error() == Some(97) => finding(
            "CAN support (AF_CAN sockets)",
            "no",
            format!("the kernel has no CAN protocol family ({e}); the vcan tests use the VM route (tests/vm)"),
        ),
        // Binding to interface 0 may be refused even where the family exists.
        Err(e) => finding(
            "CAN support (AF_CAN sockets)",
            "yes",
            format!("the socket family exists (binding any-interface said: {e})"),
        ),
    }
}

/// CAN interfaces present now (`/sys/class/net/*/type` = 280, ARPHRD_CAN).
pub fn can_interfaces() -> Vec<String> {
    let mut out = Vec::new();
    if let Ok(dir) = std::fs::read_dir("/sys/class/net") {
        for e in dir.flatten() {
            let t = std::fs::read_to_string(e.path().join("type")).unwrap_or_default();
            if t.trim() == "280" {
                out.push(e.file_name().to_string_lossy().into_owned());
            }
        }
    }
    out.sort();
    out
}

/// Whether a vcan interface can be created (tries and deletes one; needs root and `ip`).
pub fn vcan_creatable() -> Finding {
    let name = format!("vcanprobe{}", std::process::id() % 10000);
    match Command::new("ip")
        .args(["link", "add", "dev", &name, "type", "vcan"])
        .output()
    {
        Err(e) => finding(
            "vcan interfaces can be created",
            "unknown",
            format!("`ip` not runnable: {e}"),
        ),
        Ok(o) if o.status.success() => {
            let _ = Command::new("ip")
                .args(["link", "del", "dev", &name])
                .output();
            finding(
                "vcan interfaces can be created",
                "yes",
                "ip link add ... type vcan worked (probe interface deleted again)",
            )
        }
        Ok(o) => {
            let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
            let answer = if err.contains("Unknown device type") || err.contains("not supported") {
                "no"
            } else {
                "unknown"
            };
            finding(
                "vcan interfaces can be created",
                answer,
                format!("ip link add ... type vcan: {err}"),
            )
        }
    }
}

/// Serial devices found, and whether pseudo-terminal pairs can be made.
pub fn serial() -> (Vec<String>, Finding) {
    let mut ports: Vec<String> = serialport::available_ports()
        .map(|v| v.into_iter().map(|p| p.port_name).collect())
        .unwrap_or_default();
    ports.sort();
    #[cfg(not(unix))]
    let pty = finding(
        "pseudo-terminals (--transport pty)",
        "no",
        format!(
            "pseudo-terminals are unix's; this host is {}",
            std::env::consts::OS
        ),
    );
    #[cfg(unix)]
    let pty = match serialport::TTYPort::pair() {
        Ok(_) => finding(
            "pseudo-terminals (--transport pty)",
            "yes",
            "a PTY pair opened",
        ),
        Err(e) => finding("pseudo-terminals (--transport pty)", "no", e.to_string()),
    };
    (ports, pty)
}

/// Whether `program` is on PATH.
pub fn on_path(program: &str) -> Option<String> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(program))
        .find(|p| Path::new(p).is_file())
        .map(|p| p.display().to_string())
}

/// Every finding, in the order printed.
pub fn findings() -> Vec<Finding> {
    let mut out = vec![can_sockets()];
    let ifaces = can_interfaces();
    out.push(finding(
        "CAN interfaces present",
        if ifaces.is_empty() { "no" } else { "yes" },
        if ifaces.is_empty() {
            "none (on a workstation: modprobe vcan; ip link add dev vcan0 type vcan; ip link set up vcan0)".to_string()
        } else {
            ifaces.join(", ")
        },
    ));
    out.push(vcan_creatable());
    let (ports, pty) = serial();
    out.push(finding(
        "serial devices",
        if ports.is_empty() { "no" } else { "yes" },
        if ports.is_empty() {
            "none found".to_string()
        } else {
            ports.join(", ")
        },
    ));
    out.push(pty);
    for (what, prog, hint) in [
        (
            "Cortex-M4F emulator (--transport qemu)",
            "qemu-system-arm",
            "apt-get install -y --no-install-recommends qemu-system-arm",
        ),
        (
            "x86 emulator (vcan test VM, tests/vm)",
            "qemu-system-x86_64",
            "apt-get install -y --no-install-recommends qemu-system-x86",
        ),
        (
            "headless browser (viewer test)",
            "chromium",
            "apt-get install -y --no-install-recommends chromium",
        ),
    ] {
        out.push(match on_path(prog) {
            Some(p) => finding(what, "yes", p),
            None => finding(what, "no", format!("{prog} not on PATH: {hint}")),
        });
    }
    out
}

/// The report as printed by `hil doctor`.
pub fn report() -> String {
    findings()
        .iter()
        .map(|f| format!("{:<42} {:<8} {}\n", f.what, f.answer, f.detail))
        .collect()
}
