#!/usr/bin/env python3
"""Gap of heuristics to the proven optimum on generated instances.

usage: results/bench/quality.py DIAGSEQ "METHOD ..." SIZES [WORKDIR]
  e.g. results/bench/quality.py target/release/diagseq "ls rollout rollout:starts=6,kicks=16" 25x40,30x60 /tmp/q

Generates seed-1 instances 1..10 of each size into WORKDIR/NxK/ (the same
instances as `diagseq bench`), solves each with `--method exact --time-limit
120` once (kept in WORKDIR/exact/), then runs every method and prints, per
size and method, how many proven optima it matched, the mean and largest
gap (%) and the median wall time. Instances the exact solver did not prove
are left out (n says how many remain).
"""
import json, os, statistics, subprocess, sys

d, methods, sizes = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(",")
work = sys.argv[4] if len(sys.argv) > 4 else "quality-work"
os.makedirs(f"{work}/exact", exist_ok=True)


def solve(method, path, *extra):
    out = subprocess.run([d, "solve", "--method", method, "--json", *extra, path],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


for s in sizes:
    n, k = s.split("x")
    if not os.path.isdir(f"{work}/{s}"):
        subprocess.run([d, "generate", "--tasks", n, "--faults", k, "--seed", "1",
                        "--count", "10", "--out", f"{work}/{s}"], check=True,
                       capture_output=True)
    rows = {m: [] for m in methods}
    for i in range(1, 11):
        inst = f"{work}/{s}/diag{s}_{i}.json"
        ex = f"{work}/exact/diag{s}_{i}.json"
        if not os.path.exists(ex):
            with open(ex, "w") as f:
                json.dump(solve("exact", inst, "--time-limit", "120"), f)
        e = json.load(open(ex))
        if e["status"] != "optimal":
            continue
        for m in methods:
            r = solve(m, inst)
            rows[m].append((100 * (r["value"] - e["value"]) / e["value"], r["time_s"]))
    for m in methods:
        if rows[m]:
            g = [x for x, _ in rows[m]]
            t = [y for _, y in rows[m]]
            print(f"{s:>7} {m:>10} n={len(g):2d} optimal={sum(x < 1e-7 for x in g):2d} "
                  f"mean_gap={statistics.mean(g):.4f}% max_gap={max(g):.4f}% "
                  f"median_time={1000 * statistics.median(t):.2f}ms")
