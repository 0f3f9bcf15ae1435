//! Bus-load budget with stuff bits at their worst case.
//!
//! A CAN 2.0A data frame with `s` data bytes has 34 + 8s bits from SOF to the
//! end of the CRC (SOF 1, identifier 11, RTR 1, IDE 1, r0 1, DLC 4, data 8s,
//! CRC 15) in which the transmitter inserts a stuff bit after five equal bits;
//! the worst case is one stuff bit after the first 5 bits and then one every 4,
//! i.e. floor((34 + 8s - 1) / 4). The 13 bits that follow are not stuffed: CRC
//! delimiter 1, ACK slot 1, ACK delimiter 1, end of frame 7, and the interframe
//! space 3. Hence (Davis, Burns, Bril, Lukkien, "Controller Area Network (CAN)
//! schedulability analysis: refuted, revisited and revised", Real-Time Systems
//! 35(3), 2007, eq. 1 with g = 34):
//!
//! `C(s) = 8s + 47 + floor((34 + 8s - 1) / 4)` bit times, e.g. C(8) = 135.
//!
//! Layout: one 1 Mbit/s bus per leg (one plant port per leg, as robots with a
//! CAN bus per leg do): per tick a bus carries Sync (1 byte, 65 bits), Sensor
//! (8, 135) and Command (6, 115) = 315 bits of the 500 bit times of a 2 kHz
//! tick, 63 %; Status at its limit and the leg's Heartbeat add about 1.4 %. Two
//! legs per bus would need 565 bits per tick (113 %): a bus per leg pair does not fit.

use core::fmt;

use crate::id::Function;
use crate::message::frame_len;
use crate::wire::heartbeat::HEARTBEAT_PERIOD_TICKS;
use crate::wire::status::STATUS_MIN_INTERVAL_TICKS;

/// Bits of a standard frame from SOF to the end of the CRC, without data.
pub const STUFFED_HEADER_BITS: u32 = 34;
/// Unstuffed trailer: CRC delimiter, ACK slot and delimiter, EOF, interframe space.
pub const TRAILER_BITS: u32 = 13;
/// The load a bus must stay under.
pub const LOAD_LIMIT: f64 = 0.75;

/// Worst-case length of a standard data frame with `dlc` bytes, interframe space included.
pub const fn frame_bits_worst(dlc: u8) -> u32 {
    let s = 8 * dlc as u32;
    s + STUFFED_HEADER_BITS + TRAILER_BITS + (STUFFED_HEADER_BITS + s - 1) / 4
}

/// Length without any stuff bit (the best case).
pub const fn frame_bits_unstuffed(dlc: u8) -> u32 {
    8 * dlc as u32 + STUFFED_HEADER_BITS + TRAILER_BITS
}

/// The physical layout being budgeted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BusLayout {
    /// Bit rate (bit/s).
    pub bitrate_bps: u32,
    /// Control rate f_sc (Hz).
    pub tick_rate_hz: u32,
    /// Leg controllers sharing one bus.
    pub legs_per_bus: u8,
    /// Heartbeat period of every node (ticks).
    pub heartbeat_period_ticks: u32,
    /// Smallest spacing of a leg's Status frames (ticks).
    pub status_min_interval_ticks: u32,
}

impl Default for BusLayout {
    /// One 1 Mbit/s bus per leg at 2 kHz, with the protocol's rates.
    fn default() -> Self {
        BusLayout {
            bitrate_bps: 1_000_000,
            tick_rate_hz: 2_000,
            legs_per_bus: 1,
            heartbeat_period_ticks: HEARTBEAT_PERIOD_TICKS,
            status_min_interval_ticks: STATUS_MIN_INTERVAL_TICKS,
        }
    }
}

/// One message's share of the bus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BudgetLine {
    /// Message name.
    pub message: &'static str,
    /// Data bytes.
    pub dlc: u8,
    /// Worst-case bits per frame.
    pub bits: u32,
    /// Frames per tick on one bus (fractional for low-rate messages).
    pub frames_per_tick: f64,
    /// Worst-case bits per second.
    pub bits_per_s: f64,
}

/// The budget of one bus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BudgetReport {
    /// The layout.
    pub layout: BusLayout,
    /// Sync, Sensor, Command, Status, Heartbeat.
    pub lines: [BudgetLine; 5],
    /// Worst-case bits of the cyclic frames of one tick (Sync, Sensor, Command).
    pub cyclic_bits_per_tick: u32,
    /// Bit times in one tick.
    pub bit_times_per_tick: f64,
    /// Worst-case bits per second, all messages.
    pub bits_per_s: f64,
    /// Worst-case load (fraction of the bit rate).
    pub load: f64,
}

impl BudgetReport {
    /// True when the load stays under [`LOAD_LIMIT`].
    pub fn ok(&self) -> bool {
        self.load < LOAD_LIMIT
    }
}

/// The worst-case load of one bus of `layout`.
pub fn budget(layout: &BusLayout) -> BudgetReport {
    let legs = f64::from(layout.legs_per_bus);
    let tick_hz = f64::from(layout.tick_rate_hz);
    let line = |message, function, frames_per_tick: f64| {
        let dlc = frame_len(function);
        let bits = frame_bits_worst(dlc);
        BudgetLine {
            message,
            dlc,
            bits,
            frames_per_tick,
            bits_per_s: f64::from(bits) * frames_per_tick * tick_hz,
        }
    };
    let lines = [
        line("Sync", Function::Sync, 1.0),
        line("Sensor", Function::Sensor, legs),
        line("Command", Function::Command, legs),
        line(
            "Status",
            Function::Status,
            legs / f64::from(layout.status_min_interval_ticks.max(1)),
        ),
        line(
            "Heartbeat",
            Function::Heartbeat,
            legs / f64::from(layout.heartbeat_period_ticks.max(1)),
        ),
    ];
    let cyclic = lines[0].bits + u32::from(layout.legs_per_bus) * (lines[1].bits + lines[2].bits);
    let bits_per_s: f64 = lines.iter().map(|l| l.bits_per_s).sum();
    BudgetReport {
        layout: *layout,
        lines,
        cyclic_bits_per_tick: cyclic,
        bit_times_per_tick: f64::from(layout.bitrate_bps) / tick_hz,
        bits_per_s,
        load: bits_per_s / f64::from(layout.bitrate_bps),
    }
}

