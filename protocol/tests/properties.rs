//! Property tests: round trips, range refusal, quantisation, decoders on arbitrary input.

use proptest::prelude::*;

use protocol::serial::{encode, Batch, Decoder, MAX_FRAMES, MAX_WIRE};
use protocol::signal::Signal;
use protocol::wire::{command, sensor};
use protocol::*;

fn phys(s: &Signal, raw: i64) -> Option<f32> {
    s.decode(raw)
}

fn raw_in(s: Signal) -> impl Strategy<Value = i64> {
    s.raw_min()..=s.raw_max()
}

fn opt_value(s: Signal) -> impl Strategy<Value = Option<f32>> {
    prop_oneof![1 => Just(None), 9 => raw_in(s).prop_map(move |r| phys(&s, r))]
}

fn state() -> impl Strategy<Value = NodeState> {
    prop::sample::select(NodeState::ALL.to_vec())
}

fn status_byte() -> impl Strategy<Value = StatusByte> {
    (
        state(),
        prop::sample::select(FaultCode::ALL.to_vec()),
        any::<[bool; 2]>(),
    )
        .prop_map(|(state, fault, saturated)| StatusByte {
            state,
            fault,
            saturated,
        })
}

fn message() -> impl Strategy<Value = (u8, Message)> {
    let leg = 1..=MAX_LEGS;
    prop_oneof![
        any::<u32>().prop_map(|t| (0, Message::Sync(SyncRepr::for_tick(t)))),
        any::<u32>().prop_map(|tick| (0, Message::Clock(ClockRepr { tick }))),
        (
            leg.clone(),
            opt_value(sensor::THETA1),
            opt_value(sensor::THETA2),
            opt_value(sensor::FX),
            opt_value(sensor::FY),
            0u8..16
        )
            .prop_map(|(n, a, b, x, y, seq)| (
                n,
                Message::Sensor(SensorRepr {
                    theta: [a, b],
                    force_counts: [x, y],
                    seq
                })
            )),
        (
            leg.clone(),
            opt_value(command::TAU1),
            opt_value(command::TAU2),
            any::<u8>(),
            status_byte()
        )
            .prop_map(|(n, a, b, seq, status)| (
                n,
                Message::Command(CommandRepr {
                    tau: [a, b],
                    seq,
                    status
                })
            )),
        (leg.clone(), status_byte(), any::<u32>(), any::<[u8; 3]>()).prop_map(
            |(n, status, event_tick, c)| (
                n,
                Message::Status(StatusRepr {
                    status,
                    event_tick,
                    missed: c[0],
                    rejected: c[1],
                    faults: c[2]
                })
            )
        ),
        (leg.clone(), prop::sample::select(NmtState::ALL.to_vec()))
            .prop_map(|(n, state)| (n, Message::Heartbeat(HeartbeatRepr { state }))),
        (
            leg.clone(),
            prop::sample::select(Param::ALL.to_vec()),
            any::<u32>()
        )
            .prop_map(|(n, param, raw)| (n, Message::Config(ConfigRepr { param, raw }))),
        (leg.clone(), any::<u32>(), any::<u8>())
            .prop_map(|(n, hash, count)| (n, Message::ConfigCommit(CommitRepr { hash, count }))),
        (
            leg,
            any::<u32>(),
            prop::sample::select(AckResult::ALL.to_vec())
        )
            .prop_map(|(n, hash, result)| (n, Message::ConfigAck(AckRepr { hash, result }))),
    ]
}

fn any_frame() -> impl Strategy<Value = CanFrame> {
    (0u16..0x800, prop::collection::vec(any::<u8>(), 0..=8))
        .prop_map(|(id, d)| CanFrame::new(id, &d).unwrap())
}

fn finite() -> impl Strategy<Value = f32> {
    any::<f32>().prop_filter("finite", |v| v.is_finite())
}

fn leg_params() -> impl Strategy<Value = LegParams> {
    (
        (1u8..=MAX_LEGS).prop_flat_map(|n| (Just(n), 1..=n)),
        any::<u8>(),
        any::<bool>(),
        any::<bool>(),
        (1u32.., prop::sample::select(ForceLsb::ALL.to_vec())),
        prop::array::uniform16(finite()),
    )
        .prop_map(
            |((n_legs, leg), gait, sine, ff, (wd, force_lsb), f)| LegParams {
                gait,
                trajectory: u8::from(sine),
                leg_index: leg,
                n_legs,
                duty_factor: f[0],
                kp: [f[1], f[2]],
                k_alpha: [f[3], f[4]],
                alpha: [f[5], f[6]],
                torque_max: f[7],
                step_length: f[8],
                body_height: f[9],
                foot_clearance: f[10],
                body_velocity: f[11],
                stroke_pitch: f[12],
                foot_offset: f[13],
                link_length: [f[14], f[15]],
                force_feedback: ff,
                k_c2: f[0] * 0.5,
                watchdog_ticks: wd,
                time_origin: u8::from(!sine),
                force_lsb,
                law: gait.wrapping_add(1),
                kd: [f[15], f[14]],
                ki: [f[13] * 0.25, f[12]],
                d_cutoff_hz: f[11] * 0.5,
            },
        )
}

