#!/usr/bin/env python3
"""Turns FORDYCA's per-interval metrics into rows of waggle's runs.csv.

  convert.py --row --condition C --run K --seed S RUN_DIR
      prints one runs.csv row (no header) for the FORDYCA output folder
      RUN_DIR (the output_root/output_dir of one simulation).
  convert.py --collect RUNS_DIR --out RESULT_DIR
      reads every CONDITION-seedN.row in RUNS_DIR (written by run.sh), checks
      it against the metrics beside it, and writes RESULT_DIR/runs.csv and
      RESULT_DIR/blocks_over_time.csv, the two files `waggle claims` reads.

Columns (waggle's runs.csv; waggle's own statistics columns stay empty):
  B  blocks collected: cum_collected of the last row of
     metrics/block-transport.csv (FORDYCA's transport collector counts every
     block dropped in the nest).
  I  inaccuracies as FORDYCA reports them, the quantity the paper's Table 3
     most plausibly shows (waggle's results/paper/inaccuracy_units.md): the
     last row of the perception metrics, ST_EMPTY + ST_HAS_BLOCK +
     ST_HAS_CACHE. At ace84533 (perception-world-model.csv) a row is the sum,
     over the interval's ticks and all robots, of each robot's cumulative
     count of wrong known cells in view, divided by the ticks elapsed; the
     last row is about T / 50, T the swarm's run total (waggle's I is T).
     At 65f9cedf the cum_avg_* columns of the same file are used, also about
     T / 50.
     waggle's runs table holds integer counts, so I is that value rounded
     to the nearest integer (the values are in the hundreds or more); the
     unrounded value is kept in fordyca_metrics.csv.
  P  B / I (nan when I = 0), as waggle defines it.
--collect also writes RESULT_DIR/conditions.csv (per condition: runs, B and
FORDYCA's unrounded I, each mean with its 95% Student-t interval) and
RESULT_DIR/fordyca_metrics.csv: per run the ticks,
B, the unrounded I and its ST_EMPTY / ST_HAS_BLOCK parts.
Every FORDYCA file uses ';' as separator and ends each line with one.
"""

import argparse
import csv
import glob
import math
import os
import sys

RUNS_COLUMNS = [
    "condition", "run", "seed", "B", "I", "P", "sent", "nothing_to_send", "received",
    "discarded_receive", "integrated", "rejected_stale", "rejected_malformed",
    "rejected_min_tau", "medium_delivered", "medium_lost", "events", "outcome_hash",
]
CONDITION_ORDER = ["set%d" % k for k in range(1, 10)] + ["rcs", "crw", "silent"]


def read_fordyca_csv(path):
    """Rows of a FORDYCA metrics file as dicts (values as strings)."""
    with open(path) as f:
        lines = [l.rstrip("\n") for l in f if l.strip()]
    if not lines:
        sys.exit("convert.py: '%s' is empty" % path)
    header = [h for h in lines[0].split(";")]
    rows = []
    for line in lines[1:]:
        fields = line.split(";")
        rows.append(dict(zip(header, fields)))
    return header, rows


def metrics_file(run_dir, names):
    for n in names:
        p = os.path.join(run_dir, "metrics", n)
        if os.path.exists(p):
            return p
    sys.exit("convert.py: none of %s in %s/metrics" % (", ".join(names), run_dir))


def blocks_series(run_dir):
    """[(tick, cumulative blocks)] at the end of each interval.

    The clock column is the number of ticks run when the row was written
    (1000, 2000, ...).
    """
    _, rows = read_fordyca_csv(metrics_file(run_dir, ["block-transport.csv"]))
    return [(int(r["clock"]), int(float(r["cum_collected"]))) for r in rows]


def inaccuracies(run_dir, ticks):
    """FORDYCA's reported inaccuracies in the last row, by cell state."""
    path = metrics_file(run_dir, ["perception-world-model.csv", "perception-mdpo.csv"])
    header, rows = read_fordyca_csv(path)
    states = ["ST_EMPTY", "ST_HAS_BLOCK", "ST_HAS_CACHE"]
    if "ST_EMPTY_inaccuracies" in header:
        cols = [s + "_inaccuracies" for s in states]
    elif "cum_avg_ST_EMPTY_inaccuracies" in header:
        cols = ["cum_avg_" + s + "_inaccuracies" for s in states]
    else:
        sys.exit("convert.py: no inaccuracy columns in %s" % path)
    if not rows:
        return {s: 0.0 for s in states}
    last = rows[-1]
    if int(last["clock"]) != ticks:
        sys.exit("convert.py: the last row of %s is at tick %s, not %d"
                 % (path, last["clock"], ticks))
    parts = {}
    for st, c in zip(states, cols):
        v = float(last.get(c, "0") or 0)
        parts[st] = 0.0 if math.isnan(v) else v
    return parts


