"""What the goal scripts share (safety_goals.py, sensing_goals.py): running
one `keepout montecarlo` campaign and reading its rows, the campaigns'
dispersion and the safety issue's small disturbance."""
import csv
import os
import subprocess
import sys

# Uniform starts at least 2 deg from every cone, with a rate dispersion.
CAMPAIGN = [
    "montecarlo.initial_attitude=uniform",
    "montecarlo.min_initial_margin_deg=2",
    "montecarlo.omega_sigma=0.01",
]
# The safety issue's small disturbance: 0.05 N m per axis at the paper's
# frequencies and phases, bound 0.1 N m (docs/safety.md, "Goals").
SMALL = [
    "disturbance.model=sinusoid",
    "disturbance.amplitude=[0.05,0.05,0.05]",
    "disturbance.frequency=[0.6283185307179586,0.3141592653589793,0.15707963267948966]",
    "disturbance.phase=[0,1.5707963267948966,0]",
    "disturbance.bound=0.1",
]


def campaign(keepout, scenario, sets, runs, seed, out):
    """Runs the campaign into out; its runs.csv rows by run index. Exits on a failed command."""
    cmd = [keepout, "montecarlo", scenario, "--runs", str(runs), "--seed", str(seed), "-o", out]
    for s in sets:
        cmd += ["--set", s]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()}")
    with open(os.path.join(out, "runs.csv"), newline="") as f:
        return {int(r["run"]): r for r in csv.DictReader(f)}
