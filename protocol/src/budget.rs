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

/// Bits of an extended frame from SOF to the end of the CRC, without data:
/// SOF 1, base identifier 11, SRR 1, IDE 1, extension 18, RTR 1, r1 1, r0 1,
/// DLC 4, CRC 15.
pub const EXT_STUFFED_HEADER_BITS: u32 = 54;

/// Worst-case length of an extended data frame with `dlc` bytes (Davis et
/// al., eq. 1 with g = 54), interframe space included.
pub const fn frame_bits_worst_ext(dlc: u8) -> u32 {
    let s = 8 * dlc as u32;
    s + EXT_STUFFED_HEADER_BITS + TRAILER_BITS + (EXT_STUFFED_HEADER_BITS + s - 1) / 4
}

/// An extended frame's length without any stuff bit.
pub const fn frame_bits_unstuffed_ext(dlc: u8) -> u32 {
    8 * dlc as u32 + EXT_STUFFED_HEADER_BITS + TRAILER_BITS
}

/// Length without any stuff bit (the best case).
pub const fn frame_bits_unstuffed(dlc: u8) -> u32 {
    8 * dlc as u32 + STUFFED_HEADER_BITS + TRAILER_BITS
}

/// CRC-15 of CAN 2.0 (x^15 + x^14 + x^10 + x^8 + x^7 + x^4 + x^3 + 1),
/// bit by bit: `crc` after the low `width` bits of `v`, most significant first.
const fn crc15_bits(mut crc: u16, v: u32, width: u32) -> u16 {
    let mut i = width;
    while i > 0 {
        i -= 1;
        let next = ((v >> i) & 1 == 1) ^ ((crc >> 14) & 1 == 1);
        crc = (crc << 1) & 0x7fff;
        if next {
            crc ^= 0x4599;
        }
    }
    crc
}

/// The CRC-15 register after a byte, by the byte's top bits (`crc >> 7 ^ b`).
const CRC15_TABLE: [u16; 256] = {
    let mut t = [0u16; 256];
    let mut i = 0;
    while i < 256 {
        t[i] = crc15_bits((i as u16) << 7, 0, 8);
        i += 1;
    }
    t
};

/// CRC-15 after one more byte.
fn crc15_byte(crc: u16, b: u8) -> u16 {
    let idx = ((crc >> 7) ^ u16::from(b)) & 0xff;
    ((crc << 8) ^ CRC15_TABLE[usize::from(idx)]) & 0x7fff
}

/// The exact length on the wire of a standard data frame with identifier
/// `id` and payload `data` (at most 8 bytes), in bit times: its stuff bits
/// counted on its own bits (SOF to the end of the CRC, a stuff bit after
/// five equal bits, stuff bits counting towards the next run), the 13
/// unstuffed bits after them, interframe space included. Between
/// [`frame_bits_unstuffed`] and [`frame_bits_worst`].
pub fn frame_bits(id: u16, data: &[u8]) -> u32 {
    let data = &data[..data.len().min(8)];
    // After SOF (a dominant bit; the CRC of it alone is 0): the 11-bit id,
    // RTR, IDE and r0 (0), the DLC: 18 bits, the first two one by one and
    // then two whole bytes, as are the data and the CRC's last byte.
    let header = (u32::from(id & 0x7ff) << 7) | data.len() as u32;
    let mut st = Stuffing {
        state: 0,
        stuffed: 0,
    };
    st.chunk(&STUFF_TABLE_2, (header >> 16) as usize);
    let mut crc = crc15_bits(0, header >> 16, 2);
    for b in [(header >> 8) as u8, header as u8] {
        st.chunk(&STUFF_TABLE, usize::from(b));
        crc = crc15_byte(crc, b);
    }
    for &b in data {
        st.chunk(&STUFF_TABLE, usize::from(b));
        crc = crc15_byte(crc, b);
    }
    st.chunk(&STUFF_TABLE_7, usize::from(crc >> 8));
    st.chunk(&STUFF_TABLE, usize::from(crc & 0xff));
    19 + 8 * data.len() as u32 + 15 + st.stuffed + TRAILER_BITS
}

/// The exact length on the wire of an extended (CAN 2.0B) data frame with
/// the 29-bit identifier `id` and payload `data` (at most 8 bytes), in bit
/// times, counted as [`frame_bits`] counts a standard one; between
/// [`frame_bits_unstuffed_ext`] and [`frame_bits_worst_ext`].
pub fn frame_bits_extended(id: u32, data: &[u8]) -> u32 {
    let data = &data[..data.len().min(8)];
    // After SOF: the identifier's 11 base bits, SRR and IDE (recessive),
    // its 18 extension bits, RTR, r1 and r0 (dominant), the DLC: 38 bits,
    // the first 6 one by one, then four whole bytes.
    let id = u64::from(id & 0x1FFF_FFFF);
    let header = ((id >> 18) << 27) | (0b11 << 25) | ((id & 0x3FFFF) << 7) | data.len() as u64;
    let mut st = Stuffing {
        state: 0,
        stuffed: 0,
    };
    let top = (header >> 32) as u32;
    st.bits(top, 6);
    let mut crc = crc15_bits(0, top, 6);
    for b in (header as u32)
        .to_be_bytes()
        .into_iter()
        .chain(data.iter().copied())
    {
        st.chunk(&STUFF_TABLE, usize::from(b));
        crc = crc15_byte(crc, b);
    }
    st.chunk(&STUFF_TABLE_7, usize::from(crc >> 8));
    st.chunk(&STUFF_TABLE, usize::from(crc & 0xff));
    39 + 8 * data.len() as u32 + 15 + st.stuffed + TRAILER_BITS
}

