"""waggle emulate end to end, with external nodes written in Python
(net/bridge/clients/waggle_radio.py).

    python3 emulate_test.py WAGGLE SOURCE_DIR OUT_DIR CASE

CASE is one of:
  loss     two nodes 1 m apart exchange 10,000 frames through
           range(2) | bernoulli(0.3) | delay(const, 100ms): the loss ratio is
           within 3 standard errors of 0.3, every frame arrives exactly 100 ms
           of simulated time after its send, and on the wall clock within
           PACING_TOLERANCE_MS of 100 ms / speed (99% of frames; every frame
           within that plus the lag the emulator reports); moved 3 m apart, they hear
           nothing
  mixed    a node inside set 9's swarm of 128 robots hears their packets
           (decoded with the paper's codec), and its own frames reach them:
           the robots' counters show them rejected as malformed; the link
           trace names the node
  garbage  wrong version, short, long, unknown node and a flood of 100,000
           datagrams a second for 2 s are refused and counted; the run keeps
           its pace and ends normally
  view     --view serves the viewer's page beside the bridge (its feed telling
           the run's speed); a node hears the robots meanwhile; at the run's
           end the figures and --stats come at once ("1 node joined"), the
           page stays until Ctrl-C, which then reports no interruption
Exit status 0 when every check holds; each check is printed.
"""

import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import threading
import time

waggle, source, out_dir, case = sys.argv[1:5]
sys.path.insert(0, os.path.join(source, "net", "bridge", "clients"))
import waggle_radio as wr  # noqa: E402
sys.path.insert(0, os.path.join(source, "tests", "cli"))
sys.path.insert(0, os.path.join(source, "tests", "experiment"))
from ws_client import ws_messages  # noqa: E402
import read_recording  # noqa: E402

# How far a frame's wall-clock arrival may stray from its simulated latency
# divided by the speed (a shared 2-core machine, other tests running).
PACING_TOLERANCE_MS = 30.0

os.makedirs(out_dir, exist_ok=True)
failures = 0


def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures += 1


