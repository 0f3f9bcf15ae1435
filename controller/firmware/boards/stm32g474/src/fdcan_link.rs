//! FDCAN1 (classic mode) behind `embedded_can::nb::Can` and the acceptance
//! filters of the identifier plan. The HAL's driver (the `fdcan` crate)
//! has its own frame API, so this adapter converts: frames are
//! `protocol::CanFrame`, which implements `embedded_can::Frame`.

use core::num::{NonZeroU16, NonZeroU8};
use embedded_can::ErrorKind;
use fdcan::config::NominalBitTiming;
use fdcan::filter::{Action, FilterType, StandardFilter, StandardFilterSlot};
use fdcan::frame::{FrameFormat, TxFrameHeader};
use fdcan::id::Id;
use fdcan::{ConfigMode, FdCan, NormalOperationMode, ReceiveOverrun};
use firmware_core::filter::FilterError;
use protocol::id::Acceptance;
use protocol::CanFrame;
use stm32g4xx_hal::can::Can;
use stm32g4xx_hal::pac::FDCAN1;

/// FDCAN's standard filter elements on the G4.
pub const FILTER_ELEMENTS: usize = 28;

/// 1 Mbit/s from the 24 MHz crystal: 24 time quanta of 41.7 ns, sample
/// point at 87.5 % (1 + 20 of 24), resynchronisation jump width 3.
pub fn bit_timing_24mhz_1mbit() -> NominalBitTiming {
    NominalBitTiming {
        prescaler: NonZeroU16::MIN,
        seg1: NonZeroU8::new(20).unwrap_or(NonZeroU8::MIN),
        seg2: NonZeroU8::new(3).unwrap_or(NonZeroU8::MIN),
        sync_jump_width: NonZeroU8::new(3).unwrap_or(NonZeroU8::MIN),
    }
}

/// Filter entries leg `leg` needs.
pub fn entries(leg: u8) -> usize {
    protocol::id::acceptance(leg).count()
}

/// Programs one standard mask filter element per entry into FIFO 0, and
/// rejects every frame that matches none (and every remote and extended frame).
pub fn set_filters(
    can: &mut FdCan<Can<FDCAN1>, ConfigMode>,
    entries: &[Acceptance],
) -> Result<(), FilterError> {
    if entries.len() > FILTER_ELEMENTS {
        return Err(FilterError::NoRoom {
            need: entries.len(),
            have: FILTER_ELEMENTS,
        });
    }
    can.set_global_filter(fdcan::config::GlobalFilter::reject_all());
    for (i, a) in entries.iter().enumerate() {
        // i < FILTER_ELEMENTS (checked above): a slot that exists.
        let slot = StandardFilterSlot::from(i as u8);
        can.set_standard_filter(
            slot,
            StandardFilter {
                filter: FilterType::BitMask {
                    filter: a.id,
                    mask: a.mask,
                },
                action: Action::StoreInFifo0,
            },
        );
    }
    Ok(())
}

/// Errors of the adapter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FdcanError {
    /// The RX FIFO was full and a frame was lost.
    Overrun,
    /// A frame that is not a classic standard data frame (filtered out in hardware).
    NotStandard,
}

impl embedded_can::Error for FdcanError {
    fn kind(&self) -> ErrorKind {
        match self {
            FdcanError::Overrun => ErrorKind::Overrun,
            FdcanError::NotStandard => ErrorKind::Other,
        }
    }
}

/// FDCAN1 in normal operation.
pub struct Fdcan {
    can: FdCan<Can<FDCAN1>, NormalOperationMode>,
    overrun: bool,
}

impl Fdcan {
    /// The adapter over a started controller.
    pub fn new(can: FdCan<Can<FDCAN1>, NormalOperationMode>) -> Self {
        Self {
            can,
            overrun: false,
        }
    }

    /// Clears the RX FIFO 0 new-message interrupt flag.
    pub fn acknowledge_rx(&mut self) {
        self.can
            .clear_interrupt(fdcan::interrupt::Interrupt::RxFifo0NewMsg);
    }
}

impl embedded_can::nb::Can for Fdcan {
    type Frame = CanFrame;
    type Error = FdcanError;

    fn transmit(&mut self, frame: &CanFrame) -> nb::Result<Option<CanFrame>, FdcanError> {
        let id = fdcan::id::StandardId::new(frame.raw_id())
            .ok_or(nb::Error::Other(FdcanError::NotStandard))?;
        let header = TxFrameHeader {
            len: frame.len(),
            frame_format: FrameFormat::Standard,
            id: id.into(),
            bit_rate_switching: false,
            marker: None,
        };
        // The TX queue sends by identifier; a full queue gives up its
        // lowest-priority frame (not returned by this driver call).
        self.can
            .transmit(header, frame.payload())
            .map(|_| None)
            .map_err(|e| match e {
                nb::Error::WouldBlock => nb::Error::WouldBlock,
                nb::Error::Other(never) => match never {},
            })
    }

    fn receive(&mut self) -> nb::Result<CanFrame, FdcanError> {
        if self.overrun {
            self.overrun = false;
            return Err(nb::Error::Other(FdcanError::Overrun));
        }
        // Classic mode: at most 8 bytes; the buffer holds an FD frame's 64 anyway.
        let mut buf = [0u8; 64];
        let info = match self.can.receive0(&mut buf) {
            Ok(ReceiveOverrun::NoOverrun(i)) => i,
            Ok(ReceiveOverrun::Overrun(i)) => {
                self.overrun = true;
                i
            }
            Err(nb::Error::WouldBlock) => return Err(nb::Error::WouldBlock),
            Err(nb::Error::Other(never)) => match never {},
        };
        let len = usize::from(info.len).min(8);
        match info.id {
            Id::Standard(id) if !info.rtr => CanFrame::new(id.as_raw(), &buf[..len])
                .map_err(|_| nb::Error::Other(FdcanError::NotStandard)),
            _ => Err(nb::Error::Other(FdcanError::NotStandard)),
        }
    }
}
