//! The MIT actuator profile takes any frames without panicking: each is a
//! 2-byte identifier, a length byte and up to 8 bytes. A drive answers an
//! 8-byte frame to one of its identifiers with a 6-byte reply on the
//! master's identifier, and nothing else; a command's bytes are what it
//! parses to.
#![no_main]

use hil_engine::bus::mit::Mit;
use hil_engine::bus::{PlantNode, Settings};
use libfuzzer_sys::fuzz_target;
use protocol::mit::{self, Request};
use protocol::CanFrame;

fuzz_target!(|data: &[u8]| {
    let s = Settings::default();
    let mut node = PlantNode::new(6, Box::new(Mit::new(6, &s, 200.0)));
    let mut rest = data;
    let mut out = Vec::new();
    while rest.len() >= 3 {
        let id = u16::from_le_bytes([rest[0], rest[1]]) & 0x7FF;
        let len = usize::from(rest[2] % 9).min(rest.len() - 3);
        let payload = &rest[3..3 + len];
        rest = &rest[3 + len..];
        let Ok(frame) = CanFrame::new(id, payload) else {
            continue;
        };
        if let Ok(Request::Command(c)) = mit::parse(payload) {
            assert_eq!(&c.bytes()[..], payload);
        }
        out.clear();
        node.on_frame(0, &frame, &mut out);
        let drive = (1..=12).contains(&id) && len == 8;
        assert_eq!(out.len(), usize::from(drive), "id {id:#x}, {len} bytes");
        for r in &out {
            assert_eq!((r.raw_id(), r.payload().len()), (s.mit_master_id, 6));
            assert_eq!(u16::from(r.payload()[0]), id);
        }
    }
});
