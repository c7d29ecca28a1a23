"""Tests of keepout.plot (python/keepout/plot.py): the figure sheet, the animation and the CLI.

The runs are real: they come from the keepout CLI (env KEEPOUT_CLI, default build/keepout
in the repository), shortened with --set simulation.duration=40 (the reaction-wheel run to 20 s).
scenarios/multi_sensor.toml gives a run with two sensors and a keep-in zone; a copy of a run
rewritten to the older format (no "sensors", no "kind", margin_1_deg ...) checks that old run
directories still plot.
plot.py is loaded from its file, so these tests do not need the compiled extension
(keepout/__init__.py may import it).
"""

from __future__ import annotations

import ast
import importlib.util
import json
import os
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(os.environ.get("KEEPOUT_SOURCE_DIR", Path(__file__).resolve().parents[2]))
PLOT_PY = REPO / "python" / "keepout" / "plot.py"
SCENARIOS = REPO / "scenarios"
DURATION = "simulation.duration=40"


def _load_plot_module():
    spec = importlib.util.spec_from_file_location("keepout_plot_under_test", PLOT_PY)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


plot = _load_plot_module()


def _cli() -> Path:
    env = os.environ.get("KEEPOUT_CLI")
    p = Path(env) if env else REPO / "build" / "keepout"
    if not p.is_file():
        pytest.skip(f"keepout CLI not found at {p} (build it, or set KEEPOUT_CLI)")
    return p


def _simulate(out_dir: Path, scenario: str, *sets: str) -> Path:
    cmd = [str(_cli()), "simulate", str(SCENARIOS / f"{scenario}.toml"), "-o", str(out_dir), "--set", DURATION]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert (out_dir / "trajectory.csv").is_file() and (out_dir / "summary.json").is_file()
    return out_dir


def _run_plot_cli(*args, cwd=None):
    """plot.py as a script (works whether or not the keepout package imports its extension)."""
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONDONTWRITEBYTECODE="1")
    env.pop("DISPLAY", None)
    return subprocess.run([sys.executable, str(PLOT_PY), *map(str, args)], capture_output=True, text=True,
                          timeout=120, env=env, cwd=cwd)


@pytest.fixture(scope="session")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("runs")
    return {
        "ex1": _simulate(base / "example1", "example1"),
        "ex1u": _simulate(base / "example1_unconstrained", "example1_unconstrained"),
        "ex2": _simulate(base / "example2", "example2"),
    }


@pytest.fixture(scope="session")
def multi_run(tmp_path_factory):
    # Two sensors: tracker (keep-outs "sun", "earth") and antenna (keep-in "earth_link", 60 deg).
    return _simulate(tmp_path_factory.mktemp("multi") / "multi_sensor", "multi_sensor")


@pytest.fixture(scope="session")
def wheel_run(tmp_path_factory):
    # Four wheels in a pyramid; the later --set simulation.duration=20 wins over DURATION.
    return _simulate(tmp_path_factory.mktemp("wheels") / "example1_wheels", "example1_wheels",
                     "simulation.duration=20")


