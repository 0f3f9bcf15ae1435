//! CANopen (CiA 301) frames as a drive speaks them, and the CiA 402 drive
//! profile's control and status words: the wire side of `bus.profile =
//! "cia402"` (the drive itself, its object dictionary and its SDO server
//! are the plant's, `hil-engine/src/bus/cia402/`).
//!
//! | service | COB-ID | data |
//! |---|---|---|
//! | NMT node control | 0x000 | command, node (0: all) |
//! | SYNC | 0x080 | none, or a counter |
//! | EMCY | 0x080 + node | error code u16, error register u8, 5 bytes |
//! | TPDO1..4 | 0x180, 0x280, 0x380, 0x480 + node | mapped objects |
//! | RPDO1..4 | 0x200, 0x300, 0x400, 0x500 + node | mapped objects |
//! | SDO server to client | 0x580 + node | 8 bytes |
//! | SDO client to server | 0x600 + node | 8 bytes |
//! | NMT error control (boot-up, heartbeat) | 0x700 + node | state |
//!
//! Every multi-byte value is little-endian.

use crate::frame::CanFrame;

/// The largest CANopen node-ID.
pub const MAX_NODE: u8 = 127;

/// COB-ID of NMT node control.
pub const NMT: u16 = 0x000;
/// COB-ID of SYNC.
pub const SYNC: u16 = 0x080;
/// Base of EMCY (plus the node-ID).
pub const EMCY: u16 = 0x080;
/// Base of the first TPDO (plus the node-ID; the next ones 0x100 apart).
pub const TPDO1: u16 = 0x180;
/// Base of the first RPDO.
pub const RPDO1: u16 = 0x200;
/// Base of the SDO server's answers.
pub const SDO_TX: u16 = 0x580;
/// Base of the SDO client's requests.
pub const SDO_RX: u16 = 0x600;
/// Base of NMT error control: boot-up and heartbeat.
pub const HEARTBEAT: u16 = 0x700;

/// An NMT state, as the heartbeat carries it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NmtState {
    /// The boot-up message's state (sent once, after initialisation).
    BootUp = 0x00,
    /// Stopped: only NMT and heartbeat.
    Stopped = 0x04,
    /// Operational: PDOs too.
    Operational = 0x05,
    /// Pre-operational: SDO, SYNC, EMCY, no PDO.
    PreOperational = 0x7F,
}

/// An NMT node-control command (CiA 301 7.2.8.3.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NmtCommand {
    /// Start remote node: to operational.
    Start,
    /// Stop remote node: to stopped.
    Stop,
    /// Enter pre-operational.
    PreOperational,
    /// Reset node: the application's values back to their defaults, then boot-up.
    ResetNode,
    /// Reset communication: the communication objects' values back, then boot-up.
    ResetCommunication,
}

impl NmtCommand {
    /// The command of its specifier byte.
    pub const fn from_byte(b: u8) -> Option<Self> {
        Some(match b {
            0x01 => Self::Start,
            0x02 => Self::Stop,
            0x80 => Self::PreOperational,
            0x81 => Self::ResetNode,
            0x82 => Self::ResetCommunication,
            _ => return None,
        })
    }

    /// Its specifier byte.
    pub const fn byte(self) -> u8 {
        match self {
            Self::Start => 0x01,
            Self::Stop => 0x02,
            Self::PreOperational => 0x80,
            Self::ResetNode => 0x81,
            Self::ResetCommunication => 0x82,
        }
    }
}

/// An NMT frame: the command and the node it addresses (0: every node),
/// if it is one.
pub fn parse_nmt(frame: &CanFrame) -> Option<(NmtCommand, u8)> {
    match (frame.raw_id(), frame.payload()) {
        (NMT, &[cmd, node]) => Some((NmtCommand::from_byte(cmd)?, node)),
        _ => None,
    }
}

/// The heartbeat (or boot-up) frame of `node` in `state`.
pub fn heartbeat(node: u8, state: NmtState) -> CanFrame {
    frame(HEARTBEAT + u16::from(node & MAX_NODE), &[state as u8])
}

