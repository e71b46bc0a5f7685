#!/usr/bin/env python3
"""Test counts on a multi-fault instance: the tree's, Huffman's and the exact
per-hypothesis hitting sets' (issue #14's 25x40, m = 2 gap).

usage: m2-test-counts.py DIAGSEQ INSTANCE.json WORKDIR

Expands INSTANCE (diagseq expand), solves it with local search (diagseq solve
-m ls -o), and prints, weighted by the hypotheses' priors:
- the number of tests on the LS tree's path to each hypothesis;
- Huffman's expected depth over the distinct signatures (and their entropy);
- the fewest tests that tell each hypothesis from every other one (an exact
  minimum hitting set of the signature differences, by branch and bound).
Standard library only.
"""
import heapq
import json
import math
import subprocess
import sys


def main():
    diagseq, inst, work = sys.argv[1], sys.argv[2], sys.argv[3]
    exp, tree = f"{work}/expanded.json", f"{work}/ls-tree.json"
    subprocess.run([diagseq, "expand", inst, "-o", exp], check=True, capture_output=True)
    subprocess.run([diagseq, "solve", inst, "-m", "ls", "-o", tree], check=True, capture_output=True)
    d = json.load(open(exp))
    n = len(d["tasks"])
    hyps = [(f["name"], f["probability"], int(f["signature"][::-1], 2)) for f in d["faults"]]
    total = sum(p for _, p, _ in hyps)
    depth = {}

    def walk(v, k):
        if "task" in v:
            walk(v["pass"], k + 1)
            walk(v["fail"], k + 1)
        elif "fault" in v:
            depth[v["fault"]] = k
        else:
            for f in v["faults"]:
                depth[f] = k

    walk(json.load(open(tree))["tree"], 0)
    mass = {}
    for _, p, s in hyps:
        mass[s] = mass.get(s, 0.0) + p / total
    heap = list(mass.values())
    heapq.heapify(heap)
    huffman = 0.0
    while len(heap) > 1:
        a, b = heapq.heappop(heap), heapq.heappop(heap)
        huffman += a + b
        heapq.heappush(heap, a + b)
    entropy = -sum(p * math.log2(p) for p in mass.values())

    def minimal(sets):
        out = []
        for s in sorted(set(sets), key=lambda x: bin(x).count("1")):
            if not any(o & s == o for o in out):
                out.append(s)
        return out

    def hitting(sets):
        best = [n]

        def rec(chosen, k):
            if k >= best[0]:
                return
            un = None
            for s in sets:
                if s & chosen == 0 and (un is None or bin(s).count("1") < bin(un).count("1")):
                    un = s
            if un is None:
                best[0] = k
                return
            x = un
            while x:
                b = x & -x
                x ^= b
                rec(chosen | b, k + 1)

        rec(0, 0)
        return best[0]

    sigs = list(mass)
    hs = sum(mass[s] * hitting(minimal([s ^ o for o in sigs if o != s])) for s in sigs)
    tests = sum(p * depth[name] for name, p, _ in hyps) / total
    print(f"{inst}: {len(hyps)} hypotheses, {len(sigs)} distinct signatures, {n} tasks")
    print(f"tests on the LS tree's paths: {tests:.3f}")
    print(f"Huffman expected depth: {huffman:.3f} (entropy {entropy:.3f} bits)")
    print(f"exact per-hypothesis hitting sets: {hs:.3f}")


main()
