//! The Sensor frame's force resolution (`controller.force_lsb_n`, the config
//! parameter FORCE_LSB) on the stiff soils of Table II: the default walk on
//! concrete and on wood, implicit contact at 100 kHz, lands with spikes beyond
//! the 1 N field (+-16,383 N). At 2 N per count (+-32,766 N) it completes with
//! nothing saturated, no fault and the weight carried within 1 % (at the plant rate); at 1 N per
//! count the same walk ends faulted (sensor_out_of_range), its message naming
//! the key and the value that fits. The legs are told the point-sampled force
//! here (`sensor.force_filter = "sample"`): with the default mean over the
//! control period the spikes fit 1 N per count (scenarios/soil-concrete.toml).

mod common;

use serde_json::Value;
use std::path::Path;

/// The robot's weight m g [N] (body and legs), as the plant's model has it.
fn weight() -> f64 {
    let m = plant::Model::paper_default();
    let chain = plant::dynamics::Chain::new(&m);
    chain.mass * m.plant.gravity_mps2 * m.n_legs() as f64
}

/// The mean of the feet's summed vertical force over every 2 kHz row of
/// ticks.csv [N].
fn mean_vertical_force(dir: &Path) -> f64 {
    let text = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let fy: Vec<usize> = (1..=6)
        .map(|i| {
            let name = format!("leg{i}_fy");
            header.iter().position(|h| *h == name).unwrap()
        })
        .collect();
    let (mut sum, mut rows) = (0.0, 0usize);
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        sum += fy
            .iter()
            .map(|&c| cells[c].parse::<f64>().unwrap())
            .sum::<f64>();
        rows += 1;
    }
    assert_eq!(rows, 6000, "3 s at 2 kHz");
    sum / rows as f64
}

