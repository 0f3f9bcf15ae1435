//! Every gait walks: the six gaits at duty factors 0.35, 0.5, 0.65 and 0.8
//! on the default robot, 3 s each, with no fault, no missing command and no
//! sensor value saturated or flagged (the table in docs/PERFORMANCE.md).

mod common;

#[test]
fn six_gaits_at_four_duty_factors_walk_cleanly() {
    let mut bad = Vec::new();
    let mut table =
        String::from("gait beta status distance_m fx_abs_n fy_n torque_saturated_ticks\n");
    for gait in ["wg", "ephc", "epfc", "bw", "bephc", "bepfc"] {
        for beta in ["0.35", "0.5", "0.65", "0.8"] {
            let dir = common::scratch(&format!("grid-{gait}-{beta}"));
            let out = common::hil(&[
                "run",
                "--quiet",
                "--out",
                dir.to_str().unwrap(),
                "--gait",
                gait,
                "--beta",
                beta,
            ]);
            let s = common::summary(&dir);
            let f = &s["peak_ground_force_n"];
            table.push_str(&format!(
                "{gait} {beta} {} {:.3} {:.0} {:.0} {}\n",
                s["status"], s["distance_m"], f["fx_abs"], f["fy"], s["saturated_ticks"]
            ));
            let clean = out.status.success()
                && s["status"] == "completed"
                && s["fault_count"] == 0
                && s["missing_commands"] == 0
                && s["bus"]["sensor_values_flagged"] == 0
                && s["bus"]["sensor_values_saturated"] == 0
                && s["ticks"] == 6000;
            // It walked: at least 90 % of the planned 3 m.
            let walked = s["distance_m"].as_f64().unwrap() > 0.9 * 3.0;
            if !(clean && walked) {
                bad.push(format!(
                    "{gait} beta {beta}: exit {:?}, {}, problems {}",
                    out.status.code(),
                    s["status"],
                    s["problems"]
                ));
            }
        }
    }
    println!("{table}");
    assert!(bad.is_empty(), "{}\n{table}", bad.join("\n"));
}
