//! The per-tick rows and the logs they go to (`run.log`: the formats of
//! [`super::FORMATS`], every `run.log_rate`-th tick).
//!
//! The loop writes each row's cells once, as 64-bit words (an f64's bits,
//! an f32's value as the f64 of the same value, an integer as is), into a
//! [`Batch`]; every whole batch goes to each log's [`RowSink`], on a writer
//! thread of its own (or on the loop's thread, row by row, in real time, for
//! a format that allows it). The rows' hash ([`RowLogs::rows_hash`]) is of
//! the same words, computed on the loop as a batch is handed over, so
//! `summary.json` has a fingerprint of the logged values for every choice
//! of logs.
//!
//! While a leg is unheard (its command missing) the rows are held back: a
//! leg that faulted then dates the fault in its Status frame when it is
//! heard again, and the held rows get the leg's state and fault from that
//! tick on ([`RowLogs::date`]), so ticks.csv has one time per fault, the
//! controller's.
//!
//! A format is a [`LogFormat`]: its name, its file and how to open its
//! sink. Adding one is a file (its sink) and a line in `FORMATS`; a program
//! embedding the engine may also hand its own to a run
//! (`RunOptions::extra_logs`).

use crate::error::HilError;
use crate::log::candump::{CandumpWriter, TapFrame};
use crate::log::columns::Cell as Kind;
use crate::log::Busy;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, sync_channel, Sender, SyncSender, TrySendError};
use std::sync::Arc;
use std::thread::JoinHandle;

/// FNV-1a's 64-bit offset basis (the hash's start).
const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a's 64-bit prime.
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// Rows handed to the writer threads at a time.
const BATCH_ROWS: usize = 100;

/// Batches in flight to a writer before the loop waits for it (bounds memory).
const BATCHES_IN_FLIGHT: usize = 8;

/// Ticks the rows stay held after the last tick a leg was unheard: its
/// dating Status frame may come a few ticks after its first command.
pub const HOLD_AFTER_TICKS: u32 = 20;

/// Rows held at most (10 s at 2 kHz, ~12 MB for six legs): older rows go
/// to the logs as the plant heard them.
pub const MAX_HELD_ROWS: usize = 20_000;

/// Whole rows and the bus frames logged with them.
#[derive(Debug, Default)]
pub struct Batch {
    /// The rows' cells, row after row, `columns` words each.
    pub words: Vec<u64>,
    /// Words per row.
    pub columns: usize,
    /// The frames `bus.log` logged since the batch before (only when a log wants them).
    pub frames: Vec<TapFrame>,
    /// The interface names the frames' `iface` indexes.
    pub ifaces: Vec<String>,
    /// Each row's tick.
    pub ticks: Vec<u32>,
}

impl Batch {
    /// The rows, each `columns` words.
    pub fn rows(&self) -> std::slice::ChunksExact<'_, u64> {
        self.words.chunks_exact(self.columns.max(1))
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.words.len() / self.columns.max(1)
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }
}

/// A cell's value from its word and its column's kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// An f64.
    F64(f64),
    /// An f32 (the controller's arithmetic).
    F32(f32),
    /// A non-negative integer (also a flag or a code).
    Int(u64),
}

impl Value {
    /// The value of `word` in a column of kind `kind`.
    #[inline]
    pub fn of(kind: Kind, word: u64) -> Value {
        match kind {
            Kind::F64 => Value::F64(f64::from_bits(word)),
            // The f64 of an f32 converts back exactly.
            Kind::F32 => Value::F32(f64::from_bits(word) as f32),
            Kind::Int | Kind::Flag | Kind::Code => Value::Int(word),
        }
    }

    /// The value as an f64.
    pub fn as_f64(self) -> f64 {
        match self {
            Value::F64(x) => x,
            Value::F32(x) => f64::from(x),
            Value::Int(x) => x as f64,
        }
    }
}

/// What a sink is handed: whole rows, or rows its format's [`Encode`] made
/// into bytes on the loop's thread while the sink's thread was behind.
pub enum Rows<'a> {
    /// Whole rows.
    Batch(&'a Batch),
    /// Encoded rows: their bytes and how many.
    Encoded(&'a [u8], usize),
}

/// What a log reports once everything so far is written.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Report {
    /// SHA-256 of the whole file, lowercase hex (`ticks.csv`: `log_sha256`).
    pub sha256: Option<String>,
}

