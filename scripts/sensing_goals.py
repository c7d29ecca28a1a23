#!/usr/bin/python3
"""The sensing goal campaigns (docs/sensing.md, "Goals").

For every case and law, runs `keepout montecarlo` twice with the same seed:
once reading the true state, once reading the MEKF's estimate from the goal
sensors (a 5 arcsec tracker at 5 Hz, a 0.01 deg/sqrt(h) gyro at the control
rate) with one control period of delay; `--stress` runs the filter cases with
poor sensors instead (STRESS). Run k of both has the same start, so
the comparison is run by run. Reports per pair: violations, the median and
95th percentile settle time, chattering and final pointing error, and the
estimate's RMS error. The filter cases add `[safety] filter = "cbf"` at
1 N m with the safety issue's small disturbance and report the violations
among viable starts.

    /usr/bin/python3 scripts/sensing_goals.py --keepout build/keepout --runs 1000 \
        [--only NAME] [--json out.json] [--stress]
"""
import argparse
import json
import math
import os
import tempfile

from goal_campaigns import CAMPAIGN, SMALL, campaign

SENSORS = [
    "estimator.type=mekf",
    "sensors.star_tracker.noise_cross_arcsec=5",
    "sensors.star_tracker.rate_hz=5",
    "sensors.gyro.arw_deg_per_sqrt_h=0.01",
    "timing.delay_steps=1",
]
# A poor attitude solution: a 60 arcsec tracker at 1 Hz, a 0.3 deg/sqrt(h)
# gyro with a 10 deg/h bias, a 1 deg initial error and three periods of delay
# (--stress): where the filter's estimation margin is measurable.
STRESS = [
    "estimator.type=mekf",
    "sensors.star_tracker.noise_cross_arcsec=60",
    "sensors.star_tracker.noise_about_arcsec=480",
    "sensors.star_tracker.rate_hz=1",
    "sensors.gyro.arw_deg_per_sqrt_h=0.3",
    "sensors.gyro.rrw_deg_per_h_per_sqrt_h=0.1",
    "sensors.gyro.initial_bias_deg_per_h=10",
    "estimator.initial_sigma_deg=1",
    "timing.delay_steps=3",
]
FILTER = SMALL + ["actuator.max_torque=[1,1,1]", "simulation.duration=400", "safety.filter=cbf"]

# (name, scenario, extra overrides for both runs of the pair)
CASES = [
    ("E1", "scenarios/example1.toml", []),
    ("E2", "scenarios/example2.toml", []),
]
FILTER_CASES = [
    ("E1, cbf at 1 N m", "scenarios/example1.toml", FILTER),
    ("E2, cbf at 1 N m", "scenarios/example2.toml", FILTER),
]
# (label, overrides): the laws and gains compared.
LAWS = [
    ("ftsmc", ["controller.law=ftsmc"]),
    ("ftsmc, phi = 1e-3", ["controller.law=ftsmc", "controller.boundary_layer=0.001"]),
    ("ftsmc, phi = 1e-2", ["controller.law=ftsmc", "controller.boundary_layer=0.01"]),
    ("kulumani-lee", ["controller.law=kulumani-lee"]),
]
FILTER_LAWS = [
    ("ftsmc, margin 3 sigma", ["controller.law=ftsmc"]),
    ("ftsmc, margin 0", ["controller.law=ftsmc", "estimator.margin_sigma=0"]),
    ("ftsmc, phi = 1e-3, margin 3 sigma", ["controller.law=ftsmc", "controller.boundary_layer=0.001"]),
    ("kulumani-lee, margin 3 sigma", ["controller.law=kulumani-lee"]),
]


def quantile(values, p):
    """Nearest rank, as the campaign summaries (docs/montecarlo.md)."""
    v = sorted(values)
    if not v:
        return math.nan
    return v[max(0, math.ceil(p / 100.0 * len(v)) - 1)]


def column(rows, name, keep=None):
    out = []
    for k, r in rows.items():
        if r["status"] == "error" or (keep is not None and k not in keep):
            continue
        out.append(float(r[name]) if r[name] else math.inf)
    return out


