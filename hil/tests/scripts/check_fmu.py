#!/usr/bin/env python3
"""The hexapod FMU (`hil fmu`) driven by FMPy, a co-simulation master this
project did not write.

  check_fmu.py stand FMU            3 s standing under a PD written here: the
                                    feet carry the weight within 1 %, no fault
  check_fmu.py replay FMU RUN_DIR   the torques of a `hil run`'s ticks.csv fed
                                    in at its ticks: every output row equals
                                    the run's, bit for bit
  check_fmu.py errors FMU           a step that is not whole plant steps, a
                                    parameter out of range and a fixed
                                    parameter set after initialization: each
                                    an FMI error with a log message naming it,
                                    and the instance goes on

Each prints `ok ...` lines and exits 0, or prints `FAIL ...` and exits 1.
"""

import csv
import sys
from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave

FAILED = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        FAILED.append(what)


class Fmu:
    """One instance of FMU at `path`, either standard, its log messages kept."""

    def __init__(self, path):
        self.md = read_model_description(path)
        self.v3 = self.md.fmiVersion.startswith("3")
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.logs = []
        unzip = extract(path)
        kw = dict(
            guid=self.md.guid,
            unzipDirectory=unzip,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="check",
        )
        if self.v3:
            self.fmu = FMU3Slave(**kw)
            self.fmu.instantiate(
                logMessage=lambda env, status, cat, msg: self.logs.append(
                    (status, cat.decode(), msg.decode())
                )
            )
        else:
            self.fmu = FMU2Slave(**kw)
            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(
                lambda env, name, status, cat, msg: self.logs.append(
                    (status, cat.decode(), msg.decode())
                )
            )
            from fmpy.fmi1 import calloc, free

            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self.callbacks = cb
            self.fmu.instantiate(callbacks=cb)

    def init(self):
        if self.v3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def get(self, names):
        vrs = [self.vr[n] for n in names]
        return (self.fmu.getFloat64 if self.v3 else self.fmu.getReal)(vrs)

    def set(self, names, values):
        vrs = [self.vr[n] for n in names]
        (self.fmu.setFloat64 if self.v3 else self.fmu.setReal)(vrs, list(values))

    def flags(self, names):
        return self.fmu.getBoolean([self.vr[n] for n in names])

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def end(self):
        self.fmu.terminate()
        self.fmu.freeInstance()

    def refused(self, call, words):
        """`call` raises FMI's error status and a new error message has `words`."""
        before = len(self.logs)
        try:
            call()
        except FMICallException as e:
            new = [m for _, _, m in self.logs[before:]]
            ok = e.status == 3 and any(all(w in m for w in words) for m in new)
            check(ok, f"refused with status {e.status}: {new}")
            return
        check(False, f"accepted; expected an error naming {words}")


def legs(f):
    return sum(1 for n in f.vr if n.endswith("_theta1"))


def stand(path):
    f = Fmu(path)
    f.init()
    n = legs(f)
    h = 1.0 / 2000.0
    q = [f"leg{i}_theta{j}" for i in range(1, n + 1) for j in (1, 2)]
    dq = [f"leg{i}_theta{j}_dot" for i in range(1, n + 1) for j in (1, 2)]
    tau = [f"leg{i}_tau{j}" for i in range(1, n + 1) for j in (1, 2)]
    fy = [f"leg{i}_fy" for i in range(1, n + 1)]
    q0 = f.get(q)
    mass, g = f.get(["total_mass_kg", "plant.gravity_mps2"])
    # A PD of this script's own on every joint, holding the start posture.
    kp, kd = 4000.0, 120.0
    carried = []
    steps = int(round(3.0 / h))
    for k in range(steps):
        x, v = f.get(q), f.get(dq)
        f.set(tau, [kp * (a - b) - kd * w for a, b, w in zip(q0, x, v)])
        f.step(k * h, h)
        if k * h >= 2.5:
            carried.append(sum(f.get(fy)))
    faulted, fell = [bool(x) for x in f.flags(["faulted", "fell"])]
    weight = mass * g
    mean = sum(carried) / len(carried)
    check(not faulted and not fell, f"3 s standing: faulted {faulted}, fell {fell}")
    check(
        abs(mean - weight) <= 0.01 * weight,
        f"the feet carry {mean:.1f} N of the weight {weight:.1f} N ({100 * (mean / weight - 1):+.2f} %) over 2.5-3 s",
    )
    f.end()


