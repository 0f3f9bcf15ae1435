#!/usr/bin/env python3
"""The canopen package's CiA 402 node, BaseNode402, unchanged, against the
simulated hexapod's joint drives (`hil plant --profile cia402`): every
joint taken from NMT pre-operational to operational, set up by SDO
(expedited and segmented, both ways), its PDOs remapped, its power state
machine driven to operation enabled by PDO, then run in cyclic synchronous
position (the walk's plan, `hil plan`) and in cyclic synchronous torque.

    node402.py --out DIR [--duration S] [--can IF] [--cst-ticks N]
               [--received FILE] [--hil HIL]

The master and the plant share one interface (--can, default vcan0; the
test VM has it: ./dev vm). Before the first SYNC, by SDO with the EDS of
`hil eds` (contrib/actuators/cia402.eds): the device name read (a
segmented upload), mode 8 and the first target written (expedited), the
following error window written as a segmented download and read back, and
the PDOs remapped (canopen's PDO save) and read back by
BaseNode402.setup_402_state_machine:

    RPDO1  controlword, modes of operation   event-driven (255): at once
    RPDO2  target position, target torque    synchronous (1): at the SYNC
    TPDO1  statusword, modes of operation display, torque actual   (1)
    TPDO2  position actual, velocity actual                        (1)

Then NMT operational, and a master cycle (every drive's RPDO2, then a
SYNC, and the wait for its TPDOs) on a thread of its own while
BaseNode402 sets the mode (op_mode)
and the state (state = 'OPERATION ENABLED') by RPDO1, reading the
statusword from TPDO1 as it comes. The cyclic phases go cycle by cycle
(RPDO2s, SYNC, wait for every TPDO): CSP on the plan's angles, then, for
the last --cst-ticks ticks, CST (the switch on the thread again) holding
each joint's last torque actual value, until the plant's run ends. Every TPDO received is written to --received (JSON: per node, each
TPDO's bytes in order, and the SDO reads with the tick they were made
in), for a test to hold against ticks.csv and actuators.csv.

BaseNode402's timeouts (TIMEOUT_SWITCH_STATE_SINGLE and the others, class
attributes meant to be set) and the SDO client's RESPONSE_TIMEOUT are
raised to 10 s: the plant answers in lockstep, so how long an answer takes
depends on this machine (a test VM without KVM is slow).
"""

import argparse
import json
import math
import os
import sys
import threading

from hil_plant import Plant, plan as hil_plan

