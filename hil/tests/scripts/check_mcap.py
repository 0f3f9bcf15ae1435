"""Reads a run folder's run.mcap with the `mcap` package and decodes its
messages with `google.protobuf` from the FileDescriptorSet embedded in the
file (no code of this project), then compares them with ticks.csv and
bus.log. Prints one line per check and "N passed, M failed"; exits 1 on any
failure.

usage: check_mcap.py RUN_DIR
"""

import csv
import json
import math
import struct
import sys
from pathlib import Path

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader

run = Path(sys.argv[1])
passed = 0
failed = []


def check(ok, what):
    global passed
    if ok:
        passed += 1
    else:
        failed.append(what)
        print("FAIL", what)


with open(run / "ticks.csv", newline="") as f:
    rows = list(csv.reader(f))
header, rows = rows[0], rows[1:]
col = {name: i for i, name in enumerate(header)}
legs = sum(1 for h in header if h.endswith("_theta1"))

frames = []
for line in (run / "bus.log").read_text().splitlines():
    ts, iface, frame = line.split(" ")
    ident, data = frame.split("#")
    frames.append((float(ts.strip("()")), iface, int(ident, 16), bytes.fromhex(data)))

classes = {}
by_topic = {}
with open(run / "run.mcap", "rb") as f:
    reader = make_reader(f)
    summary = reader.get_summary()
    for schema_id, schema in summary.schemas.items():
        check(schema.encoding == "protobuf", f"schema {schema.name} is protobuf")
        fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
        pool = descriptor_pool.DescriptorPool()
        for fd in fds.file:
            pool.Add(fd)
        classes[schema_id] = message_factory.GetMessageClass(
            pool.FindMessageTypeByName(schema.name)
        )
    topics = sorted(c.topic for c in summary.channels.values())
    want = sorted(
        ["/body", "/can", "/scene"]
        + [f"/leg{i}/{k}" for i in range(1, legs + 1) for k in ("state", "reference")]
    )
    check(topics == want, f"channels {topics} == {want}")
    for schema, channel, message in reader.iter_messages(log_time_order=True):
        msg = classes[schema.id].FromString(message.data)
        if channel.topic == "/scene":
            check_once = schema.name == "foxglove.SceneUpdate" and channel.message_encoding == "protobuf"
            by_topic.setdefault("/scene", []).append((message.log_time, msg, check_once))
            continue
        by_topic.setdefault(channel.topic, []).append((message.log_time, msg))
    metadata = list(reader.iter_metadata())
    attachments = {a.name: a.data for a in reader.iter_attachments()}

n = len(rows)
for topic, msgs in by_topic.items():
    if topic not in ("/can", "/scene"):
        check(len(msgs) == n, f"{topic}: {len(msgs)} messages == {n} rows of ticks.csv")
        check(
            summary.statistics.channel_message_counts[
                next(c.id for c in summary.channels.values() if c.topic == topic)
            ]
            == n,
            f"{topic}: the statistics' count is {n}",
        )

# Log times are ticks.csv's t in nanoseconds.
times = [round(float(r[col["t"]]) * 1e9) for r in rows]
for topic in ["/body", "/leg1/state", f"/leg{legs}/reference"]:
    got = [t for t, _ in by_topic[topic]]
    check(got == times, f"{topic}: log times == ticks.csv t * 1e9")


def f32(text):
    return struct.unpack("<f", struct.pack("<f", float(text)))[0]