def number(v):
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        return repr(v) if v != int(v) else str(int(v))
    return str(v)


def row_for(condition, run, seed, run_dir):
    series = blocks_series(run_dir)
    if not series:
        sys.exit("convert.py: %s has no block-transport rows" % run_dir)
    ticks, b = series[-1]
    parts = inaccuracies(run_dir, ticks)
    i = int(round(sum(parts.values())))
    p = b / i if i > 0 else float("nan")
    values = {"condition": condition, "run": run, "seed": seed, "B": b, "I": i, "P": p}
    row = [number(values[c]) if c in values else "" for c in RUNS_COLUMNS]
    detail = [condition, run, seed, ticks, b, "%.6f" % sum(parts.values()),
              "%.6f" % parts["ST_EMPTY"], "%.6f" % parts["ST_HAS_BLOCK"]]
    return row, detail


def t_critical_975(df):
    """Two-sided 95% Student t critical value."""
    table = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
             2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
             2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042]
    if df <= len(table):
        return table[df - 1]
    z = 1.959963984540054  # Cornish-Fisher expansion beyond the table
    g1 = (z ** 3 + z) / 4
    g2 = (5 * z ** 5 + 16 * z ** 3 + 3 * z) / 96
    return z + g1 / df + g2 / df ** 2


def summary(values):
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return mean, float("nan"), float("nan")
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    h = t_critical_975(n - 1) * sd / math.sqrt(n)
    return mean, mean - h, mean + h


def collect(runs_dir, out_dir):
    rows, details, series = [], [], {}
    for path in glob.glob(os.path.join(runs_dir, "*.row")):
        with open(path) as f:
            r = next(csv.reader(f))
        run_dir = path[:-len(".row")]
        row, detail = row_for(r[0], int(r[1]), int(r[2]), run_dir)
        if row != r:
            sys.exit("convert.py: %s does not match its metrics (%s)" % (path, ",".join(row)))
        rows.append(row)
        details.append(detail)
        series.setdefault(r[0], []).append(dict(blocks_series(run_dir)))
    if not rows:
        sys.exit("convert.py: no .row files in %s" % runs_dir)

    def key(r):
        c = r[0]
        return (CONDITION_ORDER.index(c) if c in CONDITION_ORDER else len(CONDITION_ORDER), c,
                int(r[1]))
    rows.sort(key=key)
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "runs.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(RUNS_COLUMNS)
        w.writerows(rows)
    details.sort(key=lambda d: key([d[0], d[1]]))
    with open(os.path.join(out_dir, "fordyca_metrics.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["condition", "run", "seed", "ticks", "B", "I_unrounded",
                    "I_ST_EMPTY", "I_ST_HAS_BLOCK"])
        w.writerows(details)
    conds = sorted(series, key=lambda c: key([c, "0"]))
    # Per condition: B and FORDYCA's own (unrounded) I, mean and 95% interval.
    with open(os.path.join(out_dir, "conditions.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["condition", "runs", "B_mean", "B_ci_low", "B_ci_high", "I_mean", "I_ci_low", "I_ci_high"])
        for c in conds:
            mine = [d for d in details if d[0] == c]
            out = [c, len(mine)]
            for values in ([float(d[4]) for d in mine], [float(d[5]) for d in mine]):
                out += [number(float(x)) for x in summary(values)]
            w.writerow(out)
    with open(os.path.join(out_dir, "blocks_over_time.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["condition", "tick", "cum_blocks_mean", "cum_blocks_ci_low", "cum_blocks_ci_high"])
        for c in conds:
            ticks = sorted(set.intersection(*(set(s) for s in series[c])))
            for t in ticks:
                m, lo, hi = summary([s[t] for s in series[c]])
                w.writerow([c, t, number(float(m)), number(lo), number(hi)])


def main():
    ap = argparse.ArgumentParser(description="FORDYCA metrics -> waggle runs.csv")
    ap.add_argument("--row", action="store_true")
    ap.add_argument("--collect", metavar="RUNS_DIR")
    ap.add_argument("--out", metavar="RESULT_DIR")
    ap.add_argument("--condition")
    ap.add_argument("--run", type=int)
    ap.add_argument("--seed", type=int)
    ap.add_argument("run_dir", nargs="?")
    a = ap.parse_args()
    if a.row:
        if a.condition is None or a.run is None or a.seed is None or a.run_dir is None:
            ap.error("--row needs --condition, --run, --seed and RUN_DIR")
        csv.writer(sys.stdout, lineterminator="\n").writerow(
            row_for(a.condition, a.run, a.seed, a.run_dir)[0])
    elif a.collect:
        if not a.out:
            ap.error("--collect needs --out")
        collect(a.collect, a.out)
    else:
        ap.error("give --row or --collect")


if __name__ == "__main__":
    main()