HERE = os.path.dirname(os.path.abspath(__file__))
COUNTS_PER_RAD = 65536 / (2 * math.pi)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="the run folder hil plant writes")
    ap.add_argument("--duration", type=float, default=2.0, help="simulated seconds (default 2)")
    ap.add_argument("--can", default="vcan0", help="the interface (default vcan0)")
    ap.add_argument("--cst-ticks", type=int, default=150, help="ticks for CST at the end, its switch included (default 150)")
    ap.add_argument("--received", help="write what the master read to this JSON file")
    ap.add_argument("--hil", default="hil", help="the hil binary (default: hil on PATH)")
    a = ap.parse_args()

    import canopen

    common = ["--profile", "cia402", "--transport", f"can:{a.can}",
              "--set", f"run.duration_s={a.duration}"]
    plan = hil_plan(a.hil, common, "node402.py")
    legs = (len(plan[0]) - 1) // 4
    ticks = len(plan)

    def planned(k, j):
        leg, n = divmod(j, 2)
        return round(plan[min(k, ticks - 1)][1 + 4 * leg + n] * COUNTS_PER_RAD)

    eds = os.path.join(HERE, "cia402.eds")
    network = canopen.Network()
    network.connect(interface="socketcan", channel=a.can)
    joints = 2 * legs
    received = {"tpdo": {}, "sdo": []}
    cond = threading.Condition()
    got = {"n": 0}

    def on_tpdo(can_id, data, timestamp):
        with cond:
            received["tpdo"].setdefault(f"{can_id:03X}", []).append(bytes(data).hex())
            got["n"] += 1
            cond.notify_all()

    for node_id in range(1, joints + 1):
        for base in (0x180, 0x280):
            network.subscribe(base + node_id, on_tpdo)

    plant = Plant([a.hil, "plant", *common, "--out", a.out, "--force"])
    syncs = {"n": 0}
    try:
        nodes = []
        for node_id in range(1, joints + 1):
            node = canopen.BaseNode402(node_id, eds)
            for t in ("TIMEOUT_RESET_FAULT", "TIMEOUT_SWITCH_OP_MODE", "TIMEOUT_SWITCH_STATE_FINAL",
                      "TIMEOUT_SWITCH_STATE_SINGLE", "TIMEOUT_CHECK_TPDO"):
                setattr(node, t, 10.0)
            node.sdo.RESPONSE_TIMEOUT = 10.0
            network.add_node(node)
            nodes.append(node)

        # Set-up by SDO, before the first SYNC (the plant's tick 0).
        expected_name = nodes[0].object_dictionary[0x1008].default
        for j, node in enumerate(nodes):
            node.nmt.state = "PRE-OPERATIONAL"
            name = node.sdo[0x1008].raw
            if name != expected_name:
                sys.exit(f"node402.py: node {node.id}: device name {name!r}, the EDS says {expected_name!r}")
            node.sdo["Modes of operation"].raw = 8
            node.sdo["Target position"].raw = planned(0, j)
            window = (40000).to_bytes(4, "little")
            node.sdo.download(0x6065, 0, window, force_segment=True)
            if node.sdo["Following error window"].raw != 40000:
                sys.exit(f"node402.py: node {node.id}: the following error window did not take")
            node.rpdo.read()
            node.tpdo.read()
            remap(node.rpdo[1], ["Controlword", "Modes of operation"], 255)
            remap(node.rpdo[2], ["Target position", "Target torque"], 1)
            remap(node.tpdo[1], ["Statusword", "Modes of operation display", "Torque actual value"], 1)
            remap(node.tpdo[2], ["Position actual value", "Velocity actual value"], 1)
            node.rpdo.save()
            node.tpdo.save()
            # Reads the PDO configuration back by SDO.
            node.setup_402_state_machine(read_pdos=True)
            for n, want in [(1, [0x6040, 0x6060]), (2, [0x607A, 0x6071])]:
                have = [v.index for v in node.rpdo[n].map]
                if have != want or not node.rpdo[n].enabled:
                    sys.exit(f"node402.py: node {node.id}: RPDO{n} reads back {have}")
            node.rpdo[2]["Target position"].raw = planned(0, j)
            node.rpdo[2]["Target torque"].raw = 0
        for node in nodes:
            node.nmt.state = "OPERATIONAL"

        def cycle():
            for node in nodes:
                node.rpdo[2].transmit()
            network.sync.transmit()
            syncs["n"] += 1

        def lockstep_cycle():
            with cond:
                seen = got["n"]
            cycle()
            with cond:
                if not cond.wait_for(lambda: got["n"] >= seen + 2 * joints, timeout=60):
                    sys.exit(f"node402.py: SYNC {syncs['n']}: TPDOs missing")

        def on_thread(work):
            """`work` while the master cycles on a thread of its own: a cycle,
            its TPDOs, 5 ms, the next (a cycle no faster than this script
            takes its TPDOs in)."""
            stop = threading.Event()

            def run():
                while not stop.is_set() and syncs["n"] < ticks - 1:
                    lockstep_cycle()
                    stop.wait(0.005)

            t = threading.Thread(target=run, daemon=True)
            t.start()
            try:
                work()
            finally:
                stop.set()
                t.join()

        def enable(mode):
            """Every node to `mode` and operation enabled, all at once (a
            thread each: each change waits for a TPDO1, and every SYNC
            meanwhile is a tick of the plant)."""
            errors = []

            def one(node):
                try:
                    node.op_mode = mode
                    if node.op_mode != mode:
                        errors.append(f"node {node.id}: mode {node.op_mode}, not {mode}")
                    node.state = "OPERATION ENABLED"
                except Exception as e:
                    errors.append(f"node {node.id}: {e}")

            threads = [threading.Thread(target=one, args=(node,)) for node in nodes]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            if errors:
                sys.exit("node402.py: " + "; ".join(errors))

        on_thread(lambda: enable("CYCLIC SYNCHRONOUS POSITION"))
        print(f"node402.py: operation enabled in CSP after {syncs['n']} SYNCs", file=sys.stderr)
        # CSP on the plan, cycle by cycle, until the CST phase.
        while syncs["n"] < ticks - a.cst_ticks:
            k = syncs["n"]
            for j, node in enumerate(nodes):
                node.rpdo[2]["Target position"].raw = planned(k, j)
            lockstep_cycle()
            if k % 50 == 0:
                # The actual values by SDO, between SYNCs: tick syncs["n"]'s.
                node = nodes[k % joints]
                read = {hex(i): node.sdo[i].raw for i in (0x6041, 0x6064, 0x606C, 0x6077)}
                received["sdo"].append({"node": node.id, "tick": syncs["n"], "values": read})
        # CST, each joint holding its last torque actual value.
        for node in nodes:
            node.rpdo[2]["Target torque"].raw = node.tpdo_values[0x6077]
        before = syncs["n"]
        on_thread(lambda: enable("CYCLIC SYNCHRONOUS TORQUE"))
        print(f"node402.py: CST after {syncs['n'] - before} SYNCs more", file=sys.stderr)
        while syncs["n"] < ticks:
            lockstep_cycle()
        # The last TPDO1s (no SYNC follows to wait for).
        for node in nodes:
            if node.state != "OPERATION ENABLED" or node.tpdo_values[0x6061] != 10:
                sys.exit(f"node402.py: node {node.id}: {node.state}, mode {node.tpdo_values[0x6061]} at the end")
    except BaseException:
        plant.kill()
        raise
    finally:
        network.disconnect()
    code = plant.finish(timeout=600, summary_to=sys.stdout)
    if a.received:
        received["syncs"] = syncs["n"]
        with open(a.received, "w") as f:
            json.dump(received, f, indent=1)
    sys.exit(f"node402.py: hil plant exited {code}" if code else 0)


def remap(pdo, names, trans_type):
    """`pdo` to carry `names` with `trans_type`, enabled (saved later)."""
    pdo.clear()
    for name in names:
        pdo.add_variable(name)
    pdo.trans_type = trans_type
    pdo.enabled = True


if __name__ == "__main__":
    main()
