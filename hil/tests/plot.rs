//! `hil run` writes its standard plots; `hil plot` draws any column of any
//! run folder, including one whose ticks.csv was cut mid-line.

mod common;

fn is_png(path: &std::path::Path) -> bool {
    std::fs::read(path).is_ok_and(|b| b.starts_with(b"\x89PNG\r\n\x1a\n"))
}

#[test]
fn run_writes_plots_and_plot_reads_a_truncated_log() {
    let dir = common::scratch("plot-run");
    common::run(&dir, &["--duration", "0.3"]);
    for stem in ["body", "leg1-joints", "leg1-ground-force"] {
        assert!(
            is_png(&dir.join("plots").join(format!("{stem}.png"))),
            "{stem}.png"
        );
        let svg = std::fs::read_to_string(dir.join("plots").join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("t [s]"), "{stem}.svg has a time axis label");
    }

    // A copy of the log cut in the middle of a row, as a killed run leaves it.
    let cut = common::scratch("plot-truncated");
    std::fs::create_dir_all(&cut).unwrap();
    let text = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let rows = text.lines().count() - 1;
    let end = text.len() * 2 / 3;
    let partial = &text[..end];
    assert!(!partial.ends_with('\n'));
    std::fs::write(cut.join("ticks.csv"), partial).unwrap();
    let complete_rows = partial.matches('\n').count() - 1;
    assert!(complete_rows < rows);

    let svg = cut.join("fy.svg");
    let out = common::hil(&[
        "plot",
        cut.to_str().unwrap(),
        "--signal",
        "leg1_fy",
        "--signal",
        "leg1_theta1",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("leg1_fy [N]") && text.contains("leg1_theta1 [rad]"),
        "labelled with units"
    );

    let out = common::hil(&["plot", cut.to_str().unwrap(), "--signal", "body_y"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(is_png(&cut.join("plots").join("body_y.png")));

    let out = common::hil(&["plot", cut.to_str().unwrap(), "--signal", "leg9_fy"]);
    assert_eq!(out.status.code(), Some(2), "an unknown column is bad input");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("leg9_fy") && err.contains("leg1_fy"), "{err}");

    let out = common::hil(&[
        "plot",
        cut.to_str().unwrap(),
        "--signal",
        "body_y",
        "--out",
        "x.pdf",
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
    std::fs::remove_dir_all(&cut).ok();
}
