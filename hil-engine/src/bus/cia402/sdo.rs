//! A drive's SDO server (CiA 301 7.2.4): expedited and segmented upload
//! and download over the dictionary ([`super::od`]), with the standard
//! abort codes; block transfers are answered "command specifier not valid".

use super::od::{find, Access, Type, Values, OBJECTS};
use protocol::canopen::{self as co, Abort, SdoRequest};

/// A transfer in progress.
#[derive(Debug, Clone, PartialEq)]
enum Transfer {
    /// A segmented download to entry `at`: the bytes so far, the size
    /// indicated, the toggle bit the next segment must carry.
    Download {
        at: usize,
        buf: Vec<u8>,
        size: Option<u32>,
        toggle: bool,
    },
    /// A segmented upload of `data` from `pos`, the next toggle bit.
    Upload {
        data: Vec<u8>,
        pos: usize,
        toggle: bool,
    },
}

/// One drive's SDO server.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Server {
    transfer: Option<Transfer>,
}

/// What a write may change now: the NMT state matters to PDO mapping.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WriteContext {
    /// The node is operational (its PDOs run).
    pub operational: bool,
}

impl Server {
    /// The answer to the request `data` (the 8 bytes of an SDO frame to
    /// this node), reading and writing `values`; `None` for an abort from
    /// the client (it gets no answer) or a frame of another length.
    pub fn handle(
        &mut self,
        data: &[u8],
        values: &mut Values,
        ctx: WriteContext,
    ) -> Option<[u8; 8]> {
        let req = co::parse_sdo(data)?;
        Some(match req {
            SdoRequest::Abort => {
                self.transfer = None;
                return None;
            }
            SdoRequest::Upload { index, sub } => {
                self.transfer = None;
                match upload(values, index, sub) {
                    Err(a) => co::abort(index, sub, a),
                    Ok(bytes) if bytes.len() <= 4 => co::upload_expedited(index, sub, &bytes),
                    Ok(bytes) => {
                        let size = bytes.len() as u32;
                        self.transfer = Some(Transfer::Upload {
                            data: bytes,
                            pos: 0,
                            toggle: false,
                        });
                        co::upload_segmented(index, sub, size)
                    }
                }
            }
            SdoRequest::UploadSegment { toggle } => match self.transfer.take() {
                Some(Transfer::Upload {
                    data,
                    pos,
                    toggle: t,
                }) if t == toggle => {
                    let end = (pos + 7).min(data.len());
                    let last = end == data.len();
                    let answer = co::upload_segment(toggle, &data[pos..end], last);
                    if !last {
                        self.transfer = Some(Transfer::Upload {
                            data,
                            pos: end,
                            toggle: !toggle,
                        });
                    }
                    answer
                }
                Some(Transfer::Upload { .. }) => co::abort(0, 0, Abort::Toggle),
                _ => co::abort(0, 0, Abort::Command),
            },
            SdoRequest::Download {
                index,
                sub,
                expedited,
                size,
            } => {
                self.transfer = None;
                let at = match writable(index, sub) {
                    Ok(at) => at,
                    Err(a) => return Some(co::abort(index, sub, a)),
                };
                match expedited {
                    Some((bytes, n)) => {
                        // Without the size indicated, the type's bytes.
                        let n = if data[0] & 0x01 == 0 {
                            OBJECTS[at].ty.bytes()
                        } else {
                            usize::from(n)
                        };
                        match write(values, at, &bytes[..n.min(4)], ctx) {
                            Ok(()) => co::download_ack(index, sub),
                            Err(a) => co::abort(index, sub, a),
                        }
                    }
                    None => {
                        self.transfer = Some(Transfer::Download {
                            at,
                            buf: Vec::new(),
                            size,
                            toggle: false,
                        });
                        co::download_ack(index, sub)
                    }
                }
            }
            SdoRequest::DownloadSegment { toggle, data, last } => match self.transfer.take() {
                Some(Transfer::Download {
                    at,
                    mut buf,
                    size,
                    toggle: t,
                }) if t == toggle => {
                    buf.extend_from_slice(&data.0[..usize::from(data.1)]);
                    let (index, sub) = (OBJECTS[at].index, OBJECTS[at].sub);
                    if buf.len() > 4 {
                        return Some(co::abort(index, sub, Abort::Length));
                    }
                    if !last {
                        self.transfer = Some(Transfer::Download {
                            at,
                            buf,
                            size,
                            toggle: !toggle,
                        });
                        return Some(co::download_segment_ack(toggle));
                    }
                    if size.is_some_and(|s| s as usize != buf.len()) {
                        return Some(co::abort(index, sub, Abort::Length));
                    }
                    match write(values, at, &buf, ctx) {
                        Ok(()) => co::download_segment_ack(toggle),
                        Err(a) => co::abort(index, sub, a),
                    }
                }
                Some(Transfer::Download { at, .. }) => {
                    co::abort(OBJECTS[at].index, OBJECTS[at].sub, Abort::Toggle)
                }
                _ => co::abort(0, 0, Abort::Command),
            },
            SdoRequest::Unknown { index, sub } => {
                self.transfer = None;
                co::abort(index, sub, Abort::Command)
            }
        })
    }
}