/// The mean of the feet's summed vertical force over every plant step of
/// plant.csv [N]: the landing spikes, a few steps wide, are sampled as
/// often as the plant steps, not hit or missed by the 2 kHz rows.
fn mean_vertical_force_plant_rate(dir: &Path) -> f64 {
    let text = std::fs::read_to_string(dir.join("plant.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let c = header.iter().position(|h| *h == "fy_feet").unwrap();
    let (mut sum, mut rows) = (0.0, 0usize);
    for line in lines {
        sum += line.split(',').nth(c).unwrap().parse::<f64>().unwrap();
        rows += 1;
    }
    assert_eq!(rows, 300_000, "3 s at 100 kHz");
    sum / rows as f64
}

/// The default walk on `soil`, implicit contact at 100 kHz, `lsb` N per count.
fn walk(dir: &Path, soil: &str, lsb: u32, more: &[&str]) -> std::process::Output {
    let lsb = format!("controller.force_lsb_n={lsb}");
    let mut args = vec![
        "run",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
        "--soil",
        soil,
        "--set",
        "plant.contact_solver=implicit",
        "--set",
        "controller.plant_rate_hz=100000",
        "--set",
        &lsb,
        "--set",
        "sensor.force_filter=sample",
    ];
    args.extend_from_slice(more);
    common::hil(&args)
}

fn text(out: &std::process::Output) -> String {
    format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

#[test]
fn concrete_and_wood_walk_at_100_khz_with_2_n_per_count_and_fault_at_1() {
    let w = weight();
    assert!((w - 986.9).abs() < 0.1, "m g = {w} N");
    for soil in ["concrete", "wood"] {
        let dir = common::scratch(&format!("force-lsb-{soil}-2"));
        let out = walk(&dir, soil, 2, &["--set", "run.plant_log=1"]);
        assert!(out.status.success(), "{soil} at 2 N: {}", text(&out));
        let s = common::summary(&dir);
        assert_eq!(s["status"], "completed", "{soil}: {s}");
        assert_eq!(s["fault_count"], 0, "{soil}");
        assert_eq!(s["problems"], Value::Array(vec![]), "{soil}");
        assert_eq!(s["bus"]["sensor_values_saturated"], 0, "{soil}");
        assert_eq!(s["bus"]["sensor_values_flagged"], 0, "{soil}");
        assert_eq!(s["missing_commands"], 0, "{soil}");
        // The spikes that did not fit 1 N per count are carried: the point
        // samples, the rows' peak (the plant steps' peak is higher).
        let peak = s["peak_ground_force_rows_n"]["fy"].as_f64().unwrap();
        assert!(s["peak_ground_force_n"]["fy"].as_f64().unwrap() >= peak);
        assert!(
            peak > 16383.0 && peak <= 32766.0,
            "{soil}: peak f_y {peak} N"
        );
        assert!(s["distance_m"].as_f64().unwrap() > 2.8, "{soil}");
        // The 2 kHz rows point-sample the landing pulses (+1.58 % on
        // concrete, 2026-12-25); the plant rate's mean below is the weight
        // check.
        let support = mean_vertical_force(&dir) / w - 1.0;
        assert!(
            support.abs() < 0.02,
            "{soil}: mean vertical force off the weight by {:+.2} %",
            support * 100.0
        );
        let support = mean_vertical_force_plant_rate(&dir) / w - 1.0;
        assert!(
            support.abs() < 0.01,
            "{soil}: mean vertical force at the plant rate off the weight by {:+.2} %",
            support * 100.0
        );
        let resolved = std::fs::read_to_string(dir.join("resolved.toml")).unwrap();
        assert!(resolved.contains("\nforce_lsb_n = 2\n"), "{resolved}");

        // The control: the same walk at 1 N per count saturates its spikes.
        let dir = common::scratch(&format!("force-lsb-{soil}-1"));
        let out = walk(&dir, soil, 1, &[]);
        assert_eq!(out.status.code(), Some(3), "{soil} at 1 N: {}", text(&out));
        let s = common::summary(&dir);
        assert_eq!(s["status"], "faulted", "{soil}");
        assert_eq!(s["fault_count"], 0, "{soil}: the legs do not fault");
        let problems = s["problems"].as_array().unwrap();
        assert_eq!(problems.len(), 1, "{soil}: {problems:?}");
        assert_eq!(problems[0]["kind"], "sensor_out_of_range", "{soil}");
        let message = problems[0]["message"].as_str().unwrap();
        assert!(
            message.contains("controller.force_lsb_n = 2 (+-32766 N; this run: 1, +-16383 N)"),
            "{soil}: {message}"
        );
        assert!(text(&out).contains("controller.force_lsb_n = 2"), "{soil}");
        let sats = s["sensor_saturations"].as_array().unwrap();
        assert!(!sats.is_empty(), "{soil}");
        for sat in sats {
            let (v, limit) = (
                sat["value"].as_f64().unwrap(),
                sat["limit"].as_f64().unwrap(),
            );
            assert_eq!(limit.abs(), 16383.0, "{soil}: {sat}");
            assert!(
                v.abs() > 16383.0 && v.signum() == limit.signum(),
                "{soil}: {sat}"
            );
        }
    }
}

#[test]
fn a_force_beyond_2_n_per_count_is_reported_in_newtons_with_the_value_that_fits() {
    // Concrete without force feedback lands harder (the controller does not
    // read the forces, so the walk is the same at every resolution): beyond
    // +-32,766 N, saturated at 2 N per count and reported in N.
    let dir = common::scratch("force-lsb-concrete-ff-off-2");
    let out = walk(&dir, "concrete", 2, &["--force-feedback", "off"]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out));
    let s = common::summary(&dir);
    assert_eq!(s["status"], "faulted");
    let sats = s["sensor_saturations"].as_array().unwrap();
    assert!(!sats.is_empty());
    for sat in sats {
        let (v, limit) = (
            sat["value"].as_f64().unwrap(),
            sat["limit"].as_f64().unwrap(),
        );
        assert_eq!(limit.abs(), 32766.0, "{sat}");
        assert!(v.abs() > 32766.0, "{sat}");
    }
    let message = s["problems"][0]["message"].as_str().unwrap();
    assert!(
        message.contains("fits the field at controller.force_lsb_n = 4 (+-65532 N; this run: 2"),
        "{message}"
    );
}
