//! The CiA 402 drives take any frames without panicking: each is a 2-byte
//! identifier, a length byte and up to 8 bytes. An SDO request (8 bytes to
//! 0x600 + a drive's node) gets exactly one 8-byte answer on 0x580 + that
//! node, unless it is the client's own abort; nothing else is answered
//! but by the drives' SYNC (their TPDOs) and NMT (boot-up on a reset).
#![no_main]

use hil_engine::bus::cia402::Cia402;
use hil_engine::bus::PlantNode;
use libfuzzer_sys::fuzz_target;
use protocol::canopen as co;
use protocol::CanFrame;

fuzz_target!(|data: &[u8]| {
    let mut node = PlantNode::new(6, Box::new(Cia402::new(6, 250.0)));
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
        out.clear();
        node.on_frame(0, &frame, &mut out);
        let sdo_node = id.wrapping_sub(co::SDO_RX);
        if (1..=12).contains(&sdo_node) && len == 8 {
            let client_abort = payload[0] >> 5 == 4;
            assert_eq!(out.len(), usize::from(!client_abort), "id {id:#x}");
            for r in &out {
                assert_eq!((r.raw_id(), r.payload().len()), (co::SDO_TX + sdo_node, 8));
            }
        } else if id != co::SYNC && id != co::NMT {
            assert!(out.is_empty(), "id {id:#x} answered: {out:02x?}");
        }
    }
});
