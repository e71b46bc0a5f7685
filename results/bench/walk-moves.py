#!/usr/bin/env python3
"""Why the walk bound was needed (paper/README.md, the walk bound): on an
instance and its optimal tree, the prior-weighted mean cost of the moves
between tasks on the faults' paths, against the mean of the five cheapest
ways into tasks (the cheapest move into each task from home or another
task), which the bounds before the walk bound charged a path of six tasks.

  diagseq generate -n 40 -k 80 -s 1 -o d40
  diagseq solve d40/diag40x80_1.json -m exact -o d40/tree.json
  python3 results/bench/walk-moves.py d40/diag40x80_1.json d40/tree.json

Instances without poses or stationary tasks only (durations over home and
the tasks, in task order).
"""
import json, sys

inst, tree = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))["tree"]
index = {name: i + 1 for i, name in enumerate(inst["tasks"])}
dur, prior = inst["durations"], {f["name"]: f["probability"] for f in inst["faults"]}
paths = {}

def go(node, path):
    if "task" in node:
        here = path + [index[node["task"]]]
        go(node["pass"], here)
        go(node["fail"], here)
    else:
        for name in node.get("faults") or [node["fault"]]:
            paths[name] = path

go(tree, [])
num = sum(prior[f] * dur[a][b] for f, path in paths.items() for a, b in zip(path, path[1:]))
den = sum(prior[f] * (len(path) - 1) for f, path in paths.items())
depth = sum(prior[f] * len(path) for f, path in paths.items())
ways_in = sorted(min(dur[j][i] for j in range(len(dur)) if j != i) for i in range(1, len(dur)))
print(f"tasks on a fault's path (prior-weighted): {depth:.2f}")
print(f"a move between tasks on the paths (prior-weighted mean): {num / den:.4f} s")
print(f"the five cheapest ways into tasks (mean): {sum(ways_in[:5]) / 5:.4f} s")