/// The exact length of `frame` on the wire ([`frame_bits`] or
/// [`frame_bits_extended`]).
pub fn frame_bits_of(frame: &crate::CanFrame) -> u32 {
    if frame.is_extended() {
        frame_bits_extended(frame.id_bits(), frame.payload())
    } else {
        frame_bits(frame.raw_id(), frame.payload())
    }
}

/// The stuffing of the bits sent so far: the state of [`stuff_step`] and
/// the stuff bits inserted.
struct Stuffing {
    state: u8,
    stuffed: u32,
}

impl Stuffing {
    /// The low `width` bits of `v`, most significant first, one by one.
    fn bits(&mut self, v: u32, width: u32) {
        for i in (0..width).rev() {
            let (next, c) = stuff_step(self.state, (v >> i) & 1 == 1);
            self.state = next;
            self.stuffed += c;
        }
    }

    /// The bits of `v` (`N` = 2^width values) through a [`stuff_table`].
    fn chunk<const N: usize>(&mut self, table: &[[u8; N]; 8], v: usize) {
        let e = table[usize::from(self.state & 7)][v & (N - 1)];
        self.state = e >> 4;
        self.stuffed += u32::from(e & 0xf);
    }
}

/// The stuffing rule as a state machine over the bits sent: the state is
/// the last bit and how many equal bits end there (1..=4; a fifth adds a
/// stuff bit, their complement, which starts a run of 1). State index
/// `bit * 4 + run - 1`.
const fn stuff_step(state: u8, b: bool) -> (u8, u32) {
    let (last, run) = (state / 4 == 1, state % 4 + 1);
    if b != last {
        return ((b as u8) * 4, 0);
    }
    if run == 4 {
        // The fifth equal bit: a stuff bit (!b) follows and starts a run.
        return ((!b as u8) * 4, 1);
    }
    ((b as u8) * 4 + run, 0)
}

/// [`stuff_step`] over `N` = 2^`width` values of `width` bits (most
/// significant first), for each of the 8 states: the new state and the
/// stuff bits, packed `state << 4 | count`.
const fn stuff_table<const N: usize>(width: u32) -> [[u8; N]; 8] {
    let mut t = [[0u8; N]; 8];
    let mut s = 0;
    while s < 8 {
        let mut v = 0;
        while v < N {
            let (mut state, mut count) = (s as u8, 0u32);
            let mut i = width;
            while i > 0 {
                i -= 1;
                let (next, c) = stuff_step(state, (v >> i) & 1 == 1);
                state = next;
                count += c;
            }
            t[s][v] = (state << 4) | count as u8;
            v += 1;
        }
        s += 1;
    }
    t
}

