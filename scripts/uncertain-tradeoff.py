#!/usr/bin/env python3
"""What ignoring uncertainty costs, and the trade-off as the misdiagnosis
cost grows (results/uncertain/). For each c and each generated instance
(10 tasks x 12 faults, 20 % don't-care entries, seed 1, 10 instances):

- the uncertain optimum (`solve -m exact`): objective, expected duration,
  misdiagnosis probability (`evaluate --json`);
- the deterministic optimum of the likelier reading (each `x` read as its
  likelier outcome, pass: the file without the uncertain fields), its tree
  evaluated under the true model;
- EPC and local search on the uncertain model.

Usage: scripts/uncertain-tradeoff.py BIN OUTDIR
"""
import csv, json, os, subprocess, sys, tempfile

BIN, OUT = sys.argv[1], sys.argv[2]
COSTS = [0, 10, 30, 100, 300, 1000]
N, K, COUNT = 10, 12, 10


def run(*args):
    return subprocess.run([BIN, *args], check=True, capture_output=True, text=True).stdout


def evaluate(inst, tree):
    return json.loads(run("evaluate", "--json", "--ignore-name", inst, tree))


rows = []
with tempfile.TemporaryDirectory() as tmp:
    for c in COSTS:
        d = os.path.join(tmp, f"c{c}")
        run("generate", "-n", str(N), "-k", str(K), "-s", "1", "-c", str(COUNT),
            "--uncertain", "0.2", "--misdiagnosis-cost", str(c), "-o", d)
        for i in range(1, COUNT + 1):
            inst = os.path.join(d, f"diag{N}x{K}_{i}.json")
            data = json.load(open(inst))
            det = dict(data)
            for f in ("misdiagnosis_cost", "fail_probability", "false_alarm", "missed_detection"):
                det.pop(f, None)
            det["faults"] = [dict(f, signature=f["signature"].replace("x", "0")) for f in data["faults"]]
            det_path = os.path.join(d, f"det_{i}.json")
            json.dump(det, open(det_path, "w"))
            for method in ("exact", "deterministic-exact", "epc", "ls"):
                tree = os.path.join(d, f"{method}_{i}.tree.json")
                src = det_path if method == "deterministic-exact" else inst
                m = "exact" if method == "deterministic-exact" else method
                try:
                    run("solve", "-m", m, "-q", src, "-o", tree)
                    e = evaluate(inst, tree)
                except subprocess.CalledProcessError as err:
                    print(f"c={c} {inst} {method}: {err.stderr.strip()}", file=sys.stderr)
                    continue
                rows.append({
                    "instance": data["name"], "misdiagnosis_cost": c, "method": method,
                    "objective": e["objective"], "expected_duration": e["expected_duration"],
                    "misdiagnosis_probability": e["misdiagnosis_probability"],
                })

os.makedirs(OUT, exist_ok=True)
with open(os.path.join(OUT, "tradeoff.csv"), "w", newline="") as fh:
    w = csv.DictWriter(fh, fieldnames=list(rows[0].keys()))
    w.writeheader()
    w.writerows(rows)


def mean(xs):
    return sum(xs) / len(xs) if xs else float("nan")


# Means over the instances every method solved (the deterministic reading
# of some instances has two equal signatures and no deterministic optimum).
solved = {}
for r in rows:
    solved.setdefault((r["misdiagnosis_cost"], r["instance"]), set()).add(r["method"])
full = {key for key, ms in solved.items() if len(ms) == 4}
rows_all = rows
rows = [r for r in rows if (r["misdiagnosis_cost"], r["instance"]) in full]
lines = ["| c | method | mean objective | mean expected duration (s) | mean misdiagnosis probability | instances |",
         "|---:|---|---:|---:|---:|---:|"]
for c in COSTS:
    for method in ("exact", "deterministic-exact", "epc", "ls"):
        sel = [r for r in rows if r["misdiagnosis_cost"] == c and r["method"] == method]
        lines.append(f"| {c} | {method} | {mean([r['objective'] for r in sel]):.4f} | "
                     f"{mean([r['expected_duration'] for r in sel]):.4f} | "
                     f"{mean([r['misdiagnosis_probability'] for r in sel]):.4f} | {len(sel)} |")
open(os.path.join(OUT, "tradeoff.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
