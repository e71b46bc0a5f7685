#!/usr/bin/env python3
"""An independent reference of SPEC 7.4 (multiple faults, OR signatures),
with poses and stationary tasks (7.1-7.2) where given, written from the SPEC
alone: the expansion into hypotheses (sets of 1..m faults, by size then the
members' file positions, names joined with '+', prior proportional to
prod p_k prod (1 - p_k) normalised over the hypotheses, OR signatures,
ambiguity groups), solved by spec7.py's memoised DP. Small instances only.

  scripts/reference/spec74.py check [--cases N] [--seed S] [--bin PATH]
      random small max_faults instances (m in 1..K+1, sometimes far above K;
      identical base signatures; with and without poses and stationary
      tasks): `diagseq expand` must give the reference's hypotheses (name and
      signature exact, prior to 1e-12, other fields kept); diagseq's exact
      value on the instance (and on its expansion) must equal the
      reference's (1e-6); each side must accept the other's tree with the
      same value; max_faults 1 must equal the single-fault instance with
      priors proportional to p/(1-p) (SPEC 7.6); then fixed bad inputs must
      be refused with a one-line error and a non-zero exit, never a panic.
  scripts/reference/spec74.py solve INSTANCE.json [--tree-out TREE.json]
  scripts/reference/spec74.py expand INSTANCE.json OUT.json

Not run by CI (it needs Python 3); a developer's cross-check.
"""
import json, math, os, random, subprocess, sys, tempfile
from itertools import combinations
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from spec7 import model, solve as solve_single

# ---------------------------------------------------------------- the model

def check_multi(inst):
    """The 7.4 input rules; raises ValueError with a one-line reason."""
    m = inst["max_faults"]
    if isinstance(m, bool) or not isinstance(m, int) or m < 1:
        raise ValueError(f"max_faults must be an integer >= 1, got {m!r}")
    for f in inst["faults"]:
        if "+" in f["name"]:
            raise ValueError(f"fault {f['name']!r}: '+' in a fault name with max_faults")
        p = f["probability"]
        if not (isinstance(p, (int, float)) and 0.0 < p < 1.0):
            raise ValueError(f"fault {f['name']!r}: probability {p!r} not in (0, 1) with max_faults")

def hypotheses(inst):
    """[(members as file positions, name, prior, OR signature)] in SPEC order."""
    check_multi(inst)
    faults = inst["faults"]
    K = len(faults)
    m = min(inst["max_faults"], K)
    p = [f["probability"] for f in faults]
    n = len(inst["tasks"])
    out = []
    for size in range(1, m + 1):
        for S in combinations(range(K), size):   # lexicographic in positions
            # log of prod_{k in S} p_k prod_{k not in S} (1 - p_k): no underflow
            lw = math.fsum(math.log(p[k]) if k in S else math.log1p(-p[k]) for k in range(K))
            sig = "".join("1" if any(faults[k]["signature"][i] == "1" for k in S) else "0"
                          for i in range(n))
            out.append((S, "+".join(faults[k]["name"] for k in S), lw, sig))
    top = max(lw for _, _, lw, _ in out)
    w = [math.exp(lw - top) for _, _, lw, _ in out]
    total = math.fsum(w)
    return [(S, name, w[j] / total, sig) for j, (S, name, _, sig) in enumerate(out)]

def expand(inst):
    """The equivalent single-fault instance (7.4): every field kept but
    `max_faults`, the faults replaced by the hypotheses, groups allowed."""
    if "max_faults" not in inst:
        return inst
    out = {k: v for k, v in inst.items() if k != "max_faults"}
    out["faults"] = [{"name": name, "probability": pr, "signature": sig}
                     for _, name, pr, sig in hypotheses(inst)]
    out["ambiguity_groups"] = True
    return out

def solve(inst):
    return solve_single(expand(inst))

