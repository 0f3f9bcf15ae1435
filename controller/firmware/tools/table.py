#!/usr/bin/env python3
"""The per-target table of the firmware README from qemu runs.

    tools/table.py --inproc INPROC_RUN [--inproc ...] QEMU_RUN [QEMU_RUN ...]

Each QEMU_RUN is the --out folder of `hil run --transport qemu --set
qemu.machine=NAME [--set controller.law=LAW]` (its summary.json); each
INPROC_RUN the same walk in-process, one per law. Prints one markdown row
per machine: target, machine, FPU, instructions per leg per tick for each
law (median / max), the class budget and whether every law meets it,
text, static RAM (data + bss), stack (the measured high-water mark and the
static bound of tools/stack.py, of the first law's run), and whether every
law's ticks.csv is bit-identical to its in-process run. Fails (exit 1) if a
run is missing, failed, has no firmware figures or differs.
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


def law_of(s):
    # Runs from before controller.law have the paper's law.
    return s.get("law") or "fo"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--inproc", required=True, action="append")
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    refs = {}
    for run in a.inproc:
        ref = load(run)
        if ref.get("status") != "completed":
            sys.exit(f"{run}: the in-process run did not complete")
        refs[law_of(ref)] = ref
    here = os.path.dirname(os.path.abspath(__file__))
    bad = False
    machines = {}
    laws = []
    for run in a.runs:
        s = load(run)
        fw = s.get("firmware")
        if s.get("status") != "completed" or not isinstance(fw, dict) or "error" in fw:
            print(f"{run}: the run failed: {s.get('failure')}", file=sys.stderr)
            bad = True
            continue
        law = law_of(s)
        if law not in refs:
            sys.exit(f"{run}: no in-process run of law {law} (--inproc)")
        if law not in laws:
            laws.append(law)
        m = machines.setdefault(fw["machine"], {"fw": fw, "laws": {}, "same": True, "met": True})
        m["laws"][law] = fw
        m["same"] &= s.get("log_sha256") == refs[law].get("log_sha256")
        m["met"] &= bool(fw["within_budget"])
    print("| target | machine | FPU | " + " | ".join(f"{l}: median / max" for l in laws)
          + " | budget | text | RAM (data + bss) | stack: measured / static bound | bit-identical |")
    print("|---|---|---|" + "---|" * len(laws) + "---|---|---|---|---|")
    for name, m in machines.items():
        fw = m["fw"]
        # stack.py decodes Arm code only: no static bound for RISC-V.
        bound = "not computed" if fw["target"].startswith("riscv") else "?"
        image = fw.get("image", "")
        if os.path.isfile(image) and not fw["target"].startswith("riscv"):
            out = subprocess.run([sys.executable, os.path.join(here, "stack.py"), image,
                                  "--nest", "DefaultHandler,HardFault_", "--json"],
                                 capture_output=True, text=True)
            if out.returncode == 0:
                bound = f"{json.loads(out.stdout)['total_bytes']:,} B"
        cells = []
        for l in laws:
            f = m["laws"].get(l)
            cells.append("-" if f is None else
                         f"{f['instructions_per_tick_median']:,} / {f['instructions_per_tick_max']:,}")
            bad |= f is None
        budget = "met" if m["met"] else "NOT MET"
        print(f"| {fw['target']} | {name} | {'yes' if fw['fpu'] else 'no'} | " + " | ".join(cells)
              + f" | {fw['instructions_budget_per_tick']:,}: {budget} "
              f"| {fw['text_bytes']:,} B | {fw['ram_bytes']:,} B "
              f"| {fw['stack_high_water_bytes']:,} B / {bound} | {'yes' if m['same'] else 'NO'} |")
        bad |= not m["same"]
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
