"""keepout.check: the analyses of `keepout check` as a dict.

Each number is compared with an independent path: the margins with
keepout.margins, viability with the simulator's viable_start, the law's
torque at t = 0 with the run's first row, and every figure with the line the
CLI prints from the same library call (keepout::checkProblem).
"""

import math
import re

import numpy as np
import pytest

import keepout


def g(x, digits):
    """A number as the CLI's fmt "{:.<digits>g}" prints it."""
    return f"{x:.{digits}g}"


def cli_check(run_cli, path, sets=()):
    args = [a for s in sets for a in ("--set", s)]
    proc = run_cli("check", path, *args)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_constraints_and_viability(example1, run_cli):
    sc = keepout.load_scenario(example1)
    c = keepout.check(sc)
    assert set(c) == {"constraints", "viability", "torque_limit", "wheels"}
    assert c["torque_limit"] is None and c["wheels"] is None
    [k] = c["constraints"]
    assert (k["name"], k["kind"], k["sensor"]) == ("keep_out_1", "keep_out", "boresight")
    m = keepout.margins(sc, sc.initial_R)
    assert k["initial_margin_deg"] == pytest.approx(m["deg"][0], abs=1e-12)
    assert k["initial_m"] == pytest.approx(m["cos"][0], abs=1e-15)
    assert k["desired_margin_deg"] == pytest.approx(keepout.margins(sc, sc.desired_R)["deg"][0], abs=1e-12)
    assert k["half_angle_deg"] == pytest.approx(sc.cones[0]["half_angle_deg"], abs=1e-12)
    v = c["viability"]
    assert v["braking"] == "unbounded" and v["viable"] and v["guaranteed_brake_Nm"] == math.inf
    assert v["barrier_deg"] == pytest.approx(k["initial_margin_deg"], abs=1e-12)  # buffer 0, nothing to stop
    out = cli_check(run_cli, example1)
    assert f"minus buffer_deg is {g(v['barrier_deg'], 6)} deg" in out


@pytest.mark.parametrize("omega, viable", [("[0.001, 0.001, 0.001]", True), ("[0.01, 0.01, 0.01]", False)])
def test_viability_with_a_box_is_the_runs_viable_start(example1, run_cli, omega, viable):
    sets = ["actuator.max_torque=[1, 1, 1]", f"initial.omega={omega}", "simulation.duration=5"]
    sc = keepout.load_scenario(example1, sets)
    v = keepout.check(sc)["viability"]
    assert v["braking"] == "bounded" and v["viable"] is viable
    assert keepout.simulate(sc, trajectory=False).summary["viable_start"] is viable
    w = sc.initial_omega
    assert v["kinetic_energy_J"] == pytest.approx(0.5 * w @ sc.inertia @ w, rel=1e-14)
    assert v["stopping_angle_deg"] == pytest.approx(np.degrees(v["kinetic_energy_J"] / v["guaranteed_brake_Nm"]),
                                                    rel=1e-14)
    assert (v["barrier_deg"] >= 0) is viable and 0.0 <= v["closing_share"] <= 1.0
    line = next(ln for ln in cli_check(run_cli, example1, sets).splitlines() if ln.startswith("viable start"))
    assert line.startswith(f"viable start: {'yes' if viable else 'NO'} (barrier H' = {g(v['barrier_deg'], 6)} deg")
    assert f"= {g(v['stopping_angle_deg'], 6)} deg, the share" in line


def test_torque_limit(example1, run_cli):
    sets = ["actuator.max_torque=[1, 1, 1]", "simulation.duration=30"]
    t = keepout.check(keepout.load_scenario(example1, sets))["torque_limit"]
    free = keepout.simulate(keepout.load_scenario(example1, sets[1:]))
    first = np.array([free.columns[f"tau_{a}"][0] for a in "xyz"])
    np.testing.assert_array_equal(t["initial_torque_Nm"], first)  # the law at t = 0 is the run's first torque
    np.testing.assert_array_equal(t["max_torque_Nm"], [1.0, 1.0, 1.0])
    assert t["binds"] and t["ratio"] == pytest.approx(t["peak_torque_Nm"].max(), rel=1e-15)
    assert t["peak_torque_Nm"].max() == pytest.approx(free.summary["peak_torque_Nm"], rel=1e-15)
    out = cli_check(run_cli, example1, sets)
    assert f"the law asks up to {g(t['ratio'], 3)}x the box" in out


def test_wheels_and_the_shortest_slew(source_dir, run_cli):
    path = source_dir / "scenarios" / "example1_wheels.toml"
    sc = keepout.load_scenario(path)
    w = keepout.check(sc)["wheels"]
    assert (w["wheels"], w["working"]) == (4, 4)
    s = w["slew"]
    R_e = sc.desired_R.T @ sc.initial_R
    assert s["angle_deg"] == pytest.approx(np.degrees(keepout.so3.angle(R_e)), abs=1e-10)
    assert np.linalg.norm(s["axis"]) == pytest.approx(1.0, abs=1e-15)
    assert s["inertia_kgm2"] == pytest.approx(s["axis"] @ sc.inertia @ s["axis"], rel=1e-15)
    # the closed form of the bang-bang slew, from the dict's own figures
    theta, J, u, h = math.radians(s["angle_deg"]), s["inertia_kgm2"], s["torque_Nm"], s["momentum_Nms"]
    a, w_max = u / J, h / J
    t_min = 2 * math.sqrt(theta / a) if math.sqrt(theta * a) <= w_max else theta / w_max + w_max / a
    assert s["min_time_s"] == pytest.approx(t_min, rel=1e-12) and s["fits"]
    out = cli_check(run_cli, path)
    assert f"takes at least {g(s['min_time_s'], 4)} s with these wheels" in out
    assert re.search(rf"needs wheel momentum up to {re.escape(g(w['momentum_need_Nms'], 4))} N m s "
                     rf"\({re.escape(g(100 * w['momentum_ratio'], 3))} % of the", out)
    # a disturbance bound above the wheels' torque: no guaranteed slew
    none = keepout.check(sc.with_overrides({"disturbance.bound": 5}))["wheels"]["slew"]
    assert none["min_time_s"] is None and not none["fits"]


def test_no_cones_and_bad_argument(example1):
    sc = keepout.load_scenario(example1, ["keep_out=[]"])
    assert keepout.check(sc) == {"constraints": [], "viability": None, "torque_limit": None, "wheels": None}
    with pytest.raises(TypeError, match="needs a keepout.Scenario"):
        keepout.check(example1)
