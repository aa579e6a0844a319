#!/usr/bin/env python3
"""An example robot on waggle's emulated radio: it wanders in a small square,
tells the others once a tick that it sees a block in the cell it stands on
(the paper's 6-byte packet), and prints the packets it hears.

    waggle emulate scenarios/set9.ini            # terminal 1: prints "on udp 127.0.0.1:PORT"
    python3 net/bridge/clients/example_robot.py 127.0.0.1:PORT   # terminal 2

Options: --x/--y (where it starts, m; default the middle of the paper's arena,
among the simulated robots), --seconds (how long it stays), --cell (the
arena's cell size, m, to name its cell in packets).
"""

import argparse
import math
import os
import random
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import waggle_radio as wr  # noqa: E402

STATES = {wr.UNKNOWN: "unknown", wr.EMPTY: "empty", wr.HAS_BLOCK: "has_block"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("emulator", help="HOST:PORT that waggle emulate printed")
    ap.add_argument("--x", type=float, default=12.0)
    ap.add_argument("--y", type=float, default=6.0)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--cell", type=float, default=0.2)
    a = ap.parse_args()
    host, port = a.emulator.rsplit(":", 1)
    x, y = a.x, a.y
    with wr.Node((host, int(port)), x=x, y=y) as node:
        tick = node.tick_ns / 1e9
        print("joined as node %d beside %d simulated robots; a tick is %g s" % (node.id, node.robots, tick))
        rng = random.Random(node.id)
        heading = rng.uniform(0, 2 * math.pi)
        end = time.monotonic() + a.seconds
        sent = heard = 0
        while time.monotonic() < end:
            # Wander: 0.1 m a tick, turning a little, kept within 1 m of the start.
            heading += rng.gauss(0, 0.3)
            x = min(max(x + 0.1 * math.cos(heading), a.x - 1), a.x + 1)
            y = min(max(y + 0.1 * math.sin(heading), a.y - 1), a.y + 1)
            node.move(x, y)
            cell = (int(x / a.cell), int(y / a.cell))
            _, refused = node.send(wr.encode_packet(cell[0], cell[1], wr.HAS_BLOCK, 1 + node.id % 255, 1.0))
            sent += 0 if refused else 1
            for f in node.receive(tick):
                p = wr.decode_packet(f.data)
                heard += 1
                if p is None:
                    print("t=%.1f s from %d: %d bytes, not a packet" % (f.arrived_ns / 1e9, f.sender, len(f.data)))
                else:
                    print("t=%.1f s from %d: cell (%d, %d) %s, block %d, tau %.2f%s" % (
                        f.arrived_ns / 1e9, f.sender, p[0], p[1], STATES[p[2]], p[3], p[4],
                        " (corrupted)" if f.corrupted else ""))
        print("sent %d packets, heard %d" % (sent, heard))


if __name__ == "__main__":
    main()
