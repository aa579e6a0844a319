"""The Wireshark dissector (tools/wireshark/waggle.lua) on a capture waggle
writes: a 50-tick set 9 run with --pcap and --trace, read three ways.

    python3 wireshark_test.py WAGGLE SOURCE_DIR OUT_DIR

The capture's records are parsed here byte by byte (pcap file header, the
12-byte record header of net/trace.h, the 6-byte packet of robots/message.h);
tshark with the dissector must decode every record to the same sender, nodes
in reach, cell, state, reserved byte, block, pheromone byte and tau (byte / 255,
and byte / 10 with -o waggle.tau_encoding:tenths); and the link trace must
have, for every record, as many links from that sender at that send time as
the record says were offered (the last tick's, still in flight when the run
ends, at most as many). Exit 77 (skipped) without tshark; 0 when every
check holds, 1 with the first few mismatches otherwise.
"""

import csv
import glob
import os
import shutil
import struct
import subprocess
import sys
from collections import Counter

waggle, source, out_dir = sys.argv[1:4]
script = os.path.join(source, "tools", "wireshark", "waggle.lua")

tshark = shutil.which("tshark")
if tshark is None:
    print("skipped: no tshark (apt-get install tshark)")
    sys.exit(77)

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


shutil.rmtree(out_dir, ignore_errors=True)
os.makedirs(os.path.dirname(out_dir) or ".", exist_ok=True)
run = subprocess.run([waggle, "run", os.path.join(source, "scenarios", "set9.ini"), "--runs", "1",
                      "--ticks", "50", "--pcap", "tx.pcap", "--trace", "links.csv", "--out", out_dir],
                     capture_output=True, text=True)
if run.returncode != 0:
    print("waggle run failed (exit %d):\n%s%s" % (run.returncode, run.stdout, run.stderr))
    sys.exit(1)
pcaps = glob.glob(os.path.join(out_dir, "*", "run_000", "tx.pcap"))
if len(pcaps) != 1:
    print("expected one tx.pcap under %s, found %s" % (out_dir, pcaps))
    sys.exit(1)
pcap = pcaps[0]
trace = os.path.join(os.path.dirname(pcap), "links.csv")

# The capture, parsed independently of the dissector.
with open(pcap, "rb") as f:
    data = f.read()
magic, _major, _minor, _zone, _sigfigs, _snaplen, linktype = struct.unpack_from("<IHHiIII", data, 0)
check(magic == 0xA1B23C4D, "pcap magic is nanosecond little-endian (0x%08x)" % magic)
check(linktype == 147, "link type is USER0 (147), got %d" % linktype)
records = []
at = 24
while at < len(data):
    sec, nsec, caplen, wirelen = struct.unpack_from("<IIII", data, at)
    body = data[at + 16:at + 16 + caplen]
    at += 16 + caplen
    rmagic, version, length, sender, offered = struct.unpack_from("<BBHII", body, 0)
    records.append({"ns": sec * 10**9 + nsec, "caplen": caplen, "wirelen": wirelen, "magic": rmagic,
                    "version": version, "length": length, "sender": sender, "offered": offered,
                    "frame": body[12:]})
print("%d records" % len(records))
check(len(records) > 1000, "a 50-tick set 9 run transmits more than 1,000 frames")
check(all(r["magic"] == 0x57 and r["version"] == 1 for r in records), "every record has magic 0x57, version 1")
check(all(r["caplen"] == r["wirelen"] == 12 + r["length"] == 12 + len(r["frame"]) for r in records),
      "every record is 12 bytes of header and the frame its length field gives")
check(all(r["length"] == 6 for r in records), "every robot frame is the 6-byte packet")
senders = {r["sender"] for r in records}
check(len(senders) > 100, "more than 100 robots sent (%d)" % len(senders))
check(any(r["frame"][2] == 3 for r in records if len(r["frame"]) == 6), "some packets are block claims (state 3)")