# Decoded values equal the CSV's cells exactly (shortest round-trip text).
mismatch = 0
compared = 0
body = by_topic["/body"]
for k in range(0, n, max(1, n // 50)):
    row = rows[k]
    b = body[k][1]
    for name in ["t", "body_x", "body_y", "energy_kinetic", "actuator_work"]:
        compared += 1
        mismatch += getattr(b, name) != float(row[col[name]])
    for leg in range(1, legs + 1):
        s = by_topic[f"/leg{leg}/state"][k][1]
        r = by_topic[f"/leg{leg}/reference"][k][1]
        for name in ["theta1", "theta2_dot", "foot_y", "fy", "tau1", "tau_m2"]:
            compared += 1
            mismatch += getattr(s, name) != float(row[col[f"leg{leg}_{name}"]])
        for name in ["contact", "state", "fault", "impacts1"]:
            compared += 1
            mismatch += int(getattr(s, name)) != int(row[col[f"leg{leg}_{name}"]])
        for name in ["theta1_d", "foot_x_d", "hip_y_d"]:
            compared += 1
            mismatch += getattr(r, name) != f32(row[col[f"leg{leg}_{name}"]])
        compared += 1
        mismatch += int(r.support_d) != int(row[col[f"leg{leg}_support_d"]])
check(mismatch == 0 and compared > 100, f"{compared} decoded values == ticks.csv cells ({mismatch} differ)")

# The CAN channel is bus.log, frame for frame, in order.
# One /can message per instant, its frames in bus order.
can = [(t_ns, fr) for t_ns, m in by_topic["/can"] for fr in m.frames]
check(
    all(len(m.frames) > 0 for _, m in by_topic["/can"]),
    f"/can: {len(by_topic['/can'])} messages, none empty",
)
check(len(can) == len(frames), f"/can: {len(can)} frames == {len(frames)} lines of bus.log")
bad = 0
for (t_ns, m), (ts, iface, ident, data) in zip(can, frames):
    ok = (
        m.id == ident
        and bytes(m.data) == data
        and m.dlc == len(data)
        and m.interface == iface
        and not m.extended
        and abs(t_ns / 1e9 - ts) <= 0.5e-6 + 1e-9
    )
    bad += not ok
check(bad == 0, f"/can: ids, payloads, interfaces and times == bus.log ({bad} differ)")

# The robot as a Foxglove scene, every 40th row: a line per leg (hip, knee,
# foot, the foot where ticks.csv has it), a line per side's hips, an arrow per
# loaded foot.
scene = by_topic["/scene"]
check(all(ok for _, _, ok in scene), "/scene: foxglove.SceneUpdate, protobuf messages")
check(len(scene) == (n + 39) // 40, f"/scene: {len(scene)} messages == one per 40 rows of {n}")
bad = 0
for j, (t_ns, upd, _) in enumerate(scene):
    row = rows[40 * j]
    ent = upd.entities[0]
    bad += t_ns != times[40 * j]
    bad += ent.timestamp.seconds * 10**9 + ent.timestamp.nanos != t_ns
    bad += ent.frame_id != "world"
    bad += len(ent.lines) != legs + 2
    for leg in range(1, legs + 1):
        foot = ent.lines[leg - 1].points[2]
        bad += foot.x != float(row[col[f"leg{leg}_foot_x"]])
        bad += foot.z != float(row[col[f"leg{leg}_foot_y"]])
    loaded = sum(
        1
        for leg in range(1, legs + 1)
        if math.hypot(float(row[col[f"leg{leg}_fx"]]), float(row[col[f"leg{leg}_fy"]])) > 1.0
    )
    bad += len(ent.arrows) != loaded
check(bad == 0, f"/scene: times, legs, feet and arrows == ticks.csv ({bad} differ)")

# The summary as metadata, the configuration as attachments.
summ = [m for m in metadata if m.name == "summary"]
check(len(summ) == 1, "one summary metadata record")
if summ:
    disk = json.loads((run / "summary.json").read_text())
    meta = summ[0].metadata
    check(json.loads(meta["ticks"]) == disk["ticks"] == n, "metadata ticks == summary.json's == rows")
    check(json.loads(meta["rows_hash"]) == disk["rows_hash"], "metadata rows_hash == summary.json's")
    check("wall_time_s" not in meta, "no wall-clock figure in the metadata")
check(
    attachments.get("config.toml") == (run / "config.toml").read_bytes(),
    "config.toml attached as written",
)
check(
    attachments.get("resolved.toml") == (run / "resolved.toml").read_bytes(),
    "resolved.toml attached as written",
)

print(f"{passed} passed, {len(failed)} failed")
sys.exit(1 if failed else 0)