def judge(inst, tree):
    """Strict evaluator (SPEC 1, 7.1-7.4) of `tree` on `inst` (expanded if it
    has max_faults): (value, None) or (None, reason)."""
    ex = expand(inst)
    tasks, stat, opts, d, faults, sig, prob = model(ex)
    has_poses = bool(ex.get("poses"))
    posidx = {(t, name): q for t in tasks for q, name in opts.get(t, [])}
    byname = {f["name"]: k for k, f in enumerate(faults)}
    ret = lambda p: 0.0 if p == 0 else d[p][0]
    def splits(F, i):
        return len({sig[k][i] for k in F}) == 2
    def walk(node, F, p, path):
        mass = math.fsum(prob[k] for k in F)
        if not isinstance(node, dict):
            raise ValueError(f"not a vertex: {node!r}")
        if "task" in node:
            t = node["task"]
            if t not in tasks:
                raise ValueError(f"unknown task {t!r}")
            if t in path:
                raise ValueError(f"task {t} repeats on a path")
            i = tasks.index(t)
            if not splits(F, i):
                raise ValueError(f"task {t} does not split its set")
            if t in stat:
                if "pose" in node:
                    raise ValueError(f"a pose on stationary task {t}")
                cost, q = stat[t], p
            elif has_poses:
                q = posidx.get((t, node.get("pose")))
                if q is None:
                    raise ValueError(f"task {t}: missing or wrong pose {node.get('pose')!r}")
                cost = d[p][q]
            else:
                if "pose" in node:
                    raise ValueError(f"a pose on {t} without poses")
                q = opts[t][0][0]
                cost = d[p][q]
            if "pass" not in node or "fail" not in node:
                raise ValueError(f"task {t}: a child is missing")
            Fp = frozenset(k for k in F if sig[k][i] == "0")
            Ff = frozenset(k for k in F if sig[k][i] == "1")
            return mass * cost + walk(node["pass"], Fp, q, path | {t}) + walk(node["fail"], Ff, q, path | {t})
        if "fault" in node:
            names = [node["fault"]]
        elif "faults" in node:
            names = node["faults"]
            if not isinstance(names, list) or len(names) < 2:
                raise ValueError(f"group leaf of fewer than two: {names!r}")
        else:
            raise ValueError(f"neither task nor leaf: {node!r}")
        if len(set(names)) != len(names):
            raise ValueError(f"leaf {names} repeats a name")
        if any(n not in byname for n in names):
            raise ValueError(f"leaf {names} names an unknown hypothesis")
        if {byname[n] for n in names} != set(F):
            want = sorted(faults[k]["name"] for k in F)
            raise ValueError(f"leaf {names} but the set there is {want}")
        if any(splits(F, i) for i in range(len(tasks))):
            raise ValueError(f"leaf {names}: a task still splits it")
        return mass * ret(p)
    try:
        return walk(tree, frozenset(range(len(faults))), 0, frozenset()), None
    except ValueError as e:
        return None, str(e)

# ------------------------------------------------------- random instances

NAMES = ["F1", "F2", "F3", "F4", "F5", "F6", "F10", "F11", "A", "Zeta", "b_2", "m-1", "F 7", "x.y"]

