//! Bus layouts: `--transport can:IF1,IF2,...` spreads the legs over the
//! interfaces; `hil budget` prints which leg goes where and each bus's
//! load; a layout with a bus over the load limit is refused before the run
//! (exit 2, nothing written), naming the bus and its load. These need no
//! CAN interface: the refusal comes before any socket is opened (the runs
//! over six vcan interfaces are in can_vm/vcan.rs).

mod common;

#[test]
fn budget_prints_the_legs_and_load_of_every_bus() {
    let six = "can:vcan0,vcan1,vcan2,vcan3,vcan4,vcan5";
    let out = common::hil(&["budget", "--transport", six]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    for i in 0..6 {
        assert!(
            text.contains(&format!("bus vcan{i}: legs {}, 64.4 % load", i + 1)),
            "{text}"
        );
    }
    assert!(
        text.contains(&format!("6 leg(s) over 6 bus(es) ({six})")),
        "{text}"
    );
}

#[test]
fn an_overloaded_layout_is_refused_before_the_run_naming_bus_and_load() {
    for (transport, bus, legs) in [
        ("can:vcan0", "vcan0", "1-6"),
        ("can:vcan0,vcan1,vcan2", "vcan0", "1-2"),
    ] {
        for cmd in [&["run"][..], &["plant"], &["controller", "--legs", "1-6"]] {
            let dir = common::scratch("layout-refused");
            let mut args: Vec<&str> = cmd.to_vec();
            args.extend(["--transport", transport, "--out", dir.to_str().unwrap()]);
            if cmd[0] == "controller" {
                args.truncate(args.len() - 2);
            }
            let out = common::hil(&args);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
            assert!(
                err.contains(&format!(
                    "bus {bus} would carry legs {legs} of the hil profile at 2000 Hz: "
                )) && err.contains("% worst-case load of 1000 kbit/s (limit 75 %)")
                    && err.contains("--transport"),
                "{args:?}: {err}"
            );
            assert!(!dir.exists(), "{args:?} wrote {}", dir.display());
        }
    }
    // More interfaces than legs, and a list with a hole, are refused too.
    let out = common::hil(&[
        "budget",
        "--set",
        "robot.legs=4",
        "--transport",
        "can:a,b,c,d,e",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = common::hil(&["run", "--transport", "can:vcan0,,vcan1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("can:IFACE[,IFACE...]"));
}
