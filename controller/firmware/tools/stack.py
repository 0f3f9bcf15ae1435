#!/usr/bin/env python3
"""Static worst-case stack estimate of a firmware ELF (Cortex-M Thumb or RISC-V).

    tools/stack.py IMAGE [--nest IRQ,IRQ,...] [--json]

Method (a call-graph bound, computed from the machine code the linker wrote):
- `llvm-objdump -d` disassembles every function; a function's frame at each
  instruction is the sum of the stack decrements before it (push, vpush,
  `str rX, [sp, #-N]!`, `sub sp, #N`; RISC-V `addi sp, sp, -N`). Restores
  are not subtracted, so a function with several prologue paths is counted
  with all of them (an over-estimate, never an under-estimate).
- Edges: direct calls (`bl`, `jal`), tail calls (a branch to another
  function), and indirect calls (`blx rN`, `jalr`), which may reach any
  address-taken function: one whose address (Thumb: address | 1) is stored
  in .rodata or .data (vtables, function pointers; the vector table is not
  counted, its handlers are roots). depth(f) = max over call sites of the
  frame there plus depth(callee).
- Cycles (recursion, e.g. core::fmt formatting a nested value through a
  vtable) are broken: a function already on the path adds nothing, and the
  cycle is reported, because the bound then holds only if the recursion is
  not deeper than the code shows once.
- The total is the thread's path from the reset handler plus, for each
  interrupt that can preempt (`--nest`, default: every handler in the
  vector table other than the default one), the exception frame the core
  pushes (Cortex-M with an FPU: 26 words + 4 alignment bytes = 108 B;
  without: 8 words + 4 = 36 B; RISC-V: the handler's own frame only) plus
  the handler's depth.

The result is an upper bound of the stack the image can use, provided the
code does not grow the stack by a computed amount (Rust does not) and no
recursion goes deeper than once; `--json` prints the figures for scripts.
"""

import argparse
import json
import re
import struct
import subprocess
import sys

SHF_ALLOC = 2
SHF_EXECINSTR = 4


