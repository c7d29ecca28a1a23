#!/usr/bin/python3
"""The worst case in instructions (docs/performance.md, "The worst case in
instructions"): deterministic instruction counts of one control update,
the worst found by a search beside the typical step, per law and for the
safety filter with 1, 3 and 8 cones, counted by valgrind's callgrind.

Usage: scripts/worst_case_instructions.py [--build BUILD] [--rounds R] [--seed S]

The driver is BUILD/bench/keepout_worst_case_driver (bench/worst_case_driver.cpp).
1. The filter's starts: the work-counter search of tests/safety_search.hpp,
   run natively (`driver search N`), one point per score, and the points
   of the searches with fewer cones, the added cones far (a smaller
   problem's worst state is one of the larger's).
   The laws' starts: 24 random states per law (seeded).
2. R rounds of a seeded local search on the instruction count itself: each
   round perturbs the three most expensive points of each law and cone
   count eight times, and callgrind counts every point (one valgrind run per
   round, `driver measure`, one dump per point).
3. The typical step: the mean over a whole filtered run, 20 001 control
   steps (one valgrind run; its total over the steps).
Callgrind counts instructions, not time: the same binary, input and
valgrind give the same counts on any machine, and a count does not drift
with the load.
Prints a Markdown table. Exit 2 on bad arguments, 1 when a run fails.
"""
import argparse
import glob
import os
import random
import re
import subprocess
import sys
import tempfile

LAWS = ["ftsmc", "ftsmc-unconstrained", "ftsmc-tracking", "kulumani-lee", "geometric-pd"]
CONES = [1, 3, 8]


def run_callgrind(driver, cases, workdir):
    """Instruction counts of each case line, {label: Ir}, and the steps of run cases."""
    for f in glob.glob(os.path.join(workdir, "callgrind.out*")):
        os.remove(f)
    out = os.path.join(workdir, "callgrind.out")
    proc = subprocess.run(
        ["valgrind", "--tool=callgrind", "--instr-atstart=no", "--collect-atstart=no",
         f"--callgrind-out-file={out}", driver, "measure"],
        input="".join(c + "\n" for c in cases), capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"worst_case_instructions: the driver failed under callgrind:\n{proc.stderr[-2000:]}")
    counts = {}
    for path in glob.glob(out + "*"):
        label, total = None, None
        with open(path) as f:
            for line in f:
                m = re.match(r"desc: Trigger: Client Request: (\S+)", line)
                if m:
                    label = m.group(1)
                m = re.match(r"(?:summary|totals): (\d+)", line)
                if m:
                    total = int(m.group(1))
        if label is not None and total is not None:
            counts[label] = total
    steps = {}
    for line in proc.stdout.splitlines():
        m = re.match(r"steps (\S+) (\d+)", line)
        if m:
            steps[m.group(1)] = int(m.group(2))
        m = re.match(r"passes (\S+) (.*)", line)
        if m:
            steps["passes " + m.group(1)] = [int(x) for x in m.group(2).split()]
    missing = [c.split()[1] for c in cases if c.split()[1] not in counts]
    if missing:
        sys.exit(f"worst_case_instructions: no count for {', '.join(missing[:5])}")
    return counts, steps


def case_line(kind, label, key, u):
    return f"{kind} {label} {key} " + " ".join(float(x).hex() for x in u)


def perturb(rng, u, sigma):
    return [min(1.0, max(0.0, x + sigma * rng.gauss(0.0, 1.0))) for x in u]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--seed", type=int, default=20261222)
    a = ap.parse_args()
    driver = os.path.join(a.build, "bench", "keepout_worst_case_driver")
    if not os.access(driver, os.X_OK):
        print(f"worst_case_instructions: {driver} is missing: build the target keepout_worst_case_driver",
              file=sys.stderr)
        return 2
    if a.rounds < 0:
        print("worst_case_instructions: --rounds must be >= 0", file=sys.stderr)
        return 2
    rng = random.Random(a.seed)
    # points[(kind, key)] = list of (u, score name or "random")
    points = {}
    for n in CONES:
        out = subprocess.run([driver, "search", str(n)], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            f = line.split()
            points.setdefault(("filter", str(n)), []).append(([float.fromhex(x) for x in f[3:]], f[1].split("_", 1)[1]))
    # A worst state with fewer cones is one with more, the others far: each
    # added cone of the smallest half-angle (its coordinate 0) with its axis
    # opposite the boresight (polar coordinate 1), so the search with n cones
    # starts from the smaller searches' points too.
    for n in CONES:
        for m in (k for k in CONES if k < n):
            for u, origin in list(points[("filter", str(m))]):
                if origin.endswith("cones"):
                    continue
                points[("filter", str(n))].append((u + [1.0, 0.0, 0.0] * (n - m), f"{origin}, from {m} cones"))
    for law in LAWS:
        points[("law", law)] = [([rng.random() for _ in range(6)], "random") for _ in range(24)]
    best = {}  # (kind, key) -> list of (Ir, u, origin), most expensive first
    with tempfile.TemporaryDirectory() as work:
        for r in range(a.rounds + 1):
            cases, index = [], {}
            for (kind, key), pts in points.items():
                for j, (u, origin) in enumerate(pts):
                    label = f"{kind}_{key}_{r}_{j}"
                    index[label] = (kind, key, u, origin)
                    cases.append(case_line(kind, label, key, u))
            counts, _ = run_callgrind(driver, cases, work)
            for label, (kind, key, u, origin) in index.items():
                best.setdefault((kind, key), []).append((counts[label], u, origin))
            for k in best:
                best[k].sort(key=lambda t: -t[0])
                del best[k][8:]
            sigma = 0.05 * 0.5 ** r
            points = {k: [(perturb(rng, u, sigma), f"{origin}+local") for (_, u, origin) in v[:3] for _ in range(8)]
                      for k, v in best.items()}
            print(f"round {r}: {len(cases)} points counted", file=sys.stderr)
        runs = [f"filter-run filter{n} {n}" for n in CONES] + [f"law-run law_{law} {law}" for law in LAWS]
        runs += [case_line("law-fixed", f"fixed_{law}", law, best[("law", law)][0][1]) for law in LAWS]
        counts, steps = run_callgrind(driver, runs, work)
    print("| update | typical step (mean over the run) | worst found | worst / typical | found by |")
    print("| --- | ---: | ---: | ---: | --- |")
    for law in LAWS:
        typ = counts[f"law_{law}"] / steps[f"law_{law}"]
        w, _, origin = best[("law", law)][0]
        fixed = counts[f"fixed_{law}"]
        print(f"| law `{law}` | {typ:,.0f} | {w:,} ({fixed:,} with the desired frame unchanged) | {w / typ:.2f} | {origin} |")
    for n in CONES:
        typ = counts[f"filter{n}"] / steps[f"filter{n}"]
        w, _, origin = best[("filter", str(n))][0]
        print(f"| filter, {n} cone{'s' if n > 1 else ''} | {typ:,.0f} | {w:,} | {w / typ:.2f} | {origin} |")
    print()
    for n in CONES:
        active, *solves = steps[f"passes filter{n}"]
        print(f"The filter's run with {n} cone{'s' if n > 1 else ''}: {steps[f'filter{n}']:,} steps, {active:,} active; "
              f"steps with 0, 1, 2, 3 solves: {', '.join(f'{c:,}' for c in solves)}.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