fn batch() -> impl Strategy<Value = Batch> {
    (
        any::<u32>(),
        prop::collection::vec(any_frame(), 0..=MAX_FRAMES),
    )
        .prop_map(|(tick, frames)| Batch {
            tick,
            frames: frames.into_iter().collect(),
        })
}

fn wire(b: &Batch) -> Vec<u8> {
    let mut out = [0u8; MAX_WIRE];
    let n = encode(b, &mut out).unwrap();
    out[..n].to_vec()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn every_message_round_trips((node, m) in message()) {
        let f = m.emit(node).unwrap();
        prop_assert_eq!(Message::parse_addressed(&f), Ok((node, m)));
    }

    #[test]
    fn parse_never_panics_and_reemits_the_same_bytes(f in any_frame()) {
        if let Ok((node, m)) = Message::parse_addressed(&f) {
            prop_assert_eq!(m.emit(node), Ok(f));
        }
    }

    #[test]
    fn quantisation_error_is_within_half_a_step(
        which in 0usize..6,
        u in -1.0f64..1.0,
    ) {
        let s = [sensor::THETA1, sensor::THETA2, sensor::FX, sensor::FY, command::TAU1, command::TAU2][which];
        let v = (u * s.max()) as f32;
        let raw = s.encode(Some(v), RangePolicy::Refuse).unwrap();
        let back = s.decode(raw).unwrap();
        let step = s.scale.to_f64();
        let err = (f64::from(back) - f64::from(v)).abs();
        // Half a step, plus one f32 rounding in encode and one in decode
        // (the codec computes in f32, as the Cortex-M4F does).
        prop_assert!(err <= step / 2.0 + 2.0 * f64::from(f32::EPSILON) * f64::from(v.abs()).max(step), "{} {} {}", s.name, v, err);
    }

    #[test]
    fn out_of_range_is_refused_or_flagged(which in 0usize..6, excess in 0.51f64..1e6, neg in any::<bool>()) {
        let signals = [sensor::THETA1, sensor::THETA2, sensor::FX, sensor::FY, command::TAU1, command::TAU2];
        let s = signals[which];
        let mag = s.max() + excess * s.scale.to_f64();
        let v = (if neg { -mag } else { mag }) as f32;
        let mut vals = [Some(0.0f32); 6];
        vals[which] = Some(v);
        let sensor = Message::Sensor(SensorRepr { theta: [vals[0], vals[1]], force_counts: [vals[2], vals[3]], seq: 0 });
        let cmd = Message::Command(CommandRepr { tau: [vals[4], vals[5]], seq: 0, status: StatusByte::default() });
        let m = if which < 4 { sensor } else { cmd };
        prop_assert_eq!(m.emit(1), Err(Error::OutOfRange(s.field)));
        let flagged = Message::parse(&m.emit_with(1, RangePolicy::Flag).unwrap()).unwrap();
        let got = match flagged {
            Message::Sensor(r) => [r.theta[0], r.theta[1], r.force_counts[0], r.force_counts[1]][which],
            Message::Command(r) => r.tau[which - 4],
            _ => unreachable!(),
        };
        prop_assert_eq!(got, None);
    }

    #[test]
    fn forces_at_any_lsb_come_back_within_half_a_count_and_counts_exactly(
        lsb in prop::sample::select(ForceLsb::ALL.to_vec()),
        u in prop::array::uniform2(-1.0f64..1.0),
        seq in 0u8..16,
    ) {
        let step = lsb.newtons() as f32;
        let force = u.map(|x| Some((x * lsb.range_n()) as f32));
        let r = SensorRepr::from_newtons([Some(0.1), None], force, lsb, seq);
        let f = Message::Sensor(r).emit(4).unwrap();
        let Ok(Message::Sensor(back)) = Message::parse(&f) else { panic!("{f:?}") };
        let newtons = back.force_n(lsb);
        for ((sent, got), counts) in force.iter().zip(newtons).zip(back.force_counts) {
            let (sent, got, counts) = (sent.unwrap(), got.unwrap(), counts.unwrap());
            // Half a count (the counts are exact in f32: N / lsb is, for a
            // power of two), and the newtons back are counts x lsb exactly.
            prop_assert!((got - sent).abs() <= step / 2.0, "{sent} -> {got} at {step} N");
            prop_assert_eq!(counts, counts.round());
            prop_assert_eq!(got, counts * step);
        }
        // At 1 N per count a force is sent as the counts it always was.
        if lsb == ForceLsb::N1 {
            let old = SensorRepr { theta: [Some(0.1), None], force_counts: force, seq };
            prop_assert_eq!(Message::Sensor(old).emit(4).unwrap(), f);
        }
    }

    #[test]
    fn config_exchange_round_trips_in_any_order(p in leg_params(), seed in any::<u64>()) {
        let node = p.leg_index;
        let mut frames: Vec<CanFrame> = p.to_frames(node).unwrap().collect();
        let commit = frames.pop().unwrap();
        // Deterministic shuffle of the Config frames: order must not matter.
        let mut s = seed | 1;
        for i in (1..frames.len()).rev() {
            s ^= s << 13; s ^= s >> 7; s ^= s << 17;
            frames.swap(i, (s % (i as u64 + 1)) as usize);
        }
        let mut a = ConfigAssembler::new(node);
        for f in &frames {
            prop_assert_eq!(a.push(f), Ok(None));
        }
        let c = a.push(&commit).unwrap().unwrap();
        prop_assert_eq!(c.params, Ok(p));
        prop_assert!(p.acked_by(&c.ack));
    }

    #[test]
    fn assembler_never_panics(frames in prop::collection::vec(any_frame(), 0..64), node in 1..=MAX_LEGS) {
        let mut a = ConfigAssembler::new(node);
        for f in &frames {
            let _ = a.push(f);
        }
    }

    #[test]
    fn serial_batches_round_trip(b in batch()) {
        let w = wire(&b);
        prop_assert!(w.len() <= MAX_WIRE);
        let mut d = Decoder::new();
        let mut got = Vec::new();
        d.push_slice(&w, |r| got.push(r));
        prop_assert_eq!(got, vec![Ok(b)]);
    }

    #[test]
    fn serial_decoder_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..4000)) {
        let mut d = Decoder::new();
        let mut n = 0u64;
        d.push_slice(&bytes, |_| n += 1);
        let s = d.stats();
        prop_assert_eq!(s.ok + s.truncated + s.bad_crc + s.malformed + s.overlong, n);
    }

    #[test]
    fn a_valid_batch_after_any_garbage_is_recovered(
        garbage in prop::collection::vec(any::<u8>(), 0..2000),
        b in batch(),
    ) {
        let mut d = Decoder::new();
        let mut got = Vec::new();
        d.push_slice(&garbage, |r| got.push(r));
        got.clear();
        d.push_slice(&wire(&b), |r| got.push(r));
        let want = Ok(b);
        prop_assert_eq!(got.last(), Some(&want));
        prop_assert!(got.len() <= 2);
    }
}

