"""An independent reader of waggle's recording format, written from the
specification in src/experiment/recording.h alone (Python's standard
library: struct, zlib, json), checked against waggle's own reader.

    python3 read_recording.py WAGGLE SOURCE_DIR OUT_DIR

It records a short set 9 run, decodes every frame, and compares, for several
ticks, the robots, blocks, broadcasts, links, verdict counts and beliefs with
`waggle view REC --frame T` (waggle's reader, as JSON); the end frame with
the run's summary.json; and the sample frames with series.csv. Any
mismatch fails the test with what differs. Importable: decode(bytes) returns
the recording as dicts (other tests read recordings with it).
"""

import csv
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import zlib


class FormatError(Exception):
    pass


class Cursor:
    def __init__(self, data, where):
        self.b = data
        self.at = 0
        self.where = where

    def take(self, fmt):
        n = struct.calcsize(fmt)
        if self.at + n > len(self.b):
            raise FormatError("%s: payload ends at byte %d, %d more needed" % (self.where, self.at, n))
        v = struct.unpack_from(fmt, self.b, self.at)
        self.at += n
        return v if len(v) > 1 else v[0]

    def raw(self, n):
        if self.at + n > len(self.b):
            raise FormatError("%s: payload ends inside %d bytes" % (self.where, n))
        s = self.b[self.at:self.at + n]
        self.at += n
        return s

    def leb128(self):
        v, shift = 0, 0
        while True:
            byte = self.take("<B")
            v |= (byte & 0x7F) << shift
            if not byte & 0x80:
                return v
            shift += 7
            if shift > 63:
                raise FormatError(self.where + ": a LEB128 number longer than 64 bits")


def palette_bits(p):
    return 0 if p <= 1 else 1 if p <= 2 else 2 if p <= 4 else 4 if p <= 16 else 8


