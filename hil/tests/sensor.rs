//! The foot force sensor (`[sensor]`): the force each Sensor frame carries
//! is the mean of the plant's force over the control period (by default),
//! a low-pass of it, or the point sample at the tick; checked frame by
//! frame against plant.csv's force at every plant step. The summary's peak
//! forces are the plant steps', beside the rows'.

mod common;

use protocol::{CanFrame, Message};
use std::path::Path;

/// Column `name` of the CSV at `path`, as numbers.
fn column(path: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let c = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("{name} in {header:?}"));
    lines
        .map(|l| l.split(',').nth(c).unwrap().parse().unwrap())
        .collect()
}

/// Leg 1's Sensor FY at each tick [N at 1 N per count], from bus.log.
fn sensor_fy(dir: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("bus.log")).unwrap();
    let mut fy = Vec::new();
    for line in text.lines() {
        // candump -l: `(TIME) IFACE ID#DATA`.
        let frame = line.split(' ').nth(2).expect("a candump line");
        let (id, hex) = frame.split_once('#').unwrap();
        let id = u16::from_str_radix(id, 16).unwrap();
        let data: Vec<u8> = (0..hex.len() / 2)
            .map(|i| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).unwrap())
            .collect();
        let frame = CanFrame::new(id, &data).unwrap();
        if let Ok((1, Message::Sensor(s))) = Message::parse_addressed(&frame) {
            fy.push(f64::from(s.force_counts[1].unwrap()));
        }
    }
    fy
}

fn run(name: &str, sets: &[&str]) -> std::path::PathBuf {
    let dir = common::scratch(name);
    let mut args = vec!["--duration", "1", "--set", "run.plant_log=1"];
    for s in sets {
        args.extend(["--set", s]);
    }
    common::run(&dir, &args);
    dir
}

#[test]
fn the_sensor_frame_carries_the_mean_of_the_control_period_by_default() {
    let dir = run("sensor-mean", &[]);
    let fy = sensor_fy(&dir);
    let steps = column(&dir.join("plant.csv"), "leg1_fy");
    let rows = column(&dir.join("ticks.csv"), "leg1_fy");
    assert_eq!(steps.len(), 10 * rows.len(), "10 plant steps per tick");
    assert_eq!(fy.len(), rows.len(), "one Sensor frame of leg 1 per tick");
    // Tick 0 reads the start state; tick k the mean of steps 10(k-1)+1..=10k
    // (plant.csv's rows 10(k-1)..10k), to the nearest count.
    assert!((fy[0] - rows[0]).abs() <= 0.5, "{} {}", fy[0], rows[0]);
    let mut apart = 0;
    for k in 1..fy.len() {
        let period = &steps[10 * (k - 1)..10 * k];
        let mean = period.iter().sum::<f64>() / 10.0;
        assert!(
            (fy[k] - mean).abs() <= 0.5 + 1e-9,
            "tick {k}: FY {} against the period's mean {mean}",
            fy[k]
        );
        if (mean - rows[k]).abs() > 5.0 {
            apart += 1;
        }
    }
    // The mean is not the point sample: on landings they differ.
    assert!(
        apart > 10,
        "only {apart} ticks where the mean and the sample differ by 5 N"
    );
    // The summary's peaks are the plant steps', at least the rows'.
    let s = common::summary(&dir);
    let all_fy = |c: &str| -> f64 {
        (1..=6)
            .flat_map(|i| column(&dir.join("plant.csv"), &format!("leg{i}_{c}")))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert_eq!(
        s["peak_ground_force_n"]["fy"].as_f64().unwrap(),
        all_fy("fy")
    );
    assert!(
        s["peak_ground_force_n"]["fy"].as_f64().unwrap()
            >= s["peak_ground_force_rows_n"]["fy"].as_f64().unwrap()
    );
}

#[test]
fn the_point_sample_and_the_low_pass_are_what_they_say() {
    let dir = run("sensor-sample", &["sensor.force_filter=sample"]);
    let fy = sensor_fy(&dir);
    let rows = column(&dir.join("ticks.csv"), "leg1_fy");
    for (k, (a, b)) in fy.iter().zip(&rows).enumerate() {
        assert!(
            (a - b).abs() <= 0.5,
            "tick {k}: FY {a} against the sample {b}"
        );
    }
    // A first-order low-pass at 200 Hz, stepped at 20 kHz, of plant.csv's force.
    let dir = run(
        "sensor-lowpass",
        &["sensor.force_filter=lowpass", "sensor.force_cutoff_hz=200"],
    );
    let fy = sensor_fy(&dir);
    let steps = column(&dir.join("plant.csv"), "leg1_fy");
    let rows = column(&dir.join("ticks.csv"), "leg1_fy");
    let a = 1.0 - (-2.0 * std::f64::consts::PI * 200.0 / 20_000.0).exp();
    let mut y = rows[0];
    for k in 1..fy.len() {
        for f in &steps[10 * (k - 1)..10 * k] {
            y += a * (f - y);
        }
        assert!(
            (fy[k] - y).abs() <= 0.5 + 1e-6,
            "tick {k}: FY {} against {y}",
            fy[k]
        );
    }
}

#[test]
fn a_bad_filter_or_cutoff_is_refused() {
    for (set, words) in [
        ("sensor.force_filter=avg", "mean, lowpass, sample"),
        ("sensor.force_cutoff_hz=15000", "half the plant rate"),
    ] {
        let dir = common::scratch("sensor-bad");
        let mut args = vec!["run", "--out", dir.to_str().unwrap(), "--set", set];
        if set.contains("cutoff") {
            args.extend(["--set", "sensor.force_filter=lowpass"]);
        }
        let out = common::hil(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{set}: {err}");
        assert!(err.contains(words), "{set}: {err}");
        assert!(!dir.exists(), "a refused run left {}", dir.display());
    }
}