/// A log's writing side: it runs on its writer thread (or the loop's).
pub trait RowSink: Send {
    /// Takes whole rows, in file order.
    fn write(&mut self, rows: Rows<'_>) -> Result<(), HilError>;
    /// Everything taken so far reaches the file; what the run reports of it.
    fn flush(&mut self) -> Result<Report, HilError>;
    /// Ends the file; `meta` is the run's summary as name-value pairs, for
    /// formats that carry it (MCAP's metadata record).
    fn finish(self: Box<Self>, meta: &BTreeMap<String, String>) -> Result<(), HilError>;
}

/// A format whose rows encode to bytes independently of what came before
/// (CSV text): the loop may encode a batch itself when the writer is behind,
/// so the two cores share the work; the bytes are the same.
pub trait Encode: Send + Sync {
    /// Appends the batch's rows as the file's bytes.
    fn encode(&self, b: &Batch, out: &mut String);
}

/// An opened log: its sink and, for formats that have one, its encoder.
pub struct Opened {
    /// The writing side.
    pub sink: Box<dyn RowSink>,
    /// The loop-side encoder ([`Encode`]).
    pub encoder: Option<Arc<dyn Encode>>,
}

/// What a log is opened with.
pub struct Context<'a> {
    /// The run folder (`config.toml` and `resolved.toml` are in it).
    pub dir: &'a Path,
    /// The log's file.
    pub path: PathBuf,
    /// Legs of the robot.
    pub legs: usize,
    /// The columns' names, in file order ([`crate::log::columns::header`]).
    pub header: &'a [String],
    /// Each column's kind, in file order.
    pub kinds: &'a [Kind],
    /// The legs' link lengths L_i1, L_i2 [m].
    pub links: [f64; 2],
}

/// A log format of the rows: one entry of [`super::FORMATS`].
#[derive(Clone, Copy)]
pub struct LogFormat {
    /// Its word in `run.log` (`csv`).
    pub name: &'static str,
    /// Its file in the run folder (`ticks.csv`).
    pub file: &'static str,
    /// It takes the bus frames with the rows (`bus.log`'s tap is kept).
    pub wants_frames: bool,
    /// It may write on the loop's thread, row by row (a real-time run does so).
    pub inline: bool,
    /// Opens the file (creating it, writing any header).
    pub open: fn(&Context<'_>) -> Result<Opened, HilError>,
    /// The file's expected size [bytes] for `rows` rows of `legs` legs, before the run.
    pub expected_bytes: fn(rows: f64, legs: usize) -> u64,
}

impl std::fmt::Debug for LogFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogFormat")
            .field("name", &self.name)
            .field("file", &self.file)
            .finish()
    }
}

/// What a writer thread is sent, in file order.
enum Job {
    Rows(Arc<Batch>),
    Encoded(String, usize),
    Flush(Sender<Result<Report, HilError>>),
    Finish(BTreeMap<String, String>),
}

/// One log's writer: on a thread of its own, or on the loop's.
enum Writer {
    Inline(Box<dyn RowSink>),
    Thread {
        jobs: SyncSender<Job>,
        handle: JoinHandle<Result<(), HilError>>,
        encoder: Option<Arc<dyn Encode>>,
    },
}

/// One log of the run.
struct Log {
    format: LogFormat,
    writer: Option<Writer>,
    busy: Busy,
}