def stats(rows, keep=None):
    return {
        "violated": sum(r["status"] == "violated" for k, r in rows.items() if keep is None or k in keep),
        "not_settled": sum(r["status"] == "not_settled" for k, r in rows.items() if keep is None or k in keep),
        "settle_p50_s": quantile(column(rows, "settle_time_s", keep), 50),
        "settle_p95_s": quantile(column(rows, "settle_time_s", keep), 95),
        "chattering_p50": quantile(column(rows, "chattering_Nm_per_s", keep), 50),
        "chattering_p95": quantile(column(rows, "chattering_Nm_per_s", keep), 95),
        "final_err_p50_deg": quantile(column(rows, "final_err_angle_deg", keep), 50),
        "final_err_p95_deg": quantile(column(rows, "final_err_angle_deg", keep), 95),
        "min_margin_deg": min(column(rows, "min_margin_deg", keep) or [math.nan]),
    }


def pair(keepout, case, law, runs, seed, sensors):
    name, scenario, extra = case
    label, law_sets = law
    sets = CAMPAIGN + extra + law_sets
    with tempfile.TemporaryDirectory() as tmp:
        truth = campaign(keepout, scenario, sets, runs, seed, os.path.join(tmp, "truth"))
        noisy = campaign(keepout, scenario, sets + sensors, runs, seed, os.path.join(tmp, "mekf"))
    viable = {k for k, r in noisy.items() if r["viable_start"] == "1" and r["status"] != "error"}
    row = {"case": name, "law": label, "runs": runs, "seed": seed, "viable": len(viable),
           "truth": stats(truth), "mekf": stats(noisy),
           "truth_viable": stats(truth, viable), "mekf_viable": stats(noisy, viable),
           "est_err_rms_p50_deg": quantile(column(noisy, "est_err_rms_deg"), 50),
           "est_err_max_deg": max(column(noisy, "est_err_max_deg") or [math.nan]),
           "errors": sum(r["status"] == "error" for r in noisy.values())}
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keepout", default="build/keepout")
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--only", help="run only the cases whose name contains this")
    ap.add_argument("--json", help="also write the rows to this file")
    ap.add_argument("--stress", action="store_true",
                    help="run only the filter cases, with the poor sensors of STRESS instead of the goal sensors")
    a = ap.parse_args()
    sensors = STRESS if a.stress else SENSORS
    rows = []
    print("| case | law | violated truth -> mekf | median settle [s] | p95 settle [s] | median chattering [N m/s] "
          "| median final error [deg] | p95 final error [deg] | est. error RMS, median [deg] "
          "| smallest margin truth -> mekf [deg] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for case in [] if a.stress else CASES:
        if a.only and a.only not in case[0]:
            continue
        for law in LAWS:
            r = pair(a.keepout, case, law, a.runs, a.seed, sensors)
            rows.append(r)
            t, m = r["truth"], r["mekf"]
            print(f"| {r['case']} | {r['law']} | {t['violated']} -> {m['violated']} "
                  f"| {t['settle_p50_s']:.2f} -> {m['settle_p50_s']:.2f} | {t['settle_p95_s']:.2f} -> {m['settle_p95_s']:.2f} "
                  f"| {t['chattering_p50']:.1f} -> {m['chattering_p50']:.1f} "
                  f"| {t['final_err_p50_deg']:.2e} -> {m['final_err_p50_deg']:.2e} "
                  f"| {t['final_err_p95_deg']:.2e} -> {m['final_err_p95_deg']:.2e} | {r['est_err_rms_p50_deg']:.2e} "
                  f"| {t['min_margin_deg']:.3f} -> {m['min_margin_deg']:.3f} |",
                  flush=True)
    print()
    print("| case | law | viable | violated viable truth -> mekf | settled viable mekf | median settle viable [s] "
          "| median chattering [N m/s] | smallest margin viable truth -> mekf [deg] | est. error max [deg] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for case in FILTER_CASES:
        if a.only and a.only not in case[0]:
            continue
        for law in FILTER_LAWS:
            r = pair(a.keepout, case, law, a.runs, a.seed, sensors)
            rows.append(r)
            t, m = r["truth_viable"], r["mekf_viable"]
            settled = r["viable"] - m["violated"] - m["not_settled"]
            print(f"| {r['case']} | {r['law']} | {r['viable']}/{r['runs']} | {t['violated']} -> {m['violated']} "
                  f"| {100.0 * settled / max(1, r['viable']):.1f} % "
                  f"| {t['settle_p50_s']:.2f} -> {m['settle_p50_s']:.2f} "
                  f"| {t['chattering_p50']:.1f} -> {m['chattering_p50']:.1f} "
                  f"| {t['min_margin_deg']:.3f} -> {m['min_margin_deg']:.3f} "
                  f"| {r['est_err_max_deg']:.3f} |", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