# The link trace: a row per link offered, at the send time, from the sender.
links = Counter()
with open(trace, newline="") as f:
    for row in csv.DictReader(f):
        links[(int(row["time_ns"]), int(row["sender"]))] += 1
offered = Counter()
for r in records:
    if r["offered"] > 0:
        offered[(r["ns"], r["sender"])] += r["offered"]
# The last tick's frames are still in flight when the run ends (one tick of
# latency): only their losses at the send have rows.
last = max(r["ns"] for r in records)
check(len(links) > 0, "the link trace has rows")
check({k: v for k, v in links.items() if k[0] < last} == {k: v for k, v in offered.items() if k[0] < last},
      "each record's offered count is its sender's links in the trace at its send time")
check(all(k in offered and v <= offered[k] for k, v in links.items() if k[0] == last),
      "the last tick's trace rows are at most the links its records offered")

fields = ["frame.time_epoch", "waggle.magic", "waggle.version", "waggle.length", "waggle.sender",
          "waggle.offered", "waggle.cell_x", "waggle.cell_y", "waggle.state", "waggle.reserved",
          "waggle.block", "waggle.pheromone", "waggle.tau"]


def dissect(extra):
    cmd = [tshark, "-X", "lua_script:" + script, "-r", pcap, "-T", "fields", "-E", "separator=,"]
    for name in fields:
        cmd += ["-e", name]
    res = subprocess.run(cmd + extra, capture_output=True, text=True)
    if res.returncode != 0:
        print("tshark failed (exit %d): %s\n%s" % (res.returncode, " ".join(cmd + extra), res.stderr))
        sys.exit(1)
    # A dissector that fails to load makes tshark warn on stderr and print
    # empty waggle fields; both are failures.
    lua_errors = [line for line in res.stderr.splitlines() if "lua" in line.lower()]
    check(not lua_errors, "tshark loads the dissector without Lua errors %s" % lua_errors)
    return [line.split(",") for line in res.stdout.splitlines()]


def compare(rows, divisor, label):
    check(len(rows) == len(records), "%s: tshark decodes %d records (%d in the file)" % (label, len(rows), len(records)))
    bad = []
    for i, (row, r) in enumerate(zip(rows, records)):
        fr = r["frame"]
        want = {
            "waggle.magic": 0x57, "waggle.version": 1, "waggle.length": r["length"],
            "waggle.sender": r["sender"], "waggle.offered": r["offered"],
            "waggle.cell_x": fr[0], "waggle.cell_y": fr[1], "waggle.state": fr[2],
            "waggle.reserved": fr[3], "waggle.block": fr[4], "waggle.pheromone": fr[5],
        }
        got = dict(zip(fields, row))
        secs, _, frac = got["frame.time_epoch"].partition(".")
        ns = int(secs) * 10**9 + int((frac + "000000000")[:9])
        if ns != r["ns"]:
            bad.append("record %d: time %s, sent at %d ns" % (i, got["frame.time_epoch"], r["ns"]))
        for name, value in want.items():
            text = got.get(name, "")
            try:
                decoded = int(text, 0)
            except ValueError:
                decoded = None
            if decoded != value:
                bad.append("record %d: %s is %r, the bytes say %d" % (i, name, text, value))
        try:
            tau = float(got.get("waggle.tau", ""))
        except ValueError:
            tau = None
        if tau is None or abs(tau - fr[5] / divisor) > 1e-9:
            bad.append("record %d: waggle.tau is %r, byte %d / %g is %g" % (i, got.get("waggle.tau"), fr[5],
                                                                              divisor, fr[5] / divisor))
    check(not bad, "%s: every field of every record matches the bytes%s" % (
        label, "" if not bad else ":\n  " + "\n  ".join(bad[:10])))


compare(dissect([]), 255.0, "default tau encoding (byte / 255)")
compare(dissect(["-o", "waggle.tau_encoding:tenths"]), 10.0, "tau_encoding tenths (byte / 10)")

if failures:
    print("%d check(s) failed" % len(failures))
    sys.exit(1)
print("all checks passed")
