#!/usr/bin/env python3
"""A walking controller of your own against the simulated hexapod: every
joint an MIT-mode actuator (`hil plant --profile mit`), driven by the MIT
client from PyPI (mini-cheetah-motor-driver-socketcan, motor_driver.canmotorlib,
unchanged), the actuators doing the PD; or every joint a CiA 402 drive
(`--profile cia402`), driven by the canopen package in cyclic synchronous
position, the drives doing their position and velocity loops.

    walk.py --profile mit --out DIR [--duration S] [--can IF] [--plant-can IF]
            [--kp KP] [--kd KD] [--config FILE] [--set KEY=VALUE ...]

It reads the plant's ranges (`hil config show`), exports the walk's plan
(`hil plan`: every leg's theta_d and theta_d_dot at every tick), starts
`hil plant` in lockstep on --plant-can, enables (and so zeroes) the twelve
joints over --can, then sends each joint every cycle (p = theta_d -
theta_d(0), v = theta_d_dot, kp, kd, t_ff = 0). The plant starts the robot
on the plan, so the angle a joint is zeroed at is its planned angle at tick
0. DIR is the plant's run folder (ticks.csv, bus.log, summary.json, ...).

The client binds one socket and turns CAN_RAW_LOOPBACK off, so nothing on
the same host hears it on a vcan; --can and --plant-can are the two ends
of a vxcan pair (`ip link add vxcan0 type vxcan peer name vxcan1`; the
test VM has one: ./dev vm), or two interfaces of a real bus.

With --profile cia402 (docs/CIA402.md) the master and the plant share one
interface (--can, default vcan0). Before the first SYNC, by NMT and SDO
with the EDS of `hil eds` (contrib/actuators/cia402.eds): every drive
pre-operational, mode 8 (CSP), its target at its planned angle, RPDO1
remapped to controlword and target position (canopen's PDO save), started,
then switched on and enabled by controlword, each step read back from the
statusword. Then each cycle: every drive's RPDO1 (controlword 0Fh, the
plan's angle in counts), a SYNC, and the wait for every drive's TPDO1: the
plant advances one cycle per SYNC, so the run is the same however fast
this script is.
"""

import argparse
import os
import subprocess
import sys
import tomllib

import math
import threading

from hil_plant import Plant, plan as hil_plan

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--profile", default="mit", choices=["mit", "cia402"], help="the plant's bus profile")
    ap.add_argument("--out", required=True, help="the run folder hil plant writes")
    ap.add_argument("--duration", type=float, default=3.0, help="simulated seconds (default 3)")
    ap.add_argument("--can", help="the master's interface (default vxcan0; cia402: vcan0)")
    ap.add_argument("--plant-can", help="the plant's interface (default vxcan1; cia402: --can)")
    ap.add_argument("--kp", type=float, default=2500.0, help="actuator kp [N m/rad] (default 2500)")
    ap.add_argument("--kd", type=float, default=60.0, help="actuator kd [N m s/rad] (default 60)")
    ap.add_argument("--config", help="a hil config file, for plan and plant")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a hil config key, for plan and plant")
    ap.add_argument("--hil", default="hil", help="the hil binary (default: hil on PATH)")
    a = ap.parse_args()
    if a.profile == "cia402":
        a.can = a.can or "vcan0"
        a.plant_can = a.plant_can or a.can
    else:
        a.can = a.can or "vxcan0"
        a.plant_can = a.plant_can or "vxcan1"

    common = ["--profile", a.profile, "--transport", f"can:{a.plant_can}",
              "--set", f"run.duration_s={a.duration}"]
    if a.config:
        common += ["--config", a.config]
    for s in a.set:
        common += ["--set", s]
    shown = subprocess.run([a.hil, "config", "show", *common], capture_output=True, text=True)
    if shown.returncode != 0:
        sys.exit(f"walk.py: hil config show: {shown.stderr.strip()}")
    bus = tomllib.loads(shown.stdout)["bus"]

    plan = hil_plan(a.hil, common, "walk.py")
    legs = (len(plan[0]) - 1) // 4

    if a.profile == "cia402":
        code = walk_cia402(a, common, plan, legs)
        sys.exit(f"walk.py: hil plant exited {code}" if code else 0)
    import motor_driver.canmotorlib as lib

    # The plant zeroes at once; the client's 1.5 s pause for a real drive is
    # a module setting, not its code.
    lib.set_zero_sleep = 0.0
    plant = Plant([a.hil, "plant", *common, "--out", a.out, "--force"])

    try:
        # A drive type whose readings the client does not mirror
        # (AXIS_DIRECTION 1), with the plant's ranges.
        # Each joint's identifier: bus.mit_ids, else leg n's hip 2n - 1, knee 2n.
        listed = [int(x) for x in bus.get("mit_ids", "").split(",") if x.strip()]
        ids = listed or list(range(1, 2 * legs + 1))
        joints = []
        for j in ids:
            m = lib.CanMotorController(a.can, motor_id=j, motor_type="AK80_6_V2", socket_timeout=60)
            p, v, t = bus["mit_p_max_rad"], bus["mit_v_max_rad_s"], bus["mit_t_max_nm"]
            m.change_motor_constants(-p, p, -v, v, 0.0, bus["mit_kp_max"], 0.0, bus["mit_kd_max"], -t, t)
            joints.append(m)

        zero = plan[0]
        for k, row in enumerate(plan):
            if k == 0:
                for m in joints:
                    if m.enable_motor() is None:
                        sys.exit(f"walk.py: joint {m.motor_id}: enabling failed")
            for j, m in enumerate(joints):
                leg, n = divmod(j, 2)
                col = 1 + 4 * leg
                p_des = row[col + n] - zero[col + n]
                if m.send_rad_command(p_des, row[col + 2 + n], a.kp, a.kd, 0.0) is None:
                    sys.exit(f"walk.py: cycle {k}, joint {m.motor_id}: no reply")
    except BaseException:
        # A client that fails leaves no plant waiting for it.
        plant.kill()
        raise
    code = plant.finish(timeout=600, summary_to=sys.stdout)
    sys.exit(f"walk.py: hil plant exited {code}" if code else 0)

