//! `run.mcap`: the rows of `ticks.csv` and the frames of `bus.log` as
//! protobuf messages in one MCAP file (docs/MCAP.md), which Foxglove and
//! PlotJuggler open as it is.
//!
//! The messages' fields come from the one column list
//! ([`crate::log::columns`]): the body message has the body and energy
//! columns, each leg's `state` message its columns without a plan, its
//! `reference` message the planned ones (the names ending in `_d`). The
//! schemas are a FileDescriptorSet encoded here (descriptors are protobuf
//! messages themselves), so no protobuf compiler is needed.
//!
//! The loop hands each row's values over as they are; a writer thread
//! encodes (no float text: doubles are 8 bytes on the wire), compresses
//! and writes them. Every time in the file is simulated time in
//! nanoseconds, so a lockstep run's file is the same byte for byte.

use crate::error::HilError;
use crate::log::candump::{nanos, TapFrame};
use crate::log::columns::{self, Cell as Kind, ColumnInfo, LegCol};
use crate::log::rows::{Batch, Context, LogFormat, Opened, Report, RowSink, Rows, Value};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The protobuf file all schemas are in.
const PROTO_FILE: &str = "hil.proto";

/// Uncompressed bytes of a chunk before it is compressed and written.
const CHUNK_BYTES: u64 = 1 << 20;

/// `run.mcap` in [`super::FORMATS`].
pub const FORMAT: LogFormat = LogFormat {
    name: "mcap",
    file: "run.mcap",
    wants_frames: true,
    inline: false,
    open,
    expected_bytes,
};

/// Protobuf's sizes per tick plus MCAP's record and index bytes, before
/// compression, with two CAN frames per leg per tick.
fn expected_bytes(rows: f64, legs: usize) -> u64 {
    // A message record (31 bytes) and its index entry (16); a field's tag.
    let record = 31.0 + 16.0;
    let fields: f64 = columns::kinds(legs)
        .into_iter()
        .map(|k| match k {
            Kind::F64 => 10.0,
            Kind::F32 => 6.0,
            Kind::Int | Kind::Flag | Kind::Code => 3.0,
        })
        .sum();
    let legs = legs as f64;
    let per_tick = fields + record * (1.0 + 2.0 * legs) + 2.0 * legs * (record + 22.0);
    (per_tick * rows) as u64
}

/// Creates the file, its schemas and channels, and attaches the run's
/// `config.toml` and `resolved.toml`.
fn open(ctx: &Context<'_>) -> Result<Opened, HilError> {
    let path = &ctx.path;
    let file = File::create(path).map_err(|e| HilError::io(path.display().to_string(), e))?;
    let mut sink = Sink::open(path, BufWriter::with_capacity(1 << 20, file), ctx)?;
    for name in ["config.toml", "resolved.toml"] {
        let p = ctx.dir.join(name);
        let data = std::fs::read(&p).map_err(|e| HilError::io(p.display().to_string(), e))?;
        sink.attach(name, &data)?;
    }
    Ok(Opened {
        sink: Box::new(sink),
        encoder: None,
    })
}

/// Where a leg column's value goes.
#[derive(Clone, Copy)]
struct Slot {
    /// In the reference message (else the state message).
    reference: bool,
    /// Its protobuf field number.
    field: u32,
}

/// The writer thread's side.
struct Sink {
    path: PathBuf,
    w: mcap::Writer<BufWriter<File>>,
    legs: usize,
    body: u16,
    state: Vec<u16>,
    reference: Vec<u16>,
    can: u16,
    scene: u16,
    /// L_i1 [m]: the knee is drawn from the hip, theta_i1 and L_i1.
    l1: f64,
    /// Each column's kind, in file order.
    kinds: Vec<Kind>,
    /// Rows seen so far (every [`SCENE_EVERY`]-th goes to the scene).
    rows_seen: usize,
    slots: Vec<Slot>,
    seq: u32,
    buf: Vec<u8>,
    ref_buf: Vec<u8>,
}

/// Every how many logged rows `/scene` gets a message (50 Hz at 2 kHz).
const SCENE_EVERY: usize = 40;