/// The bytes of `index`/`sub`'s value.
fn upload(values: &Values, index: u16, sub: u8) -> Result<Vec<u8>, Abort> {
    let at = find(index, sub)?;
    let e = &OBJECTS[at];
    if let super::od::Init::Text(t) = e.default {
        return Ok(t.as_bytes().to_vec());
    }
    let mut b = [0u8; 4];
    let n = e.ty.encode(values.at(at), &mut b);
    Ok(b[..n].to_vec())
}

/// The entry a download may write, or its abort.
fn writable(index: u16, sub: u8) -> Result<usize, Abort> {
    let at = find(index, sub)?;
    match OBJECTS[at].access {
        Access::Rw => Ok(at),
        Access::Ro | Access::Const => Err(Abort::ReadOnly),
    }
}

/// Writes `bytes` to entry `at` after the checks a drive makes: the
/// length, the range, a mode the drive has, a PDO mapping it can carry.
fn write(values: &mut Values, at: usize, bytes: &[u8], ctx: WriteContext) -> Result<(), Abort> {
    let e = &OBJECTS[at];
    let v = e.ty.decode(bytes).ok_or(Abort::Length)?;
    if v > e.max {
        return Err(Abort::TooHigh);
    }
    if v < e.min {
        return Err(Abort::TooLow);
    }
    match (e.index, e.sub) {
        (0x6060, 0) if protocol::canopen::ds402::Mode::from_code(v as i8).is_none() => {
            return Err(Abort::Range)
        }
        (0x1600..=0x17FF | 0x1A00..=0x1BFF, sub) => {
            if ctx.operational {
                return Err(Abort::DeviceState);
            }
            if sub == 0 {
                let bits: i64 = (1..=v as u8).map(|s| values.get(e.index, s) & 0xFF).sum();
                if bits > 64 {
                    return Err(Abort::PdoTooLong);
                }
            } else if v != 0 {
                check_mapping(v, e.index >= 0x1A00)?;
            }
        }
        _ => {}
    }
    values.set_at(at, v);
    Ok(())
}