/// [`stuff_table`] of a byte.
const STUFF_TABLE: [[u8; 256]; 8] = stuff_table(8);
/// [`stuff_table`] of the CRC's first 7 bits.
const STUFF_TABLE_7: [[u8; 128]; 8] = stuff_table(7);
/// [`stuff_table`] of the header's first 2 bits after SOF.
const STUFF_TABLE_2: [[u8; 4]; 8] = stuff_table(2);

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

    #[test]
    fn exact_frame_lengths_lie_between_the_best_and_worst_cases() {
        // No data, id 0: SOF and 11 zero bits, RTR, IDE, r0, DLC 0000 -> a
        // run of 19 dominant bits, stuffed after every fifth.
        let b = frame_bits(0, &[]);
        assert!(
            b > frame_bits_unstuffed(0) && b <= frame_bits_worst(0),
            "{b}"
        );
        // Alternating bits need no stuff bit in the data: 0x55 bytes.
        let alt = frame_bits(0x555, &[0x55; 8]);
        let zeros = frame_bits(0x000, &[0x00; 8]);
        assert!(zeros > alt, "{zeros} > {alt}");
        assert!(zeros <= frame_bits_worst(8) && alt >= frame_bits_unstuffed(8));
    }

    #[test]
    fn the_crc_and_the_stuffing_by_table_equal_bit_by_bit() {
        // CRC-15 of no bits is 0, of a lone 1 the polynomial itself.
        assert_eq!(crc15_bits(0, 0, 0), 0);
        assert_eq!(crc15_bits(0, 1, 1), 0x4599);
        for b in 0..=255u8 {
            for crc in [0u16, 0x1234, 0x7fff] {
                assert_eq!(crc15_byte(crc, b), crc15_bits(crc, u32::from(b), 8));
            }
        }
        // The count by table against the rule applied bit by bit.
        let slow = |s: u128, n: u32| {
            let (mut stuffed, mut run, mut last) = (0, 0, None);
            for i in (0..n).rev() {
                let b = (s >> i) & 1 == 1;
                if Some(b) == last {
                    run += 1;
                } else {
                    (last, run) = (Some(b), 1);
                }
                if run == 5 {
                    stuffed += 1;
                    (last, run) = (Some(!b), 1);
                }
            }
            stuffed
        };
        // The `n`-bit stream `s` (its first bit in place n - 1) through
        // `Stuffing`: the first bits one by one, then whole bytes.
        let stuff_bits = |s: u128, n: u32| {
            let mut st = Stuffing {
                state: (((s >> (n - 1)) & 1) as u8) * 4,
                stuffed: 0,
            };
            let mut i = n - 1;
            while !i.is_multiple_of(8) {
                i -= 1;
                let (next, c) = stuff_step(st.state, (s >> i) & 1 == 1);
                st.state = next;
                st.stuffed += c;
            }
            while i > 0 {
                i -= 8;
                st.chunk(&STUFF_TABLE, ((s >> i) & 0xff) as usize);
            }
            st.stuffed
        };
        let mut x: u128 = 0x0123_4567_89ab_cdef_0fed_cba9_8765_4321;
        for n in [1u32, 5, 9, 34, 42, 98] {
            for _ in 0..2000 {
                // xorshift, and long runs by clearing random stretches
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let s = (x & (x >> 3)) & ((1u128 << n) - 1);
                assert_eq!(stuff_bits(s, n), slow(s, n), "{s:#x} {n}");
                let s = (x | (x >> 5)) & ((1u128 << n) - 1);
                assert_eq!(stuff_bits(s, n), slow(s, n), "{s:#x} {n}");
            }
        }
    }

    proptest! {
        #[test]
        fn any_frame_is_within_its_bounds(id in 0u16..0x800, data in proptest::collection::vec(any::<u8>(), 0..=8)) {
            let b = frame_bits(id, &data);
            let dlc = data.len() as u8;
            prop_assert!(b >= frame_bits_unstuffed(dlc) && b <= frame_bits_worst(dlc));
        }
    }

    /// The bits of a real standard data frame, stuffed, plus the unstuffed trailer.
    fn simulated_bits(id: u16, data: &[u8]) -> u32 {
        simulated(None, u32::from(id), data)
    }

    /// The same of an extended frame (`Some` extension bits) or a standard one.
    fn simulated(ext: Option<u32>, base: u32, data: &[u8]) -> u32 {
        let mut bits: Vec<bool> = Vec::new();
        let push = |v: u32, n: u32, bits: &mut Vec<bool>| {
            for i in (0..n).rev() {
                bits.push(v >> i & 1 == 1);
            }
        };
        push(0, 1, &mut bits); // SOF (dominant)
        push(base, 11, &mut bits);
        if let Some(ext) = ext {
            push(0b11, 2, &mut bits); // SRR, IDE (recessive)
            push(ext, 18, &mut bits);
            push(0, 3, &mut bits); // RTR, r1, r0
        } else {
            push(0, 3, &mut bits); // RTR, IDE, r0
        }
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

        #[test]
        fn the_exact_length_is_the_real_frames(id in 0u16..0x800, data in proptest::collection::vec(any::<u8>(), 0..=8)) {
            prop_assert_eq!(frame_bits(id, &data), simulated_bits(id, &data));
        }

        #[test]
        fn an_extended_frames_exact_length_is_the_real_frames(id in 0u32..0x2000_0000, data in proptest::collection::vec(any::<u8>(), 0..=8)) {
            let n = simulated(Some(id & 0x3FFFF), id >> 18, &data);
            prop_assert_eq!(frame_bits_extended(id, &data), n);
            let s = data.len() as u8;
            prop_assert!(n >= frame_bits_unstuffed_ext(s) && n <= frame_bits_worst_ext(s));
            let f = crate::CanFrame::new_extended(id, &data).unwrap();
            prop_assert_eq!(frame_bits_of(&f), n);
        }
    }

    #[test]
    fn extended_frames_are_twenty_bits_longer_before_stuffing() {
        for s in 0..=8u8 {
            assert_eq!(frame_bits_unstuffed_ext(s), frame_bits_unstuffed(s) + 20);
            assert_eq!(frame_bits_worst_ext(s), frame_bits_worst(s) + 25);
        }
        // All zero but SRR and IDE, which break the run: 150 of the bound's 160.
        assert_eq!(frame_bits_extended(0, &[0; 8]), 150);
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
