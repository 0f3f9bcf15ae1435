"""Decodes a run's bus.log with cantools and the MIT profile's DBC (hil dbc
with bus.profile = "mit"): prints one JSON object with every command's
KP and KD (special frames left out), every reply's ID and P, in order,
and how many frames had an identifier the DBC does not know.

usage: mit_dbc.py DBC BUS_LOG
"""
import json
import sys

import cantools

db = cantools.database.load_file(sys.argv[1], strict=True)
out = {"kp": [], "kd": [], "reply_id": [], "reply_p": [], "lines": 0, "unknown": 0}
for line in open(sys.argv[2]):
    _, _, frame = line.split()
    ident, data = frame.split("#")
    data = bytes.fromhex(data)
    out["lines"] += 1
    try:
        msg = db.get_message_by_frame_id(int(ident, 16))
    except KeyError:
        out["unknown"] += 1  # an identifier no joint listens on
        continue
    if len(data) != msg.length:
        continue
    d = msg.decode(data)
    if msg.name == "MIT_REPLY":
        out["reply_id"].append(d["ID"])
        out["reply_p"].append(d["P"])
    elif data[:7] != b"\xff" * 7:
        out["kp"].append(d["KP"])
        out["kd"].append(d["KD"])
print(json.dumps(out))
