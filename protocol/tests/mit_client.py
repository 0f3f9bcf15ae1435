"""Drives the MIT-protocol client from PyPI (mini-cheetah-motor-driver-socketcan,
motor_driver.canmotorlib, unchanged) against frames written by hil's
protocol::mit: its socket I/O alone is replaced by a list of frames, so what
it sends and what it decodes are its own code's.

usage: mit_client.py CASES.json  -> prints JSON: for each case the bytes the
client sent and the state it decoded from hil's reply.

CASES.json: {"motor_type": "...", "cases": [{"command": [p, v, kp, kd, t],
"reply": "hex of hil's 6-byte reply"}]}
"""

import contextlib
import io
import json
import sys

import motor_driver.canmotorlib as lib

spec = json.load(open(sys.argv[1]))
with contextlib.redirect_stdout(io.StringIO()):
    # No CAN socket on this machine: the client prints its error and goes on.
    motor = lib.CanMotorController("vcan0", motor_id=1, motor_type=spec["motor_type"])
sent = []
pending = []
motor._send_can_frame = lambda data: sent.append(bytes(data))
motor._recv_can_frame = lambda: (1, len(pending[0]), pending.pop(0))
out = []
for case in spec["cases"]:
    sent.clear()
    pending.append(bytes.fromhex(case["reply"]))
    with contextlib.redirect_stdout(io.StringIO()):
        p, v, t = motor.send_rad_command(*case["command"])
    out.append({"sent": [s.hex() for s in sent], "state": [p, v, t]})
for name in ["enable_motor", "disable_motor", "set_zero_position"]:
    sent.clear()
    pending[:] = [bytes.fromhex(spec["cases"][0]["reply"])] * 3
    lib.set_zero_sleep = 0.0
    with contextlib.redirect_stdout(io.StringIO()):
        getattr(motor, name)()
    out.append({"call": name, "sent": [s.hex() for s in sent]})
print(json.dumps(out))