def replay(path, run):
    f = Fmu(path)
    f.init()
    n = legs(f)
    with open(f"{run}/ticks.csv") as fh:
        rows = list(csv.DictReader(fh))
    h = float(rows[1]["t"]) - float(rows[0]["t"])
    outs = [
        f"leg{i}_{c}"
        for i in range(1, n + 1)
        for c in ("theta1", "theta2", "theta1_dot", "theta2_dot", "motor1", "motor2",
                  "hip_x", "hip_y", "foot_x", "foot_y", "fx", "fy", "tau_m1", "tau_m2")
    ] + ["body_x", "body_y", "energy_kinetic", "energy_potential", "energy_dissipated", "actuator_work"]
    tau = [f"leg{i}_tau{j}" for i in range(1, n + 1) for j in (1, 2)]
    differ = []
    for k, row in enumerate(rows):
        got = f.get(outs)
        for name, x in zip(outs, got):
            if x != float(row[name]):
                differ.append((k, name, x, row[name]))
        if differ:
            break
        f.set(tau, [float(row[t]) for t in tau])
        f.step(k * h, h)
    check(not differ, f"{len(rows)} rows x {len(outs)} outputs equal ticks.csv bit for bit: first difference {differ[:1]}")
    f.end()


def errors(path):
    f = Fmu(path)
    gap = "joint.backlash_rad[0]"
    f.refused(lambda: f.set([gap], [7.0]), [gap, "7"])
    f.set([gap], [0.01])
    check(f.get([gap])[0] == 0.01, "a parameter in range is taken before initialization")
    f.init()
    f.refused(lambda: f.set([gap], [0.02]), [gap, "ExitInitializationMode"])
    f.refused(lambda: f.step(0.0, 0.7e-4), ["not a whole number of plant steps"])
    # The instance goes on: whole steps still work.
    f.step(0.0, 0.5e-3)
    t = f.get(["time"])[0]
    check(abs(t - 0.5e-3) < 1e-12, f"after the refusals a step advances to {t} s")
    f.end()
    # A saved state taken back gives the same future, bit for bit; a reset
    # gives the start again.
    f = Fmu(path)
    f.init()
    h, outs = 0.5e-3, ["leg1_theta1", "leg4_fy", "body_y", "energy_dissipated"]
    for k in range(20):
        f.set(["leg1_tau1"], [5.0])
        f.step(k * h, h)
    get, put, drop = (
        (f.fmu.getFMUState, f.fmu.setFMUState, f.fmu.freeFMUState)
        if f.v3
        else (f.fmu.getFMUstate, f.fmu.setFMUstate, f.fmu.freeFMUstate)
    )
    saved = get()
    for k in range(20, 40):
        f.step(k * h, h)
    later = f.get(outs)
    put(saved)
    for k in range(20, 40):
        f.step(k * h, h)
    check(f.get(outs) == later, f"after SetFMUState the same 20 steps give the same outputs {later}")
    drop(saved)
    start = f.get(outs)
    f.fmu.reset()
    f.init()
    check(f.get(["time"])[0] == 0.0 and f.get(outs) != start, "a reset starts at 0 s again")
    f.end()
    # The plant rate is a parameter: at 40 kHz (25 us steps) 38.5 us is
    # refused, 75 us (3 steps, 1.5 of the default rate's) is taken.
    f = Fmu(path)
    f.set(["plant.rate_hz"], [40000.0])
    f.init()
    f.refused(lambda: f.step(0.0, 38.5e-6), ["not a whole number of plant steps", "40000"])
    f.step(0.0, 75e-6)
    t = f.get(["time"])[0]
    check(abs(t - 75e-6) < 1e-15, f"at plant.rate_hz = 40000 a 75 us step advances to {t} s")
    f.end()


def main():
    mode, path = sys.argv[1], sys.argv[2]
    if mode == "stand":
        stand(path)
    elif mode == "replay":
        replay(path, sys.argv[3])
    elif mode == "errors":
        errors(path)
    else:
        sys.exit(f"unknown mode {mode}")
    print(f"{len(FAILED)} failed")
    sys.exit(1 if FAILED else 0)


if __name__ == "__main__":
    main()