/// An EMCY frame of `node`: the error code, the error register (1001h),
/// and five manufacturer-specific bytes.
pub fn emcy(node: u8, code: u16, register: u8, extra: [u8; 5]) -> CanFrame {
    let c = code.to_le_bytes();
    let d = [
        c[0], c[1], register, extra[0], extra[1], extra[2], extra[3], extra[4],
    ];
    frame(EMCY + u16::from(node & MAX_NODE), &d)
}

/// A frame whose identifier and length are valid by construction.
fn frame(id: u16, data: &[u8]) -> CanFrame {
    CanFrame::new(id & 0x7FF, &data[..data.len().min(8)]).unwrap_or_else(|_| unreachable!())
}

/// An SDO abort code (CiA 301 7.2.4.3.17) the drive answers with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Abort {
    /// 0503 0000h: toggle bit not alternated.
    Toggle,
    /// 0504 0001h: client/server command specifier not valid or unknown.
    Command,
    /// 0601 0001h: attempt to read a write-only object.
    WriteOnly,
    /// 0601 0002h: attempt to write a read-only object.
    ReadOnly,
    /// 0602 0000h: object does not exist in the object dictionary.
    NoObject,
    /// 0604 0041h: object cannot be mapped to the PDO.
    NotMappable,
    /// 0604 0042h: the number and length of the objects to be mapped would
    /// exceed the PDO length.
    PdoTooLong,
    /// 0607 0010h: data type does not match, length of service parameter
    /// does not match.
    Length,
    /// 0609 0011h: sub-index does not exist.
    NoSubIndex,
    /// 0609 0030h: invalid value for parameter (download only).
    Range,
    /// 0609 0031h: value of parameter written too high.
    TooHigh,
    /// 0609 0032h: value of parameter written too low.
    TooLow,
    /// 0800 0022h: data cannot be transferred or stored because of the
    /// present device state.
    DeviceState,
}

impl Abort {
    /// Its code.
    pub const fn code(self) -> u32 {
        match self {
            Self::Toggle => 0x0503_0000,
            Self::Command => 0x0504_0001,
            Self::WriteOnly => 0x0601_0001,
            Self::ReadOnly => 0x0601_0002,
            Self::NoObject => 0x0602_0000,
            Self::NotMappable => 0x0604_0041,
            Self::PdoTooLong => 0x0604_0042,
            Self::Length => 0x0607_0010,
            Self::NoSubIndex => 0x0609_0011,
            Self::Range => 0x0609_0030,
            Self::TooHigh => 0x0609_0031,
            Self::TooLow => 0x0609_0032,
            Self::DeviceState => 0x0800_0022,
        }
    }
}

/// An SDO request from the client (CiA 301 7.2.4.3), as the server reads it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SdoRequest {
    /// Initiate download: an expedited write (`data` of `len` 1..=4 bytes,
    /// `len` 4 when the size is not indicated), or the start of a
    /// segmented one (`size` bytes to come, when indicated).
    Download {
        /// Index.
        index: u16,
        /// Sub-index.
        sub: u8,
        /// Expedited: the value's bytes and how many of them are data.
        expedited: Option<([u8; 4], u8)>,
        /// Segmented: the size indicated, if any [bytes].
        size: Option<u32>,
    },
    /// A download segment: up to 7 bytes, the toggle bit, the last one.
    DownloadSegment {
        /// The toggle bit.
        toggle: bool,
        /// The bytes and how many are data.
        data: ([u8; 7], u8),
        /// No more segments follow.
        last: bool,
    },
    /// Initiate upload: a read of `index`/`sub`.
    Upload {
        /// Index.
        index: u16,
        /// Sub-index.
        sub: u8,
    },
    /// An upload segment request with its toggle bit.
    UploadSegment {
        /// The toggle bit.
        toggle: bool,
    },
    /// The client aborts the transfer.
    Abort,
    /// A command specifier this server does not serve (block transfers).
    Unknown {
        /// Index (as the frame would have it).
        index: u16,
        /// Sub-index.
        sub: u8,
    },
}

