//! The CAN round trip: one socket sends, a second socket on the same
//! interface must receive the identical frame.

use std::fmt;
use std::time::{Duration, Instant};

use socketcan::{CanFrame, CanSocket, EmbeddedFrame, Socket, StandardId};

/// Identifier of the probe frame (11-bit standard id).
const PROBE_ID: u16 = 0x123;
/// Payload of the probe frame.
const PROBE_DATA: [u8; 8] = [0xDE, 0xAD, 0xBE, 0xEF, 0x01, 0x02, 0x03, 0x04];
/// How long the receiver waits for the frame.
const RECV_TIMEOUT: Duration = Duration::from_secs(2);

/// Why the round trip failed.
#[derive(Debug)]
pub enum ProbeError {
    /// Opening or binding a CAN_RAW socket on the interface failed.
    Open(String, std::io::Error),
    /// Setting the receive timeout failed.
    Timeout(std::io::Error),
    /// Sending the frame failed.
    Send(std::io::Error),
    /// No frame arrived (or the read failed).
    Receive(std::io::Error),
    /// The probe frame itself could not be built (a bug in the constants).
    Build,
    /// A frame arrived but differs from the one sent.
    Mismatch { sent: String, received: String },
}

impl fmt::Display for ProbeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProbeError::Open(iface, e) => write!(f, "cannot open CAN socket on {iface}: {e}"),
            ProbeError::Timeout(e) => write!(f, "cannot set receive timeout: {e}"),
            ProbeError::Build => write!(f, "probe frame {PROBE_ID:03X} could not be built"),
            ProbeError::Send(e) => write!(f, "send failed: {e}"),
            ProbeError::Receive(e) => write!(f, "receive failed: {e}"),
            ProbeError::Mismatch { sent, received } => {
                write!(f, "mismatch: sent {sent}, received {received}")
            }
        }
    }
}

/// Opens a CAN_RAW socket bound to all interfaces (ifindex 0): this fails
/// with EAFNOSUPPORT (os error 97) when the kernel has no CAN core.
pub fn can_core() -> Result<(), std::io::Error> {
    CanSocket::open_iface(0).map(drop)
}

/// Sends the probe frame on `iface` and receives it on a second socket.
pub fn round_trip(iface: &str) -> Result<String, ProbeError> {
    let open =
        |what| CanSocket::open(iface).map_err(|e| ProbeError::Open(format!("{iface} ({what})"), e));
    let rx = open("rx")?;
    let tx = open("tx")?;
    rx.set_read_timeout(RECV_TIMEOUT)
        .map_err(ProbeError::Timeout)?;
    let id = StandardId::new(PROBE_ID).ok_or(ProbeError::Build)?;
    let frame = CanFrame::new(id, &PROBE_DATA).ok_or(ProbeError::Build)?;
    let start = Instant::now();
    tx.write_frame(&frame).map_err(ProbeError::Send)?;
    let got = rx.read_frame().map_err(ProbeError::Receive)?;
    let rtt = start.elapsed();
    let (sent, received) = (describe(&frame), describe(&got));
    if got.id() != frame.id() || got.data() != frame.data() {
        return Err(ProbeError::Mismatch { sent, received });
    }
    Ok(format!(
        "sent {sent} on {iface}, received {received} on a second socket after {} us",
        rtt.as_micros()
    ))
}

/// A frame as `ID#HEXDATA`, the form candump uses.
fn describe(frame: &CanFrame) -> String {
    let id = match frame.id() {
        socketcan::Id::Standard(s) => format!("{:03X}", s.as_raw()),
        socketcan::Id::Extended(e) => format!("{:08X}", e.as_raw()),
    };
    let data: String = frame.data().iter().map(|b| format!("{b:02X}")).collect();
    format!("{id}#{data}")
}
