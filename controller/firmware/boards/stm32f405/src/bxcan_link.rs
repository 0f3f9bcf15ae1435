//! bxCAN1 behind `embedded_can::nb::Can` (the `bxcan` crate implements it)
//! and the acceptance filters of the identifier plan.

use bxcan::filter::Mask16;
use bxcan::{Fifo, StandardId};
use firmware_core::filter::FilterError;
use protocol::id::Acceptance;
use protocol::CanFrame;
use stm32f4xx_hal::can::Can;
use stm32f4xx_hal::pac::CAN1;

/// The controller.
pub type Can1 = bxcan::Can<Can<CAN1>>;

/// 1 Mbit/s from APB1 at 42 MHz: prescaler 3, 14 time quanta (1 + 11 + 2),
/// sample point at 85.7 %, resynchronisation jump width 1
/// (BTR = SJW-1 << 24 | TS2-1 << 20 | TS1-1 << 16 | BRP-1).
pub const BTR_42MHZ_1MBIT: u32 = (1 << 20) | (10 << 16) | 2;

/// Filter banks CAN1 has (of the 28 shared with CAN2, split at 14).
pub const BANKS: usize = 14;

/// Filter entries leg `leg` needs.
pub fn entries(leg: u8) -> usize {
    protocol::id::acceptance(leg).count()
}

/// Programs the entries as 16-bit mask filters, two per bank, into FIFO 0;
/// frames that match none are not received (bxCAN's rule).
pub fn set_filters(can: &mut Can1, entries: &[Acceptance]) -> Result<(), FilterError> {
    let need = entries.len().div_ceil(2);
    if need > BANKS {
        return Err(FilterError::NoRoom {
            need: entries.len(),
            have: 2 * BANKS,
        });
    }
    let mask = |a: &Acceptance| {
        let (Some(id), Some(m)) = (StandardId::new(a.id), StandardId::new(a.mask)) else {
            return Err(FilterError::NoRoom {
                need: entries.len(),
                have: 0,
            });
        };
        Ok(Mask16::frames_with_std_id(id, m))
    };
    let mut f = can.modify_filters();
    f.clear();
    for (bank, pair) in entries.chunks(2).enumerate() {
        let first = mask(&pair[0])?;
        // An odd entry out fills both halves of its bank.
        let second = match pair.get(1) {
            Some(a) => mask(a)?,
            None => first,
        };
        f.enable_bank(bank as u8, Fifo::Fifo0, [first, second]);
    }
    Ok(())
}

/// bxCAN1 as the link's controller.
pub struct Bx {
    can: Can1,
}

impl Bx {
    /// The adapter over an enabled controller.
    pub fn new(can: Can1) -> Self {
        Self { can }
    }
}

impl embedded_can::nb::Can for Bx {
    type Frame = bxcan::Frame;
    type Error = bxcan::OverrunError;

    fn transmit(&mut self, frame: &bxcan::Frame) -> nb::Result<Option<bxcan::Frame>, Self::Error> {
        embedded_can::nb::Can::transmit(&mut self.can, frame)
    }

    fn receive(&mut self) -> nb::Result<bxcan::Frame, Self::Error> {
        embedded_can::nb::Can::receive(&mut self.can)
    }
}

/// A compile-time check that protocol frames convert from bxCAN's.
#[allow(dead_code)]
fn converts(f: &bxcan::Frame) -> Option<CanFrame> {
    CanFrame::from_frame(f).ok()
}
