#!/usr/bin/env python3
"""Decode a run's bus.log with the DBC (cantools, an independent parser) and
check every Sensor and Command frame against ticks.csv, within half the
signal's scale (plus the f32 rounding the plant applies before quantising).

usage: decode_candump.py DBC RUN_DIR   -> prints 'N passed, N failed' and exits 1 on any mismatch
"""
import csv
import sys

import cantools


def main():
    dbc_path, run = sys.argv[1], sys.argv[2]
    db = cantools.database.load_file(dbc_path, strict=True)
    rows = {}
    with open(f"{run}/ticks.csv", newline="") as f:
        for r in csv.DictReader(f):
            rows[round(float(r["t"]) * 2000)] = r
    checked = failed = 0
    seen_cmd = seen_sensor = 0
    with open(f"{run}/bus.log") as f:
        for line in f:
            ts, _iface, frame = line.split()
            micros = round(float(ts.strip("()")) * 1e6)
            ident, data = frame.split("#")
            msg = db.get_message_by_frame_id(int(ident, 16))
            values = msg.decode(bytes.fromhex(data), decode_choices=False, scaling=True)
            name = msg.name
            if not (name.startswith("SENSOR_LEG") or name.startswith("COMMAND_LEG")):
                continue
            # A frame's time is when it crossed its bus, in or after its tick
            # (bit-timed; the first ticks queue behind the configuration):
            # its tick is the latest one at or before that time whose
            # sequence number it carries.
            seq, bits = (values["SEQ8"], 8) if name.startswith("COMMAND") else (values["SEQ4"], 4)
            latest = micros // 500
            tick = latest - ((latest - int(seq)) % (1 << bits))
            row = rows.get(tick)
            if row is None:
                continue
            leg = int(name.rsplit("LEG", 1)[1])
            if name.startswith("COMMAND"):
                seen_cmd += 1
                pairs = [("TAU1", f"leg{leg}_tau1", 0.01), ("TAU2", f"leg{leg}_tau2", 0.01)]
            else:
                seen_sensor += 1
                # Half the DBC's resolution: what rounding to the wire allows.
                half = lambda sig: msg.get_signal_by_name(sig).scale / 2 * 1.004
                pairs = [
                    ("THETA1", f"leg{leg}_theta1", half("THETA1")),
                    ("THETA2", f"leg{leg}_theta2", half("THETA2")),
                    ("FX", f"leg{leg}_fx", half("FX")),
                    ("FY", f"leg{leg}_fy", half("FY")),
                ]
            for sig, col, tol in pairs:
                checked += 1
                got, want = float(values[sig]), float(row[col])
                if abs(got - want) > tol:
                    failed += 1
                    if failed <= 10:
                        print(f"MISMATCH t={micros/1e6} {name}.{sig} = {got}, ticks.csv {col} = {want} (tol {tol})")
    if seen_cmd == 0 or seen_sensor == 0:
        print(f"no frames checked (commands {seen_cmd}, sensors {seen_sensor})")
        failed += 1
    print(f"decoded {seen_sensor} sensor and {seen_cmd} command frames")
    print(f"{checked - failed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