def random_instance(rng, name):
    n = rng.randint(1, 6)
    K = rng.randint(1, 6)
    tasks = [f"T{i+1}" for i in range(n)]
    sigs = []
    for _ in range(K):
        if sigs and rng.random() < 0.2:
            sigs.append(rng.choice(sigs))                 # identical base signatures
        else:
            sigs.append("".join("1" if rng.random() < rng.choice([0.2, 0.4, 0.6]) else "0" for _ in range(n)))
    def prob():
        r = rng.random()
        if r < 0.1:
            return rng.choice([1e-6, 1e-3, 0.999, 1 - 1e-6])
        if r < 0.2:
            return rng.choice([0.5, 0.25, 0.1])
        return rng.uniform(0.01, 0.99)
    names = rng.sample(NAMES, K)                          # file order != name order
    faults = [{"name": names[k], "probability": prob(), "signature": sigs[k]} for k in range(K)]
    r = rng.random()
    m = 50 if r < 0.07 else rng.randint(1, K + 1)
    n_stat = rng.choice([0, 0, 1, 2]) if n > 1 else 0
    stationary = {t: float(rng.randint(1, 6)) for t in rng.sample(tasks, min(n_stat, n - 1))}
    robotic = [t for t in tasks if t not in stationary]
    inst = {"name": name, "description": "spec74 random", "tasks": tasks, "faults": faults}
    if rng.random() < 0.5:
        poses = [{"name": f"{t}{'abc'[j]}", "task": t} for t in robotic for j in range(rng.randint(1, 2 if n > 4 else 3))]
        inst["poses"] = poses
        M = len(poses)
    else:
        M = len(robotic)
    pts = [(rng.randint(0, 9), rng.randint(0, 9)) for _ in range(M + 1)]
    own = [0] + [rng.randint(1, 4) for _ in range(M)]
    inst["durations"] = [[0.0 if a == b else float(abs(pts[a][0] - pts[b][0]) + abs(pts[a][1] - pts[b][1]) + own[b])
                          for b in range(M + 1)] for a in range(M + 1)]
    if stationary:
        inst["stationary"] = stationary
    if rng.random() < 0.15:
        inst["ambiguity_groups"] = True
    inst["max_faults"] = m
    return inst

def single_fault_equivalent(inst):
    """SPEC 7.6: the single-fault instance with priors proportional to p/(1-p)."""
    out = {k: v for k, v in inst.items() if k != "max_faults"}
    w = [f["probability"] / (1.0 - f["probability"]) for f in inst["faults"]]
    tot = math.fsum(w)
    out["faults"] = [dict(f, probability=w[k] / tot) for k, f in enumerate(inst["faults"])]
    if len({f["signature"] for f in inst["faults"]}) < len(inst["faults"]):
        out["ambiguity_groups"] = True
    return out

# ------------------------------------------------------------ diagseq runs

