//! Every CAN message decoder takes any identifier and payload without
//! panicking, and whatever parses re-emits to the same frame.
#![no_main]

use libfuzzer_sys::fuzz_target;
use protocol::{CanFrame, Message};

fuzz_target!(|data: &[u8]| {
    if data.len() < 2 {
        return;
    }
    let id = u16::from_le_bytes([data[0], data[1]]) & 0x7FF;
    let payload = &data[2..data.len().min(10)];
    let Ok(frame) = CanFrame::new(id, payload) else {
        return;
    };
    if let Ok((node, msg)) = Message::parse_addressed(&frame) {
        assert_eq!(msg.emit(node), Ok(frame), "{msg:?}");
    }
    let mut asm = protocol::ConfigAssembler::new(id as u8 & 0x7F);
    let _ = asm.push(&frame);
});
