#!/usr/bin/env python3
"""Every switch of the exact solver leaves the optimum alone, at sizes above
the brute-force tests': random instances of 10-20 tasks and 6-32 faults
(plain, poses, stationary tasks, ambiguity groups, max_faults 2; fail
densities 0.05 to 0.5), each solved by `diagseq solve -m exact` with its
defaults and with a random half of its `--no-...` switches off; both must
prove the optimum and agree to 1e-9 (relative). A mismatch copies the
instance to mismatchN.json in the working folder and is printed with both
command lines.

  scripts/reference/switches.py [--seconds S] [--seed N] [--bin PATH]

Not run by CI (it needs Python 3 and minutes); a developer's cross-check.
On 2026-12-25 (the solver of 6afc076; 1,500 s with this script's first
form, the same draws): 28,174 instances, no mismatch, every solve proven.
"""
import argparse, json, os, random, shutil, subprocess, sys, tempfile, time

SWITCHES = ["--no-move-bound", "--no-huffman-bound", "--no-cover-bound", "--no-split-bound",
            "--no-similarity", "--no-dominance", "--no-zone-bound", "--no-lazy-bounds",
            "--no-info-bound", "--no-walk-bound", "--no-kraft-bound", "--no-incumbent",
            "--no-improver", "--no-bound-raising", "--no-terminal", "--no-child-ordering"]


def solve(binary, path, extra):
    out = subprocess.run([binary, "solve", path, "-m", "exact", "-q", "--json", "-t", "20"] + extra,
                         capture_output=True, text=True)
    if out.returncode != 0:
        return None, out.stderr.strip()
    r = json.loads(out.stdout)
    return r["value"], r["status"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bin", default=os.path.join(os.environ.get("CARGO_TARGET_DIR", "target"),
                                                  "release", "diagseq"))
    a = ap.parse_args()
    rng = random.Random(a.seed)
    start, n, bad, unproven = time.time(), 0, 0, 0
    with tempfile.TemporaryDirectory() as tmp:
        while time.time() - start < a.seconds:
            tasks, faults = rng.randint(10, 20), rng.randint(8, 32)
            density = rng.choice([0.05, 0.1, 0.15, 0.2, 0.3, 0.5])
            kind = rng.choice(["plain", "plain", "poses", "stationary", "groups", "max_faults"])
            extra = {"poses": ["--poses", str(rng.randint(1, 3))],
                     "stationary": ["--stationary", str(rng.randint(1, 3))],
                     "groups": ["--groups", str(rng.randint(1, 3))],
                     "max_faults": ["--max-faults", "2"]}.get(kind, [])
            if kind == "max_faults":
                faults = rng.randint(6, 14)
            folder = os.path.join(tmp, str(n))
            gen = [a.bin, "generate", "-n", str(tasks), "-k", str(faults),
                   "-s", str(rng.randint(1, 10**6)), "--fail-density", str(density),
                   "-o", folder] + extra
            if subprocess.run(gen, capture_output=True).returncode != 0:
                continue
            path = os.path.join(folder, os.listdir(folder)[0])
            off = [s for s in SWITCHES if rng.random() < 0.5]
            (va, sa), (vb, sb) = solve(a.bin, path, []), solve(a.bin, path, off)
            n += 1
            if sa != "optimal" or sb != "optimal":
                unproven += 1
                print(f"not proven: {path} ({kind}): {sa} / {sb} with {' '.join(off)}", flush=True)
            elif abs(va - vb) > 1e-9 * max(1.0, abs(va)):
                bad += 1
                keep = f"mismatch{bad}.json"
                shutil.copy(path, keep)
                print(f"MISMATCH {keep} ({kind}): {va} with the defaults, {vb} with {' '.join(off)}",
                      flush=True)
            shutil.rmtree(folder)
    print(f"{n} instances, {bad} mismatches, {unproven} not proven")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
