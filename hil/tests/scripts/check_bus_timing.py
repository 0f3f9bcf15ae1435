#!/usr/bin/env python3
"""Checks that a run's bus.log is traffic a CAN bus could carry, read with
python-can's candump reader (can.CanutilsLogReader): on each interface no
frame ends sooner after the one before than its own shortest length (47 +
8 x DLC bit times: no stuff bits) allows at the bit rate, the lines are in
time order, and the interfaces are those given.

usage: check_bus_timing.py BUS_LOG BITRATE_BPS IFACE[,IFACE...]
prints each interface's frames and load; exits 1 on any violation.
"""
import sys

import can


def main():
    path, bitrate, ifaces = sys.argv[1], int(sys.argv[2]), sys.argv[3].split(",")
    last_t = None
    ends = {}
    bits = {i: 0 for i in ifaces}
    counts = {i: 0 for i in ifaces}
    first = {}
    bad = 0
    for m in can.CanutilsLogReader(path):
        ch = m.channel
        if ch not in bits:
            print(f"frame on {ch!r}, not one of {ifaces}: {m}")
            bad += 1
            continue
        if last_t is not None and m.timestamp < last_t - 1e-9:
            print(f"out of time order: {m.timestamp} after {last_t}")
            bad += 1
        last_t = m.timestamp
        shortest = (47 + 8 * m.dlc) / bitrate
        # The log's times are whole microseconds: 1 us of slack.
        if ch in ends and m.timestamp - ends[ch] < shortest - 1e-6 - 1e-9:
            if bad < 10:
                print(f"{ch}: frame {m.arbitration_id:03X} ends {1e6 * (m.timestamp - ends[ch]):.1f} us after the one before, shorter than its {1e6 * shortest:.0f} us")
            bad += 1
        ends[ch] = m.timestamp
        first.setdefault(ch, m.timestamp - shortest)
        bits[ch] += 47 + 8 * m.dlc
        counts[ch] += 1
    for ch in ifaces:
        if counts[ch] == 0:
            print(f"{ch}: no frames")
            bad += 1
            continue
        span = ends[ch] - first[ch]
        print(f"{ch}: {counts[ch]} frames, at least {100 * bits[ch] / bitrate / span:.1f} % load")
    print("possible bus" if bad == 0 else f"{bad} violations")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
