#!/usr/bin/env python3
"""A CANopen master's view of a run's bus.log, by the `canopen` package.

usage: canopen_listen.py BUS_LOG

Feeds every logged frame to a canopen.Network that knows a remote node for
every node-id 1..127 (each with its NMT state machine, heartbeat consumer,
EMCY consumer and SDO client, subscribed by the package itself) and an LSS
master. Reports NMT commands (frames the package dispatches to the NMT
command handlers on 0x000: a node's state machine moving), EMCY messages,
SDO and LSS responses, and the NMT state each node's heartbeats left it in.
Exits 1 when the traffic commands any node, carries an EMCY, SDO or LSS
frame, or a heartbeat with a state CiA 301 does not define.
"""
import sys

import canopen
from canopen.nmt import NMT_STATES

SENTINEL = 96  # STANDBY: no command of the walk's traffic may move a node from it


def main():
    network = canopen.Network()
    nodes = {}
    for node_id in range(1, 128):
        node = canopen.RemoteNode(node_id, canopen.ObjectDictionary())
        network.add_node(node)
        node.nmt._state = SENTINEL
        nodes[node_id] = node
    nmt_commands = []
    network.subscribe(0x000, lambda can_id, data, ts: nmt_commands.append((ts, bytes(data))))
    bad_states = []
    for node_id, node in nodes.items():
        node.nmt.add_heartbeat_callback(
            lambda state, n=node_id: state in NMT_STATES or bad_states.append((n, state))
        )
    frames = 0
    with open(sys.argv[1]) as f:
        for line in f:
            ts, _iface, frame = line.split()
            ident, data = frame.split("#")
            network.notify(int(ident, 16), bytearray.fromhex(data), float(ts.strip("()")))
            frames += 1
    failures = []
    if nmt_commands:
        failures.append(f"{len(nmt_commands)} NMT commands, first {nmt_commands[0]}")
    # A command may also have moved a node without our subscription seeing it.
    heard = {n: node for n, node in nodes.items() if node.nmt.timestamp is not None}
    moved = [n for n, node in nodes.items() if n not in heard and node.nmt._state != SENTINEL]
    if moved:
        failures.append(f"NMT state of silent nodes {moved} changed")
    emcy = {n: len(node.emcy.log) for n, node in nodes.items() if node.emcy.log}
    if emcy:
        failures.append(f"EMCY messages from nodes {emcy}")
    sdo = [n for n, node in nodes.items() if not node.sdo.responses.empty()]
    if sdo:
        failures.append(f"SDO responses from nodes {sdo}")
    if not network.lss.responses.empty():
        failures.append("LSS responses")
    if bad_states:
        failures.append(f"heartbeats with undefined NMT states {bad_states[:5]}")
    print(f"canopen: {frames} frames, 0x000 frames {len(nmt_commands)}")
    for n, node in heard.items():
        print(f"canopen: node {n} heartbeat, NMT state {node.nmt.state}")
    for m in failures:
        print(f"FAIL: {m}")
    print("canopen: no NMT command, EMCY, SDO or LSS traffic" if not failures else "canopen: FAILED")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