/// A mapping entry's object: in the dictionary, mappable, its length its
/// type's, readable for a TPDO and writable for an RPDO.
fn check_mapping(entry: i64, transmit: bool) -> Result<(), Abort> {
    let (index, sub, bits) = ((entry >> 16) as u16, (entry >> 8) as u8, entry as u8);
    let e = &OBJECTS[find(index, sub)?];
    let direction_ok = transmit || e.access == Access::Rw;
    if !e.pdo || e.ty == Type::Str || !direction_ok {
        return Err(Abort::NotMappable);
    }
    if usize::from(bits) != 8 * e.ty.bytes() {
        return Err(Abort::Length);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const PRE_OP: WriteContext = WriteContext { operational: false };

    fn ask(s: &mut Server, v: &mut Values, d: [u8; 8]) -> [u8; 8] {
        s.handle(&d, v, PRE_OP).expect("an answer")
    }

    fn abort_code(a: [u8; 8]) -> u32 {
        assert_eq!(a[0], 0x80, "{a:02x?}");
        u32::from_le_bytes([a[4], a[5], a[6], a[7]])
    }

    #[test]
    fn expedited_write_then_read() {
        let (mut s, mut v) = (Server::default(), Values::new(3));
        // 6060h = 10 (CST), one byte, size indicated.
        let a = ask(&mut s, &mut v, [0x2F, 0x60, 0x60, 0, 10, 0, 0, 0]);
        assert_eq!(a, [0x60, 0x60, 0x60, 0, 0, 0, 0, 0]);
        assert_eq!(v.get(0x6060, 0), 10);
        let a = ask(&mut s, &mut v, [0x40, 0x60, 0x60, 0, 0, 0, 0, 0]);
        assert_eq!(a, [0x4F, 0x60, 0x60, 0, 10, 0, 0, 0]);
        // The node-ID in a default: TPDO1's COB-ID.
        let a = ask(&mut s, &mut v, [0x40, 0x00, 0x18, 1, 0, 0, 0, 0]);
        assert_eq!(u32::from_le_bytes([a[4], a[5], a[6], a[7]]), 0x183);
    }

    #[test]
    fn segmented_upload_of_the_device_name_and_segmented_download() {
        let (mut s, mut v) = (Server::default(), Values::new(1));
        let a = ask(&mut s, &mut v, [0x40, 0x08, 0x10, 0, 0, 0, 0, 0]);
        assert_eq!(a[0], 0x41);
        let size = u32::from_le_bytes([a[4], a[5], a[6], a[7]]) as usize;
        let mut text = Vec::new();
        let mut toggle = 0u8;
        loop {
            let a = ask(&mut s, &mut v, [0x60 | toggle, 0, 0, 0, 0, 0, 0, 0]);
            assert_eq!(a[0] & 0x10, toggle);
            let n = 7 - usize::from((a[0] >> 1) & 7);
            text.extend_from_slice(&a[1..1 + n]);
            toggle ^= 0x10;
            if a[0] & 1 == 1 {
                break;
            }
        }
        assert_eq!(text.len(), size);
        assert_eq!(text, b"hil simulated joint drive");
        // A repeated toggle bit aborts.
        ask(&mut s, &mut v, [0x40, 0x08, 0x10, 0, 0, 0, 0, 0]);
        ask(&mut s, &mut v, [0x60, 0, 0, 0, 0, 0, 0, 0]);
        let a = ask(&mut s, &mut v, [0x60, 0, 0, 0, 0, 0, 0, 0]);
        assert_eq!(abort_code(a), 0x0503_0000);
        // 1017h = 500 ms in one segment of 2 bytes.
        let a = ask(&mut s, &mut v, [0x21, 0x17, 0x10, 0, 2, 0, 0, 0]);
        assert_eq!(a[0], 0x60);
        let a = ask(&mut s, &mut v, [0x0B, 0xF4, 0x01, 0, 0, 0, 0, 0]);
        assert_eq!(a[0], 0x20);
        assert_eq!(v.get(0x1017, 0), 500);
    }

    #[test]
    fn the_standard_aborts() {
        let (mut s, mut v) = (Server::default(), Values::new(1));
        let mut code = |d| abort_code(ask(&mut s, &mut v, d));
        assert_eq!(code([0x40, 0x00, 0x20, 0, 0, 0, 0, 0]), 0x0602_0000);
        assert_eq!(code([0x40, 0x41, 0x60, 1, 0, 0, 0, 0]), 0x0609_0011);
        assert_eq!(code([0x2B, 0x41, 0x60, 0, 1, 0, 0, 0]), 0x0601_0002);
        // 6072h max torque at most 32767; 605Ah at least 0; a mode this
        // drive has not (1, profile position).
        assert_eq!(code([0x2B, 0x72, 0x60, 0, 0x00, 0x80, 0, 0]), 0x0609_0031);
        assert_eq!(code([0x2B, 0x5A, 0x60, 0, 0xFF, 0xFF, 0, 0]), 0x0609_0032);
        assert_eq!(code([0x2F, 0x60, 0x60, 0, 1, 0, 0, 0]), 0x0609_0030);
        // Two bytes to a 4-byte object.
        assert_eq!(code([0x2B, 0x7A, 0x60, 0, 1, 0, 0, 0]), 0x0607_0010);
        // A block download.
        assert_eq!(code([0xC2, 0x7A, 0x60, 0, 0, 0, 0, 0]), 0x0504_0001);
    }

    #[test]
    fn pdo_mapping_is_checked() {
        let (mut s, mut v) = (Server::default(), Values::new(1));
        let mut code = |v: &mut Values, d: [u8; 8]| abort_code(s.handle(&d, v, PRE_OP).unwrap());
        // TPDO1 entries 3 and 4: 6064h and 606Ch, 32 bits each: with the
        // 16 + 32 already mapped, four entries are 112 bits.
        let m = |x: i64| (x as u32).to_le_bytes();
        let p = m(super::super::od::mapping(0x606C, 0, 32));
        let mut s2 = Server::default();
        for sub in [3u8, 4] {
            let d = [0x23, 0x00, 0x1A, sub, p[0], p[1], p[2], p[3]];
            assert_eq!(s2.handle(&d, &mut v, PRE_OP).unwrap()[0], 0x60);
        }
        assert_eq!(code(&mut v, [0x2F, 0x00, 0x1A, 0, 4, 0, 0, 0]), 0x0604_0042);
        // An object that is not mappable, and a wrong length.
        let q = m(super::super::od::mapping(0x1017, 0, 16));
        assert_eq!(
            code(&mut v, [0x23, 0x00, 0x1A, 3, q[0], q[1], q[2], q[3]]),
            0x0604_0041
        );
        let q = m(super::super::od::mapping(0x6041, 0, 8));
        assert_eq!(
            code(&mut v, [0x23, 0x00, 0x1A, 3, q[0], q[1], q[2], q[3]]),
            0x0607_0010
        );
        // A read-only object in an RPDO.
        let q = m(super::super::od::mapping(0x6041, 0, 16));
        assert_eq!(
            code(&mut v, [0x23, 0x00, 0x16, 3, q[0], q[1], q[2], q[3]]),
            0x0604_0041
        );
        // Operational: the mapping is not changed.
        let op = WriteContext { operational: true };
        let a = Server::default().handle(&[0x2F, 0x00, 0x1A, 0, 1, 0, 0, 0], &mut v, op);
        assert_eq!(abort_code(a.unwrap()), 0x0800_0022);
    }
}