def read_links(c, robots):
    n = c.take("<I")
    if n == 0:
        return []
    form = c.take("<B")
    if form == 0:
        mask = c.raw((robots + 7) // 8)
        receivers = [r for r in range(robots) if mask[r // 8] >> (r % 8) & 1]
        if any(mask[r // 8] >> (r % 8) & 1 for r in range(robots, len(mask) * 8)):
            raise FormatError(c.where + ": the receiver mask names a robot beyond the swarm")
        if len(receivers) != n:
            raise FormatError("%s: the mask holds %d receivers, the count says %d" % (c.where, len(receivers), n))
    elif form == 1:
        receivers, r = [], 0
        for _ in range(n):
            r += c.leb128()
            receivers.append(r)
    else:
        raise FormatError("%s: receiver form %d" % (c.where, form))
    if any(r >= robots for r in receivers) or receivers != sorted(receivers):
        raise FormatError(c.where + ": receivers beyond the swarm or not ascending")
    p = c.take("<B")
    if p == 0:
        raise FormatError(c.where + ": an empty palette")
    palette = [c.take("<BB") for _ in range(p)]
    bits = palette_bits(p)
    packed = c.raw((n * bits + 7) // 8)
    links = []
    for i, r in enumerate(receivers):
        k = 0
        if bits:
            bit = i * bits
            k = packed[bit // 8] >> (bit % 8) & ((1 << bits) - 1)
        if k >= p:
            raise FormatError("%s: palette index %d of %d" % (c.where, k, p))
        links.append({"receiver": r, "verdict": palette[k][0], "flags": palette[k][1]})
    return links


def read_tick(c, h):
    t, blocks, inacc, n = c.take("<qQQI")
    if n != h["robots"]["count"]:
        raise FormatError("%s: %d robots, the header says %d" % (c.where, n, h["robots"]["count"]))
    robots = [dict(zip(("x", "y", "heading", "state", "carrying"), c.take("<fffBB"))) for _ in range(n)]
    nb = c.take("<H")
    if nb != h["arena"]["blocks"]:
        raise FormatError("%s: %d blocks, the header says %d" % (c.where, nb, h["arena"]["blocks"]))
    cells = [c.take("<i") for _ in range(nb)]
    nc = c.take("<I")
    broadcasts = []
    for _ in range(nc):
        sender, sent_ns, fl = c.take("<IqB")
        frame = c.raw(fl)
        travelling = c.take("<I")
        broadcasts.append({"sender": sender, "sent_ns": sent_ns, "bytes": frame, "travelling": travelling,
                           "links": read_links(c, n)})
    return {"tick": t, "blocks": blocks, "inaccuracies": inacc, "robots": robots, "block_cells": cells,
            "broadcasts": broadcasts}


def read_belief(c):
    t, robot, key, n = c.take("<qIBI")
    if key > 1:
        raise FormatError("%s: keyframe flag %d" % (c.where, key))
    cells = [dict(zip(("cell", "state", "block", "tau"), c.take("<IBBf"))) for _ in range(n)]
    return {"tick": t, "robot": robot, "keyframe": key == 1, "cells": cells}


def decode(data):
    """The recording in `data` (bytes): {"header", "ticks", "beliefs",
    "samples", "nodes", "end"}."""
    if data[:8] != b"WAGGLREC":
        raise FormatError("no WAGGLREC magic")
    version, hlen = struct.unpack_from("<II", data, 8)
    if version != 1:
        raise FormatError("format version %d" % version)
    h = json.loads(data[16:16 + hlen].decode("utf-8"))
    rec = {"header": h, "ticks": [], "beliefs": [], "samples": [], "nodes": [], "end": None}
    at = 16 + hlen
    while at < len(data):
        if rec["end"] is not None:
            raise FormatError("byte %d: a frame after the end frame" % at)
        if at + 5 > len(data):
            raise FormatError("byte %d: the file ends inside a frame's length" % at)
        length, ftype = struct.unpack_from("<IB", data, at)
        payload = data[at + 5:at + 5 + length]
        if len(payload) != length:
            raise FormatError("byte %d: a frame of %d bytes runs past the end" % (at, length))
        where = "frame at byte %d (type %d)" % (at, ftype)
        if ftype & 0x80:
            raw_len = struct.unpack_from("<I", payload, 0)[0]
            payload = zlib.decompress(payload[4:])
            if len(payload) != raw_len:
                raise FormatError("%s: inflates to %d bytes, not %d" % (where, len(payload), raw_len))
            ftype &= 0x7F
        c = Cursor(payload, where)
        if ftype == 1:
            rec["ticks"].append(read_tick(c, h))
        elif ftype == 2:
            rec["beliefs"].append(read_belief(c))
        elif ftype == 3:
            t, n = c.take("<qI")
            rec["samples"].append({"tick": t, "values": [c.take("<Q") for _ in range(n)]})
        elif ftype == 4:
            rec["end"] = dict(zip(("blocks", "inaccuracies", "hash", "ticks"), c.take("<QQQq")))
        elif ftype == 5:
            t, n = c.take("<qI")
            rec["nodes"].append({"tick": t, "nodes": [dict(zip(("id", "x", "y"), c.take("<Iff"))) for _ in range(n)]})
        else:
            raise FormatError("%s: unknown frame type" % where)
        if c.at != len(payload):
            raise FormatError("%s: %d bytes left over" % (where, len(payload) - c.at))
        at += 5 + length
    if rec["end"] is None:
        raise FormatError("no end frame")
    return rec


def verdict_name(h, code):
    if code >= h["verdict_lost_base"]:
        return "lost:" + h["stages"][code - h["verdict_lost_base"]]
    return h["verdicts"][code]


def beliefs_at(rec, robot, tick):
    """Robot's beliefs at `tick`, from its keyframes and changes, tau decayed:
    sorted [cell, state, block, tau]."""
    keep = 1.0 - rec["header"]["memory"]["rho"]
    cells = {}
    for b in rec["beliefs"]:
        if b["robot"] != robot:
            continue
        if b["tick"] > tick:
            break
        if b["keyframe"]:
            cells = {}
        for c in b["cells"]:
            if c["state"] == 0:
                cells.pop(c["cell"], None)
            else:
                cells[c["cell"]] = (c["state"], c["block"], c["tau"], b["tick"])
    return [[k, s, blk, tau * keep ** (tick - t)] for k, (s, blk, tau, t) in sorted(cells.items())]


failures = 0


def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures += 1


def main():
    waggle, source, out = sys.argv[1:4]
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    ticks = 300
    subprocess.run([waggle, "run", os.path.join(source, "scenarios", "set9.ini"), "--runs", "1", "--ticks",
                    str(ticks), "--record", "rec.wgr", "--record-beliefs", "0", "--out", out],
                   check=True, stdout=subprocess.DEVNULL)
    run_dir = os.path.join(out, "set9", "run_000")
    path = os.path.join(run_dir, "rec.wgr")
    with open(path, "rb") as f:
        rec = decode(f.read())
    h = rec["header"]
    every = h["record_every"]
    cols, rows = h["arena"]["cols"], h["arena"]["rows"]
    robots, blocks = h["robots"]["count"], h["arena"]["blocks"]
    check([f["tick"] for f in rec["ticks"]] == list(range(0, ticks + 1, every)),
          "tick frames at 0, %d, ... %d" % (every, ticks))
    check(h["belief_robot"] == 0 and h["belief_robots"] == [0] and h["resolve_ticks"] >= 1,
          "the header names the belief robots and resolve_ticks")

    # Each frame on its own: states in the table, cells in the grid, carried
    # blocks off the grid, positions in the arena, links to robots.
    bad = []
    for f in rec["ticks"]:
        for i, r in enumerate(f["robots"]):
            if not (0 <= r["x"] <= h["arena"]["width_m"] and 0 <= r["y"] <= h["arena"]["height_m"]):
                bad.append("tick %d robot %d at (%g, %g), outside the arena" % (f["tick"], i, r["x"], r["y"]))
            if r["state"] >= len(h["states"]) or r["carrying"] > blocks:
                bad.append("tick %d robot %d: state %d, block %d" % (f["tick"], i, r["state"], r["carrying"]))
            if r["carrying"] and f["block_cells"][r["carrying"] - 1] != -1:
                bad.append("tick %d: robot %d carries block %d, which lies on a cell" % (f["tick"], i, r["carrying"]))
        for cell in f["block_cells"]:
            if not -1 <= cell < cols * rows:
                bad.append("tick %d: block cell %d" % (f["tick"], cell))
        for b in f["broadcasts"]:
            if b["sent_ns"] // (h["tick_ms"] * 1000000) != f["tick"] - 1:
                bad.append("tick %d: a broadcast sent at %d ns, not in tick %d" % (f["tick"], b["sent_ns"], f["tick"] - 1))
            for ln in b["links"]:
                if ln["flags"] > 7 or not (ln["verdict"] < len(h["verdicts"]) or
                                           0 <= ln["verdict"] - h["verdict_lost_base"] < len(h["stages"])):
                    bad.append("tick %d: link verdict %d flags %d" % (f["tick"], ln["verdict"], ln["flags"]))
    check(not bad, "every tick frame is consistent%s" % ("" if not bad else ": " + "; ".join(bad[:5])))

    # Against waggle's own reader, frame by frame.
    for t in (0, 5, 100, 150, 295, ticks):
        got = json.loads(subprocess.run([waggle, "view", path, "--frame", str(t)], check=True,
                                        capture_output=True, text=True).stdout)
        f = next(x for x in rec["ticks"] if x["tick"] >= t)
        verdicts = {}
        for b in f["broadcasts"]:
            for ln in b["links"]:
                name = verdict_name(h, ln["verdict"])
                verdicts[name] = verdicts.get(name, 0) + 1
        mine = {"tick": f["tick"], "blocks": f["blocks"], "inaccuracies": f["inaccuracies"],
                "robots": len(f["robots"]), "broadcasts": len(f["broadcasts"]),
                "links": sum(len(b["links"]) for b in f["broadcasts"]), "verdicts": verdicts}
        theirs = {k: got[k] for k in mine}
        check(mine == theirs, "tick %d: %s%s" % (t, json.dumps(mine, sort_keys=True),
                                                  "" if mine == theirs else " but waggle reads " +
                                                  json.dumps(theirs, sort_keys=True)))
        mb = beliefs_at(rec, 0, f["tick"])
        same = len(mb) == len(got["beliefs"]) and all(
            a[:3] == b[:3] and math.isclose(a[3], b[3], rel_tol=1e-9, abs_tol=1e-12) for a, b in zip(mb, got["beliefs"]))
        check(same, "tick %d: robot 0's %d believed cells as waggle reads them (%d)" % (t, len(mb), len(got["beliefs"])))
    check(any(f["broadcasts"] and any(b["links"] for b in f["broadcasts"]) for f in rec["ticks"]),
          "the recording holds links to compare")

    # The end frame against the run's summary; the samples against series.csv.
    with open(os.path.join(run_dir, "summary.json")) as fh:
        summary = json.load(fh)
    end = rec["end"]
    check(end["blocks"] == summary["blocks"] and end["inaccuracies"] == summary["inaccuracies"] and
          "%016x" % end["hash"] == summary["outcome_hash"] and end["ticks"] == ticks,
          "the end frame %s matches summary.json (B %d, I %d, hash %s)" %
          (end, summary["blocks"], summary["inaccuracies"], summary["outcome_hash"]))
    # The last tick's broadcasts: every link listed (none travelling), those
    # still in flight at the end flagged (bit 2) and as many as the medium's.
    last = rec["ticks"][-1]
    in_flight = sum(1 for f in rec["ticks"] for b in f["broadcasts"] for ln in b["links"] if ln["flags"] & 4)
    check(last["broadcasts"] and all(b["travelling"] == 0 for b in last["broadcasts"]) and
          in_flight == summary["medium"]["in_flight"] and in_flight > 0,
          "the last frame lists its %d broadcasts' links, %d of them in flight at the end (summary: %d)" %
          (len(last["broadcasts"]), in_flight, summary["medium"]["in_flight"]))
    check(last["blocks"] == end["blocks"] and last["inaccuracies"] == end["inaccuracies"],
          "the last tick frame's counters are the end frame's")
    with open(os.path.join(run_dir, "series.csv")) as fh:
        series = list(csv.DictReader(fh))
    fields = h["series_fields"]
    check(len(rec["samples"]) == len(series) and all(
        [int(row[k]) for k in fields] == s["values"] and int(row["tick"]) == s["tick"]
        for row, s in zip(series, rec["samples"])), "%d sample frames equal series.csv's rows" % len(series))
    print("%d failures" % failures)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