/// Ground force drawn per newton [m/N] (1 kN: 0.3 m), arrows capped at 0.6 m.
const SCENE_M_PER_N: f64 = 3e-4;

/// The JSON schema of `/scene`: Foxglove knows `foxglove.SceneUpdate` by
/// name; this lists the parts the messages use.
const SCENE_SCHEMA: &str = r#"{"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array"},"entities":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object"},"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":{"type":"object"},"frame_locked":{"type":"boolean"},"lines":{"type":"array"},"arrows":{"type":"array"}}}}}}"#;

/// The error of writing `path`: an I/O error as it is, else the MCAP writer's.
fn mcap_error(path: &Path, e: mcap::McapError) -> HilError {
    let what = path.display().to_string();
    match e {
        mcap::McapError::Io(e) => HilError::io(what, e),
        e => HilError::io(what, std::io::Error::other(e.to_string())),
    }
}

/// A leg column that is part of the plan (`theta1_d`, `support_d`, ...).
fn is_reference(c: &ColumnInfo) -> bool {
    c.name.ends_with("_d")
}

impl RowSink for Sink {
    fn write(&mut self, rows: Rows<'_>) -> Result<(), HilError> {
        match rows {
            Rows::Batch(b) => self.batch(b),
            // No encoder: only batches come.
            Rows::Encoded(..) => Err(HilError::RunFailed(
                "internal: run.mcap was handed encoded rows".into(),
            )),
        }
    }

    fn flush(&mut self) -> Result<Report, HilError> {
        // The rows taken are in the writer; the file is complete only once
        // its summary section is written (`finish`).
        Ok(Report::default())
    }

    fn finish(mut self: Box<Self>, meta: &BTreeMap<String, String>) -> Result<(), HilError> {
        if !meta.is_empty() {
            let m = mcap::records::Metadata {
                name: "summary".into(),
                metadata: meta.clone(),
            };
            self.w.write_metadata(&m).map_err(|e| self.err(e))?;
        }
        self.w.finish().map_err(|e| self.err(e))?;
        Ok(())
    }
}

impl Sink {
    fn open(path: &Path, out: BufWriter<File>, ctx: &Context<'_>) -> Result<Self, HilError> {
        let (legs, links) = (ctx.legs, ctx.links);
        let err = |e: mcap::McapError| mcap_error(path, e);
        let opts = mcap::WriteOptions::new()
            .library(concat!("hil ", env!("CARGO_PKG_VERSION")))
            .chunk_size(Some(CHUNK_BYTES));
        #[cfg(target_os = "linux")]
        // Level 1, zstd's fastest: the writer thread keeps up with the
        // loop (docs/PERFORMANCE.md); one compressing thread whatever the
        // machine, so the bytes are the same everywhere.
        let opts = opts
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            .compression_threads(0);
        #[cfg(not(target_os = "linux"))]
        let opts = opts.compression(None);
        let mut w = opts.create(out).map_err(err)?;
        let fds = descriptor_set();
        let mut schema = |name: &str| w.add_schema(name, "protobuf", &fds).map_err(err);
        let body_schema = schema("hil.Body")?;
        let state_schema = schema("hil.LegState")?;
        let ref_schema = schema("hil.LegReference")?;
        let can_schema = schema("hil.CanFrames")?;
        let none = BTreeMap::new();
        let body = w
            .add_channel(body_schema, "/body", "protobuf", &none)
            .map_err(err)?;
        let mut state = Vec::new();
        let mut reference = Vec::new();
        for i in 1..=legs {
            state.push(
                w.add_channel(state_schema, &format!("/leg{i}/state"), "protobuf", &none)
                    .map_err(err)?,
            );
            reference.push(
                w.add_channel(ref_schema, &format!("/leg{i}/reference"), "protobuf", &none)
                    .map_err(err)?,
            );
        }
        let can = w
            .add_channel(can_schema, "/can", "protobuf", &none)
            .map_err(err)?;
        let scene_schema = w
            .add_schema(
                "foxglove.SceneUpdate",
                "jsonschema",
                SCENE_SCHEMA.as_bytes(),
            )
            .map_err(err)?;
        let scene = w
            .add_channel(scene_schema, "/scene", "json", &none)
            .map_err(err)?;
        let (mut ns, mut nr) = (0, 0);
        let slots = columns::LEG
            .iter()
            .map(|c| {
                let reference = is_reference(c);
                let n = if reference { &mut nr } else { &mut ns };
                *n += 1;
                Slot {
                    reference,
                    field: *n,
                }
            })
            .collect();
        Ok(Self {
            path: path.to_path_buf(),
            w,
            legs,
            body,
            state,
            reference,
            can,
            scene,
            l1: links[0],
            kinds: ctx.kinds.to_vec(),
            rows_seen: 0,
            slots,
            seq: 0,
            buf: Vec::with_capacity(512),
            ref_buf: Vec::with_capacity(128),
        })
    }

