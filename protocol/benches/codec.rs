//! Encode/decode costs of the hot-path messages and the serial batch (medians, ns).

use std::hint::black_box;
use std::time::Instant;

use protocol::serial::{encode, Batch, Decoder, MAX_WIRE};
use protocol::*;

fn median_ns(iters: u32, mut f: impl FnMut()) -> f64 {
    let mut samples = Vec::with_capacity(31);
    for _ in 0..31 {
        let t = Instant::now();
        for _ in 0..iters {
            f();
        }
        samples.push(t.elapsed().as_nanos() as f64 / f64::from(iters));
    }
    samples.sort_by(|a, b| a.total_cmp(b));
    samples[samples.len() / 2]
}

fn main() {
    let sensor = Message::Sensor(SensorRepr {
        theta: [Some(0.5123), Some(-1.2345)],
        force_counts: [Some(-12.5), Some(480.0)],
        seq: 9,
    });
    let command = Message::Command(CommandRepr {
        tau: [Some(-120.5), Some(33.3)],
        seq: 9,
        status: StatusByte::default(),
    });
    let sf = sensor.emit(3).unwrap();
    let cf = command.emit(3).unwrap();
    let n = 100_000;
    let t = median_ns(n, || {
        black_box(black_box(&sensor).emit(3)).ok();
    });
    println!("sensor emit    {t:8.1} ns");
    let t = median_ns(n, || {
        black_box(Message::parse(black_box(&sf))).ok();
    });
    println!("sensor parse   {t:8.1} ns");
    let t = median_ns(n, || {
        black_box(black_box(&command).emit(3)).ok();
    });
    println!("command emit   {t:8.1} ns");
    let t = median_ns(n, || {
        black_box(Message::parse(black_box(&cf))).ok();
    });
    println!("command parse  {t:8.1} ns");

    // One plant -> legs tick of a hexapod: Sync + 6 Sensor frames.
    let mut batch = Batch {
        tick: 1234,
        frames: heapless::Vec::new(),
    };
    let _ = batch
        .frames
        .push(Message::Sync(SyncRepr::for_tick(1234)).emit(0).unwrap());
    for leg in 1..=6 {
        let _ = batch.frames.push(sensor.emit(leg).unwrap());
    }
    let mut out = [0u8; MAX_WIRE];
    let len = encode(&batch, &mut out).unwrap();
    println!(
        "hexapod tick batch: {} frames, {} bytes on the wire",
        batch.frames.len(),
        len
    );
    let t = median_ns(20_000, || {
        black_box(encode(black_box(&batch), &mut out)).ok();
    });
    println!("batch encode   {t:8.1} ns");
    let wire = out[..len].to_vec();
    let mut d = Decoder::new();
    println!(
        "batch decode   {:8.1} ns",
        median_ns(20_000, || {
            for &b in &wire {
                black_box(d.push(b));
            }
        })
    );
    println!("decoder size   {} bytes", std::mem::size_of::<Decoder>());
    println!("batch size     {} bytes", std::mem::size_of::<Batch>());
    println!("{}", protocol::budget::budget(&Default::default()));
}
