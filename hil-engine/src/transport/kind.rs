//! Which link carries the frames, as a user names it.

/// Which link carries the frames.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TransportKind {
    /// Plant and controllers in one process, frames through a queue.
    Inproc,
    /// A pseudo-terminal pair created by `hil`, serial framing.
    Pty,
    /// A serial device at the path, serial framing.
    Serial(String),
    /// A SocketCAN interface (vcan0, can0).
    Can(String),
    /// The firmware image on an emulated Cortex-M4F (qemu-system-arm), serial framing over its UART.
    Qemu,
}

impl TransportKind {
    /// Parses `inproc | pty | qemu | serial:PATH | can:IFACE`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "inproc" => Ok(Self::Inproc),
            "pty" => Ok(Self::Pty),
            "qemu" => Ok(Self::Qemu),
            _ => {
                if let Some(p) = s.strip_prefix("serial:").filter(|p| !p.is_empty()) {
                    Ok(Self::Serial(p.to_string()))
                } else if let Some(i) = s.strip_prefix("can:").filter(|i| !i.is_empty()) {
                    Ok(Self::Can(i.to_string()))
                } else {
                    Err(format!(
                        "transport {s:?}: allowed inproc, pty, qemu, serial:PATH, can:IFACE"
                    ))
                }
            }
        }
    }

    /// The name written in logs (`inproc`, `pty`, `serial:/dev/..`, `can:vcan0`).
    pub fn name(&self) -> String {
        match self {
            Self::Inproc => "inproc".into(),
            Self::Pty => "pty".into(),
            Self::Serial(p) => format!("serial:{p}"),
            Self::Can(i) => format!("can:{i}"),
            Self::Qemu => "qemu".into(),
        }
    }
}