def start(scenario, *extra):
    stats = os.path.join(out_dir, case + "_stats.json")
    if os.path.exists(stats):
        os.remove(stats)
    proc = subprocess.Popen([waggle, "emulate", os.path.join(source, "scenarios", scenario), "--stats", stats] + list(extra),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    line = proc.stdout.readline()
    m = re.search(r"on udp (127\.0\.0\.1):(\d+)", line)
    if not m:
        proc.kill()
        print(line + proc.stdout.read())
        sys.exit(1)
    print(line.strip(), flush=True)
    return proc, ("127.0.0.1", int(m.group(2))), stats


def finish(proc, stats, interrupt=True):
    if interrupt:
        proc.send_signal(signal.SIGINT)
    rest = proc.communicate(timeout=120)[0]
    print(rest.strip(), flush=True)
    with open(stats) as f:
        return proc.returncode, json.load(f)


def loss():
    speed = 5.0
    proc, addr, stats = start("silent.ini", "--speed", str(speed), "--ticks", "30000",
                              "--set", "run.tick_ms=10",
                              "--set", "channel.spec=range(2) | bernoulli(0.3) | delay(const, 100ms)")
    check(addr[0] == "127.0.0.1", "the emulator listens on loopback")
    a = wr.Node(addr, x=5.0, y=5.0)
    b = wr.Node(addr, x=6.0, y=5.0)
    check(a.robots == 0 and a.tick_ns == 10_000_000, "silent robots are not on the radio; ticks of 10 ms")
    sent = {}  # sequence -> (stamp ns, wall time of the SENT reply)
    got = {}   # sequence -> (arrived ns, wall time of reception)
    # b listens on a thread of its own, so a frame is timed when it arrives.
    listening = [True]

    def listen():
        while listening[0]:
            for f in b.receive(0.05):
                got[struct.unpack("<I", f.data)[0]] = (f.arrived_ns, f.read_at)

    listener = threading.Thread(target=listen)
    listener.start()
    seq = 0
    slot = a.tick_ns
    last_stamp = -slot
    while seq < 10000:
        stamp, refused = a.send(struct.pack("<I", seq))
        now = time.monotonic()
        if refused:
            time.sleep(0.0005)
            continue
        sent[seq] = (stamp, now)
        seq += 1
        # The next slot begins at most one slot of simulated time later.
        wait = (slot - (stamp % slot)) / 1e9 / speed
        time.sleep(max(0.0, wait))
    time.sleep(1.0)
    listening[0] = False
    listener.join()
    n = len(sent)
    ratio = 1.0 - len(got) / n
    se = (0.3 * 0.7 / n) ** 0.5
    check(abs(ratio - 0.3) <= 3 * se, "loss ratio %.4f within 3 standard errors (%.4f) of 0.3 over %d frames"
          % (ratio, 3 * se, n))
    sim_lat = {s: got[s][0] - sent[s][0] for s in got}
    check(all(v == 100_000_000 for v in sim_lat.values()),
          "every frame arrives 100 ms of simulated time after its send (%d frames)" % len(sim_lat))
    wall_err = sorted(abs((got[s][1] - sent[s][1]) * 1000.0 - 100.0 / speed) for s in got)
    worst, p99 = wall_err[-1], wall_err[int(0.99 * (len(wall_err) - 1))]
    # Moved 3 m apart: nothing.
    b.move(8.0, 5.0)
    time.sleep(0.05)
    b.receive(0.3)
    quiet = 0
    for i in range(100):
        stamp, refused = a.send(struct.pack("<I", 10**6 + i))
        quiet += 0 if refused else 1
        time.sleep(slot / 1e9 / speed)
    heard = b.receive(0.5)
    check(quiet > 50 and len(heard) == 0, "3 m apart, %d frames sent, %d heard" % (quiet, len(heard)))
    a.close()
    b.close()
    rc, st = finish(proc, stats)
    check(rc == 130, "an interrupt ends the emulator with 130 (got %d)" % rc)
    check(st["nodes_joined"] == 2 and st["refused_total"] == 0, "two nodes joined, nothing refused")
    print("lag: " + json.dumps(st["lag_ms"]))
    # The pacing promise: a frame is late on the wall clock by no more than
    # the tolerance plus the lag the emulator itself reports. A descheduled
    # emulator on a shared machine shows up in its lag figures, not as a
    # silent error; the tolerance covers the Python side and the loopback.
    lag_max = st["lag_ms"]["max"]
    print("wall-clock latency error: p99 %.2f ms, max %.2f ms (tolerance %.0f ms + reported lag max %.2f ms)"
          % (p99, worst, PACING_TOLERANCE_MS, lag_max))
    check(p99 <= PACING_TOLERANCE_MS, "99%% of wall-clock latencies are 100 ms / %g = %.0f ms within %.0f ms (p99 error %.2f)"
          % (speed, 100.0 / speed, PACING_TOLERANCE_MS, p99))
    check(worst <= PACING_TOLERANCE_MS + lag_max,
          "every wall-clock latency is within %.0f ms plus the reported lag (max error %.2f, lag max %.2f)"
          % (PACING_TOLERANCE_MS, worst, lag_max))


def mixed():
    speed = 5.0
    trace = os.path.join(out_dir, "mixed_trace.csv")
    if os.path.exists(trace):  # emulate replaces an existing file only with --force
        os.remove(trace)
    proc, addr, stats = start("set9.ini", "--speed", str(speed), "--ticks", "200", "--seed", "3", "--trace", trace)
    # The start region's middle: the swarm is all around.
    node = wr.Node(addr, x=12.0, y=6.0)
    check(node.id == 128 and node.robots == 128, "the node is the next id after 128 robots (%d)" % node.id)
    heard, decoded, sent = [], 0, 0
    t_end = time.monotonic() + 5.0
    while time.monotonic() < t_end:
        # A frame the robots' codec refuses: state 0.
        stamp, refused = node.send(bytes([1, 1, 0, 0, 0, 255]))
        sent += 0 if refused else 1
        for f in node.receive(0.04):
            heard.append(f)
            if wr.decode_packet(f.data) is not None and f.sender < 128:
                decoded += 1
    check(len(heard) > 0 and decoded == len(heard),
          "heard %d robot packets, %d decoded by the paper's codec" % (len(heard), decoded))
    node.close()
    rc, st = finish(proc, stats, interrupt=False)
    check(rc == 0, "the run ends by itself (exit %d)" % rc)
    with open(trace) as f:
        rows = [line.split(",") for line in f.read().splitlines()[1:]]
    from_node = [r for r in rows if r[1] == "128"]
    to_node = [r for r in rows if r[2] == "128" and r[3] == "delivered"]
    check(len(from_node) > 0 and all(int(r[2]) < 128 for r in from_node) and len(to_node) >= len(heard),
          "the trace names node 128: %d links from it, %d deliveries to it (it heard %d)"
          % (len(from_node), len(to_node), len(heard)))
    check(sent > 0 and st["run"]["rejected_malformed"] > 0,
          "%d frames sent into the swarm; the robots rejected %d as malformed (robots never send one)"
          % (sent, st["run"]["rejected_malformed"]))


def garbage():
    speed = 2.0
    proc, addr, stats = start("set9.ini", "--speed", str(speed), "--ticks", "50")
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.connect(addr)
    s.settimeout(2.0)

    def error_of(d):
        s.send(d)
        r = s.recv(2048)
        return r[3], r[8], r[9:].decode()

    cases = {"bad version": b"WG\x02\x04" + bytes(4), "short": b"WG\x01", "long": wr.header(wr.BYE, 5) + b"x",
             "unknown node": wr.header(wr.MOVE, 999) + struct.pack("<dd", 1, 1),
             "unknown type": wr.header(77, 0), "bad magic": b"hello"}
    want = {"bad version": 2, "short": 3, "long": 4, "unknown node": 6, "unknown type": 5, "bad magic": 1}
    for name, d in cases.items():
        kind, code, text = error_of(d)
        check(kind == wr.ERROR and code == want[name], "%s: ERROR %s (%s)" % (name, wr.ERRORS.get(code), text))
    # A flood: 100,000 datagrams a second for 2 s, the odd one valid.
    flood = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    flood.connect(addr)
    junk = b"WG\x01\x03" + bytes(40)
    t0 = time.monotonic()
    n = 0
    while time.monotonic() - t0 < 2.0:
        for _ in range(1000):
            try:
                flood.send(junk)
                n += 1
            except OSError:
                pass
        ahead = n / 100000.0 - (time.monotonic() - t0)
        if ahead > 0:
            time.sleep(ahead)
    rate = n / (time.monotonic() - t0)
    print("flood: %d datagrams, %.0f a second" % (n, rate), flush=True)
    rc, st = finish(proc, stats, interrupt=False)
    check(rc == 0, "the run ends by itself after the flood (exit %d)" % rc)
    check(st["refused_total"] >= 6 and st["datagrams"] >= st["refused_total"],
          "%d of %d datagrams refused and counted" % (st["refused_total"], st["datagrams"]))
    check(st["error_replies"] <= 100 * (st["wall_s"] + 1), "error replies rate-limited (%d replies, %d suppressed)"
          % (st["error_replies"], st["error_replies_suppressed"]))
    check(st["lag_ms"]["p99"] < 50.0, "the run kept its pace: lag p99 %.2f ms, max %.2f ms"
          % (st["lag_ms"]["p99"], st["lag_ms"]["max"]))


def view():
    proc, addr, stats = start("set9.ini", "--speed", "5", "--ticks", "100", "--view")
    line = proc.stdout.readline()
    m = re.search(r"shown at (http://127\.0\.0\.1:(\d+)/)", line)
    check(m is not None, "--view serves the page on loopback: " + line.strip())
    import urllib.request
    page = urllib.request.urlopen(m.group(1), timeout=10).read().decode()
    check("<canvas" in page, "the page is the viewer")
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(iter(proc.stdout.readline, "")), daemon=True)
    reader.start()
    node = wr.Node(addr, x=12.0, y=6.0)
    heard = 0
    t_end = time.monotonic() + 2.0
    while time.monotonic() < t_end:
        node.send(wr.encode_packet(60, 30, wr.HAS_BLOCK, 200, 1.0))
        heard += len(node.receive(0.04))
    node.close()
    check(heard > 0, "a node beside a watched run hears the robots (%d frames)" % heard)
    time.sleep(5.0)  # the run (20 s simulated at 5x) ends; the page stays served
    check(proc.poll() is None, "the page outlives the run")
    out = "".join(lines)
    # At the run's end, as waggle view --live: it says so, and the figures
    # and --stats are there without Ctrl-C.
    check("waggle emulate: the run ended; the page stays served at " + m.group(1) in out,
          "at the run's end it says the page stays served")
    check(re.search(r"emulate: \d+ datagrams .*, 1 node joined,", out) is not None and "run: B " in out,
          "the figures are printed at the run's end, one node in the singular")
    check(os.path.exists(stats), "--stats is written at the run's end")
    # The feed, read after the run's end: its first message tells the page
    # the run's pace, and the recording draws the node where it stood.
    msgs = ws_messages("127.0.0.1", int(m.group(2)))
    check(msgs and msgs[0] == (1, b'{"live":true,"speed":5}'), "the live feed starts with the run's speed: %r" %
          (msgs[0] if msgs else None,))
    rec = read_recording.decode(b"".join(d for op, d in msgs if op == 2))
    nodes = [n for f in rec["nodes"] for n in f["nodes"]]
    check(len(rec["nodes"]) > 5 and all(n["id"] == 128 and n["x"] == 12.0 and n["y"] == 6.0 for n in nodes),
          "the recording holds the external node 128 at (12, 6) in %d nodes frames" % len(rec["nodes"]))
    ticks = {f["tick"] for f in rec["ticks"]}
    check(all(f["tick"] in ticks for f in rec["nodes"]), "each nodes frame is a recorded tick's")
    proc.send_signal(signal.SIGINT)
    rc = proc.wait(timeout=120)
    reader.join(timeout=5)
    out = "".join(lines)
    print(out.strip(), flush=True)
    check(rc == 0, "Ctrl-C after the run's end stops the server; the run had finished (exit %d)" % rc)
    check("interrupted" not in out and "stopping the server (the run had ended)" in out,
          "Ctrl-C after the run's end does not report the run interrupted")
    check(out.count("datagrams") == 1, "the figures are printed once")
    with open(stats) as f:
        st = json.load(f)
    check(st["run"]["sent"] > 0 and st["nodes_joined"] == 1, "the run's totals and the bridge's figures are written")


{"loss": loss, "mixed": mixed, "garbage": garbage, "view": view}[case]()
sys.exit(1 if failures else 0)