impl Log {
    fn open(format: LogFormat, ctx: &Context<'_>, inline: bool) -> Result<Self, HilError> {
        let opened = (format.open)(ctx)?;
        let busy = Busy::default();
        let writer = if inline && format.inline {
            Writer::Inline(opened.sink)
        } else {
            let (jobs, rx) = sync_channel::<Job>(BATCHES_IN_FLIGHT);
            let loop_cpu = crate::os::affinity::current();
            let thread_busy = busy.clone();
            let mut sink = opened.sink;
            let handle = std::thread::Builder::new()
                .name(format.file.into())
                .spawn(move || {
                    // Off the loop's CPU from the start (see start_off).
                    if let Some(cpu) = loop_cpu {
                        crate::os::affinity::start_off(cpu);
                    }
                    for job in rx {
                        match job {
                            Job::Rows(b) => thread_busy.time(|| sink.write(Rows::Batch(&b)))?,
                            Job::Encoded(text, n) => thread_busy
                                .time(|| sink.write(Rows::Encoded(text.as_bytes(), n)))?,
                            Job::Flush(done) => {
                                let _ = done.send(thread_busy.time(|| sink.flush()));
                            }
                            Job::Finish(meta) => return thread_busy.time(|| sink.finish(&meta)),
                        }
                    }
                    // The loop hung up without finishing (an early return):
                    // the rows taken are written.
                    sink.flush().map(drop)
                })
                .map_err(|e| {
                    HilError::io(format!("starting the {} writer thread", format.file), e)
                })?;
            Writer::Thread {
                jobs,
                handle,
                encoder: opened.encoder,
            }
        };
        Ok(Self {
            format,
            writer: Some(writer),
            busy,
        })
    }

    /// The thread's own error if it stopped, else a sentence saying it did.
    fn stopped(&mut self) -> HilError {
        self.join().err().unwrap_or_else(|| {
            HilError::RunFailed(format!("internal: the {} writer stopped", self.format.file))
        })
    }

    fn join(&mut self) -> Result<(), HilError> {
        match self.writer.take() {
            Some(Writer::Thread { jobs, handle, .. }) => {
                drop(jobs);
                handle.join().unwrap_or_else(|_| {
                    Err(HilError::RunFailed(format!(
                        "internal: the {} writer thread panicked",
                        self.format.file
                    )))
                })
            }
            Some(Writer::Inline(mut sink)) => sink.flush().map(drop),
            None => Ok(()),
        }
    }

    /// Hands `b` over. When the writer is behind (its queue is full) and the
    /// format encodes batches on their own, the loop encodes it instead of
    /// waiting idle.
    fn rows(&mut self, b: &Arc<Batch>) -> Result<(), HilError> {
        let sent = match &mut self.writer {
            None => return Ok(()),
            Some(Writer::Inline(sink)) => return sink.write(Rows::Batch(b)),
            Some(Writer::Thread { jobs, encoder, .. }) => match jobs.try_send(Job::Rows(b.clone()))
            {
                Ok(()) => true,
                Err(TrySendError::Full(job)) => match encoder {
                    Some(e) => {
                        let mut text = String::with_capacity(b.words.len() * 16);
                        e.encode(b, &mut text);
                        jobs.send(Job::Encoded(text, b.len())).is_ok()
                    }
                    None => jobs.send(job).is_ok(),
                },
                Err(TrySendError::Disconnected(_)) => false,
            },
        };
        if sent {
            Ok(())
        } else {
            Err(self.stopped())
        }
    }

    fn flush(&mut self) -> Result<Report, HilError> {
        match &mut self.writer {
            None => Ok(Report::default()),
            Some(Writer::Inline(sink)) => sink.flush(),
            Some(Writer::Thread { jobs, .. }) => {
                let (tx, rx) = channel();
                if jobs.send(Job::Flush(tx)).is_err() {
                    return Err(self.stopped());
                }
                match rx.recv() {
                    Ok(r) => r,
                    Err(_) => Err(self.stopped()),
                }
            }
        }
    }

    fn finish(&mut self, meta: BTreeMap<String, String>) -> Result<(), HilError> {
        match self.writer.take() {
            None => Ok(()),
            Some(Writer::Inline(sink)) => sink.finish(&meta),
            Some(Writer::Thread { jobs, handle, .. }) => {
                let sent = jobs.send(Job::Finish(meta)).is_ok();
                drop(jobs);
                let joined = handle.join().unwrap_or_else(|_| {
                    Err(HilError::RunFailed(format!(
                        "internal: the {} writer thread panicked",
                        self.format.file
                    )))
                });
                match (sent, joined) {
                    (_, Err(e)) => Err(e),
                    (true, Ok(())) => Ok(()),
                    (false, Ok(())) => Err(HilError::RunFailed(format!(
                        "internal: the {} writer stopped",
                        self.format.file
                    ))),
                }
            }
        }
    }
}

