"""The MIT client from PyPI (mini-cheetah-motor-driver-socketcan,
motor_driver.canmotorlib), unchanged, drives the plant's twelve actuators
over a virtual CAN bus: `hil plant --profile mit --transport can:vxcan1` in
lockstep, the client on vxcan0, the pair's other end (the client turns
CAN_RAW_LOOPBACK off, so on a vcan nothing on this host would hear it).

usage: mit_vcan.py OUT CYCLE_HZ CYCLES   (in the test VM: ./dev vm -- ...)

Cycle 0: a command to joint 1 before it is enabled (ignored), then every
joint enabled (the client zeroes it first) and commanded to hold its zero;
then holds; cycle CYCLES-2 disables every joint; cycle CYCLES-1 commands
the disabled joints (ignored). Writes OUT/readback.json: per cycle the
position [rad], speed [rad/s] and torque [N m] each joint replied with to
its command (cycle CYCLES-2's come from the disable, whose command the
client makes itself and whose reply it does not return).
"""

import json
import os
import sys

import motor_driver.canmotorlib as lib

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "contrib", "actuators"))
from hil_plant import Plant  # noqa: E402  (the project's own helper, beside walk.py)

out, cycle_hz, cycles = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
# The plant zeroes at once; the client's 1.5 s pause for a real drive is a
# module setting, not its code.
lib.set_zero_sleep = 0.0
# The plant's ranges (bus.mit_*, docs/ACTUATORS.md), on a drive type whose
# readings the client does not mirror (AXIS_DIRECTION 1).
P, V, T, KP_MAX, KD_MAX = 12.5, 50.0, 400.0, 5000.0, 100.0
KP, KD = 2500.0, 60.0

plant = Plant(
    ["hil", "plant", "--profile", "mit", "--transport", "can:vxcan1",
     "--set", f"bus.cycle_hz={cycle_hz}", "--duration", str(cycles / cycle_hz),
     "--out", out, "--force"])

try:
    motors = []
    for j in range(1, 13):
        m = lib.CanMotorController("vxcan0", motor_id=j, motor_type="AK80_6_V2", socket_timeout=30)
        m.change_motor_constants(-P, P, -V, V, 0.0, KP_MAX, 0.0, KD_MAX, -T, T)
        motors.append(m)

    readback = []
    for k in range(cycles):
        row = []
        if k == 0:
            motors[0].send_rad_command(0.0, 0.0, KP, KD, 0.0)
            for m in motors:
                if m.enable_motor() is None:
                    sys.exit(f"joint {m.motor_id}: enable failed")
        for m in motors:
            if k == cycles - 2:
                state = m.disable_motor()
            else:
                state = m.send_rad_command(0.0, 0.0, KP, KD, 0.0)
            if state is None:
                sys.exit(f"cycle {k}, joint {m.motor_id}: no reply")
            row.append(list(state))
        readback.append(row)
except BaseException:
    # A client that fails leaves no plant waiting for it.
    plant.kill()
    raise
code = plant.finish(timeout=120)
with open(f"{out}/readback.json", "w") as f:
    json.dump({"cycles": readback}, f)
sys.exit(f"hil plant exited {code}" if code else 0)
