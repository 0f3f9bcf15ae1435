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
use foxglove::messages as fg;
use foxglove::Encode as _;
use prost::encoding::{encode_key, encode_varint, WireType};
use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};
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
            .library(crate::source::get().to_string())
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
        let fds = descriptor_set().encode_to_vec();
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
        let scene_schema = fg::SceneUpdate::get_schema()
            .ok_or_else(|| HilError::RunFailed("foxglove.SceneUpdate has no schema".into()))?;
        let scene_schema = w
            .add_schema(
                &scene_schema.name,
                &scene_schema.encoding,
                &scene_schema.data,
            )
            .map_err(err)?;
        let encoding = fg::SceneUpdate::get_message_encoding();
        let scene = w
            .add_channel(scene_schema, "/scene", &encoding, &none)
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
                let extended = f.id & protocol::frame::EXTENDED_FLAG;
                varint_field(b, 1, u64::from(f.id & !protocol::frame::EXTENDED_FLAG));
                varint_field(b, 2, u64::from(extended != 0));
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
                scene(&num, self.legs, self.l1, t_ns).encode_raw(&mut self.buf);
                self.message(self.scene, t_ns, false)?;
            }
            self.rows_seen += 1;
        }
        self.kinds = kinds;
        Ok(())
    }
}

fn point(x: f64, y: f64, z: f64) -> fg::Point3 {
    fg::Point3 { x, y, z }
}

fn rgb(r: f64, g: f64, b: f64) -> Option<fg::Color> {
    Some(fg::Color { r, g, b, a: 1.0 })
}

/// A LinePrimitive: a strip through `points`.
fn line(points: Vec<fg::Point3>, color: Option<fg::Color>, thickness: f64) -> fg::LinePrimitive {
    fg::LinePrimitive {
        pose: Some(fg::Pose {
            position: Some(fg::Vector3::default()),
            orientation: Some(fg::Quaternion {
                w: 1.0,
                ..Default::default()
            }),
        }),
        thickness,
        points,
        color,
        ..Default::default()
    }
}

/// The robot at one row as a `foxglove.SceneUpdate`: every leg as a line
/// (hip, knee, foot), each side's hips as the body, each loaded foot's
/// ground force as an arrow. The paper's plane is x (forward) and y (up);
/// in the scene up is z, the left (odd) legs at y = +0.25 m, the right at
/// -0.25 m.
fn scene(num: &dyn Fn(usize) -> f64, legs: usize, l1: f64, t_ns: u64) -> fg::SceneUpdate {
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
        return fg::SceneUpdate::default();
    };
    let mut lines = Vec::with_capacity(legs + 2);
    let mut arrows = Vec::new();
    let mut hips: Vec<(f64, f64, f64)> = Vec::with_capacity(legs);
    for leg in 0..legs {
        let c = |k: usize| num(nb + leg * nl + k);
        let side = if leg % 2 == 0 { 0.25 } else { -0.25 };
        let (x, y, t1) = (c(hx), c(hy), c(th));
        let (px, py) = (c(fx), c(fy));
        hips.push((x, side, y));
        let color = if leg % 2 == 0 {
            rgb(0.12, 0.31, 0.61)
        } else {
            rgb(0.88, 0.54, 0.17)
        };
        let knee = point(x + l1 * t1.sin(), side, y - l1 * t1.cos());
        lines.push(line(
            vec![point(x, side, y), knee, point(px, side, py)],
            color,
            0.03,
        ));
        let (f_x, f_y) = (c(gx), c(gy));
        let f = f_x.hypot(f_y);
        if f > 1.0 {
            let len = (f * SCENE_M_PER_N).min(0.6);
            // The arrow's x axis turned about y onto (f_x, 0, f_y).
            let phi = (-f_y).atan2(f_x);
            arrows.push(fg::ArrowPrimitive {
                pose: Some(fg::Pose {
                    position: Some(fg::Vector3 {
                        x: px,
                        y: side,
                        z: py,
                    }),
                    orientation: Some(fg::Quaternion {
                        x: 0.0,
                        y: (phi / 2.0).sin(),
                        z: 0.0,
                        w: (phi / 2.0).cos(),
                    }),
                }),
                shaft_length: (len - 0.04).max(0.0),
                shaft_diameter: 0.015,
                head_length: 0.04,
                head_diameter: 0.04,
                color: rgb(0.17, 0.63, 0.17),
            });
        }
    }
    // The body: a line through each side's hips, front to back.
    hips.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
    for side in [-0.25, 0.25] {
        let pts: Vec<fg::Point3> = hips
            .iter()
            .filter(|h| h.1 == side)
            .map(|h| point(h.0, h.1, h.2))
            .collect();
        if pts.len() > 1 {
            lines.push(line(pts, rgb(0.2, 0.2, 0.2), 0.06));
        }
    }
    let t = u32::try_from(t_ns / 1_000_000_000).unwrap_or(u32::MAX);
    fg::SceneUpdate {
        deletions: Vec::new(),
        entities: vec![fg::SceneEntity {
            timestamp: Some(fg::Timestamp::new(t, (t_ns % 1_000_000_000) as u32)),
            frame_id: "world".into(),
            id: "hexapod".into(),
            lifetime: Some(fg::Duration::new(0, 0)),
            lines,
            arrows,
            ..Default::default()
        }],
    }
}

