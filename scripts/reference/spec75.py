#!/usr/bin/env python3
"""An independent reference of SPEC 7.5 (uncertain outcomes), with poses and
stationary tasks (7.1-7.2) where given, written from the SPEC alone: a
memoised DP over (observed (task, outcome) pairs, last position). Small
instances only. Cross-checks `diagseq solve --method exact` (its `value` is
the objective) and exchanges trees with `diagseq evaluate`.

  scripts/reference/spec75.py check [--cases N] [--seed S] [--bin PATH]
  scripts/reference/spec75.py solve INSTANCE.json [--tree-out TREE.json]

Not run by CI (it needs Python 3); a developer's cross-check.
"""
import json, os, random, subprocess, sys, tempfile
from functools import lru_cache
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from spec7 import exchange_check, model, task_node

def fail_probs(inst):
    tasks = inst["tasks"]
    fa = inst.get("false_alarm", {}) or {}
    md = inst.get("missed_detection", {}) or {}
    fp = inst.get("fail_probability", {}) or {}
    q = []
    for f in inst["faults"]:
        row = []
        for i, c in enumerate(f["signature"]):
            t = tasks[i]
            if c == "0":
                v = fa.get(t, 0.0)
            elif c == "1":
                v = 1.0 - md.get(t, 0.0)
            else:
                v = 0.5
            v = fp.get(f["name"], {}).get(t, v)
            row.append(v)
        q.append(row)
    return q

def solve(inst):
    tasks, stat, opts, d, faults, sig, prob = model(inst)
    q = fail_probs(inst)
    c = inst["misdiagnosis_cost"]
    K, N = len(faults), len(tasks)
    def ret(p):
        return 0.0 if p == 0 else d[p][0]
    def weights(obs):
        w = []
        for k in range(K):
            x = prob[k]
            for i, o in obs:
                x *= q[k][i] if o == 1 else 1.0 - q[k][i]
            w.append(x)
        return w
    @lru_cache(maxsize=None)
    def V(obs, p):
        w = weights(obs)
        mass = sum(w)
        kbest = max(range(K), key=lambda k: (w[k], -k))
        best = (mass * ret(p) + c * (mass - w[kbest]), ("leaf", kbest))
        done = {i for i, _ in obs}
        for i in range(N):
            if i in done:
                continue
            pf = sum(w[k] * q[k][i] for k in range(K))
            pp = sum(w[k] * (1.0 - q[k][i]) for k in range(K))
            if pf <= 0.0 or pp <= 0.0:
                continue
            t = tasks[i]
            moves = [(stat[t], p, None)] if t in stat else [(d[p][qq], qq, name) for qq, name in opts[t]]
            for cost, qq, name in moves:
                o0 = tuple(sorted(obs + ((i, 0),)))
                o1 = tuple(sorted(obs + ((i, 1),)))
                v = mass * cost + V(o0, qq)[0] + V(o1, qq)[0]
                if v < best[0] - 1e-12:
                    best = (v, ("task", i, qq, name, o0, o1))
        return best
    def tree(obs, p):
        v, ch = V(obs, p)
        if ch[0] == "leaf":
            return {"fault": faults[ch[1]]["name"]}
        _, i, qq, name, o0, o1 = ch
        return task_node(tasks[i], name, tree(o0, qq), tree(o1, qq))
    return V((), 0)[0], tree((), 0)

def random_instance(rng, name):
    n = rng.randint(1, 4)
    k = min(rng.randint(2, 5), 3 ** n)
    tasks = [f"T{i+1}" for i in range(n)]
    while True:
        sigs = ["".join(rng.choice("0011x") for _ in range(n)) for _ in range(k)]
        inst = {"name": name, "tasks": tasks}
        w = [rng.randint(1, 20) for _ in range(k)]
        fl = [{"name": f"F{j+1}", "probability": w[j] / sum(w), "signature": s} for j, s in enumerate(sigs)]
        fl[-1]["probability"] = 1.0 - sum(f["probability"] for f in fl[:-1])
        inst["faults"] = fl
        fa = {t: round(rng.uniform(0, 0.2), 3) for i, t in enumerate(tasks)
              if rng.random() < 0.4 and any(s[i] == "0" for s in sigs)}
        md = {t: round(rng.uniform(0, 0.2), 3) for i, t in enumerate(tasks)
              if rng.random() < 0.4 and any(s[i] == "1" for s in sigs)}
        if fa: inst["false_alarm"] = fa
        if md: inst["missed_detection"] = md
        if rng.random() < 0.3:
            f = rng.choice(fl)["name"]; t = rng.choice(tasks)
            inst["fail_probability"] = {f: {t: round(rng.random(), 3)}}
        inst["misdiagnosis_cost"] = float(rng.choice([0, 1, 5, 20, 100]))
        m = n
        if rng.random() < 0.4:
            poses = []
            for t in tasks:
                for j in range(rng.randint(1, 2)):
                    poses.append({"name": f"{t}{'ab'[j]}", "task": t})
            inst["poses"] = poses
            m = len(poses)
        pts = [(rng.randint(0, 9), rng.randint(0, 9)) for _ in range(m + 1)]
        own = [0] + [rng.randint(1, 4) for _ in range(m)]
        inst["durations"] = [[0.0 if a == b else float(abs(pts[a][0]-pts[b][0]) + abs(pts[a][1]-pts[b][1]) + own[b]) for b in range(m + 1)] for a in range(m + 1)]
        vecs = [tuple(r) for r in fail_probs(inst)]
        if len(set(vecs)) == k:
            return inst

def check(cases, seed, binary):
    return exchange_check(cases, seed, binary, random_instance, solve, "objective", prefix="unc")

if __name__ == "__main__":
    a = sys.argv[1:]
    get = lambda flag, dflt: a[a.index(flag) + 1] if flag in a else dflt
    if a and a[0] == "check":
        sys.exit(0 if check(int(get("--cases", "200")), int(get("--seed", "1")), get("--bin", "target/release/diagseq")) else 1)
    elif a and a[0] == "solve":
        inst = json.load(open(a[1]))
        v, t = solve(inst)
        print(json.dumps({"value": v}))
        if "--tree-out" in a:
            json.dump({"instance": inst["name"], "method": "reference", "tree": t}, open(get("--tree-out", ""), "w"))
    else:
        print(__doc__); sys.exit(2)
