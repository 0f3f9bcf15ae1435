"""Decodes every frame of a run's bus.log (candump -l format) with a DBC.

usage: check_log.py DBC BUS_LOG
Exits 1 naming the first frame the DBC does not decode (an identifier it
lacks, or has as the other kind, standard or extended; a length other than
its message's; a value out of a signal's [min|max]); else prints the
frames decoded per message.
"""
import collections
import sys

import cantools

db = cantools.database.load_file(sys.argv[1], strict=True)
counts = collections.Counter()
with open(sys.argv[2]) as log:
    for n, line in enumerate(log, 1):
        _, iface, frame = line.split()
        ident, data = frame.split("#")
        data = bytes.fromhex(data)
        try:
            m = db.get_message_by_frame_id(int(ident, 16))
            # candump writes an extended identifier in 8 digits, a standard one in 3.
            if m.is_extended_frame != (len(ident) == 8):
                kind = "extended" if m.is_extended_frame else "standard"
                raise ValueError(f"the DBC's {m.name} has a {kind} identifier")
            if len(data) != m.length:
                raise ValueError(f"{len(data)} bytes, the DBC's {m.name} has {m.length}")
            values = m.decode(data, decode_choices=False)
            for s in m.signals:
                lo, hi = s.minimum, s.maximum
                v = values[s.name]
                if (lo is not None and v < lo - 1e-9) or (hi is not None and v > hi + 1e-9):
                    raise ValueError(f"{m.name}.{s.name} = {v} beyond [{lo}|{hi}]")
        except (KeyError, ValueError, cantools.database.errors.DecodeError) as e:
            sys.exit(f"{sys.argv[2]}:{n}: {frame} on {iface}: {e}")
        counts[m.name] += 1
print(sum(counts.values()), "frames decoded:",
      ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
