"""A hexapod controller of a team's own, on cantools and python-can, that
walks the robot of `hil plant --dbc robot.dbc --map robot.map.toml`.

    walk.py --out DIR [--duration S] [--can IF] [--hil PATH] [--kp KP] [--kd KD]

It knows the robot only by its DBC (robot.dbc: Motorola signals, its own
identifiers and scales, a 4 ms cycle): each cycle it reads the tick and
every leg's joint angles and rates (LEGn_STATE), and sends every leg's
joint torques (LEGn_TORQUE), a PD on the walk's references,
tau = kp (theta_d - theta) + kd (theta_d_dot - theta_dot). The references
are `hil plan`'s (every leg's theta_d and theta_d_dot at every tick). It
opens its socket on --can, then starts `hil plant` in lockstep on the same
interface (the plant's first frames come as it starts), and answers every
tick until the plant's last; DIR is the plant's run folder (ticks.csv,
bus.log, summary.json, ...). docs/DBC.md.
"""

import argparse
import os
import sys

import can
import cantools

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "actuators"))
from hil_plant import Plant, plan as hil_plan  # noqa: E402

LEGS = 6


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="the run folder hil plant writes")
    ap.add_argument("--duration", type=float, default=3.0, help="simulated seconds (default 3)")
    ap.add_argument("--can", default="vcan0", help="the bus (default vcan0)")
    ap.add_argument("--kp", type=float, default=2500.0, help="joint stiffness [N m/rad] (default 2500)")
    ap.add_argument("--kd", type=float, default=60.0, help="joint damping [N m s/rad] (default 60)")
    ap.add_argument("--hil", default="hil", help="the hil binary (default: hil on PATH)")
    a = ap.parse_args()

    dbc = os.path.join(HERE, "robot.dbc")
    db = cantools.database.load_file(dbc, strict=True)
    # A frame is known by its identifier and whether it is extended (the
    # tick's and the torques' are, the states' are not).
    def key(m):
        return (m.frame_id, m.is_extended_frame)

    state = {key(db.get_message_by_name(f"LEG{n}_STATE")): n - 1 for n in range(1, LEGS + 1)}
    tick_msg = db.get_message_by_name("SIM_TICK")
    torque = [db.get_message_by_name(f"LEG{n}_TORQUE") for n in range(1, LEGS + 1)]
    tau_lo = torque[0].get_signal_by_name("HIP_TAU").minimum
    tau_hi = torque[0].get_signal_by_name("HIP_TAU").maximum

    common = ["--dbc", dbc, "--map", os.path.join(HERE, "robot.map.toml"),
              "--set", f"run.duration_s={a.duration}"]
    plan = hil_plan(a.hil, common, "walk.py")

    bus = can.Bus(interface="socketcan", channel=a.can)
    plant = Plant([a.hil, "plant", *common, "--transport", f"can:{a.can}", "--out", a.out, "--force"])
    try:
        angle = [[0.0, 0.0] for _ in range(LEGS)]
        rate = [[0.0, 0.0] for _ in range(LEGS)]
        k = 0
        while k < len(plan):
            # One cycle: the tick, then every leg's state (the feet's forces
            # come too, unused here).
            tick, fresh = None, set()
            while tick is None or len(fresh) < LEGS:
                msg = bus.recv(timeout=60)
                if msg is None:
                    sys.exit(f"walk.py: cycle {k}: the plant fell silent")
                got = (msg.arbitration_id, msg.is_extended_id)
                if got == key(tick_msg):
                    tick = tick_msg.decode(msg.data)["TICK"]
                elif got in state:
                    leg = state[got]
                    v = db.decode_message(msg.arbitration_id, msg.data)
                    angle[leg] = [v["HIP_ANG"], v["KNEE_ANG"]]
                    rate[leg] = [v["HIP_RATE"], v["KNEE_RATE"]]
                    fresh.add(leg)
            if tick != k % 65536:
                sys.exit(f"walk.py: cycle {k}: the plant's tick is {tick}")
            row = plan[k]
            for leg, m in enumerate(torque):
                tau = []
                for j in range(2):
                    ref, ref_dot = row[1 + 4 * leg + j], row[3 + 4 * leg + j]
                    u = a.kp * (ref - angle[leg][j]) + a.kd * (ref_dot - rate[leg][j])
                    tau.append(min(max(u, tau_lo), tau_hi))
                data = m.encode({"HIP_TAU": tau[0], "KNEE_TAU": tau[1]})
                bus.send(can.Message(arbitration_id=m.frame_id, data=data,
                                     is_extended_id=m.is_extended_frame))
            k += 1
    except BaseException:
        # A controller that fails leaves no plant waiting for it.
        plant.kill()
        raise
    finally:
        bus.shutdown()
    code = plant.finish(timeout=600, summary_to=sys.stdout)
    sys.exit(f"walk.py: hil plant exited {code}" if code else 0)


if __name__ == "__main__":
    main()