/// The rows of a run and the logs they go to.
pub struct RowLogs {
    logs: Vec<Log>,
    batch: Batch,
    /// Rows a batch holds before it is handed over.
    batch_rows: usize,
    in_row: usize,
    /// A log takes the bus frames with the rows.
    frames: bool,
    /// Every how many ticks a row is logged [tick].
    rate: u32,
    /// Rows offered so far (logged or skipped by the rate).
    offered: u64,
    /// FNV-1a over the logged cells' 64-bit words (see [`RowLogs::rows_hash`]).
    hash: u64,
    /// The tick of the row being written ([`RowLogs::heard`]).
    tick: u32,
    /// Rows are held back until this tick has passed (a leg was unheard).
    hold_until: Option<u32>,
}

impl crate::log::columns::CellSink for RowLogs {
    fn f64(&mut self, x: f64) {
        self.word(x.to_bits());
    }
    fn f32(&mut self, x: f32) {
        self.word(f64::from(x).to_bits());
    }
    fn int(&mut self, x: u64) {
        self.word(x);
    }
}

impl RowLogs {
    /// Opens each log of `formats` (`ctx.path` is set per format to its file
    /// in `ctx.dir`) for every `rate`-th row; `inline`: the formats that may
    /// write on the loop's thread do, row by row (real time). A frame tap
    /// is asked of `bus` if a log wants the frames.
    pub fn open(
        formats: &[LogFormat],
        ctx: &Context<'_>,
        inline: bool,
        rate: u32,
        bus: &mut CandumpWriter,
    ) -> Result<Self, HilError> {
        let mut logs = Vec::with_capacity(formats.len());
        for f in formats {
            let c = Context {
                path: ctx.dir.join(f.file),
                ..*ctx
            };
            logs.push(Log::open(*f, &c, inline)?);
        }
        let frames = formats.iter().any(|f| f.wants_frames);
        if frames {
            bus.keep_frames();
        }
        let any_inline = logs
            .iter()
            .any(|l| matches!(l.writer, Some(Writer::Inline(_))));
        let columns = ctx.kinds.len();
        let batch_rows = if any_inline { 1 } else { BATCH_ROWS };
        Ok(Self {
            logs,
            batch: Batch {
                words: Vec::with_capacity(batch_rows * columns),
                columns,
                ..Batch::default()
            },
            batch_rows,
            in_row: 0,
            frames,
            rate: rate.max(1),
            offered: 0,
            hash: FNV_OFFSET,
            tick: 0,
            hold_until: None,
        })
    }

    /// Rows without any log: only the rows' hash (`run.log = "none"`).
    pub fn hash_only(columns: usize, rate: u32) -> Self {
        Self {
            logs: Vec::new(),
            batch: Batch {
                columns,
                ..Batch::default()
            },
            batch_rows: BATCH_ROWS,
            in_row: 0,
            frames: false,
            rate: rate.max(1),
            offered: 0,
            hash: FNV_OFFSET,
            tick: 0,
            hold_until: None,
        }
    }

    /// The next row is tick `k`'s; `all_heard`: every leg's command of
    /// tick `k` arrived (else the rows from here on are held back).
    pub fn heard(&mut self, k: u32, all_heard: bool) {
        self.tick = k;
        if !all_heard {
            self.hold_until = Some(k.saturating_add(HOLD_AFTER_TICKS));
        }
    }

    /// Sets, in the rows still held with ticks in `from..to`, each
    /// `(cell index, word)` of `cells` (a fault a leg dated before the
    /// plant heard it: that leg's state and fault cells).
    pub fn date(&mut self, from: u32, to: u32, cells: &[(usize, u64)]) {
        let columns = self.batch.columns;
        for (row, &k) in self.batch.ticks.iter().enumerate() {
            if (from..to).contains(&k) {
                for &(i, w) in cells {
                    if let Some(cell) = self.batch.words.get_mut(row * columns + i) {
                        *cell = w;
                    }
                }
            }
        }
    }

    /// True while rows are held back (and fewer than [`MAX_HELD_ROWS`]).
    fn holding(&self) -> bool {
        self.hold_until.is_some_and(|h| self.tick <= h) && self.batch.len() < MAX_HELD_ROWS
    }

    /// True when the next row is logged (every `rate`-th, starting with the
    /// first); counts the row either way.
    pub fn take_due(&mut self) -> bool {
        let due = self.offered.is_multiple_of(u64::from(self.rate));
        self.offered += 1;
        due
    }

