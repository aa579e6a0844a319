"""The emulator's real-time benchmark: the paper's 128 robots (set 9) plus
16 external nodes at speed 1, each node moving and sending one packet a tick
and reading what it hears, for SECONDS of wall clock. Prints and writes the
emulator's lag behind the wall clock (its --stats) and the nodes' traffic,
as one CSV row. A benchmark, not a test.

    python3 tests/net/bridge/lag_bench.py WAGGLE SOURCE_DIR SECONDS OUT.csv
"""

import json
import os
import re
import subprocess
import sys
import threading
import time

waggle, source, seconds, out = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4]
sys.path.insert(0, os.path.join(source, "net", "bridge", "clients"))
import waggle_radio as wr  # noqa: E402

ticks = int(seconds * 5)  # 200 ms ticks at speed 1
stats = out + ".emulator.json"
proc = subprocess.Popen([waggle, "emulate", os.path.join(source, "scenarios", "set9.ini"), "--ticks", str(ticks),
                         "--speed", "1", "--stats", stats, "--force", "-q"], stdout=subprocess.PIPE, text=True)
line = proc.stdout.readline()
port = int(re.search(r"on udp 127\.0\.0\.1:(\d+)", line).group(1))
counts = []


def node(k):
    # In the start region among the robots, 0.5 m apart.
    x, y = 8.0 + 0.5 * (k % 8), 5.0 + 1.0 * (k // 8)
    n = wr.Node(("127.0.0.1", port), x=x, y=y)
    sent = heard = refused = 0
    end = time.monotonic() + seconds - 1.0
    try:
        while time.monotonic() < end:
            n.move(x, y)
            _, r = n.send(wr.encode_packet(int(x / 0.2), int(y / 0.2), wr.EMPTY, 0, 1.0))
            refused += r
            sent += not r
            heard += len(n.receive(n.tick_ns / 1e9))
    finally:
        n.close()
    counts.append((sent, refused, heard))


threads = [threading.Thread(target=node, args=(k,)) for k in range(16)]
for t in threads:
    t.start()
for t in threads:
    t.join()
proc.wait()
print(proc.stdout.read().strip())
with open(stats) as f:
    st = json.load(f)
os.remove(stats)
lag = st["lag_ms"]
result = {"robots": 128, "external_nodes": 16, "speed": 1, "ticks": ticks, "wall_s": st["wall_s"],
          "simulated_s": st["simulated_s"], "lag_samples": lag["samples"], "lag_max_ms": lag["max"],
          "lag_mean_ms": lag["mean"], "lag_p50_ms": lag["p50"], "lag_p95_ms": lag["p95"], "lag_p99_ms": lag["p99"],
          "node_sends": sum(c[0] for c in counts), "node_sends_refused": sum(c[1] for c in counts),
          "node_frames_heard": sum(c[2] for c in counts), "datagrams": st["datagrams"],
          "frames_out": st["frames_out"], "cpus": os.cpu_count()}
with open(out, "w") as f:
    f.write(",".join(result) + "\n" + ",".join(str(v) for v in result.values()) + "\n")
lag = st["lag_ms"]
print("128 robots + 16 external nodes at real time for %.0f s: lag behind the wall clock max %.2f ms, "
      "p50 %.3f, p95 %.3f, p99 %.3f ms over %d event times; the nodes sent %d packets and heard %d"
      % (st["wall_s"], lag["max"], lag["p50"], lag["p95"], lag["p99"], lag["samples"], result["node_sends"],
         result["node_frames_heard"]))