#[test]
fn invalid_values_with_a_matching_hash_are_refused_by_value() {
    // A plant that bypasses `to_frames` validation: a gait code beyond a
    // byte, correct hash. (A code that fits but names no gait is the
    // controller's to refuse: controller/src/node.rs.)
    let mut raw = LegParams {
        leg_index: 2,
        n_legs: 6,
        watchdog_ticks: 5,
        ..LegParams::default()
    }
    .to_raw();
    raw[Param::Gait as usize] = 300;
    let mut a = ConfigAssembler::new(2);
    for p in Param::ALL {
        let f = Message::Config(ConfigRepr {
            param: p,
            raw: raw[p as usize],
        })
        .emit(2)
        .unwrap();
        assert_eq!(a.push(&f), Ok(None));
    }
    let hash = protocol::params::raw_hash(&raw);
    let commit = Message::ConfigCommit(CommitRepr {
        hash,
        count: PARAM_COUNT as u8,
    })
    .emit(2)
    .unwrap();
    let c = a.push(&commit).unwrap().unwrap();
    assert_eq!(
        c.ack,
        AckRepr {
            hash,
            result: AckResult::InvalidValue
        }
    );
    assert_eq!(
        c.params,
        Err(ConfigError::BadValue(Error::OutOfRange(Field::Param(
            Param::Gait
        ))))
    );
}
