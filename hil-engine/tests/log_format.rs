//! A log format of one's own is one file and one registration: this file is
//! a toy format (`rows.txt`: each row's time, body height and hip torque of
//! leg 1, and the frames logged with it), registered with the run
//! (`RunOptions::extra_logs`); the run writes it beside `ticks.csv`, from
//! the same rows, with the bus frames of each tick.

use hil_engine::log::columns::{self, Col, LegCol};
use hil_engine::log::rows::{Context, LogFormat, Opened, Report, RowSink, Rows, Value};
use hil_engine::HilError;
use std::collections::BTreeMap;
use std::io::Write;

/// The toy format: a line per row, `t body_y leg1_tau1 frames`.
const TOY: LogFormat = LogFormat {
    name: "toy",
    file: "rows.txt",
    wants_frames: true,
    inline: false,
    open,
    expected_bytes: |rows, _| (rows * 40.0) as u64,
};

struct Toy {
    out: std::fs::File,
    /// The cells read, by their index in the row.
    t: usize,
    body_y: usize,
    tau1: usize,
    kinds: Vec<columns::Cell>,
    frames_seen: usize,
    summary_keys: usize,
}

fn open(ctx: &Context<'_>) -> Result<Opened, HilError> {
    let at = |name: &str| ctx.header.iter().position(|h| h == name).expect(name);
    let sink = Toy {
        out: std::fs::File::create(&ctx.path).map_err(|e| HilError::io("rows.txt", e))?,
        t: at(Col::T.name()),
        body_y: at(Col::BodyY.name()),
        tau1: at(&columns::leg_name(1, LegCol::Tau1)),
        kinds: ctx.kinds.to_vec(),
        frames_seen: 0,
        summary_keys: 0,
    };
    Ok(Opened {
        sink: Box::new(sink),
        encoder: None,
    })
}

impl RowSink for Toy {
    fn write(&mut self, rows: Rows<'_>) -> Result<(), HilError> {
        let Rows::Batch(b) = rows else {
            return Err(HilError::RunFailed("toy: encoded rows".into()));
        };
        self.frames_seen += b.frames.len();
        for row in b.rows() {
            let v = |i: usize| Value::of(self.kinds[i], row[i]).as_f64();
            writeln!(
                self.out,
                "{} {} {}",
                v(self.t),
                v(self.body_y),
                v(self.tau1)
            )
            .map_err(|e| HilError::io("rows.txt", e))?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<Report, HilError> {
        self.out.flush().map_err(|e| HilError::io("rows.txt", e))?;
        Ok(Report::default())
    }

    fn finish(mut self: Box<Self>, meta: &BTreeMap<String, String>) -> Result<(), HilError> {
        self.summary_keys = meta.len();
        writeln!(
            self.out,
            "frames {} summary-keys {}",
            self.frames_seen, self.summary_keys
        )
        .map_err(|e| HilError::io("rows.txt", e))
    }
}

#[test]
fn a_toy_format_of_ones_own_gets_the_rows_and_frames_of_the_run() {
    let mut doc = toml::Table::new();
    hil_engine::config::overrides::Override::parse("run.duration_s=0.25", "test")
        .unwrap()
        .apply(&mut doc)
        .unwrap();
    let cfg = hil_engine::config::build(doc).expect("the configuration builds");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("toy-log");
    let _ = std::fs::remove_dir_all(&out);
    let opts = hil_engine::run::RunOptions {
        out: out.clone(),
        spawn_controllers: true,
        // The registration.
        extra_logs: vec![TOY],
        bus_profile: None,
        ..Default::default()
    };
    let outcome = hil_engine::run::run(&cfg, &opts).expect("the run runs");
    assert!(outcome.failure.is_none());
    let toy = std::fs::read_to_string(out.join("rows.txt")).expect("the toy log is written");
    let csv = std::fs::read_to_string(out.join("ticks.csv")).expect("ticks.csv too");
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, y, tau) = (col("t"), col("body_y"), col("leg1_tau1"));
    let mut lines = toy.lines();
    let mut rows = 0;
    for (row, line) in csv.lines().skip(1).zip(&mut lines) {
        let c: Vec<&str> = row.split(',').collect();
        let want: Vec<f64> = [t, y, tau].iter().map(|&i| c[i].parse().unwrap()).collect();
        let got: Vec<f64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
        assert_eq!(got, want, "row {rows}");
        rows += 1;
    }
    assert_eq!(rows, 500, "0.25 s at 2 kHz");
    let last = lines.next().expect("the toy's closing line");
    // 13 frames a tick at least (a Sync, six Sensor and six Command frames).
    let frames: usize = last.split(' ').nth(1).unwrap().parse().unwrap();
    assert!(frames >= 13 * 500, "{last}");
    assert!(last.ends_with(&format!(
        "summary-keys {}",
        hil_engine::log::mcap::summary_metadata(&outcome.summary).len()
    )));
    assert!(lines.next().is_none());
}
