#!/usr/bin/env python3
"""The containment depth bound of results/bench/exact-long.txt (tried, not kept).

Usage: diagseq expand M2.json --out E.json; python3 contain-depth.py E.json
Prints, for the expanded (single-fault) instance over hypotheses, one leaf
per distinct signature (its hypotheses' priors summed): the Huffman cost of
the priors (the expected-depth bound the solver uses), and the
weighted Kraft bound: each hypothesis h passes at least a_h tasks (a least
hitting set of sig(g) minus sig(h) over the g whose signature strictly
contains h's) and fails at least b_h (the g strictly inside), and
sum_h x^f_h (1-x)^s_h = 1 in any tree, so for any lambda >= 0
sum_h p_h d_h >= sum_h min_{s>=a_h, f>=b_h} (p_h (s+f) + lambda x^f (1-x)^s) - lambda,
with exact hitting sets and with the cheap lower bounds (disjoint packing,
largest degrees). The least expected depth itself is the exact optimum of
the instance with every move 1 and every return 0 (see unit_cost below).
Needs only the standard library; exact hitting sets by branch and bound
(seconds at 325 hypotheses, minutes at 820).
"""
import heapq
import json
import sys


def main(path):
    inst = json.load(open(path))
    n = len(inst["tasks"])
    faults = inst["faults"]
    total = sum(f["probability"] for f in faults)
    # One leaf per signature (an ambiguity group's members share it), as in
    # the solver: Kraft's equality is over leaves.
    mass = {}
    for f in faults:
        s = int(f["signature"][::-1], 2)
        mass[s] = mass.get(s, 0.0) + f["probability"] / total
    sig = sorted(mass)
    p = [mass[s] for s in sig]
    k = len(sig)
    pc = lambda s: bin(s).count("1")

    def minimal(sets):
        out = []
        for s in sorted(set(sets), key=pc):
            if not any(m & s == m for m in out):
                out.append(s)
        return out

    def exact(sets):
        mins = minimal(sets)
        best = [n + 1]

        def bb(chosen, c):
            if c >= best[0]:
                return
            for s in mins:
                if not s & chosen:
                    t = s
                    while t:
                        b = t & -t
                        t ^= b
                        bb(chosen | b, c + 1)
                    return
            best[0] = c

        bb(0, 0)
        return best[0] if mins else 0

    def cheap(sets):
        if not sets:
            return 0
        used, packed = 0, 0
        for s in sorted(set(sets), key=pc):
            if not s & used:
                used |= s
                packed += 1
        deg = sorted((sum(s >> t & 1 for s in sets) for t in range(n)), reverse=True)
        acc, t = 0, 0
        for d in deg:
            acc += d
            t += 1
            if acc >= len(sets):
                break
        return max(packed, t)

    counts = {"exact": [], "cheap": []}
    for h in range(k):
        up, down = [], []
        for g in range(k):
            if g == h:
                continue
            if sig[g] & sig[h] == sig[h]:
                up.append(sig[g] & ~sig[h])
            elif sig[g] & sig[h] == sig[g]:
                down.append(sig[h] & ~sig[g])
        counts["exact"].append((exact(up), exact(down)))
        counts["cheap"].append((cheap(up), cheap(down)))

    def term(ph, a, b, lam, x):
        best = float("inf")
        for s in range(a, a + 25):
            for f in range(b, b + 25):
                if s + f >= 1:
                    best = min(best, ph * (s + f) + lam * x**f * (1 - x) ** s)
        return best

    def bound(c):
        best = 0.0
        for xi in range(2, 19):
            x = xi / 20
            for li in range(-32, 16):
                lam = 2 ** (li / 4)
                best = max(best, sum(term(p[h], *c[h], lam, x) for h in range(k)) - lam)
        return best

    q = list(p)
    heapq.heapify(q)
    huff = 0.0
    while len(q) > 1:
        a, b = heapq.heappop(q), heapq.heappop(q)
        huff += a + b
        heapq.heappush(q, a + b)
    print(f"{path}: {len(faults)} hypotheses, {k} distinct signatures")
    print(f"  Huffman cost of the priors          {huff:.4f}")
    print(f"  Kraft bound, cheap counts (1 x)     {bound(counts['cheap']):.4f}")
    print(f"  Kraft bound, exact counts (1 x)     {bound(counts['exact']):.4f}")


def unit_cost(path, out):
    """The instance with every move 1 and every return 0: its optimum is the least expected depth."""
    d = json.load(open(path))
    m = len(d["tasks"]) + 1
    d["durations"] = [[0.0 if i == j or j == 0 else 1.0 for j in range(m)] for i in range(m)]
    for key in ("locations", "home", "generator"):
        d.pop(key, None)
    json.dump(d, open(out, "w"))


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--unit-cost":
        unit_cost(sys.argv[2], sys.argv[3])
    else:
        main(sys.argv[1])
