#!/usr/bin/env python3
"""Decodes the PDOs of a cia402 run's bus.log with the drives' EDS and the
canopen package's own PDO maps: one CSV row per mapped value.

    pdo_log.py BUS_LOG [--eds FILE] [--nodes 1-12] [--out FILE]

Each node is a canopen RemoteNode from the EDS on a canopen Network that
is connected to no bus (the log's frames go in by `Network.notify`, as
canopen's own listener passes them on); its PDO maps
start as the EDS's defaults (canopen's `read(from_od=True)`) and follow
the master's remapping in the log itself: every expedited SDO download to
the PDO parameters (1400h-1BFFh) is written into the node's dictionary
(and taken back if the drive aborts it) and the maps are read from it
again, as canopen's PDO save leaves them. A PDO frame reaches the map subscribed to
its COB-ID, and each of the map's variables is a row:

    t_s, node, pdo, index, name, value

(`pdo` as canopen names the map, e.g. TxPDO1; `t_s` the log's time; a
value as canopen decodes it, in the dictionary's units: counts, 0.1 %).
"""

import argparse
import csv
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
LINE = re.compile(r"^\((?P<t>[0-9.]+)\)\s+\S+\s+(?P<id>[0-9A-Fa-f]+)#(?P<data>[0-9A-Fa-f]*)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("bus_log", help="the run's bus.log (candump -l format)")
    ap.add_argument("--eds", default=os.path.join(HERE, "cia402.eds"), help="the drives' EDS (default: contrib/actuators/cia402.eds)")
    ap.add_argument("--nodes", default="1-12", help="the drives' node-IDs, e.g. 1-12 or 11,12,21,22 (default 1-12)")
    ap.add_argument("--out", help="the CSV (default: standard output)")
    a = ap.parse_args()

    import canopen

    network = canopen.Network()
    nodes = {}
    rows = []

    def on_pdo(pdo):
        for v in pdo.map:
            rows.append([pdo.pdo_node.node.id, pdo.name, f"{v.index:04X}h", v.name, v.raw])

    for node_id in parse_nodes(a.nodes):
        node = canopen.RemoteNode(node_id, a.eds)
        network.add_node(node)
        for maps in (node.tpdo, node.rpdo):
            maps.read(from_od=True)
            for pdo in maps.map.values():
                pdo.add_callback(on_pdo)
        nodes[node_id] = node
    # Per node, the SDO requests not yet answered, in order: (index, sub,
    # the value before) for a download to a PDO parameter, else None.
    asked = {node_id: [] for node_id in nodes}
    out = open(a.out, "w", newline="") if a.out else sys.stdout
    w = csv.writer(out)
    w.writerow(["t_s", "node", "pdo", "index", "name", "value"])
    with open(a.bus_log) as f:
        for n, line in enumerate(f, 1):
            m = LINE.match(line)
            if not m:
                sys.exit(f"pdo_log.py: {a.bus_log}:{n}: not a candump line: {line.strip()!r}")
            can_id, data = int(m["id"], 16), bytes.fromhex(m["data"])
            base, node_id = can_id & ~0x7F, can_id & 0x7F
            node = nodes.get(node_id)
            if node is None:
                continue
            if base == 0x600 and len(data) == 8:
                index, sub = int.from_bytes(data[1:3], "little"), data[3]
                req = None
                if data[0] & 0xE3 == 0x23 and 0x1400 <= index <= 0x1BFF:
                    # The drive takes requests in order: the new value holds
                    # for the frames after it, unless the answer aborts.
                    size = 4 - ((data[0] >> 2) & 3)
                    value = int.from_bytes(data[4:4 + size], "little")
                    req = (index, sub, remap(node, index, sub, value))
                asked[node_id].append(req)
                continue
            if base == 0x580 and len(data) == 8 and asked[node_id]:
                req = asked[node_id].pop(0)
                if req is not None and data[0] == 0x80:
                    remap(node, *req)
                continue
            network.notify(can_id, data, float(m["t"]))
            for r in rows:
                w.writerow([m["t"], *r])
            rows.clear()


def remap(node, index, sub, value):
    """A PDO parameter written: into the node's dictionary, its maps read
    from it again; the value it had."""
    obj = node.object_dictionary[index]
    var = obj[sub] if hasattr(obj, "subindices") else obj
    was = var.value if var.value is not None else var.default
    var.value = value
    maps = node.rpdo if index < 0x1800 else node.tpdo
    maps.read(from_od=True)
    return was


def parse_nodes(text):
    ids = []
    for part in text.split(","):
        lo, _, hi = part.strip().partition("-")
        ids += range(int(lo), int(hi or lo) + 1)
    return ids


if __name__ == "__main__":
    main()
