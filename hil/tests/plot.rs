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

/// The x coordinates of the data lines (stroke-width 2, the SVG's series) and
/// the legend texts with their x, from an SVG written by `hil plot`.
fn svg_lines_and_texts(svg: &str) -> (f64, Vec<(f64, String)>) {
    let mut max_x = f64::NEG_INFINITY;
    for p in svg.split("<polyline").skip(1) {
        let head = p.split("/>").next().unwrap();
        if !head.contains("stroke-width=\"2\"") {
            continue;
        }
        let pts = head
            .split("points=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        for xy in pts.split_whitespace() {
            let x: f64 = xy.split(',').next().unwrap().parse().unwrap();
            max_x = max_x.max(x);
        }
    }
    let mut texts = Vec::new();
    for t in svg.split("<text x=\"").skip(1) {
        let x: f64 = t.split('"').next().unwrap().parse().unwrap();
        let body = t
            .split('>')
            .nth(1)
            .unwrap()
            .split('<')
            .next()
            .unwrap()
            .trim();
        texts.push((x, body.to_string()));
    }
    (max_x, texts)
}

#[test]
fn plot_overlays_runs_with_a_difference_panel_and_legends_beside_the_data() {
    let a = common::scratch("plot-cmp-stiff");
    let b = common::scratch("plot-cmp-sand");
    common::run(&a, &["--duration", "0.3"]);
    common::run(&b, &["--duration", "0.3", "--soil", "sand"]);
    let svg_path = common::scratch("plot-cmp").with_extension("svg");
    let out = common::hil(&[
        "plot",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--signal",
        "leg1_fy,leg2_fy",
        "--signal",
        "leg1_theta1",
        "--diff",
        "--out",
        svg_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    let (data_right, texts) = svg_lines_and_texts(&svg);
    let legend = |label: &str| {
        texts
            .iter()
            .find(|(_, t)| t == label)
            .unwrap_or_else(|| {
                panic!(
                    "no legend {label:?} in {:?}",
                    texts.iter().map(|t| &t.1).collect::<Vec<_>>()
                )
            })
            .0
    };
    // Legend by run, the runs overlaid in one panel, the differences below.
    for l in [
        "plot-cmp-stiff: leg1_fy",
        "plot-cmp-stiff: leg2_fy",
        "plot-cmp-sand: leg1_fy",
        "plot-cmp-sand: leg2_fy",
        "plot-cmp-sand - plot-cmp-stiff: leg1_fy",
        "plot-cmp-sand - plot-cmp-stiff: leg2_fy",
        "plot-cmp-stiff: leg1_theta1",
        "plot-cmp-sand - plot-cmp-stiff: leg1_theta1",
    ] {
        assert!(
            legend(l) > data_right,
            "the legend {l:?} is right of every data point ({data_right})"
        );
    }
    for axis in [
        "[N]",
        "difference [N]",
        "leg1_theta1 [rad]",
        "difference leg1_theta1 [rad]",
    ] {
        assert!(texts.iter().any(|(_, t)| t == axis), "axis label {axis:?}");
    }

    // Names given, every signal in one panel: one panel's legend, no difference.
    let svg2 = common::scratch("plot-cmp-named").with_extension("svg");
    let out = common::hil(&[
        "plot",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--signal",
        "leg1_fy",
        "--signal",
        "leg2_fy",
        "--overlay",
        "--label",
        "default-soil",
        "--label",
        "sand",
        "--out",
        svg2.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (_, texts) = svg_lines_and_texts(&std::fs::read_to_string(&svg2).unwrap());
    let legends: Vec<&str> = texts
        .iter()
        .map(|t| t.1.as_str())
        .filter(|t| t.contains(": leg") && !t.contains(" vs "))
        .collect();
    assert_eq!(
        legends,
        [
            "default-soil: leg1_fy",
            "default-soil: leg2_fy",
            "sand: leg1_fy",
            "sand: leg2_fy"
        ]
    );

    // Bad requests: exit 2 with the reason.
    for (args, why) in [
        (
            vec!["plot", a.to_str().unwrap(), "--signal", "leg1_fy", "--diff"],
            "two or more run folders",
        ),
        (
            vec![
                "plot",
                a.to_str().unwrap(),
                b.to_str().unwrap(),
                "--signal",
                "leg1_fy",
                "--label",
                "x",
            ],
            "1 label(s) for 2 run folder(s)",
        ),
        (
            vec!["plot", a.to_str().unwrap(), "--signal", "leg1_fy,,leg2_fy"],
            "an empty column name",
        ),
        (
            vec![
                "plot",
                a.to_str().unwrap(),
                b.to_str().unwrap(),
                "--signal",
                "leg1_nope",
            ],
            "leg1_nope",
        ),
    ] {
        let out = common::hil(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: {err}");
    }
}
