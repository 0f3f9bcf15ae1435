"""Cantools' view of a DBC, and frames it encodes, for the Rust reader's test.

usage: check.py DBC FRAMES_PER_MESSAGE SEED
Prints one line per message:
  M name id extended length cycle_ms|- then per signal
  S name start length order(1 intel, 0 motorola) signed factor offset min max unit
and then FRAMES_PER_MESSAGE lines per message:
  F name hexdata raw,raw,... phys,phys,...
with raw values drawn uniformly over each signal's raw range (its ends
included now and then), encoded by cantools unscaled, and decoded by it scaled.
"""
import random
import sys

import cantools

db = cantools.database.load_file(sys.argv[1], strict=True)
n = int(sys.argv[2])
rng = random.Random(int(sys.argv[3]))


def raw_range(s):
    if s.is_signed:
        return -(1 << (s.length - 1)), (1 << (s.length - 1)) - 1
    return 0, (1 << s.length) - 1


def num(x):
    return "-" if x is None else repr(float(x))


for m in db.messages:
    print("M", m.name, m.frame_id, int(m.is_extended_frame), m.length,
          "-" if m.cycle_time is None else m.cycle_time)
    for s in m.signals:
        order = 1 if s.byte_order == "little_endian" else 0
        print("S", s.name, s.start, s.length, order, int(s.is_signed),
              repr(float(s.scale)), repr(float(s.offset)), num(s.minimum), num(s.maximum),
              '"%s"' % (s.unit or ""))

for m in db.messages:
    for i in range(n):
        raws = {}
        for s in m.signals:
            lo, hi = raw_range(s)
            # Physical limits, where given, bound the raw values cantools takes.
            if s.minimum is not None or s.maximum is not None:
                a = (s.minimum - s.offset) / s.scale if s.minimum is not None else lo
                b = (s.maximum - s.offset) / s.scale if s.maximum is not None else hi
                a, b = sorted((a, b))
                lo, hi = max(lo, int(round(a))), min(hi, int(round(b)))
            r = rng.random()
            raws[s.name] = lo if r < 0.05 else hi if r < 0.1 else rng.randint(lo, hi)
        data = m.encode(raws, scaling=False, strict=False)
        phys = m.decode(data, decode_choices=False, scaling=True)
        print("F", m.name, data.hex().upper(),
              ",".join(str(raws[s.name]) for s in m.signals),
              ",".join(repr(float(phys[s.name])) for s in m.signals))