def _png_size(path: Path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    assert head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


def _joined(lines):
    """The (m, 3) points a near/far pair of Line3D artists draws (NaN in one where the other draws)."""
    near, far = (np.array(l.get_data_3d(), dtype=float).T for l in lines)
    return np.where(np.isnan(near), far, near)


# ----------------------------------------------------------------------------------------------
# The sheet, through the command line
# ----------------------------------------------------------------------------------------------


def test_cli_writes_png_svg_pdf(runs, tmp_path):
    for ext in ("png", "svg", "pdf"):
        out = tmp_path / "sub" / f"example1.{ext}"
        r = _run_plot_cli(runs["ex1"], runs["ex1u"], "-o", out)
        assert r.returncode == 0, r.stderr
        assert out.is_file() and out.stat().st_size > 10_000, ext
        assert f"wrote {out}" in r.stdout
    assert (tmp_path / "sub" / "example1.svg").read_text(encoding="utf-8")[:400].find("<svg") >= 0
    assert (tmp_path / "sub" / "example1.pdf").read_bytes()[:5] == b"%PDF-"
    # PNG pixels = figsize * dpi (16 x 12 in at 100 dpi), i.e. no tight-bbox cropping.
    assert _png_size(tmp_path / "sub" / "example1.png") == (1600, 1200)


def test_png_size_follows_size_and_dpi(runs, tmp_path):
    out = tmp_path / "small.png"
    r = _run_plot_cli(runs["ex1"], "--size", "12", "9", "--dpi", "50", "-o", out)
    assert r.returncode == 0, r.stderr
    assert _png_size(out) == (600, 450)


def test_api_figure_pixels_and_panels(runs, tmp_path):
    fig = plot.plot_runs([runs["ex1"], runs["ex1u"]], tmp_path / "api.png", dpi=80)
    w, h = fig.get_size_inches()
    assert _png_size(tmp_path / "api.png") == (round(w * 80), round(h * 80))
    k = fig.keepout
    assert k["labels"] == ["ftsmc", "ftsmc-unconstrained"]
    assert len(k["spheres"]) == 2
    # Both spheres share one view.
    assert k["axes"]["sphere0"].elev == pytest.approx(k["axes"]["sphere1"].elev)
    assert k["axes"]["sphere0"].azim == pytest.approx(k["axes"]["sphere1"].azim)
    # Every time panel has a labelled x and y axis with a unit in brackets.
    for name in ("trace", "ew", "psi", "margin", "S"):
        ax = k["axes"][name]
        assert ax.get_xlabel() == "time t [s]", name
        assert "[" in ax.get_ylabel() and "]" in ax.get_ylabel(), name
        assert ax.get_legend() is not None, name
    for ax in k["axes"]["torque"]:
        assert "N·m" in ax.get_ylabel()
    assert k["axes"]["S"].get_yscale() == "log"
    # The T_r bound (631 s) is beyond the 40 s axis: said so in the legend.
    texts = [t.get_text() for t in k["axes"]["S"].get_legend().get_texts()]
    assert any("T_r" in t and "(off axis)" in t for t in texts), texts
    assert any("reached at" in t for t in texts), texts
    # The title names the scenarios.
    assert "Paper Example 1" in fig._suptitle.get_text()


# ----------------------------------------------------------------------------------------------
# What is drawn comes from the run files
# ----------------------------------------------------------------------------------------------


def test_boresight_path_is_the_b_columns(runs):
    run = plot.load_run(runs["ex1"])
    fig = plot.make_figure([run], max_points_3d=None)
    sph = fig.keepout["spheres"][0]
    b = np.column_stack([run.columns[c] for c in ("b_x", "b_y", "b_z")])
    np.testing.assert_array_equal(sph["indices"], np.arange(run.n_rows))
    np.testing.assert_allclose(_joined(sph["boresight"]), b, rtol=0, atol=1e-12)
    # Decimated (the default): still the b columns at the rows used, with the smallest-margin row.
    fig = plot.make_figure([run])
    sph = fig.keepout["spheres"][0]
    idx = sph["indices"]
    assert len(idx) <= 1500 + 3
    assert int(np.nanargmin(run.columns["margin_deg"])) in idx
    assert idx[0] == 0 and idx[-1] == run.n_rows - 1
    np.testing.assert_allclose(_joined(sph["boresight"]), b[idx], rtol=0, atol=1e-12)


def test_body_axes_from_quaternion_match_boresight_column(runs):
    # b = R g with R from the CSV quaternion (body -> inertial): the convention the x_b, y_b, z_b paths use.
    run = plot.load_run(runs["ex2"])
    R = plot.body_axes(run)
    g = np.asarray(run.summary["boresight"], float)
    b = np.column_stack([run.columns[c] for c in ("b_x", "b_y", "b_z")])
    np.testing.assert_allclose(R @ g, b, atol=1e-9)
    np.testing.assert_allclose(np.einsum("nij,nik->njk", R, R), np.broadcast_to(np.eye(3), R.shape), atol=1e-9)
    fig = plot.make_figure([run], max_points_3d=None)
    np.testing.assert_allclose(_joined(fig.keepout["spheres"][0]["axes"]["x_b"]), R[:, :, 0], atol=1e-12)


def _angle_deg(points, axis):
    c = np.clip(points @ (axis / np.linalg.norm(axis)), -1, 1)
    return np.degrees(np.arccos(c))


def test_cone_geometry_follows_summary_json(runs, tmp_path):
    src = runs["ex1"]
    fig = plot.plot_runs([src])
    cone = fig.keepout["spheres"][0]["cones"][0]
    axis0 = np.asarray(json.loads((src / "summary.json").read_text())["cones"][0]["axis"])
    np.testing.assert_allclose(cone["geometry"]["axis"], axis0, atol=1e-12)
    np.testing.assert_allclose(_angle_deg(_joined(cone["rim"]), axis0), 12.0, atol=1e-9)

    # A copy of the run with the cone moved (and widened) in summary.json only.
    moved = tmp_path / "moved"
    shutil.copytree(src, moved)
    summary = json.loads((moved / "summary.json").read_text())
    new_axis = np.array([0.0, 0.6, 0.8])
    summary["cones"][0] = {"axis": list(new_axis), "half_angle_deg": 25.0}
    (moved / "summary.json").write_text(json.dumps(summary))
    fig2 = plot.plot_runs([moved])
    cone2 = fig2.keepout["spheres"][0]["cones"][0]
    np.testing.assert_allclose(cone2["geometry"]["axis"], new_axis, atol=1e-12)
    rim2 = _joined(cone2["rim"])
    np.testing.assert_allclose(_angle_deg(rim2, new_axis), 25.0, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(rim2, axis=1), 1.0, atol=1e-12)
    # The drawn cap (the surface artist's data) lies inside the new cone, on the unit sphere.
    X, Y, Z = cone2["geometry"]["surface"]
    cap = np.stack([X, Y, Z], axis=-1).reshape(-1, 3)
    assert np.all(_angle_deg(cap, new_axis) <= 25.0 + 1e-9)
    np.testing.assert_allclose(np.linalg.norm(cap, axis=1), 1.0, atol=1e-12)
    assert not np.allclose(_joined(cone["rim"]), rim2)


def test_cone_moved_by_the_scenario_matches_the_margin_column(runs, tmp_path):
    # --set keep_out.0.axis moves the cone in the simulation itself; the drawn cone must be the
    # one the margins were computed against: margin = angle(b, drawn axis) - drawn half angle.
    moved = _simulate(tmp_path / "moved_run", "example1", "keep_out.0.axis=[0.8,0.5,0.33166247903554]",
                      "keep_out.0.half_angle_deg=8")
    run = plot.load_run(moved)
    fig = plot.make_figure([run])
    geo = fig.keepout["spheres"][0]["cones"][0]["geometry"]
    np.testing.assert_allclose(geo["axis"], np.array([0.8, 0.5, 0.33166247903554]), atol=1e-9)
    assert geo["half_angle_deg"] == 8.0
    b = np.column_stack([run.columns[c] for c in ("b_x", "b_y", "b_z")])
    assert run.margin_columns[0] == "margin_keep_out_1_deg"
    np.testing.assert_allclose(_angle_deg(b, geo["axis"]) - geo["half_angle_deg"],
                               run.columns["margin_keep_out_1_deg"], atol=1e-6)


def test_three_cones_drawn_with_their_margins(runs):
    fig = plot.plot_runs([runs["ex2"]])
    run = fig.keepout["runs"][0]
    # Scenarios without [[sensor]] or names: one sensor "boresight", cones keep_out_1, keep_out_2, ...
    assert run.margin_columns == ["margin_keep_out_1_deg", "margin_keep_out_2_deg", "margin_keep_out_3_deg"]
    assert [name for name, _ in run.sensors] == ["boresight"]
    cones = fig.keepout["spheres"][0]["cones"]
    assert len(cones) == 3
    for c, (axis, half) in zip(cones, run.cones):
        np.testing.assert_allclose(c["geometry"]["axis"], axis / np.linalg.norm(axis))
        assert c["geometry"]["half_angle_deg"] == half
    assert [c["label"].get_text() for c in cones] == ["keep_out_1", "keep_out_2", "keep_out_3"]
    assert [c["kind"] for c in cones] == ["keep_out"] * 3
    legend = [t.get_text() for t in fig.keepout["axes"]["margin"].get_legend().get_texts()]
    assert ["keep_out_1 (keep-out)", "keep_out_2 (keep-out)", "keep_out_3 (keep-out)"] == legend[:3]
    mm = run.summary["min_margin_deg"]
    assert any(f"min {mm:.3f}°" in t and t.endswith(", keep_out_1") for t in legend), legend


# ----------------------------------------------------------------------------------------------
# Several sensors and keep-in zones (scenarios/multi_sensor.toml)
# ----------------------------------------------------------------------------------------------


def test_multi_sensor_run_reads_sensors_and_constraints(multi_run):
    run = plot.load_run(multi_run)
    summary = json.loads((multi_run / "summary.json").read_text())
    assert [name for name, _ in run.sensors] == ["tracker", "antenna"]
    np.testing.assert_array_equal(run.sensors[1][1], [0.0, 0.0, -1.0])
    assert [(c.name, c.kind, c.sensor) for c in run.constraints] == [
        ("sun", "keep_out", "tracker"), ("earth", "keep_out", "tracker"), ("earth_link", "keep_in", "antenna")]
    assert run.margin_columns == ["margin_sun_deg", "margin_earth_deg", "margin_earth_link_deg"]
    assert [c.name for c in run.constraints] == [c["name"] for c in summary["cones"]]
    # The first sensor's path is also b_x, b_y, b_z.
    np.testing.assert_array_equal(run.sensor_path("tracker"), run.vec("b_"))
    np.testing.assert_array_equal(run.sensor_path("antenna"), run.vec("b_antenna_"))


def test_every_sensor_path_drawn_in_its_own_colour(multi_run):
    run = plot.load_run(multi_run)
    fig = plot.make_figure([run], max_points_3d=None)
    sph = fig.keepout["spheres"][0]
    assert [s["name"] for s in sph["sensors"]] == ["tracker", "antenna"]
    colours = [s["colour"] for s in sph["sensors"]]
    assert len(set(colours)) == 2
    for s in sph["sensors"]:
        drawn = _joined(s["lines"])
        np.testing.assert_allclose(drawn, run.vec(f"b_{s['name']}_"), rtol=0, atol=1e-12)
        assert all(line.get_color() == s["colour"] for line in s["lines"])
    # The sensor paths are told apart from each other and from the body axes.
    axis_colours = {line.get_color() for lines in sph["axes"].values() for line in lines}
    assert not set(colours) & axis_colours
    np.testing.assert_array_equal(_joined(sph["boresight"]), _joined(sph["sensors"][0]["lines"]))
    legend = [t.get_text() for t in fig.keepout["axes"]["sphere0"].get_legend().get_texts()]
    assert "tracker: $b = Rg$" in legend and "antenna: $b = Rg$" in legend, legend
    assert "keep-out cone" in legend and "keep-in zone (stay inside)" in legend, legend


def test_keep_in_zone_drawn_as_keep_in_cap_matching_its_margin(multi_run):
    run = plot.load_run(multi_run)
    fig = plot.make_figure([run])
    cones = fig.keepout["spheres"][0]["cones"]
    assert [c["name"] for c in cones] == ["sun", "earth", "earth_link"]
    assert [c["kind"] for c in cones] == ["keep_out", "keep_out", "keep_in"]
    assert [c["label"].get_text() for c in cones] == ["sun", "earth", "earth_link"]
    keep_in = cones[2]
    assert keep_in["sensor"] == "antenna"
    # Keep-in: a translucent cap with a dashed rim; keep-out: opaque caps, solid rims.
    assert 0 < keep_in["cap"].get_alpha() < 1
    assert keep_in["rim"][0].get_linestyle() == "--"
    for c in cones[:2]:
        assert c["cap"].get_alpha() in (None, 1.0)
        assert c["rim"][0].get_linestyle() == "-"
    # The drawn zone is the one the margin column was computed against:
    # margin = half angle - angle(b_antenna, axis) > 0 inside the zone.
    geo = keep_in["geometry"]
    assert geo["half_angle_deg"] == pytest.approx(60.0, abs=1e-9)
    np.testing.assert_allclose(geo["axis"], [0.0, 0.0, -1.0], atol=1e-12)
    b = run.vec("b_antenna_")
    np.testing.assert_allclose(geo["half_angle_deg"] - _angle_deg(b, geo["axis"]),
                               run.columns["margin_earth_link_deg"], atol=1e-6)
    np.testing.assert_allclose(_angle_deg(_joined(keep_in["rim"]), geo["axis"]), 60.0, atol=1e-9)
    X, Y, Z = geo["surface"]
    cap = np.stack([X, Y, Z], axis=-1).reshape(-1, 3)
    assert np.all(_angle_deg(cap, geo["axis"]) <= 60.0 + 1e-9)
    # The keep-outs of the tracker match theirs, too.
    bt = run.vec("b_tracker_")
    for c, column in zip(cones[:2], ("margin_sun_deg", "margin_earth_deg")):
        g = c["geometry"]
        np.testing.assert_allclose(_angle_deg(bt, g["axis"]) - g["half_angle_deg"], run.columns[column], atol=1e-6)


def test_margin_panel_names_each_constraint(multi_run):
    run = plot.load_run(multi_run)
    fig = plot.make_figure([run], max_points_2d=None)
    ax = fig.keepout["axes"]["margin"]
    for column in run.margin_columns:
        assert _drawn(ax, run.columns[column]), column
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend[:3] == ["sun (keep-out, tracker)", "earth (keep-out, tracker)", "earth_link (keep-in, antenna)"]
    assert legend[3].endswith(f", {run.summary['min_margin_constraint']}"), legend
    assert "constraint" in ax.get_title(loc="left")


def test_multi_sensor_one_sphere_and_animation(multi_run, runs, tmp_path):
    from PIL import Image

    fig = plot.make_figure([plot.load_run(multi_run), plot.load_run(runs["ex1"])], one_sphere=True, dpi=40)
    sph = fig.keepout["spheres"][0]
    assert [(s["run"], s["name"]) for s in sph["sensors"]] == [(0, "tracker"), (0, "antenna"), (1, "boresight")]
    assert len({s["colour"] for s in sph["sensors"]}) == 3
    assert [c["kind"] for c in sph["cones"]] == ["keep_out", "keep_out", "keep_in"]
    out = tmp_path / "multi.gif"
    r = _run_plot_cli("--animate", multi_run, "-o", out, "--frames", "20", "--dpi", "40")
    assert r.returncode == 0, r.stderr
    with Image.open(out) as im:
        assert im.format == "GIF" and 2 <= im.n_frames <= 20


def _to_old_format(src: Path, dst: Path) -> Path:
    """A copy of run directory ``src`` as keepout wrote it before sensors and keep-in zones: summary.json
    without "sensors", "min_margin_constraint" and the cones' name/kind/sensor/min_margin_*, and the
    margin columns numbered margin_1_deg, margin_2_deg, ..."""
    shutil.copytree(src, dst)
    summary = json.loads((dst / "summary.json").read_text())
    for key in ("sensors", "min_margin_constraint"):
        summary.pop(key, None)
    names = []
    for c in summary["cones"]:
        names.append(c.pop("name"))
        for key in ("kind", "sensor", "min_margin_deg", "min_margin_t_s"):
            c.pop(key, None)
    (dst / "summary.json").write_text(json.dumps(summary))
    csv = dst / "trajectory.csv"
    head, rest = csv.read_text(encoding="utf-8").split("\n", 1)
    for i, name in enumerate(names):
        head = head.replace(f"margin_{name}_deg", f"margin_{i + 1}_deg")
    csv.write_text(head + "\n" + rest, encoding="utf-8")
    return dst


def test_old_format_run_directory_still_plots(runs, tmp_path):
    old = _to_old_format(runs["ex2"], tmp_path / "old_ex2")
    run = plot.load_run(old)
    assert "sensors" not in run.summary and all("kind" not in c for c in run.summary["cones"])
    assert run.margin_columns == ["margin_1_deg", "margin_2_deg", "margin_3_deg"]
    assert [(c.name, c.kind, c.sensor) for c in run.constraints] == [
        ("keep_out_1", "keep_out", "boresight"), ("keep_out_2", "keep_out", "boresight"),
        ("keep_out_3", "keep_out", "boresight")]
    assert [name for name, _ in run.sensors] == ["boresight"]
    out = tmp_path / "old.png"
    fig = plot.plot_runs([old], out, max_points_3d=None)
    assert out.stat().st_size > 10_000
    sph = fig.keepout["spheres"][0]
    assert [c["kind"] for c in sph["cones"]] == ["keep_out"] * 3
    assert [s["name"] for s in sph["sensors"]] == ["boresight"]
    np.testing.assert_allclose(_joined(sph["boresight"]), run.vec("b_"), rtol=0, atol=1e-12)
    legend = [t.get_text() for t in fig.keepout["axes"]["margin"].get_legend().get_texts()]
    assert legend[0] == "keep_out_1 (keep-out)" and legend[3].endswith(", cone 1"), legend
    r = _run_plot_cli(old, "-o", tmp_path / "old_cli.png", "--dpi", "40")
    assert r.returncode == 0, r.stderr


def test_constraint_of_unknown_sensor_or_without_margin_column_exits_2(multi_run, tmp_path):
    bad = tmp_path / "bad_sensor"
    shutil.copytree(multi_run, bad)
    summary = json.loads((bad / "summary.json").read_text())
    summary["cones"][2]["sensor"] = "camera"
    (bad / "summary.json").write_text(json.dumps(summary))
    line = _one_line_error(_run_plot_cli(bad, "-o", tmp_path / "x.png"), bad / "summary.json")
    assert "camera" in line
    summary["cones"][2]["sensor"] = "antenna"
    summary["cones"][2]["kind"] = "keep_near"
    (bad / "summary.json").write_text(json.dumps(summary))
    line = _one_line_error(_run_plot_cli(bad, "-o", tmp_path / "x.png"), bad / "summary.json")
    assert "kind" in line
    missing = tmp_path / "no_margin_column"
    shutil.copytree(multi_run, missing)
    csv = missing / "trajectory.csv"
    csv.write_text(csv.read_text(encoding="utf-8").replace("margin_earth_link_deg,", "margin_link_deg,", 1),
                   encoding="utf-8")
    line = _one_line_error(_run_plot_cli(missing, "-o", tmp_path / "x.png"), csv)
    assert "margin_earth_link_deg" in line


def test_envelope_keeps_extremes():
    t = np.linspace(0, 200, 20001)
    rng = np.random.default_rng(1)
    y = rng.normal(size=t.size)
    y[12345] = -50.0
    y[777] = 40.0
    td, yd = plot._envelope(t, y, 4000)
    assert len(yd) <= 4100
    assert yd.min() == -50.0 and yd.max() == 40.0
    assert np.all(np.diff(td) > 0)
    # Empty cells stay gaps.
    y[5000:6000] = np.nan
    _, yd = plot._envelope(t, y, 4000)
    assert np.isnan(yd).any()


def test_unconstrained_shows_one_potential_constrained_both(runs):
    fig = plot.plot_runs([runs["ex1"], runs["ex1u"]])
    texts = [t.get_text() for t in fig.keepout["axes"]["psi"].get_legend().get_texts()]
    assert texts == [r"$\Psi$, ftsmc", r"$\Psi_x$, ftsmc", r"$\Psi = \Psi_x$, ftsmc-unconstrained"]


def test_stopped_run_and_no_cones(tmp_path):
    # A run that leaves the domain (psi/S cells empty on the last row) and a run without cones.
    stopped = tmp_path / "stopped"
    cmd = [str(_cli()), "simulate", str(SCENARIOS / "example1.toml"), "-o", str(stopped), "--set", DURATION,
           "--set", "initial.omega=[0,0,-0.5]"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 3, r.stderr
    scen = tmp_path / "nocone.toml"
    text = (SCENARIOS / "example1.toml").read_text()
    start = text.index("[[keep_out]]")
    end = text.index("[initial]")
    scen.write_text(text[:start] + text[end:])
    nocone = tmp_path / "nocone"
    r = subprocess.run([str(_cli()), "simulate", str(scen), "-o", str(nocone), "--set", DURATION],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    run = plot.load_run(stopped)
    assert run.status[-1] != "ok" and np.isnan(run.columns["psi"][-1])
    out = tmp_path / "mixed.png"
    fig = plot.plot_runs([stopped, nocone], out)
    assert out.stat().st_size > 10_000
    assert "stopped" in fig.keepout["axes"]["sphere0"].get_title()
    assert fig.keepout["spheres"][1]["cones"] == []


def _drawn(ax, column):
    """True when one of ax's lines draws exactly ``column`` (every row)."""
    return any(len(l.get_ydata()) == len(column) and np.array_equal(np.asarray(l.get_ydata(), float), column)
               for l in ax.get_lines())


def test_wheel_panels_only_with_wheels(runs, wheel_run, tmp_path):
    # A wheel run next to an ideal-actuator run: the sheet gets (j) wheel speed and (k) wheel torque.
    out = tmp_path / "wheels.png"
    fig = plot.plot_runs([wheel_run, runs["ex1"]], out, max_points_2d=None)
    axes = fig.keepout["axes"]
    speed, torque = axes["wheel_speed"], axes["wheel_torque"]
    assert speed.get_title(loc="left").startswith("(j) wheel speed [rpm]")
    assert torque.get_title(loc="left").startswith("(k) wheel torque [N·m]")
    for ax in (speed, torque):
        assert ax.get_xlabel() == "time t [s]"
        assert ax.get_xlim() == axes["trace"].get_xlim()
        assert ax.get_position().y1 < axes["margin"].get_position().y0  # a row below the other time panels
    run = fig.keepout["runs"][0]
    assert run.n_wheels == 4 == run.summary["n_wheels"]
    assert fig.keepout["runs"][1].n_wheels == 0
    for i in range(1, 5):  # one line per wheel, drawn from its CSV column
        assert _drawn(speed, run.columns[f"wheel_speed_rpm_{i}"]), i
        assert _drawn(torque, run.columns[f"wheel_torque_Nm_{i}"]), i
    texts = [t.get_text() for t in speed.get_legend().get_texts()]
    assert texts[:4] == ["wheel 1", "wheel 2", "wheel 3", "wheel 4"]
    assert f"peak {run.summary['max_wheel_speed_rpm']:.0f} rpm" in texts[4], texts
    assert texts[5] == "ftsmc (example1): ideal actuator, no wheels", texts
    # The sheet grows by the wheel row only.
    assert tuple(fig.get_size_inches()) == (16.0, 12.0 + plot.WHEEL_ROW_IN)
    assert _png_size(out) == (1600, round(100 * (12.0 + plot.WHEEL_ROW_IN)))

    # Runs without wheels: no wheel panels, and the usual 16 x 12 in sheet.
    fig = plot.plot_runs([runs["ex1"], runs["ex1u"]])
    assert "wheel_speed" not in fig.keepout["axes"] and "wheel_torque" not in fig.keepout["axes"]
    assert not any("wheel" in ax.get_title(loc="left") for ax in fig.axes)
    assert tuple(fig.get_size_inches()) == (16.0, 12.0)


def test_incomplete_wheel_columns_exit_2(wheel_run, tmp_path):
    broken = tmp_path / "no_torque_3"
    shutil.copytree(wheel_run, broken)
    csv = broken / "trajectory.csv"
    text = csv.read_text(encoding="utf-8")
    csv.write_text(text.replace("wheel_torque_Nm_3,", "wheel_torque_3,", 1), encoding="utf-8")
    line = _one_line_error(_run_plot_cli(broken, "-o", tmp_path / "x.png"), csv)
    assert "wheel_torque_Nm_3" in line


# ----------------------------------------------------------------------------------------------
# Animation
# ----------------------------------------------------------------------------------------------


def test_frame_indices_bounded():
    for n in (1, 2, 199, 200, 201, 4001, 20001):
        idx = plot.frame_indices(n)
        assert 1 <= len(idx) <= 200 and idx[0] == 0 and idx[-1] == n - 1
        assert np.all(np.diff(idx) > 0)
        assert len(np.unique(np.diff(idx)[:-1])) <= 1  # one time stride (the last step may be shorter)


def test_animation_gif(runs, tmp_path):
    from PIL import Image

    out = tmp_path / "anim" / "ex1.gif"
    r = _run_plot_cli("--animate", runs["ex1"], "-o", out, "--frames", "40", "--dpi", "50")
    assert r.returncode == 0, r.stderr
    with Image.open(out) as im:
        assert im.format == "GIF"
        assert 2 <= im.n_frames <= 40 <= 300
        assert im.size == (320, 300)
    # The API, with its default frame budget on a 4001-row run, stays within 200 frames.
    frames = plot.frame_indices(plot.load_run(runs["ex1"]).n_rows)
    assert len(frames) <= 200


# ----------------------------------------------------------------------------------------------
# Bad input
# ----------------------------------------------------------------------------------------------


def _one_line_error(r, must_name):
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert str(must_name) in lines[0], lines[0]
    return lines[0]


def test_missing_run_dir_exits_2(tmp_path):
    missing = tmp_path / "no_such_run"
    out = tmp_path / "x.png"
    _one_line_error(_run_plot_cli(missing, "-o", out), missing)
    assert not out.exists()


def test_missing_summary_exits_2(runs, tmp_path):
    broken = tmp_path / "broken"
    broken.mkdir()
    shutil.copy(runs["ex1"] / "trajectory.csv", broken / "trajectory.csv")
    out = tmp_path / "x.png"
    _one_line_error(_run_plot_cli(runs["ex1"], broken, "-o", out), broken / "summary.json")
    assert not out.exists()
    # Missing trajectory.csv, too.
    broken2 = tmp_path / "broken2"
    broken2.mkdir()
    shutil.copy(runs["ex1"] / "summary.json", broken2 / "summary.json")
    _one_line_error(_run_plot_cli(broken2, "-o", out), broken2 / "trajectory.csv")
    # Malformed JSON, and a summary without cones.
    (broken / "summary.json").write_text("{not json")
    _one_line_error(_run_plot_cli(broken, "-o", out), broken / "summary.json")
    (broken / "summary.json").write_text(json.dumps({"law": "ftsmc", "scenario": "x", "status": "ok",
                                                     "boresight": [1, 0, 0]}))
    line = _one_line_error(_run_plot_cli(broken, "-o", out), broken / "summary.json")
    assert "cones" in line
    assert not out.exists()


def test_written_nan_rows_are_reported_in_one_line(runs, tmp_path):
    # keepout writes an undefined value as an empty cell, never as nan; a
    # file with nan or inf cells is damaged, and the CLI says so (one line a
    # run), then draws them as gaps. The clean run gets no warning.
    bad = tmp_path / "bad"
    shutil.copytree(runs["ex1"], bad)
    lines = (bad / "trajectory.csv").read_text(encoding="utf-8").split("\n")
    for k, value in ((5, "nan"), (9, "-inf")):
        cells = lines[k].split(",")
        cells[3] = value
        lines[k] = ",".join(cells)
    (bad / "trajectory.csv").write_text("\n".join(lines), encoding="utf-8")
    r = _run_plot_cli(bad, runs["ex1"], "-o", tmp_path / "f.png")
    assert r.returncode == 0, r.stderr
    warned = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(warned) == 1, r.stderr
    assert "warning" in warned[0] and "2 of" in warned[0] and "data row 5" in warned[0], warned[0]
    assert str(bad / "trajectory.csv") in warned[0]
    with pytest.warns(RuntimeWarning, match="2 of"):
        assert plot.load_run(bad).nonfinite_rows == [4, 8]
    assert plot.load_run(runs["ex1"]).nonfinite_rows == []


def test_bad_extension_and_usage_exit_2(runs, tmp_path):
    out = tmp_path / "x.jpg"
    _one_line_error(_run_plot_cli(runs["ex1"], "-o", out), out)
    assert not out.exists()
    _one_line_error(_run_plot_cli("--animate", runs["ex1"], "-o", tmp_path / "x.png"), tmp_path / "x.png")
    r = _run_plot_cli("--animate", runs["ex1"], runs["ex1u"], "-o", tmp_path / "a.gif")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    r = _run_plot_cli()
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1


# ----------------------------------------------------------------------------------------------
# The module itself
# ----------------------------------------------------------------------------------------------


def test_plot_imports_only_numpy_matplotlib_and_stdlib():
    # plot.py and its _plot_*.py modules import the standard library, numpy, matplotlib and each
    # other, never the rest of the package (the extension must not be pulled in).
    allowed = {"numpy", "matplotlib", "mpl_toolkits", "json", "csv", "pathlib", "argparse", "sys", "os", "importlib",
               "warnings",
               "__future__"}
    files = [PLOT_PY, *sorted(PLOT_PY.parent.glob("_plot_*.py"))]
    siblings = {p.stem for p in files[1:]}
    assert siblings, "plot.py's modules _plot_*.py are missing"
    for path in files:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level:
                names = [node.module] if node.module else [a.name for a in node.names]
                assert node.level == 1 and set(names) <= siblings, (path.name, names)
                continue
            elif isinstance(node, ast.ImportFrom):
                names = [node.module]
            else:
                continue
            for name in names:
                assert name.split(".")[0] in allowed, (path.name, name)


def test_plot_py_by_path_does_not_import_the_package():
    # Loaded from its file, plot.py imports its _plot_*.py siblings without keepout/__init__.py.
    code = ("import importlib.util, sys; s = importlib.util.spec_from_file_location('p', sys.argv[1]); "
            "s.loader.exec_module(importlib.util.module_from_spec(s)); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'keepout'))")
    r = subprocess.run([sys.executable, "-c", code, str(PLOT_PY)], capture_output=True, text=True, timeout=60,
                       env=dict(os.environ, PYTHONDONTWRITEBYTECODE="1"))
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_python_dash_m_keepout_plot(runs, tmp_path):
    # `python3 -m keepout.plot` with the package on PYTHONPATH (build/python under ctest, else python/).
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    env.setdefault("PYTHONPATH", str(REPO / "python"))
    probe = subprocess.run([sys.executable, "-c", "import keepout.plot"], capture_output=True, text=True, env=env)
    if probe.returncode != 0:
        pytest.skip("the keepout package does not import here (extension not built): " +
                    (probe.stderr.strip().splitlines() or ["?"])[-1])
    out = tmp_path / "m.png"
    r = subprocess.run([sys.executable, "-m", "keepout.plot", str(runs["ex1"]), str(runs["ex1u"]), "-o", str(out),
                        "--dpi", "40"], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    assert _png_size(out) == (640, 480)


def test_one_sphere_overlays_every_run_from_its_data(runs, tmp_path):
    """`keepout compare` draws all laws on one sphere: each drawn path is that run's b_* columns."""
    dirs = [runs["ex1"], runs["ex1u"]]
    r = _run_plot_cli(*dirs, "--one-sphere", "-o", tmp_path / "one.png", "--dpi", "40")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "one.png").stat().st_size > 0
    fig = plot.make_figure([plot.load_run(d) for d in dirs], one_sphere=True, dpi=40)
    spheres = fig.keepout["spheres"]
    assert len(spheres) == 1
    for run_dir, drawn in zip(dirs, spheres[0]["boresight_points"]):
        b = plot.load_run(run_dir).vec("b_")
        for p in drawn:  # every drawn point is a row of the run's boresight columns
            assert np.min(np.linalg.norm(b - p, axis=1)) < 1e-12


def test_estimator_panels_only_with_an_estimator(runs, wheel_run, tmp_path):
    # A run that read the MEKF (docs/sensing.md) next to one that read the truth: the sheet gets
    # (l) the estimation error with its 3-sigma bound and (m) the bias estimate, a row of their own.
    noisy = _simulate(tmp_path / "mekf", "example1", "estimator.type=mekf", "timing.delay_steps=1")
    out = tmp_path / "sensing.png"
    fig = plot.plot_runs([noisy, runs["ex1"]], out, max_points_2d=None)
    axes = fig.keepout["axes"]
    err, bias = axes["est_err"], axes["bias_est"]
    assert err.get_title(loc="left").startswith("(l) estimation error")
    assert bias.get_title(loc="left").startswith("(m) estimated gyro bias")
    assert err.get_yscale() == "log"
    run = fig.keepout["runs"][0]
    assert run.estimated and not fig.keepout["runs"][1].estimated
    assert _drawn(err, np.maximum(run.columns["est_err_deg"], 1e-12))
    assert _drawn(err, np.maximum(run.columns["est_3sigma_deg"], 1e-12))
    assert _drawn(bias, run.columns["bias_est_x"] * (180.0 / np.pi * 3600.0))
    for ax in (err, bias):
        assert ax.get_xlim() == axes["trace"].get_xlim()
        assert ax.get_position().y1 < axes["margin"].get_position().y0
    texts = [t.get_text() for t in err.get_legend().get_texts()]
    assert f"RMS {run.summary['est_err_rms_deg']:.2g} deg" in texts[0], texts
    assert texts[1] == "ftsmc (example1): reads the true state", texts
    assert tuple(fig.get_size_inches()) == (16.0, 12.0 + plot.WHEEL_ROW_IN)
    # With wheels as well: both rows, the estimator's below the wheels'.
    fig = plot.plot_runs([wheel_run, noisy])
    axes = fig.keepout["axes"]
    assert axes["est_err"].get_position().y1 < axes["wheel_speed"].get_position().y0
    assert tuple(fig.get_size_inches()) == (16.0, 12.0 + 2 * plot.WHEEL_ROW_IN)
