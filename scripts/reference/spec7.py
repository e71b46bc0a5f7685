#!/usr/bin/env python3
"""An independent reference of SPEC 1 and 7.1-7.3 (poses, stationary tasks,
ambiguity groups), written from the SPEC alone: a memoised DP over
(ambiguity set, last position), for cross-checking `diagseq solve --method
exact` and exchanging trees with `diagseq evaluate`. Small instances only.

  scripts/reference/spec7.py check [--cases N] [--seed S] [--bin PATH]
      random small instances with poses, stationary tasks and groups:
      diagseq's exact value must equal the reference's (1e-6), and each side
      must accept the other's tree with the same value.
  scripts/reference/spec7.py solve INSTANCE.json [--tree-out TREE.json]

Not run by CI (it needs Python 3); a developer's cross-check.
"""
import json, random, subprocess, sys, tempfile, os
from functools import lru_cache

def model(inst):
    tasks = inst["tasks"]
    stat = inst.get("stationary", {}) or {}
    poses = inst.get("poses")
    if poses:
        names = [p["name"] for p in poses]
        opts = {t: [] for t in tasks}
        for idx, p in enumerate(poses):
            opts[p["task"]].append((idx + 1, p["name"]))
    else:
        opts, pos = {}, 0
        for t in tasks:
            if t not in stat:
                pos += 1
                opts[t] = [(pos, None)]
            else:
                opts[t] = []
    d = inst["durations"]
    faults = inst["faults"]
    sig = [f["signature"] for f in faults]
    prob = [f["probability"] for f in faults]
    return tasks, stat, opts, d, faults, sig, prob

def solve(inst):
    tasks, stat, opts, d, faults, sig, prob = model(inst)
    K = len(faults)
    def splits(F, i):
        outs = {sig[k][i] for k in F}
        return len(outs) == 2
    def ret(p):
        return 0.0 if p == 0 else d[p][0]
    @lru_cache(maxsize=None)
    def V(F, p):
        mass = sum(prob[k] for k in F)
        cands = [i for i in range(len(tasks)) if splits(F, i)]
        if not cands:
            return mass * ret(p), None
        best = (float("inf"), None)
        for i in cands:
            t = tasks[i]
            Fp = frozenset(k for k in F if sig[k][i] == "0")
            Ff = frozenset(k for k in F if sig[k][i] == "1")
            moves = [(stat[t], p, None)] if t in stat else [(d[p][q], q, name) for q, name in opts[t]]
            for c, q, name in moves:
                v = mass * c + V(Fp, q)[0] + V(Ff, q)[0]
                if v < best[0] - 1e-12:
                    best = (v, (i, q, name, Fp, Ff))
        return best
    def tree(F, p):
        v, choice = V(F, p)
        if choice is None:
            names = [faults[k]["name"] for k in sorted(F)]
            return {"fault": names[0]} if len(names) == 1 else {"faults": names}
        i, q, name, Fp, Ff = choice
        return task_node(tasks[i], name, tree(Fp, q), tree(Ff, q))
    root = frozenset(range(K))
    return V(root, 0)[0], tree(root, 0)

def random_instance(rng, name):
    n = rng.randint(2, 5)
    k = rng.randint(2, 7)
    groups = rng.random() < 0.3
    if not groups:
        k = min(k, 2 ** n)
    sigs = set()
    faults = []
    while len(faults) < k:
        s = "".join(rng.choice("01") for _ in range(n))
        if s in sigs and not groups:
            continue
        sigs.add(s)
        faults.append(s)
    w = [rng.randint(1, 20) for _ in faults]
    tot = sum(w)
    fl = [{"name": f"F{j+1}", "probability": w[j] / tot, "signature": s} for j, s in enumerate(faults)]
    # normalise exactly-ish: fix the last
    fl[-1]["probability"] = 1.0 - sum(f["probability"] for f in fl[:-1])
    tasks = [f"T{i+1}" for i in range(n)]
    n_stat = rng.choice([0, 0, 1, 2]) if n > 1 else 0
    stat_tasks = rng.sample(tasks, min(n_stat, n - 1))
    stationary = {t: float(rng.randint(1, 6)) for t in stat_tasks}
    use_poses = rng.random() < 0.7
    inst = {"name": name, "tasks": tasks, "faults": fl}
    robotic = [t for t in tasks if t not in stationary]
    if use_poses:
        poses = []
        for t in robotic:
            for j in range(rng.randint(1, 3)):
                poses.append({"name": f"{t}{'abc'[j]}", "task": t})
        m = len(poses)
        inst["poses"] = poses
    else:
        m = len(robotic)
    # Points in the plane plus a changeover: the triangle inequality holds.
    pts = [(rng.randint(0, 9), rng.randint(0, 9)) for _ in range(m + 1)]
    own = [0] + [rng.randint(1, 4) for _ in range(m)]
    d = [[0.0 if a == b else float(abs(pts[a][0]-pts[b][0]) + abs(pts[a][1]-pts[b][1]) + own[b]) for b in range(m + 1)] for a in range(m + 1)]
    inst["durations"] = d
    if stationary:
        inst["stationary"] = stationary
    if groups:
        inst["ambiguity_groups"] = True
    return inst