/// Reads an SDO request's 8 bytes; `None` if it is not 8 bytes long.
pub fn parse_sdo(data: &[u8]) -> Option<SdoRequest> {
    let d: &[u8; 8] = data.try_into().ok()?;
    let index = u16::from_le_bytes([d[1], d[2]]);
    let sub = d[3];
    let four = [d[4], d[5], d[6], d[7]];
    Some(match d[0] >> 5 {
        1 => {
            let (e, s) = (d[0] & 0x02 != 0, d[0] & 0x01 != 0);
            let n = (d[0] >> 2) & 0x03;
            match (e, s) {
                (true, true) => SdoRequest::Download {
                    index,
                    sub,
                    expedited: Some((four, 4 - n)),
                    size: None,
                },
                (true, false) => SdoRequest::Download {
                    index,
                    sub,
                    expedited: Some((four, 4)),
                    size: None,
                },
                (false, s) => SdoRequest::Download {
                    index,
                    sub,
                    expedited: None,
                    size: s.then(|| u32::from_le_bytes(four)),
                },
            }
        }
        0 => {
            let mut seg = [0u8; 7];
            seg.copy_from_slice(&d[1..8]);
            SdoRequest::DownloadSegment {
                toggle: d[0] & 0x10 != 0,
                data: (seg, 7 - ((d[0] >> 1) & 0x07)),
                last: d[0] & 0x01 != 0,
            }
        }
        2 => SdoRequest::Upload { index, sub },
        3 => SdoRequest::UploadSegment {
            toggle: d[0] & 0x10 != 0,
        },
        4 => SdoRequest::Abort,
        _ => SdoRequest::Unknown { index, sub },
    })
}

/// The server's answer to an initiate download.
pub fn download_ack(index: u16, sub: u8) -> [u8; 8] {
    let i = index.to_le_bytes();
    [0x60, i[0], i[1], sub, 0, 0, 0, 0]
}

/// The server's answer to a download segment.
pub fn download_segment_ack(toggle: bool) -> [u8; 8] {
    [0x20 | (u8::from(toggle) << 4), 0, 0, 0, 0, 0, 0, 0]
}

/// An expedited upload answer carrying `value` (1..=4 bytes).
pub fn upload_expedited(index: u16, sub: u8, value: &[u8]) -> [u8; 8] {
    let n = value.len().clamp(1, 4);
    let i = index.to_le_bytes();
    let mut d = [0x43 | (((4 - n) as u8) << 2), i[0], i[1], sub, 0, 0, 0, 0];
    d[4..4 + n].copy_from_slice(&value[..n]);
    d
}

/// The answer that opens a segmented upload of `size` bytes.
pub fn upload_segmented(index: u16, sub: u8, size: u32) -> [u8; 8] {
    let i = index.to_le_bytes();
    let s = size.to_le_bytes();
    [0x41, i[0], i[1], sub, s[0], s[1], s[2], s[3]]
}

/// An upload segment of up to 7 bytes, with its toggle bit, the last one or not.
pub fn upload_segment(toggle: bool, data: &[u8], last: bool) -> [u8; 8] {
    let n = data.len().min(7);
    let mut d = [0u8; 8];
    d[0] = (u8::from(toggle) << 4) | (((7 - n) as u8) << 1) | u8::from(last);
    d[1..1 + n].copy_from_slice(&data[..n]);
    d
}

/// An abort of the transfer of `index`/`sub`.
pub fn abort(index: u16, sub: u8, why: Abort) -> [u8; 8] {
    let i = index.to_le_bytes();
    let c = why.code().to_le_bytes();
    [0x80, i[0], i[1], sub, c[0], c[1], c[2], c[3]]
}

/// The SDO server's frame of `node` carrying `data`.
pub fn sdo_answer(node: u8, data: [u8; 8]) -> CanFrame {
    frame(SDO_TX + u16::from(node & MAX_NODE), &data)
}

/// Worst-case bits one drive puts on its bus per SYNC cycle with the
/// default PDOs: RPDO1 (controlword and target torque, 4 bytes) and TPDO1
/// (statusword and position actual value, 6), stuff bits and interframe
/// space included (`crate::budget::frame_bits_worst`).
pub const JOINT_BITS_PER_CYCLE: u32 =
    crate::budget::frame_bits_worst(4) + crate::budget::frame_bits_worst(6);

