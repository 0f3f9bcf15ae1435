#!/usr/bin/env python3
"""Passes `cargo test`'s output through as it comes and, at its end, prints
how long each test binary ran (cargo runs them one after another: from its
"Running"/"Doc-tests" line to the next), longest first, for CI's log."""

import sys
import time

times = []
name, t0 = None, time.monotonic()
for line in sys.stdin:
    sys.stdout.write(line)
    sys.stdout.flush()
    s = line.strip()
    if s.startswith("Running ") or s.startswith("Doc-tests "):
        now = time.monotonic()
        if name:
            times.append((now - t0, name))
        name, t0 = s.split(" (")[0], now
if name:
    times.append((time.monotonic() - t0, name))
print("\ntest binaries by time (s):")
for secs, n in sorted(times, reverse=True)[:40]:
    print(f"{secs:8.1f}  {n}")
print(f"{sum(t for t, _ in times):8.1f}  in all ({len(times)} binaries)")