def run(binary, args):
    o = subprocess.run([binary] + args, capture_output=True, text=True)
    return o

def task_node(task, pose, passed, failed):
    """A task vertex of the tree format (its pose named when it has one)."""
    node = {"task": task}
    if pose is not None:
        node["pose"] = pose
    node["pass"] = passed
    node["fail"] = failed
    return node

def exchange_check(cases, seed, binary, make, solve, value_key, judge=None, prefix="ref"):
    """Solves `cases` random instances (`make(rng, name)`) with the reference
    `solve` and with diagseq's exact solver, and exchanges the trees: the
    optima must agree to 1e-6, diagseq must accept the reference's tree and
    value it (its --json `value_key`) as the reference does, and, with a
    `judge(inst, tree) -> value or None`, the reference must accept diagseq's
    tree at diagseq's value."""
    rng = random.Random(seed)
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for c in range(cases):
            inst = make(rng, f"{prefix}{c}")
            ip = os.path.join(tmp, f"{prefix}{c}.json")
            json.dump(inst, open(ip, "w"))
            v, t = solve(inst)
            tp = os.path.join(tmp, f"{prefix}{c}.tree.json")
            json.dump({"instance": inst["name"], "method": "reference", "tree": t}, open(tp, "w"))
            op = os.path.join(tmp, "ours.json")
            o = run(binary, ["solve", ip, "-m", "exact", "--json", "-o", op])
            if o.returncode != 0:
                print(f"case {c}: diagseq exact failed: {o.stderr.strip()}"); bad += 1; continue
            ours = json.loads(o.stdout)["value"]
            if abs(ours - v) > 1e-6 * max(1.0, abs(v)):
                print(f"case {c}: exact {ours} != reference {v} ({json.dumps(inst)})"); bad += 1
            e = run(binary, ["evaluate", ip, tp, "--json"])
            if e.returncode != 0:
                print(f"case {c}: diagseq refuses the reference's tree: {e.stderr.strip()}"); bad += 1
            else:
                ev = json.loads(e.stdout)[value_key]
                if abs(ev - v) > 1e-9 * max(1.0, abs(v)):
                    print(f"case {c}: diagseq evaluates the reference tree to {ev}, reference {v}"); bad += 1
            if judge is not None:
                ot = json.load(open(op))["tree"]
                rv = judge(inst, ot)
                if rv is None or abs(rv - ours) > 1e-9 * max(1.0, abs(ours)):
                    print(f"case {c}: the reference values diagseq's tree at {rv}, diagseq {ours}"); bad += 1
    print(f"{cases} cases, {bad} disagreements")
    return bad == 0

def check(cases, seed, binary):
    return exchange_check(cases, seed, binary, random_instance, solve, "expected_duration", walk_value, "ref")

def walk_value(inst, tree):
    tasks, stat, opts, d, faults, sig, prob = model(inst)
    posidx = {}
    for t in tasks:
        for q, name in opts.get(t, []):
            posidx[(t, name)] = q
    total = 0.0
    for k, f in enumerate(faults):
        node, p, dur, seen = tree, 0, 0.0, set()
        while "task" in node:
            t = node["task"]
            if t in seen:
                return None
            seen.add(t)
            i = tasks.index(t)
            if t in stat:
                dur += stat[t]
            else:
                q = posidx.get((t, node.get("pose")))
                if q is None:
                    return None
                dur += d[p][q]; p = q
            node = node["fail"] if sig[k][i] == "1" else node["pass"]
        names = [node["fault"]] if "fault" in node else node["faults"]
        if f["name"] not in names:
            return None
        dur += 0.0 if p == 0 else d[p][0]
        total += f["probability"] * dur
    return total

if __name__ == "__main__":
    a = sys.argv[1:]
    if a and a[0] == "check":
        get = lambda flag, dflt: a[a.index(flag) + 1] if flag in a else dflt
        ok = check(int(get("--cases", "200")), int(get("--seed", "1")), get("--bin", "target/release/diagseq"))
        sys.exit(0 if ok else 1)
    elif a and a[0] == "solve":
        inst = json.load(open(a[1]))
        v, t = solve(inst)
        print(json.dumps({"value": v}))
        if "--tree-out" in a:
            json.dump({"instance": inst["name"], "method": "reference", "expected_duration": v, "tree": t}, open(a[a.index("--tree-out") + 1], "w"))
    else:
        print(__doc__); sys.exit(2)
