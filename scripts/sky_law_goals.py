#!/usr/bin/python3
"""The laws on the moving sky (docs/sky.md, "Goals"): ftsmc-tracking and the
paper's ftsmc on the same dispersed draws of scenarios/leo_star_tracker.toml.

Runs `keepout montecarlo` once per law with the same seed and the issue's
dispersion (the epoch over a day, the start uniform at least 2 deg from the
cones, omega_sigma = 0.002) on the ideal actuator (unlimited torque). Run k
of both has the same epoch, start and rate, so the comparison is run by run.
Prints, per law: the statuses, each cone's violated runs and smallest margin,
the settle times, the peak torques; then the paired differences (settle
times where both settle, margins where both keep every cone). With
--replay it replays each run of the paper's law that entered a cone
(`keepout simulate --mc-run K`) and classifies it by its trajectory: the
first cone entered, and whether |omega| exceeded SPIN rad/s before (the
body spun up first) or not (the cone caught a slowly turning boresight).

    /usr/bin/python3 scripts/sky_law_goals.py --keepout build/keepout [--runs 1000] [--seed 1]
        [--threads 2] [--out out/sky_laws] [--replay]

Exit 1 when a campaign fails to run (a status other than 0 or 5, the
latter: some runs have status error, which is reported).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
from collections import Counter

SCENARIO = "scenarios/leo_star_tracker.toml"
SETS = [
    'actuator={type = "ideal"}',
    "montecarlo.initial_attitude=uniform",
    "montecarlo.epoch_spread_s=86400",
    "montecarlo.min_initial_margin_deg=2",
    "montecarlo.omega_sigma=0.002",
]
LAWS = ["ftsmc-tracking", "ftsmc"]
CONES = ["sun", "moon", "earth"]
SPIN = 0.05  # rad/s: ten times the campaign's rates


def sets_for(law):
    return [a for s in SETS + [f"controller.law={law}"] for a in ("--set", s)]


def run_campaign(keepout, law, a):
    out = os.path.join(a.out, law)
    cmd = [keepout, "montecarlo", SCENARIO, "--runs", str(a.runs), "--seed", str(a.seed),
           "--threads", str(a.threads), "-o", out] + sets_for(law)
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode not in (0, 5):
        sys.exit(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()}")
    with open(os.path.join(out, "runs.csv"), newline="") as f:
        rows = {int(r["run"]): r for r in csv.DictReader(f)}
    with open(os.path.join(out, "summary.json")) as f:
        return rows, json.load(f)


def quantile(v, p):
    return v[min(len(v) - 1, int(p * len(v)))] if v else float("nan")


def report(law, rows, summary):
    st = Counter(r["status"] for r in rows.values())
    print(f"## {law}: {dict(st)}")
    for c in summary["cones"]:
        m = c["min_margin_deg"]
        print(f"  {c['name']}: violated in {c['violated_runs']} runs, smallest margin {m['min']:.4g} deg "
              f"(p50 {m['p50']:.4g}, run {m['worst_run']})")
    for key in ("min_margin_deg", "settle_time_s", "peak_torque_Nm", "effort_Nms", "final_err_angle_deg"):
        m = summary["metrics"][key]
        print(f"  {key}: n {m['n']} min {m['min']:.4g} p50 {m['p50']:.4g} p95 {m['p95']:.4g} "
              f"p99 {m['p99']:.4g} max {m['max']:.4g}")
    for e in summary["errors"]:
        print(f"  error: {e['detail']} in {e['runs']} runs (the first: run {e['first_run']})")


def paired(a, b):
    keys = sorted(a)
    assert all(a[k]["epoch_utc"] == b[k]["epoch_utc"] and a[k]["q0_w"] == b[k]["q0_w"] for k in keys), "not the same draws"
    both = [k for k in keys if a[k]["status"] == "ok" and b[k]["status"] == "ok"]
    d = sorted(float(b[k]["settle_time_s"]) - float(a[k]["settle_time_s"]) for k in both)
    print(f"## paired, {LAWS[1]} minus {LAWS[0]}")
    print(f"  settle time where both settle ({len(both)} runs) [s]: p05 {quantile(d, 0.05):.1f} "
          f"p50 {quantile(d, 0.5):.1f} p95 {quantile(d, 0.95):.1f}")
    keep = [k for k in keys if a[k]["status"] in ("ok", "not_settled") and b[k]["status"] in ("ok", "not_settled")]
    m = sorted(float(b[k]["min_margin_deg"]) - float(a[k]["min_margin_deg"]) for k in keep)
    print(f"  smallest margin where both keep every cone ({len(keep)} runs) [deg]: p05 {quantile(m, 0.05):.3f} "
          f"p50 {quantile(m, 0.5):.4f} p95 {quantile(m, 0.95):.3f}")


def classify(keepout, rows, a):
    """Each violated run of the paper's law, replayed: (first cone entered, spun up before it)."""
    first, spun = Counter(), Counter()
    for k, r in sorted(rows.items()):
        if r["status"] != "violated":
            continue
        out = os.path.join(a.out, "replay", str(k))
        cmd = [keepout, "simulate", SCENARIO] + sets_for(LAWS[1]) + ["--mc-run", str(k), "--seed", str(a.seed), "-o", out]
        if subprocess.run(cmd, capture_output=True).returncode not in (0, 3):  # 3: the run stopped (inside_cone)
            sys.exit(f"{' '.join(cmd)} failed")
        with open(os.path.join(out, "trajectory.csv"), newline="") as f:
            spin_cone = None
            for x in csv.DictReader(f):
                margins = {c: float(x[f"margin_{c}_deg"]) for c in CONES}
                nearest = min(margins, key=margins.get)
                if margins[nearest] <= 0.0:  # the rates of the samples before this one decide
                    first[nearest] += 1
                    spun[("spun up beside " + spin_cone) if spin_cone else ("entered slowly: " + nearest)] += 1
                    break
                w = math.sqrt(sum(float(x["omega_" + ax]) ** 2 for ax in "xyz"))
                if spin_cone is None and w > SPIN:
                    spin_cone = nearest
    print(f"## {LAWS[1]}'s violated runs, replayed")
    print(f"  the first cone entered: {dict(first)}")
    print(f"  |omega| > {SPIN} rad/s before the entry (and the nearest cone then), or not: {dict(spun)}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--keepout", default="build/keepout")
    p.add_argument("--runs", type=int, default=1000)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default="out/sky_laws")
    p.add_argument("--replay", action="store_true")
    a = p.parse_args()
    keepout = os.path.abspath(a.keepout)
    os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    results = {law: run_campaign(keepout, law, a) for law in LAWS}
    for law in LAWS:
        report(law, *results[law])
    paired(results[LAWS[0]][0], results[LAWS[1]][0])
    if a.replay:
        classify(keepout, results[LAWS[1]][0], a)


if __name__ == "__main__":
    main()
