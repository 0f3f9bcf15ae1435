//! Every operation against the host's hardware f32 (x86-64 SSE: IEEE-754,
//! round to nearest, subnormals kept): the same bits for every pair of a
//! set of edge values (every exponent with edge significands, both signs,
//! zeros, infinities, NaN), and for random pairs, uniform in the bits and
//! near one another (cancellation). NaN results are compared as NaN.

use firmware_softfloat::{add, div, eq, le, lt, mul, sub, unordered, QNAN};

/// The edge values: every exponent with the edge significands, both signs, and NaNs.
fn edges() -> Vec<u32> {
    let mut v = Vec::new();
    for e in 0..=255u32 {
        for m in [
            0, 1, 2, 0x40_0000, 0x3f_ffff, 0x7f_fffe, 0x7f_ffff, 0x55_5555,
        ] {
            for s in [0, 0x8000_0000] {
                v.push(s | e << 23 | m);
            }
        }
    }
    v.push(QNAN);
    v.push(0xffc0_0001);
    v
}

/// A deterministic xorshift stream.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 16) as u32
    }
}

type Op = (&'static str, fn(u32, u32) -> u32, fn(f32, f32) -> f32);

const OPS: [Op; 4] = [
    ("add", add, |a, b| a + b),
    ("sub", sub, |a, b| a - b),
    ("mul", mul, |a, b| a * b),
    ("div", div, |a, b| a / b),
];

fn check(name: &str, ours: fn(u32, u32) -> u32, hw: fn(f32, f32) -> f32, a: u32, b: u32) {
    let got = ours(a, b);
    let want = hw(f32::from_bits(a), f32::from_bits(b));
    if want.is_nan() {
        assert_eq!(got, QNAN, "{name}({a:#010x}, {b:#010x}): want NaN");
    } else {
        assert_eq!(
            got,
            want.to_bits(),
            "{name}({a:#010x}, {b:#010x}) = {} want {}",
            f32::from_bits(got),
            want
        );
    }
}

fn check_compare(a: u32, b: u32) {
    let (x, y) = (f32::from_bits(a), f32::from_bits(b));
    assert_eq!(eq(a, b), x == y, "eq({x}, {y})");
    assert_eq!(lt(a, b), x < y, "lt({x}, {y})");
    assert_eq!(le(a, b), x <= y, "le({x}, {y})");
    assert_eq!(unordered(a, b), x.is_nan() || y.is_nan());
}

#[test]
fn every_pair_of_edge_values() {
    let e = edges();
    for &a in &e {
        for &b in &e {
            for (name, ours, hw) in OPS {
                check(name, ours, hw, a, b);
            }
            check_compare(a, b);
        }
    }
}

#[test]
fn random_pairs() {
    let mut r = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..4_000_000 {
        let (a, b) = (r.next(), r.next());
        for (name, ours, hw) in OPS {
            check(name, ours, hw, a, b);
        }
        check_compare(a, b);
    }
}

#[test]
fn random_pairs_near_each_other_and_in_the_controllers_range() {
    let mut r = Rng(0x2545_f491_4f6c_dd1d);
    for _ in 0..4_000_000 {
        let a = r.next();
        // Close in value (cancellation in add/sub, quotients near 1) ...
        let b = (a ^ (r.next() & 0xff)) ^ (r.next() & 0x8000_0000);
        // ... and values of the controller's size: |x| in [2^-20, 2^12).
        let c = (r.next() & 0x807f_ffff) | ((107 + r.next() % 32) << 23);
        let d = (r.next() & 0x807f_ffff) | ((107 + r.next() % 32) << 23);
        for (name, ours, hw) in OPS {
            check(name, ours, hw, a, b);
            check(name, ours, hw, c, d);
        }
    }
}

#[test]
fn results_near_the_subnormal_and_overflow_edges() {
    let mut r = Rng(7);
    for _ in 0..2_000_000 {
        // Exponents that sum (mul) or differ (div) to the edges.
        let ea = r.next() % 256;
        let eb = (r.next() % 40 + 107 + 254u32).wrapping_sub(ea) % 256;
        let a = (r.next() & 0x807f_ffff) | (ea << 23);
        let b = (r.next() & 0x807f_ffff) | (eb << 23);
        let c = (r.next() & 0x807f_ffff) | ((ea + r.next() % 4) % 256) << 23;
        for (name, ours, hw) in OPS {
            check(name, ours, hw, a, b);
            check(name, ours, hw, a, c);
        }
    }
}

/// Every exponent with edge and random significands, both signs, and the
/// values next to every integer power of two: `to_i32` is Rust's `as i32`.
#[test]
fn conversion_to_i32() {
    let mut r = Rng(11);
    let check = |a: u32| {
        assert_eq!(
            firmware_softfloat::to_i32(a),
            f32::from_bits(a) as i32,
            "{a:#010x}"
        );
    };
    for a in edges() {
        check(a);
    }
    for e in 0..=255u32 {
        for _ in 0..20_000 {
            check((r.next() & 0x807f_ffff) | e << 23);
        }
    }
}

/// Every power of two and its neighbours (the rounding edges), and random
/// integers of every bit length: `from_i32`/`from_u32` are Rust's `as f32`.
#[test]
fn conversion_from_integers() {
    let mut r = Rng(13);
    let check = |u: u32| {
        assert_eq!(firmware_softfloat::from_u32(u), (u as f32).to_bits(), "{u}");
        let i = u as i32;
        assert_eq!(firmware_softfloat::from_i32(i), (i as f32).to_bits(), "{i}");
    };
    for k in 0..32 {
        for d in 0..=600u32 {
            check((1u32 << k).wrapping_add(d));
            check((1u32 << k).wrapping_sub(d));
        }
    }
    for len in 1..=32u32 {
        for _ in 0..50_000 {
            check(r.next() >> (32 - len));
            check(r.next() | 1 << 31 >> (32 - len));
        }
    }
}
