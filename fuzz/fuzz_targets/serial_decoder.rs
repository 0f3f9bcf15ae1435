//! The serial framing decoder takes any byte stream without panicking, its
//! counters account for every packet, and a valid packet after any garbage
//! still decodes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use protocol::serial::{encode, Batch, Decoder, MAX_WIRE};
use protocol::CanFrame;

fuzz_target!(|data: &[u8]| {
    let mut d = Decoder::new();
    let mut ok = 0u64;
    let mut bad = 0u64;
    d.push_slice(data, |r| match r {
        Ok(_) => ok += 1,
        Err(_) => bad += 1,
    });
    let s = d.stats();
    assert_eq!(s.ok, ok);
    assert_eq!(s.truncated + s.bad_crc + s.malformed + s.overlong, bad);
    // A good packet after the garbage is found.
    let mut batch = Batch { tick: 42, frames: heapless::Vec::new() };
    let _ = batch.frames.push(CanFrame::new(0x181, &[1, 2, 3, 4, 5, 6, 7, 8]).unwrap());
    let mut wire = [0u8; MAX_WIRE];
    let n = encode(&batch, &mut wire).unwrap();
    let mut found = false;
    d.push_slice(&wire[..n], |r| {
        if let Ok(b) = r {
            found |= b == batch;
        }
    });
    assert!(found, "a valid packet after garbage must decode");
});