def walk_cia402(a, common, plan, legs):
    """The walk in CSP through the canopen package; the plant's exit status."""
    import canopen

    eds = os.path.join(HERE, "cia402.eds")
    counts_per_rad = 65536 / (2 * math.pi)
    network = canopen.Network()
    network.connect(interface="socketcan", channel=a.can)
    joints = 2 * legs
    # TPDO1s received, counted by a subscription (a wait per PDO could miss
    # one that came before it was asked for).
    got = {"n": 0, "statusword": {}}
    cond = threading.Condition()

    def tpdo(can_id, data, timestamp):
        with cond:
            got["n"] += 1
            got["statusword"][can_id - 0x180] = int.from_bytes(data[:2], "little")
            cond.notify_all()

    for node_id in range(1, joints + 1):
        network.subscribe(0x180 + node_id, tpdo)
    plant = Plant([a.hil, "plant", *common, "--out", a.out, "--force"])
    try:
        nodes = []
        for node_id in range(1, joints + 1):
            node = canopen.RemoteNode(node_id, eds)
            network.add_node(node)
            nodes.append(node)
        network.nmt.state = "PRE-OPERATIONAL"
        for j, node in enumerate(nodes):
            leg, n = divmod(j, 2)
            node.sdo["Modes of operation"].raw = 8
            node.sdo["Target position"].raw = round(plan[0][1 + 4 * leg + n] * counts_per_rad)
            node.rpdo.read()
            node.rpdo[1].clear()
            node.rpdo[1].add_variable("Controlword")
            node.rpdo[1].add_variable("Target position")
            node.rpdo[1].trans_type = 1
            node.rpdo[1].enabled = True
            node.rpdo.save()
            node.tpdo.read()
        network.nmt.state = "OPERATIONAL"
        for cw, want in [(0x06, 0x21), (0x07, 0x23)]:
            for node in nodes:
                node.sdo["Controlword"].raw = cw
                sw = node.sdo["Statusword"].raw
                if sw & 0x6F != want:
                    sys.exit(f"walk.py: node {node.id}: statusword {sw:#06x} after controlword {cw:#04x}")
        seen = 0
        for k, row in enumerate(plan):
            for j, node in enumerate(nodes):
                leg, n = divmod(j, 2)
                pdo = node.rpdo[1]
                pdo["Controlword"].raw = 0x0F
                pdo["Target position"].raw = round(row[1 + 4 * leg + n] * counts_per_rad)
                pdo.transmit()
            network.sync.transmit()
            seen += joints
            with cond:
                if not cond.wait_for(lambda: got["n"] >= seen, timeout=60):
                    sys.exit(f"walk.py: cycle {k}: {seen - got['n']} TPDO1s missing")
        # The last SYNC ends the run: the drives' state from their TPDO1s.
        for node_id, sw in sorted(got["statusword"].items()):
            if sw & 0x6F != 0x27:
                sys.exit(f"walk.py: node {node_id}: statusword {sw:#06x} at the end, not operation enabled")
    except BaseException:
        plant.kill()
        raise
    finally:
        network.disconnect()
    return plant.finish(timeout=600, summary_to=sys.stdout)


if __name__ == "__main__":
    main()