    #[inline]
    fn word(&mut self, w: u64) {
        self.batch.words.push(w);
        self.in_row += 1;
    }

    /// Ends the row (a row of the wrong length is dropped, the rows before
    /// it stay); the frames `bus` logged since the last row go with it.
    pub fn end_row(&mut self, bus: &mut CandumpWriter) -> Result<(), HilError> {
        let cells = std::mem::take(&mut self.in_row);
        if cells != self.batch.columns {
            let whole = self.batch.words.len() - cells;
            self.batch.words.truncate(whole);
            return Err(HilError::RunFailed(format!(
                "internal: a row has {cells} cells for {} columns; the row is dropped",
                self.batch.columns
            )));
        }
        self.batch.ticks.push(self.tick);
        if self.frames {
            bus.take_tap(&mut self.batch.frames);
        }
        if self.batch.len() >= self.batch_rows && !self.holding() {
            self.hand_over(bus)?;
        }
        Ok(())
    }

    /// Hashes the whole rows so far and hands them to every log.
    fn hand_over(&mut self, bus: &CandumpWriter) -> Result<(), HilError> {
        if self.batch.is_empty() && self.batch.frames.is_empty() {
            return Ok(());
        }
        let mut h = self.hash;
        for &w in &self.batch.words {
            h = (h ^ w).wrapping_mul(FNV_PRIME);
        }
        self.hash = h;
        if self.logs.is_empty() {
            self.batch.words.clear();
            self.batch.ticks.clear();
            return Ok(());
        }
        let columns = self.batch.columns;
        let mut b = std::mem::replace(
            &mut self.batch,
            Batch {
                words: Vec::with_capacity(self.batch_rows.min(BATCH_ROWS) * columns),
                columns,
                ..Batch::default()
            },
        );
        if self.frames {
            b.ifaces = bus.tap_ifaces().to_vec();
        }
        let b = Arc::new(b);
        for log in &mut self.logs {
            log.rows(&b)?;
        }
        Ok(())
    }

    /// Hands over the rows and frames so far and waits until every log has
    /// written them (a run's wall time then includes them); each log's report.
    pub fn flush(
        &mut self,
        bus: &mut CandumpWriter,
    ) -> Result<Vec<(&'static str, Report)>, HilError> {
        if self.frames {
            bus.take_tap(&mut self.batch.frames);
        }
        self.hand_over(bus)?;
        self.logs
            .iter_mut()
            .map(|l| Ok((l.format.name, l.flush()?)))
            .collect()
    }

    /// Writes the rest and ends every log, `meta` the run's summary.
    pub fn finish(
        &mut self,
        bus: &mut CandumpWriter,
        meta: &BTreeMap<String, String>,
    ) -> Result<(), HilError> {
        self.flush(bus)?;
        let mut first = Ok(());
        for log in &mut self.logs {
            let r = log.finish(meta.clone());
            if first.is_ok() {
                first = r;
            }
        }
        first
    }

    /// The logs' formats, in their order.
    pub fn formats(&self) -> impl Iterator<Item = &LogFormat> {
        self.logs.iter().map(|l| &l.format)
    }

    /// Each log's writer-thread busy time so far (zero for one on the loop's thread).
    pub fn busy(&self, name: &str) -> Option<std::time::Duration> {
        self.logs
            .iter()
            .find(|l| l.format.name == name)
            .map(|l| l.busy.total())
    }

    /// `summary.json`'s `rows_hash`: FNV-1a (64-bit) over the logged rows'
    /// cells in `ticks.csv`'s order, one 64-bit word per cell (an f64's
    /// bits, an f32's value as f64 bits, an integer as is), as 16 hex
    /// digits. The same for every `run.log` choice.
    pub fn rows_hash(&self) -> String {
        format!("{:016x}", self.hash)
    }
}

