"""keepout.evaluate runs the scenario's own law, for every law.

evaluate builds its law with the simulator's factory (keepout::makeController
over the scenario's ControllerSpec), so at the initial state and t = 0 its
torque is the simulation's step-0 commanded torque: the same function on the
same doubles, compared bit for bit. A law with an internal state
(kulumani-lee's delta_hat) is evaluated at its reset value, which is what
step 0 sees; later rows of such a run differ from evaluate by the estimate.
"""

import numpy as np
import pytest

import keepout

LAWS = ["ftsmc", "ftsmc-unconstrained", "ftsmc-tracking", "kulumani-lee", "geometric-pd"]
SCENARIOS = ["example1", "example2", "kulumani_lee_multi_adaptive", "tracking_spin", "tracking_slew"]
# What each law defines beyond psi, psi_x, psi_y, e_r, e_w, tr_Re and tau (the rest is NaN).
BARRIER = ("J", "e_r_dot", "rho", "rho_dot", "gamma", "h")
DEFINES_S = {"ftsmc": True, "ftsmc-unconstrained": True, "ftsmc-tracking": True, "kulumani-lee": True,
             "geometric-pd": False}
FTSMC = {"ftsmc", "ftsmc-unconstrained", "ftsmc-tracking"}


def same(a, b):
    """Bitwise equality of two arrays or scalars (NaN == NaN)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def short(source_dir, name, law):
    """The scenario with `controller.law = law`, cut to a few control steps (row 0 is all that is compared)."""
    sc = keepout.load_scenario(source_dir / "scenarios" / f"{name}.toml")
    return sc.with_overrides({"controller.law": law, "simulation.duration": 20 * sc.control_period,
                              "simulation.output_every": 1})


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("name", SCENARIOS)
def test_evaluate_is_the_simulated_law_at_step_0(source_dir, name, law):
    sc = short(source_dir, name, law)
    assert sc.law == law
    c = keepout.simulate(sc).columns
    ev = keepout.evaluate(sc, sc.initial_R, sc.initial_omega, 0.0)
    assert ev["status"] == c["status"][0] == "ok"
    tau_cmd = np.array([c["tau_cmd_x"][0], c["tau_cmd_y"][0], c["tau_cmd_z"][0]])
    assert same(ev["tau"], tau_cmd), (ev["tau"], tau_cmd)
    assert same(ev["tau_applied"], np.array([c["tau_x"][0], c["tau_y"][0], c["tau_z"][0]]))
    # the law's own diagnostics, as the trajectory records them
    assert same(ev["psi"], c["psi"][0]) and same(ev["psi_x"], c["psi_x"][0]) and same(ev["tr_Re"], c["tr_Re"][0])
    assert same(ev["e_w"], np.array([c["ew_x"][0], c["ew_y"][0], c["ew_z"][0]]))
    S = np.array([c["S_x"][0], c["S_y"][0], c["S_z"][0]])
    if DEFINES_S[law]:
        assert same(ev["S"], S)
    else:
        assert np.isnan(ev["S"]).all() and not S.any()  # the CSV writes geometric-pd's S as zero
    for key in BARRIER:
        assert np.isnan(ev[key]).all() != (law in FTSMC), key


@pytest.mark.parametrize("law", LAWS)
def test_evaluate_batch_equals_one_by_one_for_every_law(source_dir, law):
    sc = keepout.load_scenario(source_dir / "scenarios" / "tracking_spin.toml",
                               {"controller.law": law, "actuator.max_torque": [0.5, 0.5, 0.5]})
    rng = np.random.default_rng(3)
    n = 40
    R = keepout.so3.from_quaternion(rng.normal(size=(n, 4)))
    R[0] = sc.initial_R
    omega = rng.normal(scale=0.05, size=(n, 3))
    t = rng.uniform(0, 50, size=n)
    batch = keepout.evaluate(sc, R, omega, t)
    statuses = set(batch["status"])
    assert "ok" in statuses
    if law in ("ftsmc", "ftsmc-tracking", "kulumani-lee"):
        assert "inside_cone" in statuses  # random attitudes: some inside one of the three 20 deg cones
    for k in range(n):
        one = keepout.evaluate(sc, R[k], omega[k], t[k])
        assert set(one) == set(batch)
        for key, v in one.items():
            if key == "status":
                assert v == batch[key][k]
            else:
                assert same(v, batch[key][k]), (k, key)
        if one["status"] != "ok":
            assert np.isnan(one["psi"]) and np.isnan(one["e_r"]).all() and not one["tau"].any()
        if law == "geometric-pd":
            assert one["cone"] == -1  # it ignores the cones
    ok = batch["status"] == "ok"
    assert np.array_equal(batch["tau_applied"][ok], np.clip(batch["tau"][ok], -0.5, 0.5))


def test_kulumani_lee_is_not_ftsmc(source_dir):
    """The regression: evaluate ran ftsmc on every scenario ([0, 0, 0.439] N m here)."""
    sc = keepout.load_scenario(source_dir / "scenarios" / "kulumani_lee_multi_adaptive.toml")
    ev = keepout.evaluate(sc, sc.initial_R, sc.initial_omega, 0.0)
    assert np.allclose(ev["tau"], [0.0, -0.0710, 0.2630], atol=5e-4), ev["tau"]
    ftsmc = keepout.evaluate(sc.with_overrides({"controller.law": "ftsmc"}), sc.initial_R, sc.initial_omega)
    assert not np.allclose(ev["tau"], ftsmc["tau"])
    # kulumani-lee's Psi = A (1 + B): psi_x = A, psi_y = -B
    assert ev["psi"] == pytest.approx(ev["psi_x"] * (1 - ev["psi_y"]), rel=1e-14)


def test_column_tables_name_the_csv_headers(example1):
    """The column tables behind trajectory.csv and runs.csv: one name, unit and description per column."""
    for n_cones in (0, 1, 3):
        info = keepout._core.trajectory_columns(n_cones)
        assert ",".join(c["name"] for c in info) == keepout._core.trajectory_header(n_cones)
    info = keepout._core.trajectory_columns(1)
    by_name = {c["name"]: c for c in info}
    assert by_name["tau_cmd_x"]["unit"] == "N*m" and by_name["t"]["unit"] == "s"
    assert by_name["status"]["kind"] == "text" and by_name["S_x"]["empty_when"]
    assert all(c["description"] for c in info)
    assert all(c["unit"] for c in info if c["kind"] == "real")
    sc = keepout.load_scenario(example1, {"simulation.duration": 1})
    rows = keepout.montecarlo(sc, 2, seed=1)
    mc = keepout._core.montecarlo_columns()
    assert [c["name"] for c in mc] == rows.column_names == rows.to_csv().splitlines()[0].split(",")
    kinds = {c["name"]: c["kind"] for c in mc}
    assert kinds["run"] == "integer" and kinds["violated"] == "flag" and kinds["detail"] == "text"
    assert rows.columns["run"].dtype == np.int64 and rows.columns["violated"].dtype == bool
