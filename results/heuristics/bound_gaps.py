#!/usr/bin/env python3
"""Gaps of the heuristics to the exact solver's bound, per size, from runs.csv.

usage: results/heuristics/bound_gaps.py results/heuristics/runs.csv > results/heuristics/bound-gaps.md

Where the exact solver proved the optimum its bound is the optimum; beyond its
reach (stopped at the time limit) the bound is its best lower bound, so a gap
to it is an upper bound on the gap to the optimum. Per size and heuristic: the
mean gap to the bound, how many instances it improved on LS, and by how much
(mean of (LS - value) / LS).
"""
import csv, statistics, sys

rows = list(csv.DictReader(open(sys.argv[1])))
bound = {r["instance"]: (float(r["lower_bound"]), r["status"]) for r in rows
         if r["method"] == "exact" and r["lower_bound"]}
val = {(r["instance"], r["method"]): float(r["value"]) for r in rows if r["value"]}
sizes = []
for r in rows:
    s = f'{r["tasks"]}x{r["faults"]}'
    if s not in sizes:
        sizes.append(s)
print("| Size | Exact's bound | Method | Instances | Mean gap to the bound | Better than LS on | Mean saving vs LS |")
print("|---|---|---|---|---|---|---|")
for s in sizes:
    insts = sorted({r["instance"] for r in rows if f'{r["tasks"]}x{r["faults"]}' == s and r["instance"] in bound})
    if not insts:
        continue
    proved = sum(bound[i][1] == "optimal" for i in insts)
    kind = "optimum" if proved == len(insts) else f"optimum on {proved}, lower bound on {len(insts) - proved}"
    for m in ["epc", "ls", "best"]:
        have = [i for i in insts if (i, m) in val and (i, "ls") in val]
        if not have:
            continue
        g = [100 * (val[i, m] - bound[i][0]) / bound[i][0] for i in have]
        better = sum(val[i, m] < val[i, "ls"] * (1 - 1e-12) for i in have)
        save = [100 * (val[i, "ls"] - val[i, m]) / val[i, "ls"] for i in have]
        print(f"| {s} | {kind} | {m} | {len(have)} | {statistics.mean(g):.3f} % | "
              f"{better} of {len(have)} | {statistics.mean(save):.3f} % |")
