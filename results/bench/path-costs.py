#!/usr/bin/env python3
"""Where an optimal tree's expected duration goes, against the two factors the
exact solver's root bound multiplies (issue #15): the tests a fault's path runs
(against the entropy of the priors, in bits) and the time a test costs (against
the cheapest move into a task, as the move bound prices it).

  diagseq generate -n 30 -k 60 -s 1 -c 1 --fail-density 0.1 -o sp30
  diagseq solve sp30/diag30x60_1.json -m exact -q -o t1.json
  results/bench/path-costs.py sp30/diag30x60_1.json t1.json

Prints V (the tree's expected duration, return home included), E[tests] (the
prior-weighted number of tests on a fault's path), the mean time a test, the
tree's own paths priced at each task's cheapest move in, the entropy, and the
mean cheapest move in against the mean move. Plain instances (no poses or
stationary tasks).
"""
import json, math, sys

inst = json.load(open(sys.argv[1]))
tree = json.load(open(sys.argv[2]))["tree"]
index = {name: i + 1 for i, name in enumerate(inst["tasks"])}
d = inst["durations"]
prior = {f["name"]: f["probability"] for f in inst["faults"]}
total = sum(prior.values())
n = len(d)
min_in = [min(d[q][i] for q in range(n) if q != i) for i in range(n)]
rows = []


def walk(node, pos, cost, depth, cheapest):
    if "fault" in node or "faults" in node:
        faults = [node["fault"]] if "fault" in node else node["faults"]
        home = d[pos][0]
        for f in faults:
            rows.append((prior[f] / total, cost + home, depth, cheapest + (home if pos else 0.0)))
        return
    i = index[node["task"]]
    for side in ("pass", "fail"):
        walk(node[side], i, cost + d[pos][i], depth + 1, cheapest + min_in[i])


walk(tree, 0, 0.0, 0, 0.0)
v = sum(p * c for p, c, _, _ in rows)
tests = sum(p * t for p, _, t, _ in rows)
cheap = sum(p * m for p, _, _, m in rows)
h = -sum(p * math.log2(p) for p, *_ in rows if p > 0)
moves = [d[q][i] for q in range(n) for i in range(1, n) if q != i]
print(f"V {v:.4f}")
print(f"E[tests] {tests:.3f}, {v / tests:.3f} s a test")
print(f"the tree's paths at the cheapest move into each task: {cheap:.4f} ({100 * cheap / v:.1f} % of V)")
print(f"entropy {h:.3f} bits; mean cheapest move in {sum(min_in[1:]) / (n - 1):.3f} s, mean move {sum(moves) / len(moves):.3f} s")
print(f"entropy x mean cheapest move in: {h * sum(min_in[1:]) / (n - 1):.3f}")
