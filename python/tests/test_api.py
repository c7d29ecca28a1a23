"""The keepout Python API: round trip, agreement with the CLI, errors, batches.

Every "exact" comparison here is bitwise: the package runs the same C++ code
as the CLI, so nothing is compared with a tolerance unless it says why.
"""

import csv
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import keepout
from keepout import _toml

SHORT = {"simulation.duration": 20}  # 2000 control steps: fast, and long enough to move


def same(a, b):
    """Bitwise equality of two arrays or scalars (NaN == NaN)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def random_rotations(rng, n):
    q = rng.normal(size=(n, 4))
    return keepout.so3.from_quaternion(q)


def cli_error(proc):
    """The message of the CLI's one error line, without the 'keepout: error: ' prefix."""
    assert proc.returncode == 2, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("keepout: error: ")]
    assert len(lines) == 1, proc.stderr
    return lines[0][len("keepout: error: "):]


# ---- round trip -------------------------------------------------------------------


def test_round_trip(example1):
    sc = keepout.load_scenario(example1, SHORT)
    assert sc.name == "Paper Example 1: one keep-out cone"
    assert sc.law == "ftsmc"
    assert sc.source == example1
    assert sc.overrides == ("simulation.duration=20",)
    assert sc.duration == 20.0 and sc.control_period == 0.01 and sc.steps == 2000
    assert sc.inertia.shape == (3, 3) and np.array_equal(sc.inertia, np.diag([250.0, 400.0, 300.0]))
    assert np.array_equal(sc.boresight, [1.0, 0.0, 0.0])
    assert len(sc.cones) == 1 and sc.cones[0]["axis"].shape == (3,)
    assert abs(sc.cones[0]["half_angle_deg"] - 12.0) < 1e-12
    assert np.allclose(sc.initial_R, keepout.so3.exp([0, 0, math.pi / 3]), atol=0, rtol=0)
    assert np.array_equal(sc.initial_omega, [0.01, 0.01, 0.01])
    assert np.array_equal(sc.desired_R, np.eye(3)) and np.array_equal(sc.desired_omega, np.zeros(3))
    assert sc.lambda_auto and sc.lambda_ == max(1.05 * sc.lambda_smallest, 1e-6)
    assert any("norm" in w for w in sc.warnings)  # the paper's axis is not unit
    assert sc.bounds()["T_r_bound_s"] > 0

    sc5 = sc.with_overrides({"controller.alpha": 5, "controller.lambda": "auto", "initial.omega": [0, 0, 0]})
    assert sc5.alpha == 5.0 and sc.alpha == 20.0  # a new scenario; the old one is unchanged
    assert np.array_equal(sc5.initial_omega, np.zeros(3))
    assert sc5.overrides == ("simulation.duration=20", "controller.alpha=5", "controller.lambda=auto",
                             "initial.omega=[0, 0, 0]")

    res = keepout.simulate(sc)
    assert res.ok and res.status == "ok"
    cols = res.columns
    assert list(cols) == keepout.trajectory_header(1) == res.column_names
    assert len(res) == 2001 and all(len(v) == 2001 for v in cols.values())
    assert cols["t"][0] == 0.0 and cols["t"][-1] == 20.0
    assert cols["status"].dtype.kind == "U" and set(cols["status"]) == {"ok"}
    assert cols["psi"].dtype == np.float64
    assert np.array_equal(cols["margin_deg"], cols["margin_keep_out_1_deg"])
    s = res.summary
    for k in ("scenario", "law", "steps", "wall_time_s", "status", "min_margin_deg", "settle_time_s",
              "peak_torque_Nm", "effort_Nms", "lambda", "lambda_smallest", "T_r_bound_s", "warnings", "cones",
              "desired_quaternion", "duration_s"):
        assert k in s, k
    assert s["steps"] == 2000 and s["status"] == "ok" and s["lambda"] == sc.lambda_
    assert s["min_margin_deg"] > 0 and not s["violated"]


