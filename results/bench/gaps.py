#!/usr/bin/env python3
"""Gaps of a method to the cached proven optima, from one `diagseq bench` run.

usage: results/bench/gaps.py DIAGSEQ METHOD SIZES [BENCH FLAGS...]
  e.g. results/bench/gaps.py target/release/diagseq best 25x40,30x60,40x80,50x100

Runs `DIAGSEQ bench --method METHOD --sizes SIZES --instances 10 --repeat 1`
(the seed-1 generated instances), reads each instance's value from bench's
progress lines (4 decimals, so "at the optimum" means within 0.0006 %) and compares it with results/bench/optima.csv (the exact
solver's proven optima of the same instances, taken from results/heuristics
and results/sweep, so the exact solver need not run again). Prints bench's
table, then per size the instances at the optimum, the mean and largest gap.
"""
import csv, os, re, statistics, subprocess, sys

d, method, sizes = sys.argv[1], sys.argv[2], sys.argv[3]
here = os.path.dirname(os.path.abspath(__file__))
opt = {r["instance"]: float(r["optimum"]) for r in csv.DictReader(open(f"{here}/optima.csv"))}
cmd = [d, "bench", "--method", method, "--sizes", sizes, "--instances", "10", "--repeat", "1", *sys.argv[4:]]
p = subprocess.run(cmd, capture_output=True, text=True, check=True)
print("$ " + " ".join(["diagseq", *cmd[1:]]))
print(p.stdout, end="")
gaps = {}
for line in p.stderr.splitlines():
    m = re.match(r"bench: (\S+) instance (\d+)/\d+: .*, value ([0-9.]+),", line)
    if m and f"diag{m[1]}_{m[2]}" in opt:
        o = opt[f"diag{m[1]}_{m[2]}"]
        gaps.setdefault(m[1], []).append(100 * (float(m[3]) - o) / o)
if os.environ.get("GAPS_EACH"):
    print({s: [round(x, 4) for x in g] for s, g in gaps.items()})
for s in sizes.split(","):
    g = gaps.get(s, [])
    if g:
        print(f"{s:>8} {method}: n={len(g)} at_optimum={sum(x < 6e-4 for x in g)} "
              f"mean_gap={statistics.mean(g):.4f}% max_gap={max(g):.4f}%")