def elf_sections_and_symbols(path):
    b = open(path, "rb").read()
    if b[:4] != b"\x7fELF" or b[4] != 1 or b[5] != 1:
        sys.exit(f"{path}: not a 32-bit little-endian ELF")
    machine = struct.unpack_from("<H", b, 0x12)[0]
    shoff, = struct.unpack_from("<I", b, 0x20)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", b, 0x2E)
    secs = []
    for i in range(shnum):
        name, kind, flags, addr, off, size, link, info, align, entsize = struct.unpack_from(
            "<IIIIIIIIII", b, shoff + i * shentsize)
        secs.append(dict(name_off=name, kind=kind, flags=flags, addr=addr, off=off,
                         size=size, link=link, entsize=entsize))
    strtab = secs[shstrndx]
    for s in secs:
        end = b.index(b"\0", strtab["off"] + s["name_off"])
        s["name"] = b[strtab["off"] + s["name_off"]:end].decode()
    syms = {}
    sizes = {}
    for s in secs:
        if s["kind"] != 2:  # SHT_SYMTAB
            continue
        st = secs[s["link"]]
        for j in range(s["size"] // 16):
            name, value, size, info, other, shndx = struct.unpack_from("<IIIBBH", b, s["off"] + 16 * j)
            if info & 0xF != 2:  # STT_FUNC
                continue
            end = b.index(b"\0", st["off"] + name)
            syms.setdefault(value & ~1, []).append(b[st["off"] + name:end].decode())
            sizes[value & ~1] = max(sizes.get(value & ~1, 0), size)
    return b, machine, secs, syms, sizes


ARM_PUSH = re.compile(r"^(push|push\.w|stmdb(\.w)?\s+sp!,)\s*\{([^}]*)\}")
ARM_PUSH2 = re.compile(r"^(push|push\.w)\s+\{([^}]*)\}")
ARM_STMDB = re.compile(r"^stmdb(\.w)?\s+sp!,\s*\{([^}]*)\}")
ARM_VPUSH = re.compile(r"^vpush\s+\{([^}]*)\}")
ARM_STR_PRE = re.compile(r"^str(\.w)?\s+\w+,\s*\[sp,\s*#-(\d+)\]!")
ARM_SUB_SP = re.compile(r"^sub(\.w|w)?\s+sp,\s*(sp,\s*)?#(\d+)")
RV_ADDI_SP = re.compile(r"^(c\.)?addi(16sp)?\s+sp,\s*(sp,\s*)?-(\d+)")
TARGET = re.compile(r"(0x[0-9a-f]+) <([^>+]+)(\+0x[0-9a-f]+)?>")


def reg_count(regs):
    n = 0
    for part in regs.split(","):
        part = part.strip()
        if "-" in part:
            a, c = part.split("-")
            n += int(re.sub(r"\D", "", c)) - int(re.sub(r"\D", "", a)) + 1
        elif part:
            n += 1
    return n


def decrement(op, arm):
    if arm:
        m = ARM_PUSH2.match(op) or ARM_STMDB.match(op)
        if m:
            return 4 * reg_count(m.groups()[-1])
        m = ARM_VPUSH.match(op)
        if m:
            regs = m.group(1)
            return (8 if "d" in regs else 4) * reg_count(regs)
        m = ARM_STR_PRE.match(op)
        if m:
            return int(m.group(2))
        m = ARM_SUB_SP.match(op)
        if m:
            return int(m.group(3))
        return 0
    m = RV_ADDI_SP.match(op)
    return int(m.group(4)) if m else 0


def disassemble(path, arm):
    # The FP and DSP extensions named explicitly: LLVM 14's objdump does not
    # take them from a v8-M image's attributes (it would print <unknown>).
    extra = ["--mattr=+fp-armv8d16sp,+dsp"] if arm and is_v8m(path) else []
    return subprocess.run(["llvm-objdump", "-d", "--no-show-raw-insn", *extra, path],
                          capture_output=True, text=True, check=True).stdout


def is_v8m(path):
    out = subprocess.run(["llvm-readelf", "-A", path], capture_output=True, text=True)
    return "v8-M" in out.stdout or "8-M" in out.stdout


def functions(path, arm, sizes):
    """start address -> {"max": deepest frame, "calls": [(frame there, kind, target address)]}."""
    dis = disassemble(path, arm)
    if "<unknown>" in dis:
        sys.exit(f"{path}: llvm-objdump left instructions undecoded; the bound would be wrong")
    funcs = {}
    cur = None
    start = None
    label = re.compile(r"^([0-9a-f]+) <(.+)>:$")
    insn = re.compile(r"^\s*[0-9a-f]+:\s+(.*)$")
    for line in dis.splitlines():
        m = label.match(line)
        if m:
            if m.group(2).startswith("$"):
                continue  # mapping symbols ($t, $d) inside a function
            start = int(m.group(1), 16)
            cur = funcs.setdefault(start, {"frame": 0, "max": 0, "calls": []})
            continue
        m = insn.match(line)
        if not m or cur is None:
            continue
        op = re.sub(r"\s+", " ", m.group(1).split("@")[0].replace("\t", " ")).strip()
        cur["frame"] += decrement(op, arm)
        cur["max"] = max(cur["max"], cur["frame"])
        mnem = op.split(" ")[0]
        t = TARGET.search(op)
        to = int(t.group(1), 16) if t else None
        # A branch out of this function's extent (its symbol size) is a tail call.
        outside = t is not None and not start <= to < start + max(sizes.get(start, 0), 1)
        if arm:
            if mnem == "bl" and t and outside:
                cur["calls"].append((cur["frame"], "call", to))
            elif mnem == "blx" and not t:
                cur["calls"].append((cur["frame"], "indirect", None))
            elif mnem in ("b", "b.w") and outside:
                cur["calls"].append((0, "tail", to))
            elif mnem == "bx" and "lr" not in op:
                cur["calls"].append((0, "indirect", None))
        else:
            if mnem in ("jal", "call") and t and outside:
                cur["calls"].append((cur["frame"], "call", to))
            elif mnem in ("j", "tail") and outside:
                cur["calls"].append((0, "tail", to))
            elif mnem in ("jalr", "c.jalr"):
                cur["calls"].append((cur["frame"], "indirect", None))
            elif mnem in ("jr", "c.jr") and "ra" not in op:
                cur["calls"].append((0, "indirect", None))
    return funcs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("image")
    ap.add_argument("--nest", help="interrupt handlers that can preempt (comma separated names)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    b, machine, secs, syms, sizes = elf_sections_and_symbols(a.image)
    arm = machine == 40
    if not arm and machine != 243:
        sys.exit(f"{a.image}: machine {machine} is neither ARM nor RISC-V")
    funcs = functions(a.image, arm, sizes)
    by_name = {n: addr for addr, names in syms.items() for n in names}
    name = lambda addr: syms.get(addr, [hex(addr)])[0]
    # Address-taken functions: words in .rodata/.data equal to a function's
    # address (Thumb: with bit 0 set); the vector table's are the roots.
    taken = set()
    for s in secs:
        if s["flags"] & SHF_ALLOC and not s["flags"] & SHF_EXECINSTR and s["kind"] == 1 \
                and s["name"] != ".vector_table":
            data = b[s["off"]:s["off"] + s["size"]]
            for i in range(0, len(data) - 3, 4):
                w, = struct.unpack_from("<I", data, i)
                addr = w & ~1 if arm else w
                if (not arm or w & 1) and addr in funcs:
                    taken.add(addr)
    cycles = set()
    unknown = set()
    memo = {}

    via = {}

    def depth(f, path):
        if f in memo:
            return memo[f]
        if f not in funcs:
            unknown.add(f)
            return 0
        if f in path:
            cycles.add(f)
            return 0
        path.add(f)
        e = funcs[f]
        d = e["max"]
        for frame, kind, target in e["calls"]:
            if kind == "indirect":
                subs = [(depth(t, path), t) for t in sorted(taken)]
                sub, t = max(subs, default=(0, None))
            else:
                sub, t = depth(target, path), target
            if frame + sub > d:
                d = frame + sub
                via[f] = (t, frame)
        path.discard(f)
        if not (cycles & path):
            memo[f] = d
        return d

    def deepest(f):
        out, seen = [], set()
        while f is not None and f not in seen:
            seen.add(f)
            t, frame = via.get(f, (None, funcs.get(f, {}).get("max", 0)))
            out.append(f"{demangle(name(f))} ({frame} B)")
            f = t
        return out

    def addr_of(n):
        if n not in by_name or by_name[n] not in funcs:
            sys.exit(f"{a.image}: no function {n}")
        return by_name[n]

    reset = next((n for n in ("Reset", "_start") if n in by_name), None)
    if reset is None:
        sys.exit(f"{a.image}: no Reset or _start symbol")
    thread = depth(addr_of(reset), set())
    # Roots that preempt: the vector table's handlers (Cortex-M), unless named.
    if a.nest is not None:
        nest = [n for n in a.nest.split(",") if n]
    else:
        nest = []
        vt = next((s for s in secs if s["name"] == ".vector_table"), None)
        if vt is not None:
            data = b[vt["off"]:vt["off"] + vt["size"]]
            for i in range(8, len(data) - 3, 4):
                w, = struct.unpack_from("<I", data, i)
                if (w & ~1) in funcs and name(w & ~1) not in nest:
                    nest.append(name(w & ~1))
    exc_frame = (108 if fpu_image(a.image) else 36) if arm else 0
    irqs = [(h, exc_frame + depth(addr_of(h), set())) for h in nest]
    total = thread + sum(d for _, d in irqs)
    out = {
        "image": a.image,
        "thread_bytes": thread,
        "interrupts": [{"handler": h, "bytes": d} for h, d in irqs],
        "exception_frame_bytes": exc_frame,
        "total_bytes": total,
        "indirect_targets": len(taken),
        "cycles_broken": sorted(name(c) for c in cycles),
        "unknown_callees": sorted(hex(u) for u in unknown),
    }
    if a.json:
        print(json.dumps(out))
        return
    print(f"{a.image}: static stack bound {total} B = thread {thread} B (from {reset})"
          + "".join(f" + {h} {d} B" for h, d in irqs)
          + (f" (each interrupt with a {exc_frame} B exception frame)" if irqs and arm else ""))
    cyc = sorted(name(c) for c in cycles)
    print(f"  indirect calls resolved to {len(taken)} address-taken functions;"
          f" recursion broken at {len(cycles)} function(s)"
          + (f": {', '.join(cyc[:3])}{' ...' if len(cyc) > 3 else ''}" if cyc else ""))
    print("  deepest thread path: " + " > ".join(deepest(addr_of(reset))))
    if unknown:
        print(f"  callees without code (counted as 0): {', '.join(sorted(hex(u) for u in unknown))}")


def demangle(n):
    m = re.match(r"_ZN(.*)17h[0-9a-f]{16}E$", n)
    if not m:
        return n
    parts, rest = [], m.group(1)
    while rest and rest[0].isdigit():
        k = re.match(r"\d+", rest).group(0)
        parts.append(rest[len(k):len(k) + int(k)])
        rest = rest[len(k) + int(k):]
    return "::".join(parts[-2:]) if parts else n


def fpu_image(path):
    dis = disassemble(path, True)
    return re.search(r"\sv(add|mul|sub|div|ldr|str|mov|cvt)\.?", dis) is not None


if __name__ == "__main__":
    main()