def run(binary, args):
    try:
        return subprocess.run([binary] + args, capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        return subprocess.CompletedProcess(args, -1, "", "timeout after 120 s")

def close(a, b, tol):
    return a is not None and b is not None and abs(a - b) <= tol * max(1.0, abs(b))

def compare_expansion(inst, got):
    """Problems of diagseq's expansion `got` against the reference's."""
    want = expand(inst)
    probs = []
    if set(got) != set(want):
        probs.append(f"fields {sorted(got)} != {sorted(want)}")
    for key in want:
        if key != "faults" and key in got and got[key] != want[key]:
            probs.append(f"field {key}: {json.dumps(got[key])} != {json.dumps(want[key])}")
    gf, wf = got.get("faults", []), want["faults"]
    if len(gf) != len(wf):
        probs.append(f"{len(gf)} hypotheses != {len(wf)}")
    for j, (g, w) in enumerate(zip(gf, wf)):
        if g.get("name") != w["name"] or g.get("signature") != w["signature"] \
                or not isinstance(g.get("probability"), (int, float)) or abs(g["probability"] - w["probability"]) > 1e-12:
            probs.append(f"hypothesis {j}: {json.dumps(g)} != {json.dumps(w)}")
            break
    return probs

class Tally:
    def __init__(self):
        self.count, self.bad = {}, 0
    def ok(self, feature):
        self.count[feature] = self.count.get(feature, 0) + 1
    def fail(self, case, msg, inst=None):
        self.bad += 1
        print(f"case {case}: {msg}" + (f"\n  instance: {json.dumps(inst)}" if inst is not None else ""))

def check_case(c, inst, tmp, binary, tally):
    ip = os.path.join(tmp, "inst.json")
    json.dump(inst, open(ip, "w"))
    # 1. the expansion
    xp = os.path.join(tmp, "expanded.json")
    o = run(binary, ["expand", ip, "--out", xp])
    if o.returncode != 0:
        return tally.fail(c, f"expand failed: {o.stderr.strip()}", inst)
    probs = compare_expansion(inst, json.load(open(xp)))
    if probs:
        tally.fail(c, "expand: " + "; ".join(probs), inst)
    else:
        tally.ok("expand")
    # 2. the optimum
    v, t = solve(inst)
    op = os.path.join(tmp, "ours.json")
    o = run(binary, ["solve", ip, "-m", "exact", "--json", "-q", "-o", op])
    if o.returncode != 0:
        return tally.fail(c, f"solve failed: {o.stderr.strip()}", inst)
    res = json.loads(o.stdout)
    ours = res.get("value")
    if not close(ours, v, 1e-6):
        tally.fail(c, f"exact value {ours} != reference {v}", inst)
    else:
        tally.ok("exact value")
    if res.get("hypotheses") != len(expand(inst)["faults"]) or res.get("faults") != len(inst["faults"]) \
            or res.get("max_faults") != inst["max_faults"]:
        tally.fail(c, f"solve --json counts: faults {res.get('faults')} max_faults {res.get('max_faults')} hypotheses {res.get('hypotheses')}", inst)
    o = run(binary, ["solve", xp, "-m", "exact", "--json", "-q"])
    if o.returncode != 0:
        tally.fail(c, f"solve of the expansion failed: {o.stderr.strip()}", inst)
    elif not close(json.loads(o.stdout).get("value"), v, 1e-6):
        tally.fail(c, f"exact value on the expansion {json.loads(o.stdout).get('value')} != reference {v}", inst)
    else:
        tally.ok("expanded optimum")
    # 3. tree exchange
    tp = os.path.join(tmp, "ref.tree.json")
    json.dump({"instance": inst["name"], "method": "reference", "tree": t}, open(tp, "w"))
    for target, label in ((ip, "instance"), (xp, "expansion")):
        e = run(binary, ["evaluate", target, tp, "--json"])
        if e.returncode != 0:
            tally.fail(c, f"diagseq refuses the reference tree on the {label}: {e.stderr.strip()}\n  tree: {json.dumps(t)}", inst)
        elif not close(json.loads(e.stdout).get("expected_duration"), v, 1e-9):
            tally.fail(c, f"diagseq values the reference tree on the {label} at {json.loads(e.stdout).get('expected_duration')}, reference {v}", inst)
        else:
            tally.ok(f"ref tree accepted ({label})")
    ot = json.load(open(op))["tree"]
    rv, why = judge(inst, ot)
    if rv is None or not close(rv, ours, 1e-9):
        tally.fail(c, f"the reference values diagseq's tree at {rv} ({why}), diagseq {ours}\n  tree: {json.dumps(ot)}", inst)
    else:
        tally.ok("diagseq tree accepted")
    # 4. SPEC 7.6: max_faults 1 == single fault with p/(1-p)
    one = dict(inst, max_faults=1)
    single = single_fault_equivalent(inst)
    p1, ps = os.path.join(tmp, "one.json"), os.path.join(tmp, "single.json")
    json.dump(one, open(p1, "w")); json.dump(single, open(ps, "w"))
    x1 = os.path.join(tmp, "one.expanded.json")
    o = run(binary, ["expand", p1, "--out", x1])
    if o.returncode != 0:
        return tally.fail(c, f"expand (max_faults 1) failed: {o.stderr.strip()}", one)
    g = json.load(open(x1))["faults"]
    if [f["name"] for f in g] != [f["name"] for f in single["faults"]] or \
            any(abs(a["probability"] - b["probability"]) > 1e-12 for a, b in zip(g, single["faults"])):
        tally.fail(c, f"max_faults 1 expansion {json.dumps(g)} != p/(1-p) priors {json.dumps(single['faults'])}", one)
    vals, trees = {}, {}
    for path, label in ((p1, "one"), (ps, "single")):
        tpath = os.path.join(tmp, f"{label}.tree.json")
        o = run(binary, ["solve", path, "-m", "exact", "--json", "-q", "-o", tpath])
        if o.returncode != 0:
            return tally.fail(c, f"solve ({label}) failed: {o.stderr.strip()}", one)
        vals[label], trees[label] = json.loads(o.stdout)["value"], tpath
    vref = solve_single(single)[0]
    if not (close(vals["one"], vref, 1e-6) and close(vals["single"], vref, 1e-6)):
        tally.fail(c, f"max_faults 1 optimum {vals['one']}, single-fault {vals['single']}, reference {vref}", one)
    for path, tpath, label in ((ps, trees["one"], "max_faults 1 tree on single"), (p1, trees["single"], "single tree on max_faults 1")):
        e = run(binary, ["evaluate", path, tpath, "--json"])
        if e.returncode != 0 or not close(json.loads(e.stdout).get("expected_duration"), vref, 1e-9):
            tally.fail(c, f"{label}: {e.stderr.strip() or e.stdout.strip()}", one)
    tally.ok("max_faults 1 == p/(1-p)")
    # features covered
    K = len(inst["faults"])
    for feat, on in (("  with poses", "poses" in inst), ("  with stationary", "stationary" in inst),
                     ("  identical base signatures", len({f["signature"] for f in inst["faults"]}) < K),
                     ("  m > K", inst["max_faults"] > K), ("  m == K", inst["max_faults"] == K),
                     ("  1 < m < K", 1 < inst["max_faults"] < K), ("  m == 1", inst["max_faults"] == 1),
                     ("  K == 1", K == 1), ("  ambiguity_groups in the input", "ambiguity_groups" in inst),
                     ("  masked groups in the optimum", "faults" in json.dumps(t))):
        if on:
            tally.ok(feat)

def base_bad():
    return {"name": "bad", "tasks": ["T1", "T2"],
            "faults": [{"name": "F1", "probability": 0.2, "signature": "10"},
                       {"name": "F2", "probability": 0.3, "signature": "01"},
                       {"name": "F3", "probability": 0.4, "signature": "11"}],
            "durations": [[0, 2, 3], [2, 0, 1], [3, 1, 0]], "max_faults": 2}

def bad_inputs():
    """(label, instance, tree or None): each must be refused."""
    cases = []
    def with_fault(k, **kw):
        b = base_bad(); b["faults"][k].update(kw); return b
    cases.append(("'+' in a fault name", with_fault(1, name="F2+x"), None))
    cases.append(("'+' in a fault name, max_faults 1", dict(with_fault(1, name="F2+x"), max_faults=1), None))
    cases.append(("'+' name equal to a hypothesis", with_fault(2, name="F1+F2"), None))
    for p in (0, 0.0, 1, 1.0, -0.1, 1.5):
        cases.append((f"probability {p}", with_fault(0, probability=p), None))
    cases.append(("probability 0, max_faults 1", dict(with_fault(0, probability=0.0), max_faults=1), None))
    cases.append(("probability 1, max_faults 1", dict(with_fault(0, probability=1.0), max_faults=1), None))
    for m in (0, -1, 1.5, "2", True):
        cases.append((f"max_faults {json.dumps(m)}", dict(base_bad(), max_faults=m), None))
    good = base_bad()
    leaf = lambda *n: {"fault": n[0]} if len(n) == 1 else {"faults": list(n)}
    ok_tree = {"task": "T1", "pass": leaf("F2"), "fail": {"task": "T2", "pass": leaf("F1"), "fail": leaf("F3", "F1+F2", "F1+F3", "F2+F3")}}
    cases.append(("tree naming F2+F1 (not file order)", good, {"task": "T1", "pass": leaf("F2"), "fail": {"task": "T2", "pass": leaf("F1"), "fail": leaf("F3", "F2+F1", "F1+F3", "F2+F3")}}))
    cases.append(("tree naming F1+F2+F3 at max_faults 2", good, {"task": "T1", "pass": leaf("F2"), "fail": {"task": "T2", "pass": leaf("F1"), "fail": leaf("F3", "F1+F2", "F1+F3", "F2+F3", "F1+F2+F3")}}))
    cases.append(("tree missing a hypothesis", good, {"task": "T1", "pass": leaf("F2"), "fail": {"task": "T2", "pass": leaf("F1"), "fail": leaf("F3", "F1+F2", "F1+F3")}}))
    cases.append(("tree splitting a masked group into two leaves", good, {"task": "T1", "pass": leaf("F2"), "fail": {"task": "T2", "pass": leaf("F1"), "fail": {"task": "T1", "pass": leaf("F3"), "fail": leaf("F1+F2", "F1+F3", "F2+F3")}}}))
    return cases, ok_tree

def check_bad(binary, tmp, tally):
    cases, ok_tree = bad_inputs()
    tp = os.path.join(tmp, "bad.tree.json")
    ip = os.path.join(tmp, "bad.json")
    # the sanity case: the base instance and its tree are accepted
    json.dump(base_bad(), open(ip, "w"))
    json.dump({"instance": "bad", "method": "hand", "tree": ok_tree}, open(tp, "w"))
    e = run(binary, ["evaluate", ip, tp, "--json"])
    if e.returncode != 0:
        tally.fail("bad/base", f"the base instance and tree are refused: {e.stderr.strip()}")
    for label, inst, tree in cases:
        json.dump(inst, open(ip, "w"))
        json.dump({"instance": "bad", "method": "hand", "tree": tree or ok_tree}, open(tp, "w"))
        cmds = [["evaluate", ip, tp]] if tree is not None else \
            [["validate", ip], ["expand", ip, "--out", os.path.join(tmp, "bad.out.json")],
             ["solve", ip, "-m", "exact", "-q"], ["evaluate", ip, tp]]
        for cmd in cmds:
            o = run(binary, cmd)
            err = o.stderr.strip()
            if o.returncode in (0, 101, -1) or "panicked" in o.stderr or "\n" in err or not err:
                tally.fail("bad", f"{label}: `diagseq {cmd[0]}` exit {o.returncode}, stderr {err!r}, stdout {o.stdout.strip()[:200]!r}\n  instance: {json.dumps(inst)}")
            else:
                tally.ok(f"bad input refused ({cmd[0]})")

def check(cases, seed, binary):
    rng = random.Random(seed)
    tally = Tally()
    with tempfile.TemporaryDirectory() as tmp:
        for c in range(cases):
            check_case(c, random_instance(rng, f"mf{c}"), tmp, binary, tally)
        check_bad(binary, tmp, tally)
    for feat in sorted(tally.count, key=lambda f: (f.startswith(" "), f)):
        print(f"{feat}: {tally.count[feat]}")
    print(f"{cases} cases, {tally.bad} disagreements")
    return tally.bad == 0

if __name__ == "__main__":
    a = sys.argv[1:]
    get = lambda flag, dflt: a[a.index(flag) + 1] if flag in a else dflt
    if a and a[0] == "check":
        ok = check(int(get("--cases", "300")), int(get("--seed", "1")), get("--bin", "target/release/diagseq"))
        sys.exit(0 if ok else 1)
    elif a and a[0] in ("solve", "expand") and len(a) >= 2:
        inst = json.load(open(a[1]))
        try:
            if a[0] == "expand":
                json.dump(expand(inst), open(a[2], "w"), indent=1)
                sys.exit(0)
            v, t = solve(inst)
        except (ValueError, KeyError) as e:
            print(f"error: {e}", file=sys.stderr); sys.exit(1)
        print(json.dumps({"value": v}))
        if "--tree-out" in a:
            json.dump({"instance": inst["name"], "method": "reference", "expected_duration": v, "tree": t}, open(get("--tree-out", ""), "w"))
    else:
        print(__doc__); sys.exit(2)
