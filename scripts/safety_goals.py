#!/usr/bin/python3
"""The safety filter's goal campaigns (docs/safety.md, "Goals").

For every case and nominal law, runs `keepout montecarlo` twice with the same
seed, without and with `[safety] filter = "cbf"`, and reports per pair:
viable starts, violations (unfiltered; filtered among viable and non-viable
starts), the share of viable filtered runs that settled, the median settle
times on the runs the unfiltered law does not violate, and the runs that
stalled (viable, filtered, not settled, not violated).

    /usr/bin/python3 scripts/safety_goals.py --keepout build/keepout --runs 1000 \
        [--only NAME] [--json out.json]

Run k of both campaigns has the same draw (the draws depend only on the
scenario, the seed and k), so the comparison is run by run.
"""
import argparse
import json
import math
import os
import statistics
import tempfile

from goal_campaigns import CAMPAIGN, SMALL, campaign

NONE = ["disturbance.model=none", "disturbance.bound=0"]
PAPER = []  # the scenarios' own disturbance: the paper's, bound 0.9 N m
DURATION = ["simulation.duration=400"]

# (name, scenario, max torque per axis [N m], disturbance overrides)
CASES = [
    ("E1, 2 N m, paper disturbance", "scenarios/example1.toml", 2.0, PAPER),
    ("E1, 1 N m, small disturbance", "scenarios/example1.toml", 1.0, SMALL),
    ("E1, 0.5 N m, no disturbance", "scenarios/example1.toml", 0.5, NONE),
    ("E2, 2 N m, paper disturbance", "scenarios/example2.toml", 2.0, PAPER),
    ("E2, 1 N m, small disturbance", "scenarios/example2.toml", 1.0, SMALL),
    ("E2, 0.5 N m, no disturbance", "scenarios/example2.toml", 0.5, NONE),
]
# The paper's disturbance (bound 0.9 N m) at 1 N m: how conservative the filter is there.
PAPER_AT_1NM = [
    ("E1, 1 N m, paper disturbance", "scenarios/example1.toml", 1.0, PAPER),
    ("E2, 1 N m, paper disturbance", "scenarios/example2.toml", 1.0, PAPER),
]
# The wheel scenarios (docs/actuators.md) as they are: their own wheels,
# disturbance and duration (torque None: no box).
WHEELS = [
    ("example1_wheels", "scenarios/example1_wheels.toml", None, []),
    ("smallsat_sun", "scenarios/smallsat_sun.toml", None, []),
]
LAWS = ["ftsmc", "kulumani-lee", "geometric-pd"]


def settle(row):
    return float(row["settle_time_s"]) if row["settle_time_s"] else math.inf


def pair(keepout, case, law, runs, seed):
    name, scenario, torque, dist = case
    box = [f"actuator.max_torque=[{torque},{torque},{torque}]"] + DURATION if torque else []
    sets = CAMPAIGN + dist + box + [f"controller.law={law}"]
    with tempfile.TemporaryDirectory() as tmp:
        base = campaign(keepout, scenario, sets, runs, seed, os.path.join(tmp, "none"))
        filt = campaign(keepout, scenario, sets + ["safety.filter=cbf"], runs, seed, os.path.join(tmp, "cbf"))
    viable = [k for k, r in filt.items() if r["viable_start"] == "1" and r["status"] != "error"]
    nonviable = [k for k, r in filt.items() if r["viable_start"] == "0" and r["status"] != "error"]
    kept = [k for k in base if base[k]["status"] not in ("violated", "error")]
    m_base = statistics.median(settle(base[k]) for k in kept) if kept else math.nan
    m_filt = statistics.median(settle(filt[k]) for k in kept) if kept else math.nan
    stalled = [k for k in viable if filt[k]["status"] == "not_settled"]
    return {
        "case": name, "law": law, "runs": runs, "seed": seed,
        "viable": len(viable), "nonviable": len(nonviable),
        "violated_unfiltered": sum(r["status"] == "violated" for r in base.values()),
        "violated_viable": sum(filt[k]["status"] == "violated" for k in viable),
        "violated_nonviable": sum(filt[k]["status"] == "violated" for k in nonviable),
        "settled_viable": sum(filt[k]["status"] == "ok" for k in viable),
        "stalled_viable": len(stalled),
        "stalled_runs": stalled[:10],
        "runs_infeasible": sum(int(filt[k]["filter_infeasible_steps"]) > 0 for k in viable),
        "runs_wheel_speed_limited": sum(int(filt[k].get("wheel_speed_saturated_steps") or 0) > 0 for k in viable),
        "median_settle_unfiltered_s": m_base,
        "median_settle_filtered_s": m_filt,
        "settle_ratio": m_filt / m_base if m_base > 0 else math.nan,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keepout", default="build/keepout")
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--only", help="run only the cases whose name contains this")
    ap.add_argument("--laws", default=",".join(LAWS))
    ap.add_argument("--json", help="also write the rows to this file")
    ap.add_argument("--paper-at-1nm", action="store_true",
                    help="run the paper's disturbance at 1 N m instead of the goal cases")
    ap.add_argument("--wheels", action="store_true",
                    help="run the wheel scenarios (example1_wheels, smallsat_sun) instead of the goal cases")
    a = ap.parse_args()
    rows = []
    print("| case | law | viable | violated (no filter) | violated viable / non-viable (cbf) | settled viable "
          "| stalled | median settle none -> cbf [s] | ratio |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for case in (PAPER_AT_1NM if a.paper_at_1nm else WHEELS if a.wheels else CASES):
        if a.only and a.only not in case[0]:
            continue
        for law in a.laws.split(","):
            r = pair(a.keepout, case, law, a.runs, a.seed)
            rows.append(r)
            print(f"| {r['case']} | {law} | {r['viable']}/{r['runs']} | {r['violated_unfiltered']} "
                  f"| {r['violated_viable']} / {r['violated_nonviable']} "
                  f"| {100.0 * r['settled_viable'] / max(1, r['viable']):.1f} % | {r['stalled_viable']} "
                  f"| {r['median_settle_unfiltered_s']:.2f} -> {r['median_settle_filtered_s']:.2f} "
                  f"| {r['settle_ratio']:.3f} |", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
