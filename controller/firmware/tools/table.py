#!/usr/bin/env python3
"""The per-target table of the firmware README from qemu runs.

    tools/table.py --inproc INPROC_RUN QEMU_RUN [QEMU_RUN ...]

Each QEMU_RUN is the --out folder of `hil run --transport qemu --set
qemu.machine=NAME` (its summary.json); INPROC_RUN the folder of the same
walk in-process. Prints one markdown row per run: target, machine, FPU,
instructions per leg per tick (median / max, and the class budget), text,
static RAM (data + bss), stack (the measured high-water mark and the static
bound of tools/stack.py), and whether ticks.csv is bit-identical to the
in-process run. Fails (exit 1) if a run is missing, failed, or has no
firmware figures.
"""
import argparse
import json
import os
import subprocess
import sys


def load(run):
    path = os.path.join(run, "summary.json")
    if not os.path.isfile(path):
        sys.exit(f"{path}: missing (run `hil run --transport qemu --set qemu.machine=NAME --out {run}`)")
    with open(path) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--inproc", required=True)
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    ref = load(a.inproc)
    if ref.get("status") != "completed":
        sys.exit(f"{a.inproc}: the in-process run did not complete")
    here = os.path.dirname(os.path.abspath(__file__))
    print("| target | machine | FPU | instructions per leg per tick, median / max (budget) | text | RAM (data + bss) | stack: measured / static bound | bit-identical |")
    print("|---|---|---|---|---|---|---|---|")
    bad = False
    for run in a.runs:
        s = load(run)
        fw = s.get("firmware")
        if s.get("status") != "completed" or not isinstance(fw, dict) or "error" in fw:
            print(f"{run}: the run failed: {s.get('failure')}", file=sys.stderr)
            bad = True
            continue
        bound = "?"
        image = fw.get("image", "")
        if os.path.isfile(image):
            out = subprocess.run([sys.executable, os.path.join(here, "stack.py"), image,
                                  "--nest", "DefaultHandler,HardFault_", "--json"],
                                 capture_output=True, text=True)
            if out.returncode == 0:
                bound = f"{json.loads(out.stdout)['total_bytes']:,} B"
        same = s.get("log_sha256") == ref.get("log_sha256")
        budget = "met" if fw["within_budget"] else "NOT MET"
        print(f"| {fw['target']} | {fw['machine']} | {'yes' if fw['fpu'] else 'no'} "
              f"| {fw['instructions_per_tick_median']:,} / {fw['instructions_per_tick_max']:,} "
              f"({fw['instructions_budget_per_tick']:,}: {budget}) "
              f"| {fw['text_bytes']:,} B | {fw['ram_bytes']:,} B "
              f"| {fw['stack_high_water_bytes']:,} B / {bound} | {'yes' if same else 'NO'} |")
        bad |= not same
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