/// The worst-case load (fraction of `bitrate_bps`) of `joints` drives on
/// one bus at a SYNC cycle of `cycle_hz`: their default PDOs and the SYNC.
pub fn load(joints: u32, cycle_hz: f64, bitrate_bps: u32) -> f64 {
    let bits = joints * JOINT_BITS_PER_CYCLE + crate::budget::frame_bits_worst(0);
    f64::from(bits) * cycle_hz / f64::from(bitrate_bps)
}

/// CiA 402 (IEC 61800-7-201): the power drive system's state machine,
/// the controlword (6040h) that commands it and the statusword (6041h)
/// that shows it.
pub mod ds402 {
    /// A state of the power drive system's finite state machine (402 Figure 7).
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum State {
        /// Not ready to switch on (initialisation; left at once).
        NotReadyToSwitchOn,
        /// Switch on disabled: after initialisation and a fault reset.
        SwitchOnDisabled,
        /// Ready to switch on: no torque.
        ReadyToSwitchOn,
        /// Switched on: no torque, the drive ready.
        SwitchedOn,
        /// Operation enabled: the drive follows its mode's target.
        OperationEnabled,
        /// Quick stop active: the drive brakes to rest, then disables.
        QuickStopActive,
        /// Fault reaction active.
        FaultReactionActive,
        /// Fault: no torque until a fault reset.
        Fault,
    }

    impl State {
        /// Its statusword bits (0-3, 5, 6) with voltage enabled (bit 4) when powered.
        pub const fn statusword_bits(self) -> u16 {
            match self {
                Self::NotReadyToSwitchOn => 0x0000,
                Self::SwitchOnDisabled => 0x0040,
                Self::ReadyToSwitchOn => 0x0021,
                Self::SwitchedOn => 0x0023,
                Self::OperationEnabled => 0x0027,
                Self::QuickStopActive => 0x0007,
                Self::FaultReactionActive => 0x000F,
                Self::Fault => 0x0008,
            }
        }

        /// Its name as the canopen package's `BaseNode402.state` names it.
        pub const fn name(self) -> &'static str {
            match self {
                Self::NotReadyToSwitchOn => "NOT READY TO SWITCH ON",
                Self::SwitchOnDisabled => "SWITCH ON DISABLED",
                Self::ReadyToSwitchOn => "READY TO SWITCH ON",
                Self::SwitchedOn => "SWITCHED ON",
                Self::OperationEnabled => "OPERATION ENABLED",
                Self::QuickStopActive => "QUICK STOP ACTIVE",
                Self::FaultReactionActive => "FAULT REACTION ACTIVE",
                Self::Fault => "FAULT",
            }
        }

