#!/usr/bin/env python3
"""A walking controller of your own against the simulated hexapod: every
joint an MIT-mode actuator (`hil plant --profile mit`), driven by the MIT
client from PyPI (mini-cheetah-motor-driver-socketcan, motor_driver.canmotorlib,
unchanged), the actuators doing the PD.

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
"""

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import tomllib

import motor_driver.canmotorlib as lib
from hil_plant import Plant


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--profile", default="mit", choices=["mit"], help="the plant's bus profile")
    ap.add_argument("--out", required=True, help="the run folder hil plant writes")
    ap.add_argument("--duration", type=float, default=3.0, help="simulated seconds (default 3)")
    ap.add_argument("--can", default="vxcan0", help="the master's interface (default vxcan0)")
    ap.add_argument("--plant-can", default="vxcan1", help="the plant's interface (default vxcan1)")
    ap.add_argument("--kp", type=float, default=2500.0, help="actuator kp [N m/rad] (default 2500)")
    ap.add_argument("--kd", type=float, default=60.0, help="actuator kd [N m s/rad] (default 60)")
    ap.add_argument("--config", help="a hil config file, for plan and plant")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a hil config key, for plan and plant")
    ap.add_argument("--hil", default="hil", help="the hil binary (default: hil on PATH)")
    a = ap.parse_args()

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

    with tempfile.TemporaryDirectory() as tmp:
        plan_path = os.path.join(tmp, "plan.csv")
        made = subprocess.run([a.hil, "plan", *common, "--out", plan_path], capture_output=True, text=True)
        if made.returncode != 0:
            sys.exit(f"walk.py: hil plan: {made.stderr.strip()}")
        with open(plan_path) as f:
            plan = [[float(x) for x in row] for row in list(csv.reader(f))[1:]]
    legs = (len(plan[0]) - 1) // 4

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

if __name__ == "__main__":
    main()
