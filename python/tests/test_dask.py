"""Monte Carlo slices from Python and campaigns on a Dask cluster.

- keepout.montecarlo on a slice gives exactly the rows of the full campaign;
- McRows pickle and merge exactly (every field, bit for bit), as a dict of
  numpy columns;
- `python3 -m keepout.dask_mc` on a LocalCluster of 2 workers on loopback
  writes runs.csv and summary.json byte-identical to `keepout montecarlo`
  (the binary in KEEPOUT_CLI) for the same scenario, overrides and seed;
- its bad input is the CLI's: exit 2, one line, nothing written.

The Dask tests skip (with the reason) when dask.distributed cannot start a
LocalCluster on this machine.
"""

import logging
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import keepout
from keepout import dask_mc

# tornado, under distributed 2022.12, on Python 3.11
pytestmark = pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")

SEED = 5
# Short runs (2000 control steps) with every kind of input column dispersed.
SETS = ["simulation.duration=20", "montecarlo.inertia_percent=10", "montecarlo.inertia_axis_deg=2",
        "montecarlo.disturbance_scale=0.3", "montecarlo.disturbance_phase_deg=90"]
RUNS = 24


def same(a, b):
    """Bitwise equality of two arrays (NaN == NaN)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def same_columns(x, y):
    cx, cy = x.columns, y.columns
    return list(cx) == list(cy) and all(same(cx[k], cy[k]) for k in cx)


@pytest.fixture(scope="module")
def scenario(example1):
    return keepout.load_scenario(example1, SETS)


@pytest.fixture(scope="module")
def full(scenario):
    return keepout.montecarlo(scenario, range(0, RUNS), SEED, threads=2)


def cli_outputs(run_cli, example1, out: Path, runs=RUNS, seed=SEED):
    sets = [a for s in SETS for a in ("--set", s)]
    proc = run_cli("montecarlo", example1, "--runs", runs, "--seed", seed, "--threads", 2, *sets, "-o", out)
    assert proc.returncode == 0, proc.stderr
    return (out / "runs.csv").read_bytes(), (out / "summary.json").read_bytes()


def run_dask_mc(*args, cwd, env_extra=None, timeout=120):
    """Runs `python3 -m keepout.dask_mc ARGS` with this keepout on its path."""
    env = dict(os.environ)
    pkg_parent = str(Path(keepout.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([pkg_parent] + [p for p in [env.get("PYTHONPATH")] if p])
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-m", "keepout.dask_mc", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=timeout)


def error_lines(proc):
    return [ln for ln in proc.stderr.splitlines() if not ln.startswith("keepout: warning: ")]


def keepout_error_lines(proc):
    # keepout's own error lines, for a run on a cluster. Dask's client may
    # add asyncio's "Future exception was never retrieved" and a traceback
    # when a comm times out while it closes on a loaded machine (seen under
    # make sanitize): the library's noise, not keepout's output, whose exit
    # code and files are checked besides. Bad input, which starts no
    # cluster, is held to error_lines: one line and nothing else.
    return [ln for ln in proc.stderr.splitlines()
            if ln.startswith("keepout: ") and not ln.startswith("keepout: warning: ")]


# ---- slices, merging, pickling (no cluster) ------------------------------------------------


def test_slice_equals_the_full_campaign(scenario, full):
    part = keepout.montecarlo(scenario, range(5, 9), seed=SEED, threads=1)
    assert len(part) == 4 and list(part.runs) == [5, 6, 7, 8] and part.seed == SEED
    assert part == full[5:9]
    assert same_columns(part, full[5:9])
    lines = full.to_csv().splitlines(keepends=True)
    assert part.to_csv() == lines[0] + "".join(lines[6:10])  # the header, then rows 5..8
    assert part[0]["run"] == 5 and part[-1]["run"] == 8 and part[-1:] == full[8:9]
    assert part[1]["peak_torque_Nm"] == full.columns["peak_torque_Nm"][6]
    # an int is range(N); the thread count does not matter
    assert keepout.montecarlo(scenario, 6, SEED, threads=1) == full[:6]


def test_merge_in_run_order(scenario, full):
    a = keepout.montecarlo(scenario, range(0, 7), SEED, threads=1)
    b = keepout.montecarlo(scenario, range(7, 19), SEED, threads=1)
    c = keepout.montecarlo(scenario, range(19, RUNS), SEED, threads=1)
    assert keepout.McRows.merge(c, a, b) == full
    assert keepout.McRows.merge([b, c, a]) == full
    assert b + a + c == full
    assert full.to_csv() == keepout.McRows.merge(c, b, a).to_csv()
    with pytest.raises(ValueError, match="run 7 appears more than once"):
        keepout.McRows.merge(a, b, b[:1])
    other = keepout.montecarlo(scenario, range(30, 31), SEED + 1, threads=1)
    with pytest.raises(ValueError, match="different seeds"):
        a + other
    with pytest.raises(ValueError, match=f"drawn with seed {SEED}, not {SEED + 1}"):
        full.summary(scenario, SEED + 1)
    assert len(keepout.McRows.merge(seed=3)) == 0


def test_pickle_round_trip_is_exact(example1, full):
    # error rows (default inputs, a detail with ','), rows without cones (NaN margins) and normal rows
    bad = keepout.load_scenario(example1, ["simulation.duration=20", "montecarlo.min_initial_margin_deg=179"])
    err = keepout.montecarlo(bad, range(40, 42), SEED, threads=1)
    assert list(err.columns["status"]) == ["error", "error"] and "," in err[0]["detail"]
    nocone = keepout.load_scenario(example1, ["simulation.duration=20", "keep_out=[]"])
    nan = keepout.montecarlo(nocone, range(50, 53), SEED, threads=1)
    assert np.isnan(nan.columns["min_margin_deg"]).all()
    rows = keepout.McRows.merge(full, err, nan)
    for protocol in (2, pickle.HIGHEST_PROTOCOL):
        back = pickle.loads(pickle.dumps(rows, protocol=protocol))
        assert back == rows and back.seed == SEED
        assert same_columns(back, rows)
        assert back.to_csv() == rows.to_csv()
        assert back[RUNS]["detail"] == err[0]["detail"]  # the ',' survives (runs.csv shows ';')
    assert keepout.McRows.from_dict(rows.to_dict()) == rows


def test_the_transport_is_a_dict_of_numpy_columns(full):
    d = full.to_dict()
    assert d["format"] == "keepout.McRows/5" and d["seed"] == SEED
    cols = d["columns"]
    assert all(isinstance(a, np.ndarray) and a.shape[0] == RUNS for a in cols.values())
    assert cols["run"].dtype == np.int64 and list(cols["run"]) == list(range(RUNS))
    assert cols["q0_NB"].shape == (RUNS, 4) and cols["inertia_B"].shape == (RUNS, 3, 3)
    assert cols["cone_min_margin_deg"].shape[1] == 16 and cols["status"].dtype == object
    assert cols["settle_time_s_set"].dtype == np.bool_
    # the runs.csv columns are views of the same doubles
    np.testing.assert_array_equal(cols["inertia_B"][:, 0, 1], full.columns["I_xy"])
    np.testing.assert_array_equal(cols["q0_NB"][:, 0], full.columns["q0_w"])
    np.testing.assert_array_equal(cols["peak_torque_Nm"], full.columns["peak_torque_Nm"])


def test_the_transport_keeps_bits_and_odd_text(full):
    d = full[:3].to_dict()
    c = d["columns"]
    c["peak_torque_Nm"][0] = -0.0
    c["effort_Nms"][1] = np.frombuffer(np.uint64(0x7FF8_0000_DEAD_BEEF).tobytes(), dtype=np.float64)[0]  # a NaN payload
    c["settle_time_s_set"][2] = False
    c["detail"][0] = "a\0b,\udcff"  # a NUL, a comma and a byte that is not UTF-8 (surrogate escape)
    rows = keepout.McRows.from_dict(d)
    back = pickle.loads(pickle.dumps(rows)).to_dict()["columns"]
    assert same(back["peak_torque_Nm"], c["peak_torque_Nm"]) and same(back["effort_Nms"], c["effort_Nms"])
    assert np.signbit(back["peak_torque_Nm"][0]) and back["detail"][0] == "a\0b,\udcff"
    assert not back["settle_time_s_set"][2] and np.isnan(back["settle_time_s"][2])
    assert rows != full[:3]  # -0.0 is not 0.0 bit for bit


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["columns"].pop("lambda"), "column 'lambda' is missing"),
    (lambda d: d["columns"].__setitem__("bogus", np.zeros(3)), "unknown column 'bogus'"),
    (lambda d: d["columns"].__setitem__("lambda", d["columns"]["lambda"].astype(np.float32)), "column 'lambda' has dtype"),
    (lambda d: d["columns"].__setitem__("omega0_B", d["columns"]["omega0_B"][:, :2]), "column 'omega0_B' has the wrong"),
    (lambda d: d["columns"].__setitem__("lambda", d["columns"]["lambda"][:2]), "column 'lambda' has the wrong shape"),
    (lambda d: d["columns"]["status"].__setitem__(0, "fine"), "holds the status 'fine'"),
    (lambda d: d["columns"]["detail"].__setitem__(0, 5), "column 'detail' holds a value that is not a str"),
    (lambda d: d["columns"]["n_cones"].__setitem__(0, 17), "bad constraint count"),
    (lambda d: d.__setitem__("format", "keepout.McRows/3"), "written by another keepout version"),
    (lambda d: d.__setitem__("seed", -1), "seed is not an integer"),
    (lambda d: d.pop("columns"), "it needs seed and columns"),
])
def test_a_broken_dict_is_refused_naming_the_column(full, edit, message):
    d = full[:3].to_dict()
    edit(d)
    with pytest.raises(ValueError, match=f"not a keepout McRows dict .*{message}"):
        keepout.McRows.from_dict(d)


def test_pickle_keeps_every_field(source_dir):
    # Rows whose safety, wheel and per-constraint fields are not their defaults: the filter in a box at
    # 1 N m on two sensors (active steps, non-viable starts), and wheels (speeds, saturated steps).
    cbf = keepout.load_scenario(source_dir / "scenarios" / "multi_sensor.toml",
                                ["simulation.duration=20", "actuator.max_torque=[1, 1, 1]", 'safety.filter="cbf"'])
    wheels = keepout.load_scenario(source_dir / "scenarios" / "example1_wheels.toml", ["simulation.duration=20"])
    runs = {}
    for name, sc in (("cbf", cbf), ("wheels", wheels)):
        rows = runs[name] = keepout.montecarlo(sc, range(0, 12), SEED, threads=2)
        back = pickle.loads(pickle.dumps(rows))
        assert back.to_csv() == rows.to_csv()
        assert back.summary(sc, SEED) == rows.summary(sc, SEED)
    cols = runs["cbf"].columns
    assert cols["filter_active_steps"].max() > 0 and not cols["viable_start"].all()
    assert not np.isnan(runs["wheels"].columns["max_wheel_speed_rpm"]).any()
    s = runs["cbf"].summary(cbf, SEED)
    assert [z["name"] for z in s["cones"]] == ["sun", "earth", "earth_link"]
    assert min(z["min_margin_deg"]["min"] for z in s["cones"]) == s["metrics"]["min_margin_deg"]["min"]


def test_error_rows_and_their_summary(example1):
    # a setting that draws no admissible start: every run is an error row with the reason, none is lost
    bad = keepout.load_scenario(example1, ["simulation.duration=5", "montecarlo.min_initial_margin_deg=179"])
    rows = keepout.montecarlo(bad, 3, SEED, threads=2)
    assert rows.status_counts()["error"] == 3 and list(rows.runs) == [0, 1, 2]
    assert "min_initial_margin_deg" in rows[0]["detail"]
    s = rows.summary(bad)
    assert s["errors"] == [{"detail": rows[0]["detail"], "runs": 3, "first_run": 0}] and s["errors_unlisted"] == 0
    assert keepout.montecarlo(bad, 3, SEED, threads=1) == rows


def test_scenario_pickles_as_its_text(scenario, full):
    back = pickle.loads(pickle.dumps(scenario))
    assert (back.text, back.source, back.overrides, back.name) == (scenario.text, scenario.source,
                                                                   scenario.overrides, scenario.name)
    assert keepout.montecarlo(back, range(3, 5), SEED, threads=1) == full[3:5]


def test_rows_write_the_cli_bytes(tmp_path, run_cli, example1, scenario, full):
    csv_cli, summary_cli = cli_outputs(run_cli, example1, tmp_path / "cli")
    full.write(tmp_path / "py", scenario)
    assert (tmp_path / "py" / "runs.csv").read_bytes() == csv_cli
    assert (tmp_path / "py" / "summary.json").read_bytes() == summary_cli
    assert full.to_csv().encode() == csv_cli and full.summary_json(scenario).encode() == summary_cli
    assert full.summary(scenario)["runs"] == RUNS


def test_bad_arguments(scenario):
    with pytest.raises(ValueError, match="step must be 1"):
        keepout.montecarlo(scenario, range(0, 10, 2), SEED)
    with pytest.raises(ValueError, match="must be >= 0"):
        keepout.montecarlo(scenario, range(-2, 3), SEED)
    with pytest.raises(ValueError, match=r"must be in \[0, 2\*\*64 - 1\]"):
        keepout.montecarlo(scenario, 2, -1)
    with pytest.raises(ValueError, match="threads = 0"):
        keepout.montecarlo(scenario, 2, SEED, threads=0)
    with pytest.raises(TypeError):
        keepout.montecarlo(scenario, [1, 2], SEED)
    assert len(keepout.montecarlo(scenario, range(4, 4), SEED)) == 0


def test_chunking():
    assert dask_mc.chunk_ranges(range(0, 10), 4) == [range(0, 4), range(4, 8), range(8, 10)]
    assert dask_mc.chunk_ranges(range(3, 4), 100) == [range(3, 4)]
    assert dask_mc.default_chunk(1000, 2) == 125 and dask_mc.default_chunk(3, 8) == 1
    assert dask_mc.default_chunk(RUNS, 2) == 3


# ---- the command line's bad input: exit 2, one line, nothing written -----------------------


@pytest.mark.parametrize("args", [
    ["--runs", "4", "--set", "controller.alpah=5"],
    ["--runs", "4", "--set", "controller.p=1.5"],
    ["--runs", "0"],
    ["--runs", "0", "--set", "controller.beta3=0"],  # the scenario is checked first, as by the CLI
    ["--runs", "4", "--set", "nokey"],
])
def test_cli_bad_input_is_the_clis(tmp_path, run_cli, example1, args):
    argv = [example1, *args, "-o", tmp_path / "out"]
    proc = run_dask_mc(*argv, cwd=tmp_path)
    ref = run_cli("montecarlo", *argv)
    assert proc.returncode == 2 and ref.returncode == 2, proc.stderr
    assert error_lines(proc) == error_lines(ref) and len(error_lines(proc)) == 1
    assert not (tmp_path / "out").exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, message", [
    (["--runs", "4", "--chunk", "0"], "keepout: error: --chunk = 0: must be an integer >= 1"),
    (["--runs", "x"], "keepout: error: --runs = x: must be an integer in [1, 5000000]"),
    (["--runs", "4", "--seed", "-1"], "keepout: error: --seed = -1: must be an integer in [0, 18446744073709551615]"),
    (["--runs", "4", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "keepout: error: --workers = 2: only"),
    (["--runs", "4", "--bogus"], "keepout: error: unrecognized arguments: --bogus"),
    ([], "keepout: error: the following arguments are required: --runs"),
])
def test_cli_own_bad_input(tmp_path, example1, args, message):
    proc = run_dask_mc(example1, *args, "-o", tmp_path / "out", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = error_lines(proc)
    assert len(lines) == 1 and lines[0].startswith(message), proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_cli_missing_file(tmp_path, run_cli):
    proc = run_dask_mc(tmp_path / "nope.toml", "--runs", "2", cwd=tmp_path)
    ref = run_cli("montecarlo", tmp_path / "nope.toml", "--runs", "2")
    expected = f"keepout: error: {tmp_path / 'nope.toml'}: cannot open file\n"
    assert proc.returncode == 2 and proc.stderr == ref.stderr == expected


def test_cli_unreachable_scheduler(tmp_path, example1):
    proc = run_dask_mc(example1, "--runs", "2", "--scheduler", "tcp://127.0.0.1:1", "-o", tmp_path / "out",
                       cwd=tmp_path, env_extra={"DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "1s"})
    lines = error_lines(proc)
    assert proc.returncode == 1 and len(lines) == 1, proc.stderr
    assert lines[0].startswith("keepout: error: cannot connect to the Dask scheduler at tcp://127.0.0.1:1")
    assert list(tmp_path.iterdir()) == []


# ---- on a LocalCluster of 2 workers on loopback ------------------------------------------------


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed", reason="dask.distributed (python3-distributed) is not installed")
    try:
        lc = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                      dashboard_address=None, silence_logs=logging.ERROR)
    except Exception as e:  # no /dev/shm, no loopback, sandboxed processes...
        pytest.skip(f"dask.distributed cannot start a LocalCluster here: {type(e).__name__}: {e}")
    client = distributed.Client(lc, set_as_default=False)
    try:
        client.wait_for_workers(2, timeout=60)
    except Exception as e:
        client.close()
        lc.close()
        pytest.skip(f"the LocalCluster's workers did not start: {type(e).__name__}: {e}")
    yield lc, client
    client.close()
    lc.close()


def test_dask_campaign_equals_the_local_one(cluster, scenario, full):
    lc, client = cluster
    assert all(addr.startswith("tcp://127.0.0.1:") for addr in client.nthreads())
    seen = []
    rows = dask_mc.run_campaign(scenario, RUNS, SEED, client=client, chunk=5,
                                progress=lambda done, total, violated: seen.append(done))
    assert rows == full and same_columns(rows, full)
    assert seen[0] == 0 and seen[-1] == RUNS and sorted(seen) == seen and len(seen) == 1 + 5  # 5 chunks
    # a slice, through a scheduler address
    assert dask_mc.run_campaign(scenario, range(3, 11), SEED, client=lc.scheduler_address) == full[3:11]


def test_dask_cli_is_byte_identical_to_keepout_montecarlo(cluster, tmp_path, run_cli, example1):
    lc, _ = cluster
    csv_cli, summary_cli = cli_outputs(run_cli, example1, tmp_path / "cli")
    sets = [a for s in SETS for a in ("--set", s)]
    # its own LocalCluster (2 workers, loopback), uneven chunks
    proc = run_dask_mc(example1, "--runs", RUNS, "--seed", SEED, "--chunk", 7, "--workers", 2, *sets,
                   "-o", tmp_path / "local", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "4 chunks of <= 7 runs on a LocalCluster: 2 workers, 2 threads" in proc.stdout
    assert (tmp_path / "local" / "runs.csv").read_bytes() == csv_cli
    assert (tmp_path / "local" / "summary.json").read_bytes() == summary_cli
    # the running cluster, through --scheduler, default chunks (4 per worker thread)
    proc = run_dask_mc(example1, "--runs", RUNS, "--seed", SEED, "--scheduler", lc.scheduler_address, *sets,
                   "-o", tmp_path / "remote", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert f"8 chunks of <= 3 runs on {lc.scheduler_address}: 2 workers, 2 threads" in proc.stdout
    assert (tmp_path / "remote" / "runs.csv").read_bytes() == csv_cli
    assert (tmp_path / "remote" / "summary.json").read_bytes() == summary_cli
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cli", "local", "remote"]  # nothing else written here


def test_dask_cli_exits_5_on_error_runs_as_keepout_montecarlo(cluster, tmp_path, run_cli, example1):
    lc, _ = cluster
    args = [example1, "--runs", 3, "--seed", SEED, "--set", "simulation.duration=5",
            "--set", "montecarlo.min_initial_margin_deg=179"]
    ref = run_cli("montecarlo", *args, "-o", tmp_path / "cli")
    proc = run_dask_mc(*args, "--scheduler", lc.scheduler_address, "-o", tmp_path / "dask", cwd=tmp_path)
    assert ref.returncode == 5 and proc.returncode == 5, proc.stderr
    assert keepout_error_lines(proc) == error_lines(ref) == [
        "keepout: montecarlo: 3 of 3 runs have status error (runs.csv detail, summary.json errors)"]
    for f in ("runs.csv", "summary.json"):
        assert (tmp_path / "dask" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes()