// The rows' messages on protobuf's wire, through prost's encoding.

fn varint_field(b: &mut Vec<u8>, field: u32, v: u64) {
    encode_key(field, WireType::Varint, b);
    encode_varint(v, b);
}

fn bytes_field(b: &mut Vec<u8>, field: u32, data: &[u8]) {
    encode_key(field, WireType::LengthDelimited, b);
    encode_varint(data.len() as u64, b);
    b.extend_from_slice(data);
}

fn cell_field(b: &mut Vec<u8>, field: u32, c: Value) {
    match c {
        Value::F64(x) => prost::encoding::double::encode(field, &x, b),
        Value::F32(x) => prost::encoding::float::encode(field, &x, b),
        Value::Int(x) => prost::encoding::uint64::encode(field, &x, b),
    }
}

/// The protobuf type of a column's cells.
fn proto_type(k: Kind) -> Type {
    match k {
        Kind::F64 => Type::Double,
        Kind::F32 => Type::Float,
        Kind::Int => Type::Uint64,
        Kind::Flag => Type::Bool,
        Kind::Code => Type::Uint32,
    }
}

/// A field `name` of `ty`, numbered `number`, optional (`type_name` for a message).
fn field(name: &str, number: i32, ty: Type, label: Label) -> FieldDescriptorProto {
    FieldDescriptorProto {
        name: Some(name.into()),
        number: Some(number),
        label: Some(label as i32),
        r#type: Some(ty as i32),
        ..Default::default()
    }
}

/// A message `name` with `fields` numbered from 1, each optional.
fn message<'a>(name: &str, fields: impl Iterator<Item = (&'a str, Type)>) -> DescriptorProto {
    DescriptorProto {
        name: Some(name.into()),
        field: fields
            .enumerate()
            .map(|(i, (n, ty))| field(n, i as i32 + 1, ty, Label::Optional))
            .collect(),
        ..Default::default()
    }
}

/// The FileDescriptorSet of `hil.proto` (package `hil`): Body, LegState,
/// LegReference (fields in column order, numbered from 1), CanFrame and
/// CanFrames (the frames of one instant).
pub fn descriptor_set() -> FileDescriptorSet {
    let col = |c: &'static ColumnInfo| (c.name, proto_type(c.cell));
    let body = columns::BODY.iter().chain(columns::TAIL).map(col);
    let state = columns::LEG.iter().filter(|c| !is_reference(c)).map(col);
    let reference = columns::LEG.iter().filter(|c| is_reference(c)).map(col);
    let can = [
        ("id", Type::Uint32),
        ("extended", Type::Bool),
        ("data", Type::Bytes),
        ("dlc", Type::Uint32),
        ("interface", Type::String),
    ];
    let frames = DescriptorProto {
        name: Some("CanFrames".into()),
        field: vec![FieldDescriptorProto {
            type_name: Some(".hil.CanFrame".into()),
            ..field("frames", 1, Type::Message, Label::Repeated)
        }],
        ..Default::default()
    };
    FileDescriptorSet {
        file: vec![FileDescriptorProto {
            name: Some(PROTO_FILE.into()),
            package: Some("hil".into()),
            message_type: vec![
                message("Body", body),
                message("LegState", state),
                message("LegReference", reference),
                message("CanFrame", can.into_iter()),
                frames,
            ],
            syntax: Some("proto3".into()),
            ..Default::default()
        }],
    }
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
    fn cells_encode_as_protobuf_does() {
        let mut b = Vec::new();
        varint_field(&mut b, 1, 300);
        assert_eq!(b, [0x08, 0xac, 0x02]);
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