impl fmt::Display for BudgetReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let l = &self.layout;
        writeln!(
            f,
            "CAN budget: {} leg(s) per bus, {} kbit/s, {} Hz tick ({:.0} bit times), stuff bits worst case",
            l.legs_per_bus,
            l.bitrate_bps / 1000,
            l.tick_rate_hz,
            self.bit_times_per_tick
        )?;
        writeln!(
            f,
            "  {:<10} {:>3} {:>5} {:>11} {:>9}",
            "message", "dlc", "bits", "frames/tick", "kbit/s"
        )?;
        for x in &self.lines {
            writeln!(
                f,
                "  {:<10} {:>3} {:>5} {:>11.3} {:>9.1}",
                x.message,
                x.dlc,
                x.bits,
                x.frames_per_tick,
                x.bits_per_s / 1000.0
            )?;
        }
        write!(
            f,
            "  cyclic {} bits/tick; total {:.1} kbit/s = {:.1} % load (limit {:.0} %): {}",
            self.cyclic_bits_per_tick,
            self.bits_per_s / 1000.0,
            self.load * 100.0,
            LOAD_LIMIT * 100.0,
            if self.ok() { "OK" } else { "OVER" }
        )
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use proptest::prelude::*;
    use std::vec::Vec;

    /// The bits of a real standard data frame, stuffed, plus the unstuffed trailer.
    fn simulated_bits(id: u16, data: &[u8]) -> u32 {
        let mut bits: Vec<bool> = Vec::new();
        let push = |v: u32, n: u32, bits: &mut Vec<bool>| {
            for i in (0..n).rev() {
                bits.push(v >> i & 1 == 1);
            }
        };
        push(0, 1, &mut bits); // SOF (dominant)
        push(u32::from(id), 11, &mut bits);
        push(0, 3, &mut bits); // RTR, IDE, r0
        push(data.len() as u32, 4, &mut bits);
        for b in data {
            push(u32::from(*b), 8, &mut bits);
        }
        // CRC-15/CAN, polynomial 0x4599, over SOF..data.
        let mut crc: u16 = 0;
        for &b in &bits {
            let top = (crc >> 14) & 1 == 1;
            crc = (crc << 1) & 0x7FFF;
            if top != b {
                crc ^= 0x4599;
            }
        }
        push(u32::from(crc), 15, &mut bits);
        let (mut stuffed, mut run, mut last) = (0u32, 0u32, None);
        for &b in &bits {
            if Some(b) == last {
                run += 1;
            } else {
                run = 1;
                last = Some(b);
            }
            if run == 5 {
                stuffed += 1;
                last = Some(!b); // the stuff bit starts a new run
                run = 1;
            }
        }
        bits.len() as u32 + stuffed + TRAILER_BITS
    }

    #[test]
    fn formula_values() {
        assert_eq!(frame_bits_worst(8), 135);
        assert_eq!(frame_bits_worst(6), 115);
        assert_eq!(frame_bits_worst(2), 75);
        assert_eq!(frame_bits_worst(0), 55);
        // Davis et al.'s closed-form upper bound for standard frames: 55 + 10 s.
        for s in 0..=8u8 {
            assert!(frame_bits_worst(s) <= 55 + 10 * u32::from(s));
        }
    }

    proptest! {
        #[test]
        fn real_frames_stay_within_the_bound(id in 0u16..0x800, data in proptest::collection::vec(any::<u8>(), 0..=8)) {
            let n = simulated_bits(id, &data);
            let s = data.len() as u8;
            prop_assert!(n <= frame_bits_worst(s), "{} > {}", n, frame_bits_worst(s));
            prop_assert!(n >= frame_bits_unstuffed(s));
        }
    }

    #[test]
    fn worst_patterns_come_close_to_the_bound() {
        // id 0 and zero data stuff heavily: the bound must not be loose by more than a few bits.
        let n = simulated_bits(0, &[0; 8]);
        assert!(frame_bits_worst(8) - n <= 8, "simulated {n}");
    }

    #[test]
    fn one_bus_per_leg_fits_and_a_pair_does_not() {
        let r = budget(&BusLayout::default());
        assert_eq!(r.cyclic_bits_per_tick, 65 + 135 + 115);
        assert!((r.bit_times_per_tick - 500.0).abs() < 1e-9);
        // 315 bits per 500 us plus Status (135 bits at 100 Hz) and the leg's Heartbeat (65 bits at 10 Hz).
        let expect = (315.0 * 2000.0 + 135.0 * 100.0 + 65.0 * 10.0) / 1e6;
        assert!((r.load - expect).abs() < 1e-12, "{}", r.load);
        assert!(r.ok());
        let pair = budget(&BusLayout {
            legs_per_bus: 2,
            ..BusLayout::default()
        });
        assert!(!pair.ok() && pair.load > 1.0);
        let text = std::format!("{r}");
        assert!(
            text.contains("64.4 % load") && text.contains("OK"),
            "{text}"
        );
    }
}