        /// Whether the drive applies torque in it.
        pub const fn powered(self) -> bool {
            matches!(self, Self::OperationEnabled | Self::QuickStopActive)
        }
    }

    /// A device control command of the controlword (402 Table 29).
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Command {
        /// Shutdown: 0xxx x110.
        Shutdown,
        /// Switch on: 0xxx 0111.
        SwitchOn,
        /// Switch on and enable operation: 0xxx 1111.
        EnableOperation,
        /// Disable voltage: 0xxx xx0x.
        DisableVoltage,
        /// Quick stop: 0xxx x01x.
        QuickStop,
        /// Fault reset: bit 7 rising (the others then ignored).
        FaultReset,
    }

    /// The command of controlword `cw` after `prev` (the fault reset is
    /// bit 7's rising edge).
    pub const fn command(prev: u16, cw: u16) -> Command {
        if cw & 0x80 != 0 && prev & 0x80 == 0 {
            return Command::FaultReset;
        }
        if cw & 0x02 == 0 {
            Command::DisableVoltage
        } else if cw & 0x04 == 0 {
            Command::QuickStop
        } else if cw & 0x01 == 0 {
            Command::Shutdown
        } else if cw & 0x08 == 0 {
            Command::SwitchOn
        } else {
            Command::EnableOperation
        }
    }

    /// The state `cmd` takes the drive to from `s`, or `None` if the state
    /// machine has no such transition (the command is then ignored, as a
    /// drive ignores it). Quick stop option codes 0-4: quick stop active
    /// leaves for switch on disabled only; transition 16 (back to operation
    /// enabled) exists for codes 5-8, which this drive does not offer.
    pub const fn next(s: State, cmd: Command) -> Option<State> {
        use Command as C;
        use State as S;
        Some(match (s, cmd) {
            // 2, 6, 8: shutdown.
            (S::SwitchOnDisabled | S::SwitchedOn | S::OperationEnabled, C::Shutdown) => {
                S::ReadyToSwitchOn
            }
            (S::ReadyToSwitchOn, C::Shutdown) => S::ReadyToSwitchOn,
            // 3 and 5: switch on, disable operation.
            (S::ReadyToSwitchOn | S::OperationEnabled, C::SwitchOn) => S::SwitchedOn,
            (S::SwitchedOn, C::SwitchOn) => S::SwitchedOn,
            // 4, and 3 + 4 at once.
            (S::SwitchedOn | S::ReadyToSwitchOn | S::OperationEnabled, C::EnableOperation) => {
                S::OperationEnabled
            }
            // 7, 9, 10, 12: disable voltage.
            (
                S::ReadyToSwitchOn
                | S::SwitchedOn
                | S::OperationEnabled
                | S::QuickStopActive
                | S::SwitchOnDisabled,
                C::DisableVoltage,
            ) => S::SwitchOnDisabled,
            // 11: quick stop; 7 and 10 from the states without torque.
            (S::OperationEnabled | S::QuickStopActive, C::QuickStop) => S::QuickStopActive,
            (S::ReadyToSwitchOn | S::SwitchedOn | S::SwitchOnDisabled, C::QuickStop) => {
                S::SwitchOnDisabled
            }
            // 15: fault reset.
            (S::Fault, C::FaultReset) => S::SwitchOnDisabled,
            (S::Fault, _) | (S::FaultReactionActive, _) => return None,
            (_, C::FaultReset) => return None,
            _ => return None,
        })
    }

    /// A mode of operation (6060h, 6061h) this drive has.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Mode {
        /// No mode (0).
        None = 0,
        /// Cyclic synchronous position (8).
        Csp = 8,
        /// Cyclic synchronous velocity (9).
        Csv = 9,
        /// Cyclic synchronous torque (10).
        Cst = 10,
    }

    impl Mode {
        /// The mode of its code, if this drive has it.
        pub const fn from_code(c: i8) -> Option<Self> {
            Some(match c {
                0 => Self::None,
                8 => Self::Csp,
                9 => Self::Csv,
                10 => Self::Cst,
                _ => return None,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::ds402::{command, next, Command, State};
    use super::*;

    #[test]
    fn sdo_requests_as_the_standard_lays_them_out() {
        // Expedited download of 2 bytes (n = 2), 6040h sub 0 = 0x000F.
        let r = parse_sdo(&[0x2B, 0x40, 0x60, 0x00, 0x0F, 0x00, 0, 0]).unwrap();
        assert_eq!(
            r,
            SdoRequest::Download {
                index: 0x6040,
                sub: 0,
                expedited: Some(([0x0F, 0, 0, 0], 2)),
                size: None
            }
        );
        // Segmented download of 10 bytes.
        let r = parse_sdo(&[0x21, 0x08, 0x10, 0x00, 10, 0, 0, 0]).unwrap();
        assert!(matches!(
            r,
            SdoRequest::Download {
                expedited: None,
                size: Some(10),
                ..
            }
        ));
        // A last segment with 3 bytes (n = 4), toggle set.
        let r = parse_sdo(&[0x19, 1, 2, 3, 0, 0, 0, 0]).unwrap();
        assert_eq!(
            r,
            SdoRequest::DownloadSegment {
                toggle: true,
                data: ([1, 2, 3, 0, 0, 0, 0], 3),
                last: true
            }
        );
        assert_eq!(
            parse_sdo(&[0x40, 0x41, 0x60, 0, 0, 0, 0, 0]),
            Some(SdoRequest::Upload {
                index: 0x6041,
                sub: 0
            })
        );
        // Block download (ccs 6) is not served.
        assert!(matches!(
            parse_sdo(&[0xC6, 0, 0x10, 0, 0, 0, 0, 0]),
            Some(SdoRequest::Unknown { index: 0x1000, .. })
        ));
        assert_eq!(parse_sdo(&[0x40, 0, 0]), None);
    }

    #[test]
    fn sdo_answers() {
        assert_eq!(
            upload_expedited(0x6041, 0, &[0x37, 0x02]),
            [0x4B, 0x41, 0x60, 0, 0x37, 0x02, 0, 0]
        );
        assert_eq!(
            upload_expedited(0x1000, 0, &[1, 2, 3, 4]),
            [0x43, 0, 0x10, 0, 1, 2, 3, 4]
        );
        assert_eq!(
            abort(0x1234, 5, Abort::NoObject),
            [0x80, 0x34, 0x12, 5, 0x00, 0x00, 0x02, 0x06]
        );
        assert_eq!(
            upload_segment(true, b"abc", true),
            [0x19, b'a', b'b', b'c', 0, 0, 0, 0]
        );
        assert_eq!(download_segment_ack(true), [0x30, 0, 0, 0, 0, 0, 0, 0]);
        assert_eq!(sdo_answer(5, download_ack(0x6040, 0)).raw_id(), 0x585);
    }

    #[test]
    fn twelve_drives_fit_a_bus_at_250_hz() {
        // 95 + 115 bits a joint, 55 the SYNC: 2,575 bits a cycle.
        assert_eq!(JOINT_BITS_PER_CYCLE, 210);
        assert!((load(12, 250.0, 1_000_000) - 2575.0 * 250.0 / 1e6).abs() < 1e-12);
        assert!(load(12, 291.0, 1_000_000) < 0.75 && load(12, 292.0, 1_000_000) > 0.75);
    }

    #[test]
    fn nmt_and_heartbeat() {
        let f = CanFrame::new(0, &[0x01, 3]).unwrap();
        assert_eq!(parse_nmt(&f), Some((NmtCommand::Start, 3)));
        let f = CanFrame::new(0, &[0x81, 0]).unwrap();
        assert_eq!(parse_nmt(&f), Some((NmtCommand::ResetNode, 0)));
        assert_eq!(parse_nmt(&CanFrame::new(0, &[0x07, 0]).unwrap()), None);
        let h = heartbeat(12, NmtState::Operational);
        assert_eq!((h.raw_id(), h.payload()), (0x70C, &[5u8][..]));
        let e = emcy(2, 0x8611, 0x80, [0; 5]);
        assert_eq!(
            (e.raw_id(), &e.payload()[..3]),
            (0x082, &[0x11, 0x86, 0x80][..])
        );
    }

    #[test]
    fn the_state_machine_to_operation_enabled_and_back() {
        let step = |s, prev, cw| next(s, command(prev, cw));
        let s = State::SwitchOnDisabled;
        let s = step(s, 0, 0x06).unwrap();
        assert_eq!(s, State::ReadyToSwitchOn);
        let s = step(s, 0x06, 0x07).unwrap();
        assert_eq!(s, State::SwitchedOn);
        let s = step(s, 0x07, 0x0F).unwrap();
        assert_eq!(s, State::OperationEnabled);
        assert_eq!(s.statusword_bits() & 0x6F, 0x27);
        assert_eq!(step(s, 0x0F, 0x0B), Some(State::QuickStopActive));
        // Quick stop active: an enable operation held or sent again does
        // not take it back (no transition 16 at option codes 0-4).
        assert_eq!(step(State::QuickStopActive, 0x0B, 0x0F), None);
        assert_eq!(step(State::QuickStopActive, 0x0F, 0x0F), None);
        assert_eq!(step(s, 0x0F, 0x07), Some(State::SwitchedOn));
        assert_eq!(step(s, 0x0F, 0x00), Some(State::SwitchOnDisabled));
        // Not allowed: enable operation from switch on disabled; anything
        // but a fault reset in fault; a fault reset needs bit 7 rising.
        assert_eq!(step(State::SwitchOnDisabled, 0, 0x0F), None);
        assert_eq!(step(State::Fault, 0, 0x06), None);
        assert_eq!(step(State::Fault, 0, 0x80), Some(State::SwitchOnDisabled));
        assert_eq!(command(0x80, 0x80), Command::DisableVoltage);
    }
}