    fn err(&self, e: mcap::McapError) -> HilError {
        mcap_error(&self.path, e)
    }

    fn attach(&mut self, name: &str, data: &[u8]) -> Result<(), HilError> {
        let a = mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: name.into(),
            media_type: "application/toml".into(),
            data: std::borrow::Cow::Borrowed(data),
        };
        self.w.attach(&a).map_err(|e| self.err(e))
    }

    fn message(&mut self, channel: u16, t_ns: u64, reference: bool) -> Result<(), HilError> {
        let h = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: t_ns,
            publish_time: t_ns,
        };
        self.seq = self.seq.wrapping_add(1);
        let data = if reference { &self.ref_buf } else { &self.buf };
        let r = self.w.write_to_known_channel(&h, data);
        r.map_err(|e| self.err(e))
    }

    fn batch(&mut self, b: &Batch) -> Result<(), HilError> {
        let (frames, ifaces): (&[TapFrame], &[String]) = (&b.frames, &b.ifaces);
        // One /can message per instant: the frames of a tick share its
        // time, and one message instead of a dozen keeps the writer thread
        // ahead of the loop (docs/PERFORMANCE.md).
        let mut k = 0;
        while k < frames.len() {
            let t_ns = frames[k].t_ns;
            let n = frames[k..].iter().take_while(|f| f.t_ns == t_ns).count();
            self.buf.clear();
            for f in &frames[k..k + n] {
                self.ref_buf.clear();
                let b = &mut self.ref_buf;
                varint_field(b, 1, u64::from(f.id));
                varint_field(b, 2, 0); // 11-bit identifiers only
                bytes_field(b, 3, &f.data[..usize::from(f.len).min(8)]);
                varint_field(b, 4, u64::from(f.len));
                let iface = ifaces.get(usize::from(f.iface)).map_or("", String::as_str);
                bytes_field(b, 5, iface.as_bytes());
                bytes_field(&mut self.buf, 1, &self.ref_buf);
            }
            self.message(self.can, t_ns, false)?;
            k += n;
        }
        let (nb, nl) = (columns::BODY.len(), columns::LEG.len());
        let kinds = std::mem::take(&mut self.kinds);
        let value = |row: &[u64], i: usize| Value::of(kinds[i], row[i]);
        for row in b.rows() {
            let t_ns = nanos(value(row, 0).as_f64());
            self.buf.clear();
            let tail = nb + self.legs * nl;
            let body = (0..nb).chain(tail..row.len());
            for (i, c) in body.enumerate() {
                cell_field(&mut self.buf, i as u32 + 1, value(row, c));
            }
            self.message(self.body, t_ns, false)?;
            for leg in 0..self.legs {
                self.buf.clear();
                self.ref_buf.clear();
                let at = nb + leg * nl;
                for (c, s) in (at..at + nl).zip(&self.slots) {
                    let out = if s.reference {
                        &mut self.ref_buf
                    } else {
                        &mut self.buf
                    };
                    cell_field(out, s.field, value(row, c));
                }
                self.message(self.state[leg], t_ns, false)?;
                self.message(self.reference[leg], t_ns, true)?;
            }
            if self.rows_seen.is_multiple_of(SCENE_EVERY) {
                self.buf.clear();
                let num = |i: usize| value(row, i).as_f64();
                scene_json(&mut self.buf, &num, self.legs, self.l1, t_ns);
                self.message(self.scene, t_ns, false)?;
            }
            self.rows_seen += 1;
        }
        self.kinds = kinds;
        Ok(())
    }
}