impl Drop for RowLogs {
    /// An early return (an error elsewhere) still writes the complete rows
    /// logged and ends every file (without the summary); a row left
    /// half-filled is not written.
    fn drop(&mut self) {
        let whole = self.batch.words.len().saturating_sub(self.in_row);
        self.batch.words.truncate(whole);
        if !self.batch.is_empty() || !self.batch.frames.is_empty() {
            let b = Arc::new(std::mem::take(&mut self.batch));
            for log in &mut self.logs {
                let _ = log.rows(&b);
            }
        }
        for log in &mut self.logs {
            let _ = log.finish(BTreeMap::new());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::columns::CellSink;

    fn scratch_bus(name: &str) -> (PathBuf, CandumpWriter) {
        let dir = std::env::temp_dir().join(format!("hil-rows-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bus = CandumpWriter::create(&dir.join("bus.log")).unwrap();
        (dir, bus)
    }

    fn fnv(words: &[u64]) -> String {
        let mut h = FNV_OFFSET;
        for &w in words {
            h = (h ^ w).wrapping_mul(FNV_PRIME);
        }
        format!("{h:016x}")
    }

    #[test]
    fn the_hash_is_fnv1a_over_the_words_and_the_rate_skips_rows() {
        let (dir, mut bus) = scratch_bus("hash");
        let mut r = RowLogs::hash_only(3, 3);
        let due: Vec<bool> = (0..7).map(|_| r.take_due()).collect();
        assert_eq!(due, [true, false, false, true, false, false, true]);
        r.f64(0.5);
        r.f32(0.5);
        r.int(7);
        r.end_row(&mut bus).unwrap();
        // A row of the wrong length is dropped, and not hashed.
        r.int(1);
        assert!(r.end_row(&mut bus).is_err());
        r.flush(&mut bus).unwrap();
        assert_eq!(r.rows_hash(), fnv(&[0.5f64.to_bits(), 0.5f64.to_bits(), 7]));
        assert_ne!(r.rows_hash(), RowLogs::hash_only(3, 1).rows_hash());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Rows `0..n` of one cell (the tick) and a code cell; leg unheard in `gap`.
    fn dated_rows(r: &mut RowLogs, bus: &mut CandumpWriter, n: u32, gap: std::ops::Range<u32>) {
        for k in 0..n {
            r.heard(k, !gap.contains(&k));
            if r.take_due() {
                r.int(u64::from(k));
                r.int(u64::from(k >= gap.end) * 7);
                r.end_row(bus).unwrap();
            }
            if k == gap.end {
                // Heard again: the leg says it faulted 5 ticks into the gap.
                r.date(gap.start + 5, gap.end, &[(1, 7)]);
            }
        }
        r.flush(bus).unwrap();
    }

    #[test]
    fn rows_held_while_a_leg_is_unheard_take_the_fault_it_dates() {
        let (dir, mut bus) = scratch_bus("dated");
        let mut r = RowLogs::hash_only(2, 1);
        // Far into a run (many batches handed over before the gap).
        dated_rows(&mut r, &mut bus, 1000, 700..800);
        let words: Vec<u64> = (0..1000u64)
            .flat_map(|k| [k, u64::from(k >= 705) * 7])
            .collect();
        assert_eq!(r.rows_hash(), fnv(&words), "the fault from tick 705 on");
        // Every second row logged: the same ticks dated.
        let mut r = RowLogs::hash_only(2, 2);
        dated_rows(&mut r, &mut bus, 1000, 700..800);
        let words: Vec<u64> = (0..1000u64)
            .step_by(2)
            .flat_map(|k| [k, u64::from(k >= 705) * 7])
            .collect();
        assert_eq!(r.rows_hash(), fnv(&words));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn rows_are_held_at_most_max_held_rows() {
        let (dir, mut bus) = scratch_bus("cap");
        let mut r = RowLogs::hash_only(2, 1);
        let n = MAX_HELD_ROWS as u32 + 500;
        dated_rows(&mut r, &mut bus, n + 100, 0..n);
        // The rows past the cap were handed over as heard: only those
        // still held carry the dated fault.
        let words: Vec<u64> = (0..u64::from(n) + 100)
            .flat_map(|k| [k, u64::from(k >= MAX_HELD_ROWS as u64) * 7])
            .collect();
        assert_eq!(r.rows_hash(), fnv(&words));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_word_is_read_back_as_its_column_kind_says() {
        let x = 0.1f32;
        assert_eq!(Value::of(Kind::F32, f64::from(x).to_bits()), Value::F32(x));
        assert_eq!(Value::of(Kind::F64, 0.1f64.to_bits()), Value::F64(0.1));
        assert_eq!(Value::of(Kind::Flag, 1), Value::Int(1));
    }
}