def test_override_text():
    assert _toml.override_text(5) == "5"
    assert _toml.override_text(2.5) == "2.5"
    assert _toml.override_text(True) == "true"
    assert _toml.override_text([0, 0, 1]) == "[0, 0, 1]"
    assert _toml.override_text(np.array([0.5, 0, 1])) == "[0.5, 0.0, 1.0]"
    assert _toml.override_text(np.int64(7)) == "7"
    assert _toml.override_text("auto") == "auto"
    assert _toml.override_text({"rotvec": [0, 0, 0.5]}) == "{rotvec = [0, 0, 0.5]}"
    assert _toml.override_text([{"axis": [1, 0, 0], "half_angle_deg": 10}]) == \
        "[{axis = [1, 0, 0], half_angle_deg = 10}]"
    assert _toml.override_text(float("nan")) == "nan"
    with pytest.raises(TypeError):
        _toml.override_text(None)


def test_override_forms_agree(example1):
    a = keepout.load_scenario(example1, {"initial.attitude": {"quaternion": [1, 0, 0, 0]},
                                         "keep_out.0.half_angle_deg": 15})
    b = keepout.load_scenario(example1, ["initial.attitude={quaternion = [1, 0, 0, 0]}",
                                         "keep_out.0.half_angle_deg=15"])
    c = keepout.load_scenario(example1).with_overrides([("initial.attitude", {"quaternion": [1, 0, 0, 0]}),
                                                        ("keep_out.0.half_angle_deg", 15)])
    for s in (b, c):
        assert same(s.initial_R, a.initial_R) and s.cones[0]["half_angle_deg"] == a.cones[0]["half_angle_deg"]
    assert np.array_equal(a.initial_R, np.eye(3))


# ---- Python == CLI ------------------------------------------------------------------


def summary_lines_without_wall_time(path):
    return [ln for ln in Path(path).read_text().splitlines() if '"wall_time_s"' not in ln]


