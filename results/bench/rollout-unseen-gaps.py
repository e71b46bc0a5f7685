#!/usr/bin/env python3
"""Gaps of methods to the optimum on instances outside optima.csv (another bench seed).

usage: results/bench/rollout-unseen-gaps.py SIZES SEED DIAGSEQ METHOD...
  e.g. results/bench/rollout-unseen-gaps.py 25x40,30x60 2 target/release/diagseq ls best

Runs `DIAGSEQ bench --method exact --time-limit 60 --seed SEED` once (cached in
/tmp/opt_SEED_SIZES.json), then each METHOD on the same instances, and prints
per size the instances at the proven optimum (within 0.0006 %: bench prints 4
decimals) and the mean and largest gap in %, over the instances exact proved.
"""
import json, os, re, statistics, subprocess, sys

sizes, seed, binary = sys.argv[1], sys.argv[2], sys.argv[3]


def values(method, extra=()):
    cmd = [binary, "bench", "--method", method, "--sizes", sizes, "--instances", "10",
           "--repeat", "1", "--seed", seed, *extra]
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    out = {}
    for line in p.stderr.splitlines():
        m = re.match(r"bench: (\S+) instance (\d+)/\d+: .*, value ([0-9.]+), bound ([^,]*), (\S+)", line)
        if m:
            out[f"{m[1]}_{m[2]}"] = (float(m[3]), m[5])
    return out


cache = f"/tmp/opt_{seed}_{sizes}.json"
if os.path.exists(cache):
    opt = json.load(open(cache))
else:
    opt = values("exact", ("--time-limit", "60"))
    json.dump(opt, open(cache, "w"))
for method in sys.argv[4:]:
    v = values(method)
    for s in sizes.split(","):
        g = [100 * (v[k][0] - opt[k][0]) / opt[k][0]
             for k in v if k.startswith(s + "_") and opt[k][1] == "optimal"]
        print(f"seed {seed} {s:>6} {method}: n={len(g)} at_optimum={sum(x < 6e-4 for x in g)} "
              f"mean_gap={statistics.mean(g):.4f}% max_gap={max(g):.4f}%")
