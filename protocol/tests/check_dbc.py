#!/usr/bin/env python3
"""Checks protocol/hexapod.dbc with cantools.

Usage: check_dbc.py DBC [FRAMES]
Loads the DBC (strict), checks every message, and if FRAMES is given decodes each
line `ID DATAHEX NAME=VALUE ...` and compares with the expected values (numbers
within 1e-9 relative, enum names exactly).
"""
import sys

import cantools


def main():
    db = cantools.database.load_file(sys.argv[1], strict=True)
    assert len(db.messages) > 0, "no messages"
    print(f"parsed {len(db.messages)} messages, {len(db.nodes)} nodes")
    # The attributes: bus type and name, and a cycle time for every cyclic
    # message (GenMsgCycleTime in ms, a float: the 0.5 ms tick messages say
    # 0.5, not a whole ms that a DBC-driven sender would halve their rate to).
    attrs = db.dbc.attributes
    assert attrs["BusType"].value == "CAN", attrs
    assert attrs["DBName"].value == "hexapod", attrs
    cyclic = 0
    for m in db.messages:
        assert not m.is_extended_frame, m.name
        assert m.send_type in ("Cyclic", "Spontaneous"), (m.name, m.send_type)
        if m.send_type != "Cyclic":
            assert m.cycle_time is None, (m.name, m.cycle_time)
            continue
        cyclic += 1
        us = m.dbc.attributes["GenMsgCycleTimeUs"].value
        assert m.cycle_time == us / 1000, (m.name, m.cycle_time, us)
        base = m.name.split("_LEG")[0]
        want = {"SYNC": 500, "SENSOR": 500, "COMMAND": 500, "HEARTBEAT": 100_000}[base]
        assert us == want, (m.name, us)
        if base in ("SYNC", "SENSOR", "COMMAND"):
            assert m.cycle_time == 0.5, (m.name, m.cycle_time)
    assert cyclic == 1 + 3 * (len(db.nodes) - 1), cyclic
    print(f"cycle times: {cyclic} cyclic messages, each with GenMsgCycleTime")
    if len(sys.argv) < 3:
        return 0
    failures = 0
    with open(sys.argv[2]) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            frame_id, data, expect = int(parts[0], 16), bytes.fromhex(parts[1]), parts[2:]
            got = db.decode_message(frame_id, data, decode_choices=True)
            for item in expect:
                name, want = item.split("=")
                value = got.get(name)
                if value is None:
                    print(f"{frame_id:03X}: {name} missing in {got}")
                    failures += 1
                    continue
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    ok = abs(float(value) - float(want)) <= 1e-9 * max(1.0, abs(float(want)))
                else:
                    ok = str(value) == want
                if not ok:
                    print(f"{frame_id:03X}: {name} = {value!r}, expected {want}")
                    failures += 1
    print("decoded sample frames:", "OK" if failures == 0 else f"{failures} mismatches")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