def test_python_vs_cli_bytes(example1, run_cli, tmp_path):
    cli_dir, py_dir = tmp_path / "cli", tmp_path / "py"
    proc = run_cli("simulate", example1, "-o", cli_dir, "--set", "simulation.duration=20")
    assert proc.returncode == 0, proc.stderr
    res = keepout.simulate(keepout.load_scenario(example1, SHORT))
    res.write(py_dir)
    assert sorted(p.name for p in py_dir.iterdir()) == ["summary.json", "trajectory.csv"]
    assert (py_dir / "trajectory.csv").read_bytes() == (cli_dir / "trajectory.csv").read_bytes()
    assert summary_lines_without_wall_time(py_dir / "summary.json") == \
        summary_lines_without_wall_time(cli_dir / "summary.json")
    cli_sum = json.loads((cli_dir / "summary.json").read_text())
    py_sum = res.summary
    cli_sum.pop("wall_time_s"), py_sum.pop("wall_time_s")
    assert py_sum == cli_sum

    # result.columns are exactly the CSV's numbers (the CSV prints shortest round-trip)
    with open(cli_dir / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = res.columns
    assert header == list(cols)
    for j, name in enumerate(header):
        if name == "status":
            assert list(cols[name]) == [r[j] for r in body]
        else:
            want = np.array([float(r[j]) if r[j] else math.nan for r in body])
            assert same(np.asarray(cols[name], dtype=float), want), name


def test_from_dict_without_cones_matches_cli(run_cli, tmp_path):
    """A dict scenario (no cones, a run stopped at psi_max) runs identically through the CLI on its TOML text."""
    d = {
        "name": "no cones",
        "spacecraft": {"inertia": np.diag([10.0, 12.0, 14.0]), "boresight": [0, 0, 1]},
        "initial": {"attitude": {"quaternion": [0.9, 0.1, -0.2, 0.3]}, "omega": [1.0, 0.5, -1.0]},
        "controller": {"psi_max": 0.2},  # Psi(0) = 0.153: the fast spin reaches psi_max
        "simulation": {"duration": 3.0, "control_period": 0.05, "output_every": 4},
    }
    sc = keepout.Scenario.from_dict(d)
    assert sc.cones == [] and sc.source == "<dict>"
    assert any("quaternion" in w for w in sc.warnings)  # not unit: normalised, with a warning
    res = keepout.simulate(sc)
    assert np.isnan(res.columns["margin_deg"]).all()  # no cones: the CSV's empty cell
    assert res.status == "psi_max_reached" and not res.ok and res["status"][-1] == "psi_max_reached"
    assert np.isnan(res["psi"][-1]) and np.isnan(res["S_z"][-1]) and not np.isnan(res["psi"][:-1]).any()
    assert res.summary["terminated_t_s"] == res["t"][-1]
    res.write(tmp_path / "py")
    (tmp_path / "s.toml").write_text(sc.text)
    proc = run_cli("simulate", tmp_path / "s.toml", "-o", tmp_path / "cli")
    assert proc.returncode == 3, proc.stderr  # the CLI's "left the law's domain" exit code
    assert (tmp_path / "py" / "trajectory.csv").read_bytes() == (tmp_path / "cli" / "trajectory.csv").read_bytes()
    assert summary_lines_without_wall_time(tmp_path / "py" / "summary.json") == \
        summary_lines_without_wall_time(tmp_path / "cli" / "summary.json")


# ---- errors: ValueError with the CLI's message -------------------------------------------


def test_errors_match_cli(example1, run_cli, tmp_path):
    unknown = tmp_path / "unknown_key.toml"
    unknown.write_text(Path(example1).read_text().replace("[simulation]\n", "[simulation]\nbeta1 = 3\n"))
    cases = [
        (example1, {"controller.p": 1.5}, ["--set", "controller.p=1.5"]),                  # bad gain
        (example1, {"controller.alpha": -2}, ["--set", "controller.alpha=-2"]),            # bad gain
        (example1, {"controller.alpah": 5}, ["--set", "controller.alpah=5"]),              # unknown --set key
        (str(unknown), None, []),                                                        # unknown key in the file
        (str(tmp_path / "missing.toml"), None, []),                                      # missing file
        (example1, {"keep_out.3.axis": [1, 0, 0]}, ["--set", "keep_out.3.axis=[1, 0, 0]"]),  # bad index
        (example1, {"initial.attitude": {"rotvec": [0, 0, 0.38]}},
         ["--set", "initial.attitude={rotvec = [0, 0, 0.38]}"]),                         # starts inside the cone
        (example1, {"simulation.duration": 20.005}, ["--set", "simulation.duration=20.005"]),
    ]
    for path, overrides, sets in cases:
        want = cli_error(run_cli("check", path, *sets))
        with pytest.raises(ValueError) as ei:
            keepout.load_scenario(path, overrides)
        assert isinstance(ei.value, keepout.ScenarioError)
        assert str(ei.value) == want
    assert "did you mean 'controller.alpha'?" in str(
        pytest.raises(ValueError, keepout.load_scenario, example1, {"controller.alpah": 5}).value)
    assert "did you mean 'controller.beta1'?" in cli_error(run_cli("check", unknown))

    # with_overrides reports like the CLI too
    base = keepout.load_scenario(example1)
    with pytest.raises(ValueError) as ei:
        base.with_overrides({"controller.q": 0.5})
    assert str(ei.value) == cli_error(run_cli("check", example1, "--set", "controller.q=0.5"))


def test_from_dict_errors_match_cli(example1, run_cli, tmp_path):
    d = tomllib.loads(Path(example1).read_text())
    d["controller"]["beta3"] = 0
    f = tmp_path / "bad.toml"
    f.write_text(keepout.Scenario.from_dict(tomllib.loads(Path(example1).read_text())).text.replace(
        "beta3 = 2.0", "beta3 = 0"))
    want = cli_error(run_cli("check", f))
    with pytest.raises(ValueError) as ei:
        keepout.Scenario.from_dict(d)
    assert str(ei.value) == want.replace(str(f), "<dict>", 1)
    assert str(ei.value) == "<dict>: controller.beta3 = 0: must be > 0 [N m/(rad/s)^p1]"
    d["controller"]["beta3"] = float("inf")
    with pytest.raises(ValueError, match=r"controller\.beta3 = inf: must be finite"):
        keepout.Scenario.from_dict(d)
    with pytest.raises(TypeError):
        keepout.Scenario.from_dict({"name": None})


# ---- from_dict == load_scenario --------------------------------------------------------


SCENARIO_PROPS = ["name", "law", "inertia", "boresight", "initial_R", "initial_omega", "desired_R", "desired_omega",
                  "lambda_", "lambda_smallest", "lambda_auto", "warnings", "duration", "control_period", "substeps",
                  "output_every", "settle_tol_deg", "assumption3_holds", "max_torque"]


@pytest.mark.parametrize("stem", ["example1", "example2"])
def test_from_dict_equals_load_scenario(source_dir, stem):
    path = source_dir / "scenarios" / f"{stem}.toml"
    a = keepout.load_scenario(path, SHORT)
    b = keepout.Scenario.from_dict(tomllib.loads(path.read_text()), SHORT)
    for p in SCENARIO_PROPS:
        va, vb = getattr(a, p), getattr(b, p)
        assert (same(va, vb) if isinstance(va, np.ndarray) else va == vb), p
    assert [(same(x["axis"], y["axis"]), x["half_angle_deg"] == y["half_angle_deg"])
            for x, y in zip(a.cones, b.cones)] == [(True, True)] * len(a.cones)
    assert a.controller == b.controller and a.disturbance == b.disturbance and a.bounds() == b.bounds()
    ra, rb = keepout.simulate(a), keepout.simulate(b)
    for name, col in ra.columns.items():
        assert same(col, rb.columns[name]), name
    sa, sb = ra.summary, rb.summary
    sa.pop("wall_time_s"), sb.pop("wall_time_s")
    assert sa == sb


# ---- pandas and write --------------------------------------------------------------------


def test_to_pandas_and_write(example1, tmp_path):
    pd = pytest.importorskip("pandas")
    res = keepout.simulate(keepout.load_scenario(example1, {"simulation.duration": 2, "simulation.output_every": 10}))
    df = res.to_pandas()
    assert list(df.columns) == res.column_names and len(df) == len(res) == 21
    for name, col in res.columns.items():
        # Undefined cells (h_min without the filter) are NaN in both.
        assert np.array_equal(df[name].to_numpy(), col, equal_nan=np.asarray(col).dtype.kind == "f"), name
    res.write(tmp_path / "a" / "b")  # parents are created
    back = pd.read_csv(tmp_path / "a" / "b" / "trajectory.csv", float_precision="round_trip")
    assert list(back.columns) == res.column_names
    assert np.array_equal(back["psi"].to_numpy(), res["psi"]) and list(back["status"]) == list(res["status"])
    assert json.loads((tmp_path / "a" / "b" / "summary.json").read_text())["steps"] == 200
    with pytest.raises(ValueError):  # columns are read-only views
        res["t"][0] = 1.0


# ---- batches == one by one ------------------------------------------------------------------


def batch_states(sc, n=50, seed=20240611):
    rng = np.random.default_rng(seed)
    R = random_rotations(rng, n)
    R[0] = sc.initial_R
    R[1] = keepout.so3.exp([0, 0, 0.38])                # inside cone 1: inside_cone
    R[2] = sc.desired_R @ keepout.so3.exp([0, math.pi, 0])  # antipodal to the desired attitude
    omega = rng.normal(scale=0.05, size=(n, 3))
    t = rng.uniform(0, 10, size=n)
    t[:3] = 0.0  # R[2] is antipodal to the desired attitude at t = 0
    return R, omega, t


@pytest.mark.parametrize("overrides", [None, {"desired.omega": [0, 0.01, 0], "actuator.max_torque": [1, 1, 1]},
                                       {"controller.law": "ftsmc-unconstrained"}])
def test_evaluate_batch_equals_one_by_one(example1, overrides):
    sc = keepout.load_scenario(example1, overrides)
    R, omega, t = batch_states(sc)
    batch = keepout.evaluate(sc, R, omega, t)
    assert batch["status"].shape == (50,) and batch["J"].shape == (50, 3, 3) and batch["tau"].shape == (50, 3)
    statuses = set(batch["status"])
    assert "ok" in statuses and ("inside_cone" in statuses) == (sc.law == "ftsmc")
    assert "antipodal" in statuses
    for k in range(50):
        one = keepout.evaluate(sc, R[k], omega[k], t[k])
        assert set(one) == set(batch)
        for key, v in one.items():
            if key == "status":
                assert isinstance(v, str) and v == batch[key][k]
            elif isinstance(v, np.ndarray):
                assert same(v, batch[key][k]), (k, key)
            else:
                assert isinstance(v, (int, float)) and same(v, batch[key][k]), (k, key)
        if one["status"] != "ok":
            assert np.isnan(one["psi"]) and np.isnan(one["J"]).all() and not one["tau"].any()
    # omega (3,) and t scalar broadcast over R (N, 3, 3)
    b2 = keepout.evaluate(sc, R, omega[0], 1.5)
    for k in (0, 7, 49):
        one = keepout.evaluate(sc, R[k], omega[0], 1.5)
        assert same(b2["tau"][k], one["tau"]) and same(b2["e_r"][k], one["e_r"])
    # a (5, 10) batch keeps its leading shape
    b3 = keepout.evaluate(sc, R.reshape(5, 10, 3, 3), omega.reshape(5, 10, 3), t.reshape(5, 10))
    assert b3["J"].shape == (5, 10, 3, 3) and b3["status"].shape == (5, 10)
    assert same(b3["tau"].reshape(50, 3), batch["tau"])


def test_evaluate_matches_simulation(example1):
    """evaluate() at a recorded state reproduces that row's law quantities (to the CSV's quaternion rounding)."""
    sc = keepout.load_scenario(example1, {"simulation.duration": 1})
    res = keepout.simulate(sc)
    c = res.columns
    e0 = keepout.evaluate(sc, sc.initial_R, sc.initial_omega, 0.0)
    assert e0["psi"] == c["psi"][0] and same(e0["tau"], np.array([c["tau_cmd_x"][0], c["tau_cmd_y"][0],
                                                                   c["tau_cmd_z"][0]]))
    q = np.stack([c["q_w"], c["q_x"], c["q_y"], c["q_z"]], -1)
    w = np.stack([c["omega_x"], c["omega_y"], c["omega_z"]], -1)
    ev = keepout.evaluate(sc, keepout.so3.from_quaternion(q), w, c["t"])
    assert np.allclose(ev["psi"], c["psi"], rtol=1e-12, atol=1e-14)  # R rebuilt from quaternions: rounding only
    assert np.allclose(ev["S"][:, 0], c["S_x"], rtol=1e-9, atol=1e-13)


def test_margins_and_admissible_batch(example1, source_dir):
    for sc in (keepout.load_scenario(example1), keepout.load_scenario(source_dir / "scenarios" / "example2.toml")):
        R, _, t = batch_states(sc)
        m = keepout.margins(sc, R)
        k_cones = len(sc.cones)
        assert m["deg"].shape == (50, k_cones) and m["cos"].shape == (50, k_cones) and m["min_deg"].shape == (50,)
        adm = keepout.is_admissible(sc, R)
        assert adm.dtype == bool and adm.shape == (50,)
        for k in range(50):
            one = keepout.margins(sc, R[k])
            assert same(one["deg"], m["deg"][k]) and same(one["cos"], m["cos"][k])
            assert same(one["min_deg"], m["min_deg"][k])
            assert keepout.is_admissible(sc, R[k]) is bool(adm[k])
        assert same(m["min_deg"], m["deg"].min(axis=1))
        antipodal = keepout.potential(np.swapaxes(sc.desired_R, 0, 1) @ R)["s2"] <= keepout.TOLERANCES["kMinS2"]
        assert np.array_equal(adm, (m["cos"] > 0).all(axis=1) & ~antipodal)
        assert not adm[2] and adm[0]
    # without cones: empty margins, NaN min, only the antipode check
    free = keepout.load_scenario(example1, {"keep_out": []})
    R, _, _ = batch_states(free)
    m = keepout.margins(free, R)
    assert m["deg"].shape == (50, 0) and np.isnan(m["min_deg"]).all()
    assert keepout.is_admissible(free, R).sum() == 49


def test_a_trajectory_over_the_row_limit_is_refused_before_the_run(example1):
    # 1e7 control steps at output_every = 1: refused at once, not after the run
    long_run = keepout.load_scenario(example1, {"simulation.duration": 1e5})
    with pytest.raises(keepout.ScenarioError, match="simulation.output_every = 1: .* at least 6"):
        keepout.simulate(long_run)


def test_margins_of_a_nan_attitude_are_nan_not_inf(example1):
    # A NaN anywhere in R makes every margin NaN, and min_deg with them
    # (np.minimum's rule); it used to be +inf, a number that looks safe.
    sc = keepout.load_scenario(example1)
    R = np.stack([np.eye(3)] * 3)
    R[1, 0, 0] = np.nan
    m = keepout.margins(sc, R)
    assert np.isnan(m["deg"][1]).all() and np.isnan(m["min_deg"][1])
    assert np.isfinite(m["min_deg"][[0, 2]]).all()
    assert same(m["min_deg"], np.min(m["deg"], axis=1))


def test_potential_matches_evaluate_and_gradient(example1):
    sc = keepout.load_scenario(example1)
    R, omega, _ = batch_states(sc, n=10)
    ev = keepout.evaluate(sc, R, omega)       # R_ND = I: R_e = R, desired-frame axes = inertial axes
    pot = keepout.potential(R, sc.cones, alpha=sc.alpha, boresight=sc.boresight)
    assert list(pot["status"]) == list(ev["status"])
    ok = ev["status"] == "ok"
    # half_angle_deg is rad -> deg -> rad here, so equal to rounding, not bitwise
    for key in ("psi", "psi_x", "psi_y", "e_r", "J"):
        assert np.allclose(pot[key][ok], ev[key][ok], rtol=1e-12, atol=1e-15), key
    # e_r is the body-frame gradient: dPsi along R exp(h e_j^) is e_r[j] (central differences)
    k = int(np.flatnonzero(ok)[0])
    h = 1e-6
    grad = [(keepout.potential(R[k] @ keepout.so3.exp(h * e), sc.cones)["psi"]
             - keepout.potential(R[k] @ keepout.so3.exp(-h * e), sc.cones)["psi"]) / (2 * h) for e in np.eye(3)]
    assert np.allclose(grad, pot["e_r"][k], rtol=1e-6, atol=1e-8)
    free = keepout.potential(R[3:], barrier=False)  # R[2] is antipodal: NaN
    assert np.allclose(free["psi"], 2 - np.sqrt(1 + np.trace(R[3:], axis1=1, axis2=2)), rtol=1e-12, atol=1e-12)


def test_every_constraint_kind_through_evaluate_and_potential(source_dir):
    # Two sensors, two keep-out cones on one, a keep-in zone on the other (R_ND = I: R_e = R).
    sc = keepout.load_scenario(source_dir / "scenarios" / "multi_sensor.toml")
    assert [s["name"] for s in sc.sensors] == ["tracker", "antenna"]
    assert [(c["name"], c["kind"], c["sensor"]) for c in sc.cones] == [
        ("sun", "keep_out", "tracker"), ("earth", "keep_out", "tracker"), ("earth_link", "keep_in", "antenna")]
    assert np.array_equal(sc.cones[2]["boresight"], [0.0, 0.0, -1.0])
    rng = np.random.default_rng(12)
    R = random_rotations(rng, 400)
    omega = rng.normal(scale=0.02, size=(400, 3))
    ev = keepout.evaluate(sc, R, omega)
    pot = keepout.potential(R, sc.cones, alpha=sc.alpha)
    assert list(pot["status"]) == list(ev["status"])
    ok = ev["status"] == "ok"
    assert 20 <= ok.sum() < 400  # uniform attitudes leave the antenna's zone three times in four
    for key in ("psi", "psi_x", "psi_y", "e_r", "J"):
        assert np.allclose(pot[key][ok], ev[key][ok], rtol=1e-12, atol=1e-15), key
    # the margins' signs are admissibility, the keep-in zone's included
    m = keepout.margins(sc, R)
    assert np.array_equal(np.all(m["cos"] > 0, axis=1), keepout.is_admissible(sc, R))
    # e_r is the body-frame gradient of Psi (central differences), at every admissible state
    h = 1e-6
    for k in np.flatnonzero(ok)[:20]:
        grad = [(keepout.potential(R[k] @ keepout.so3.exp(h * e), sc.cones)["psi"]
                 - keepout.potential(R[k] @ keepout.so3.exp(-h * e), sc.cones)["psi"]) / (2 * h) for e in np.eye(3)]
        assert np.allclose(grad, pot["e_r"][k], rtol=1e-5, atol=1e-8)
    # a keep-in zone given by hand is the same as the scenario's
    zone = {"axis": [0, 0, -1], "half_angle_deg": 60.0, "kind": "keep_in", "boresight": [0, 0, -1]}
    alone = keepout.potential(R[ok], [zone])
    assert np.allclose(alone["psi"], keepout.potential(R[ok], [sc.cones[2]])["psi"], rtol=1e-12)
    with pytest.raises(ValueError, match="kind"):
        keepout.potential(np.eye(3), [dict(zone, kind="keep_near")])


def test_turning_axes_are_taken_at_their_time(source_dir):
    # The Earth zone turns at 0.0011 rad/s: the identity keeps the antenna on the Earth at t = 0 and has it
    # 1.1 rad (63 deg > 60 deg) off it at t = 1000 s.
    sc = keepout.load_scenario(source_dir / "scenarios" / "multi_sensor_orbit.toml")
    assert np.array_equal(sc.cones[2]["axis_rate"], [0.0, 0.0011, 0.0])
    assert list(keepout.is_admissible(sc, np.stack([np.eye(3)] * 2), [0.0, 1000.0])) == [True, False]


def test_an_imported_profile_passes_through_its_rows(source_dir):
    # scenarios/profiles/scan.csv: the reference is each row's attitude at the row's time, and its rate there.
    sc = keepout.load_scenario(source_dir / "scenarios" / "profile_scan.toml")
    rows = np.loadtxt(source_dir / "scenarios" / "profiles" / "scan.csv", delimiter=",", comments="#", skiprows=3)
    for t, qw, qx, qy, qz, wx, wy, wz in rows[::97]:
        R, w, _ = sc.reference_at(t)
        q = np.array([qw, qx, qy, qz]) / np.linalg.norm([qw, qx, qy, qz])
        assert np.allclose(R, keepout.so3.from_quaternion(q), atol=1e-15)
        assert np.allclose(w, [wx, wy, wz], atol=1e-12)
    assert keepout.is_admissible(sc, sc.reference_at(150.0)[0], 150.0)


def test_so3_helpers():
    rng = np.random.default_rng(7)
    phi = rng.normal(size=(20, 3))
    phi *= (rng.uniform(0.1, 3.0, 20) / np.linalg.norm(phi, axis=1))[:, None]
    R = keepout.so3.exp(phi)
    assert R.shape == (20, 3, 3)
    assert np.allclose(np.einsum("nji,njk->nik", R, R), np.eye(3), atol=1e-14)
    assert np.allclose(keepout.so3.log(R), phi, atol=1e-12)
    assert np.allclose(keepout.so3.angle(R), np.linalg.norm(phi, axis=1), atol=1e-12)
    q = keepout.so3.to_quaternion(R)
    assert (q[:, 0] >= 0).all() and np.allclose(keepout.so3.from_quaternion(q), R, atol=1e-14)
    assert np.allclose(keepout.so3.project(R + 1e-9), R, atol=1e-8)
    v = rng.normal(size=3)
    assert np.allclose(keepout.so3.hat(phi[0]) @ v, np.cross(phi[0], v))
    assert isinstance(keepout.so3.angle(R[0]), float)


def test_bad_arrays():
    sc = keepout.Scenario.from_dict({"spacecraft": {"inertia": np.eye(3), "boresight": [1, 0, 0]},
                                     "initial": {"attitude": {"rotvec": [0, 0, 0.1]}}})
    assert sc.name == "<dict>"
    with pytest.raises(ValueError, match=r"R must have shape \(\.\.\., 3, 3\)"):
        keepout.evaluate(sc, np.eye(2), np.zeros(3))
    with pytest.raises(ValueError):
        keepout.evaluate(sc, np.stack([np.eye(3)] * 4), np.zeros((3, 3)))  # leading shapes do not broadcast
    with pytest.raises(TypeError):
        keepout.evaluate("not a scenario", np.eye(3), np.zeros(3))
    with pytest.raises(ValueError, match="half_angle_deg"):
        keepout.potential(np.eye(3), [([1, 0, 0], 190.0)])
    e = keepout.evaluate(sc, np.full((3, 3), np.nan), np.zeros(3))
    assert e["status"] == "non_finite" and not keepout.is_admissible(sc, np.full((3, 3), np.nan))
