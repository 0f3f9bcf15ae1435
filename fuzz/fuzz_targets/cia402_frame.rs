//! The CiA 402 drives take any frames without panicking: each is a 2-byte
//! identifier, a length byte and up to 8 bytes, all in one tick. Before
//! the tick's first SYNC an SDO request (8 bytes to 0x600 + a drive's
//! node) gets exactly one 8-byte answer on 0x580 + that node, unless it is
//! the client's own abort, and any other frame but SYNC and NMT at most an
//! EMCY (an event-driven RPDO's fault reset or length error); after it
//! every frame is the next tick's (not answered now) but the RPDO a
//! waiting drive lacks, and SDO and NMT while a drive waits.
#![no_main]

use hil_engine::bus::cia402::Cia402;
use hil_engine::bus::PlantNode;
use libfuzzer_sys::fuzz_target;
use protocol::canopen as co;
use protocol::CanFrame;

fuzz_target!(|data: &[u8]| {
    let mut node = PlantNode::new(
        6,
        Box::new(Cia402::new(
            6,
            250.0,
            hil_engine::bus::traffic::NodeIds::NONE,
        )),
    );
    let mut rest = data;
    let mut out = Vec::new();
    let mut synced = false;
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
        let sdo = (1..=12).contains(&sdo_node) && len == 8;
        if sdo && !synced {
            let client_abort = payload[0] >> 5 == 4;
            assert_eq!(out.len(), usize::from(!client_abort), "id {id:#x}");
            for r in &out {
                assert_eq!((r.raw_id(), r.payload().len()), (co::SDO_TX + sdo_node, 8));
            }
        } else if sdo {
            // The next tick's, unless a drive waits for an RPDO: then served.
            assert!(out.len() <= 1, "id {id:#x} after the SYNC: {out:02x?}");
            for r in &out {
                assert_eq!(r.raw_id(), co::SDO_TX + sdo_node);
            }
        } else if id != co::SYNC && id != co::NMT && !synced {
            let emcy = |f: &CanFrame| (co::EMCY + 1..=co::EMCY + 0x7F).contains(&f.raw_id());
            assert!(out.iter().all(emcy), "id {id:#x} answered: {out:02x?}");
        }
        synced |= id == co::SYNC;
    }
});