/// A number as JSON: `std`'s shortest text (fast), `null` if not finite.
fn json_num(out: &mut String, x: f64) {
    if x.is_finite() {
        crate::log::push_float(out, x);
    } else {
        out.push_str("null");
    }
}

/// Appends a JSON point `{"x":..,"y":..,"z":..}`.
fn json_point(out: &mut String, x: f64, y: f64, z: f64) {
    out.push_str(r#"{"x":"#);
    json_num(out, x);
    out.push_str(r#","y":"#);
    json_num(out, y);
    out.push_str(r#","z":"#);
    json_num(out, z);
    out.push('}');
}

/// Appends a LinePrimitive (a strip through `points`, colour `rgb`).
fn json_line(out: &mut String, points: &[(f64, f64, f64)], rgb: &str, thickness: &str) {
    out.push_str(r#"{"type":0,"pose":{"position":{"x":0,"y":0,"z":0},"orientation":{"x":0,"y":0,"z":0,"w":1}},"thickness":"#);
    out.push_str(thickness);
    out.push_str(r#","scale_invariant":false,"points":["#);
    for (k, p) in points.iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        json_point(out, p.0, p.1, p.2);
    }
    out.push_str(r#"],"color":"#);
    out.push_str(rgb);
    out.push_str(r#","colors":[],"indices":[]}"#);
}

/// One `foxglove.SceneUpdate` (JSON) of the robot at one row: every leg as
/// a line (hip, knee, foot), each side's hips as the body, each loaded
/// foot's ground force as an arrow. The paper's plane is x (forward) and y
/// (up); in the scene up is z, the left (odd) legs at y = +0.25 m, the right
/// at -0.25 m.
fn scene_json(out: &mut Vec<u8>, num: &dyn Fn(usize) -> f64, legs: usize, l1: f64, t_ns: u64) {
    let nb = columns::BODY.len();
    let nl = columns::LEG.len();
    let at = |c: LegCol| columns::LEG.iter().position(|i| i.name == c.name());
    let (Some(hx), Some(hy), Some(th), Some(fx), Some(fy), Some(gx), Some(gy)) = (
        at(LegCol::HipX),
        at(LegCol::HipY),
        at(LegCol::Theta1),
        at(LegCol::FootX),
        at(LegCol::FootY),
        at(LegCol::Fx),
        at(LegCol::Fy),
    ) else {
        return;
    };
    let mut s = String::with_capacity(4096);
    let mut arrows = String::new();
    let mut hips: Vec<(f64, f64, f64)> = Vec::with_capacity(legs);
    s.push_str(r#"{"deletions":[],"entities":[{"timestamp":{"sec":"#);
    s.push_str(&(t_ns / 1_000_000_000).to_string());
    s.push_str(r#","nsec":"#);
    s.push_str(&(t_ns % 1_000_000_000).to_string());
    s.push_str(r#"},"frame_id":"world","id":"hexapod","lifetime":{"sec":0,"nsec":0},"frame_locked":false,"metadata":[],"lines":["#);
    for leg in 0..legs {
        let c = |k: usize| num(nb + leg * nl + k);
        let side = if leg % 2 == 0 { 0.25 } else { -0.25 };
        let (x, y, t1) = (c(hx), c(hy), c(th));
        let (px, py) = (c(fx), c(fy));
        hips.push((x, side, y));
        let rgb = if leg % 2 == 0 {
            r#"{"r":0.12,"g":0.31,"b":0.61,"a":1}"#
        } else {
            r#"{"r":0.88,"g":0.54,"b":0.17,"a":1}"#
        };
        if leg > 0 {
            s.push(',');
        }
        let knee = (x + l1 * t1.sin(), side, y - l1 * t1.cos());
        json_line(&mut s, &[(x, side, y), knee, (px, side, py)], rgb, "0.03");
        let (f_x, f_y) = (c(gx), c(gy));
        let f = f_x.hypot(f_y);
        if f > 1.0 {
            let len = (f * SCENE_M_PER_N).min(0.6);
            // The arrow's x axis turned about y onto (f_x, 0, f_y).
            let phi = (-f_y).atan2(f_x);
            if !arrows.is_empty() {
                arrows.push(',');
            }
            arrows.push_str(r#"{"pose":{"position":"#);
            json_point(&mut arrows, px, side, py);
            arrows.push_str(r#","orientation":{"x":0,"y":"#);
            json_num(&mut arrows, (phi / 2.0).sin());
            arrows.push_str(r#","z":0,"w":"#);
            json_num(&mut arrows, (phi / 2.0).cos());
            arrows.push_str(r#"}},"shaft_length":"#);
            json_num(&mut arrows, (len - 0.04).max(0.0));
            arrows.push_str(r#","shaft_diameter":0.015,"head_length":0.04,"head_diameter":0.04,"color":{"r":0.17,"g":0.63,"b":0.17,"a":1}}"#);
        }
    }
    // The body: a line through each side's hips, front to back.
    hips.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
    for side in [-0.25, 0.25] {
        let pts: Vec<(f64, f64, f64)> = hips.iter().copied().filter(|h| h.1 == side).collect();
        if pts.len() > 1 {
            s.push(',');
            json_line(&mut s, &pts, r#"{"r":0.2,"g":0.2,"b":0.2,"a":1}"#, "0.06");
        }
    }
    s.push_str(r#"],"arrows":["#);
    s.push_str(&arrows);
    s.push_str(
        r#"],"cubes":[],"spheres":[],"cylinders":[],"triangles":[],"texts":[],"models":[]}]}"#,
    );
    out.extend_from_slice(s.as_bytes());
}

// Protobuf's wire format (https://protobuf.dev/programming-guides/encoding/).

fn varint(b: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        b.push((v as u8) | 0x80);
        v >>= 7;
    }
    b.push(v as u8);
}

fn tag(b: &mut Vec<u8>, field: u32, wire: u8) {
    varint(b, (u64::from(field) << 3) | u64::from(wire));
}

fn varint_field(b: &mut Vec<u8>, field: u32, v: u64) {
    tag(b, field, 0);
    varint(b, v);
}

fn bytes_field(b: &mut Vec<u8>, field: u32, data: &[u8]) {
    tag(b, field, 2);
    varint(b, data.len() as u64);
    b.extend_from_slice(data);
}

fn cell_field(b: &mut Vec<u8>, field: u32, c: Value) {
    match c {
        Value::F64(x) => {
            tag(b, field, 1);
            b.extend_from_slice(&x.to_le_bytes());
        }
        Value::F32(x) => {
            tag(b, field, 5);
            b.extend_from_slice(&x.to_le_bytes());
        }
        Value::Int(x) => varint_field(b, field, x),
    }
}

/// FieldDescriptorProto.Type of a column's cells.
fn proto_type(k: Kind) -> u64 {
    match k {
        Kind::F64 => 1,   // TYPE_DOUBLE
        Kind::F32 => 2,   // TYPE_FLOAT
        Kind::Int => 4,   // TYPE_UINT64
        Kind::Flag => 8,  // TYPE_BOOL
        Kind::Code => 13, // TYPE_UINT32
    }
}

/// A FieldDescriptorProto: name (1), number (3), label (4, optional), type (5).
fn field_descriptor(name: &str, number: u32, ty: u64) -> Vec<u8> {
    let mut f = Vec::new();
    bytes_field(&mut f, 1, name.as_bytes());
    varint_field(&mut f, 3, u64::from(number));
    varint_field(&mut f, 4, 1); // LABEL_OPTIONAL
    varint_field(&mut f, 5, ty);
    f
}

/// A DescriptorProto `name` with one field 1, `field`, repeated, of message
/// type `type_name` (fully qualified, `.hil.CanFrame`).
fn repeated_message_descriptor(name: &str, field: &str, type_name: &str) -> Vec<u8> {
    let mut f = Vec::new();
    bytes_field(&mut f, 1, field.as_bytes());
    varint_field(&mut f, 3, 1);
    varint_field(&mut f, 4, 3); // LABEL_REPEATED
    varint_field(&mut f, 5, 11); // TYPE_MESSAGE
    bytes_field(&mut f, 6, type_name.as_bytes());
    let mut m = Vec::new();
    bytes_field(&mut m, 1, name.as_bytes());
    bytes_field(&mut m, 2, &f);
    m
}

/// A DescriptorProto: name (1), fields (2).
fn message_descriptor<'a>(name: &str, fields: impl Iterator<Item = (&'a str, u64)>) -> Vec<u8> {
    let mut m = Vec::new();
    bytes_field(&mut m, 1, name.as_bytes());
    for (i, (n, ty)) in fields.enumerate() {
        bytes_field(&mut m, 2, &field_descriptor(n, i as u32 + 1, ty));
    }
    m
}

/// The FileDescriptorSet of `hil.proto` (package `hil`): Body, LegState,
/// LegReference (fields in column order, numbered from 1), CanFrame and
/// CanFrames (the frames of one instant).
pub fn descriptor_set() -> Vec<u8> {
    let col = |c: &'static ColumnInfo| (c.name, proto_type(c.cell));
    let body = columns::BODY.iter().chain(columns::TAIL).map(col);
    let state = columns::LEG.iter().filter(|c| !is_reference(c)).map(col);
    let reference = columns::LEG.iter().filter(|c| is_reference(c)).map(col);
    let can = [
        ("id", 13),
        ("extended", 8),
        ("data", 12), // TYPE_BYTES
        ("dlc", 13),
        ("interface", 9), // TYPE_STRING
    ];
    let mut file = Vec::new();
    bytes_field(&mut file, 1, PROTO_FILE.as_bytes());
    bytes_field(&mut file, 2, b"hil");
    for m in [
        message_descriptor("Body", body),
        message_descriptor("LegState", state),
        message_descriptor("LegReference", reference),
        message_descriptor("CanFrame", can.into_iter()),
        repeated_message_descriptor("CanFrames", "frames", ".hil.CanFrame"),
    ] {
        bytes_field(&mut file, 4, &m);
    }
    bytes_field(&mut file, 12, b"proto3");
    let mut set = Vec::new();
    bytes_field(&mut set, 1, &file);
    set
}

/// The summary's deterministic fields for the metadata record (each
/// top-level key with its JSON text): without the wall-clock figures, so
/// that a lockstep run's file is the same from run to run.
pub fn summary_metadata(summary: &crate::summary::Summary) -> BTreeMap<String, String> {
    let v = serde_json::to_value(summary).unwrap_or_default();
    let mut m = BTreeMap::new();
    if let serde_json::Value::Object(o) = v {
        for (k, v) in o {
            if !matches!(
                k.as_str(),
                "wall_time_s" | "real_time_factor" | "realtime" | "firmware"
            ) {
                m.insert(k, v.to_string());
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varints_and_fields_encode_as_protobuf_does() {
        let mut b = Vec::new();
        varint(&mut b, 300);
        assert_eq!(b, [0xac, 0x02]);
        b.clear();
        cell_field(&mut b, 1, Value::F64(1.0));
        assert_eq!(b, [0x09, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f]);
        b.clear();
        cell_field(&mut b, 2, Value::F32(1.0));
        assert_eq!(b, [0x15, 0, 0, 0x80, 0x3f]);
        b.clear();
        bytes_field(&mut b, 16, b"ab");
        assert_eq!(b, [0x82, 0x01, 2, b'a', b'b']);
    }

    #[test]
    fn every_leg_column_has_one_slot_and_the_reference_is_the_plan() {
        let r: Vec<&str> = columns::LEG
            .iter()
            .filter(|c| is_reference(c))
            .map(|c| c.name)
            .collect();
        assert_eq!(
            r,
            [
                "theta1_d",
                "theta2_d",
                "hip_x_d",
                "hip_y_d",
                "foot_x_d",
                "foot_y_d",
                "support_d"
            ]
        );
    }
}
