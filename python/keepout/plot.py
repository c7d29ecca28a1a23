"""Figures and animations drawn from keepout run directories.

A run directory is what ``keepout simulate SCENARIO -o DIR`` writes:
``DIR/trajectory.csv`` (one row per output step) and ``DIR/summary.json``.
This module reads only those two files. It does not import the compiled
extension, so it works wherever numpy and matplotlib are installed, and it
draws headless (Agg canvas; no display, no pyplot state).

Command line (``python3 -m keepout.plot`` or ``python3 python/keepout/plot.py``)::

    python3 -m keepout.plot RUN_DIR [RUN_DIR ...] [-o FIGURE.{png,svg,pdf}]
    python3 -m keepout.plot --animate RUN_DIR [-o ANIMATION.gif]

Function API:

* :func:`load_run` reads a run directory into a :class:`RunData`.
* :func:`plot_runs` draws the comparison sheet (the paper's panels of
  Figs. 1 and 2 plus margins, ``||S||`` and a summary table; when a run has
  reaction wheels, a further row with the wheel speeds and wheel torques) and
  returns the matplotlib ``Figure``. ``fig.keepout`` holds the drawn artists
  and the data they were drawn from (see :func:`make_figure`).
* :func:`animate_run` writes a GIF of the boresight moving among the cones.
* :func:`cone_cap` is the cap geometry that the drawing uses, for keep-out
  cones and keep-in zones alike; :func:`body_axes` turns the CSV quaternions
  into the body axes in the inertial frame.
* ``RunData.sensors`` and ``RunData.constraints`` (:class:`Constraint`: name,
  kind, sensor, axis, half angle, margin column) say what a run's spheres
  draw: every sensor's boresight path in its own colour, keep-out cones as
  opaque caps and keep-in zones as translucent caps with a dashed rim.

Exit codes of :func:`main`: 0 success, 2 bad input (one line on stderr that
names the file), 1 any other failure. See docs/figures.md.

This module lays out the sheet and holds the command line; the rest is in its
private siblings: ``_plot_data`` (run directories), ``_plot_sphere`` (the
sphere panels), ``_plot_panels`` (the time panels and the table),
``_plot_animate`` (the GIF) and ``_plot_style`` (colours and line styles).
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers projection="3d")

__all__ = [
    "PlotInputError",
    "RunData",
    "Constraint",
    "load_run",
    "body_axes",
    "cone_cap",
    "auto_view",
    "make_figure",
    "plot_runs",
    "animate_run",
    "main",
]

if __package__:
    from . import _plot_animate, _plot_data, _plot_panels, _plot_sphere, _plot_style
else:
    # Loaded from its file rather than as keepout.plot (`python3 python/keepout/plot.py`, or by
    # path as python/tests/test_plot.py does): the sibling modules are imported as the package
    # "_keepout_plot" of this directory, which runs no __init__.py; keepout/__init__.py would
    # import the compiled extension, which the figures do not need.
    import importlib.machinery
    import importlib.util

    _package = importlib.machinery.ModuleSpec("_keepout_plot", None, is_package=True)
    _package.submodule_search_locations = [str(Path(__file__).resolve().parent)]
    sys.modules.setdefault(_package.name, importlib.util.module_from_spec(_package))
    _plot_animate, _plot_data, _plot_panels, _plot_sphere, _plot_style = (
        importlib.import_module(f"{_package.name}.{name}")
        for name in ("_plot_animate", "_plot_data", "_plot_panels", "_plot_sphere", "_plot_style"))

# keepout.plot's names, from the modules that define them.
PlotInputError = _plot_data.PlotInputError
PlotInputError.__module__ = __name__  # tracebacks name it where it is imported from: keepout.plot
RunData = _plot_data.RunData
Constraint = _plot_data.Constraint
load_run = _plot_data.load_run
run_labels = _plot_data.run_labels
quat_to_matrix = _plot_data.quat_to_matrix
body_axes = _plot_data.body_axes
desired_boresight = _plot_data.desired_boresight
FIGURE_FORMATS = _plot_data.FIGURE_FORMATS
ANIMATION_FORMATS = _plot_data.ANIMATION_FORMATS
REQUIRED_COLUMNS = _plot_data.REQUIRED_COLUMNS
REQUIRED_SUMMARY_KEYS = _plot_data.REQUIRED_SUMMARY_KEYS
cone_cap = _plot_sphere.cone_cap
auto_view = _plot_sphere.auto_view
draw_sphere = _plot_sphere.draw_sphere
draw_overlay_sphere = _plot_sphere.draw_overlay_sphere
draw_constraints = _plot_sphere.draw_constraints
frame_indices = _plot_animate.frame_indices
animate_run = _plot_animate.animate_run
COMPONENT_COLOURS = _plot_style.COMPONENT_COLOURS
RUN_STYLES = _plot_style.RUN_STYLES
RUN_COLOURS = _plot_style.RUN_COLOURS
CONE_COLOURS = _plot_style.CONE_COLOURS
BORESIGHT_COLOUR = _plot_style.BORESIGHT_COLOUR
SENSOR_COLOURS = _plot_style.SENSOR_COLOURS
_envelope = _plot_panels.envelope  # python/tests/test_plot.py checks the 2-D decimation through this name

# Default sheet growth [in]: per extra row of spheres (3+ runs), and for each row of wheel or
# estimator panels.
SPHERE_ROW_IN = 4.0
WHEEL_ROW_IN = 3.25


# --------------------------------------------------------------------------------------------
# The sheet
# --------------------------------------------------------------------------------------------


def make_figure(runs, *, title=None, figsize=None, dpi=100, view=None, tmax=None,
                max_points_3d=1500, max_points_2d=4000, sphere_legend=True, one_sphere=False) -> Figure:
    """Draw the comparison sheet for already loaded runs (a list of :class:`RunData`).

    Panels: (a)/(c) one sphere per run (same view; every sensor's boresight path, keep-out cones,
    keep-in zones), (b) tr(R_e), (d) e_omega, (e) Psi and Psi_x, (f) applied torque (one strip per
    run, common y scale), (g) per-constraint margins,
    (h) ||S|| (log) with reaching times and the T_r bound, (i) summary table. Only when at
    least one run has reaction wheels: a further row (below the time panels, above the table
    when the table has a row of its own) with (j) the wheel speeds [rpm] and (k) the net
    wheel torques [N·m], one line per wheel and run; the default ``figsize`` is then
    ``WHEEL_ROW_IN`` taller. Only when at least one run read an estimator
    (``[estimator] type = "mekf"``): a further row below that, as tall, with (l) the
    estimate's attitude error and its 3-sigma bound [deg] and (m) the estimated gyro bias
    [deg/h]. Without either the sheet is exactly as before.

    ``view`` is (elev, azim) in degrees (default :func:`auto_view`); ``tmax`` limits the time
    axes (default: the longest run). ``max_points_3d`` / ``max_points_2d`` bound the points
    per drawn line (None: every row); 2-D lines use a min/max envelope and 3-D paths keep the
    smallest-margin row, so extremes are never decimated away.

    With ``one_sphere`` every run's boresight paths (of every sensor) are drawn on a single sphere
    (:func:`draw_overlay_sphere`), as `keepout compare` does for its laws.

    The returned figure has ``fig.keepout``: ``{"runs", "labels", "view", "spheres"`` (one
    :func:`draw_sphere` result per run, or the one overlay) ``, "axes"`` (name -> Axes; with
    wheels also ``"wheel_speed"`` and ``"wheel_torque"``) ``}``."""
    runs = list(runs)
    if not runs:
        raise ValueError("make_figure needs at least one run")
    n = len(runs)
    labels = run_labels(runs)
    view = tuple(view) if view is not None else auto_view(runs)
    t_end = max(float(np.nanmax(r.t)) for r in runs)
    xlim = (0.0, float(tmax) if tmax is not None else (t_end if t_end > 0 else 1.0))

    n_spheres = 1 if one_sphere else n
    sphere_rows = 0 if n_spheres <= 2 else int(np.ceil(n_spheres / 3))
    wheels = any(r.n_wheels > 0 for r in runs)
    sensing = any(r.estimated for r in runs)
    extra = (["wheels"] if wheels else []) + (["sensing"] if sensing else [])
    title_kw = {}
    if figsize is None:
        figsize = (16.0, 12.0 + SPHERE_ROW_IN * sphere_rows + WHEEL_ROW_IN * len(extra))
        if extra:  # the title as far below the top edge as without the extra rows (suptitle's default y is 0.98)
            title_kw["y"] = 1 - 0.02 * (figsize[1] - WHEEL_ROW_IN * len(extra)) / figsize[1]
    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    if title is None:
        names = []
        for r in runs:
            if r.scenario not in names:
                names.append(r.scenario)
        title = "  vs  ".join(names)
        if len(title) > 110:  # one scenario per line rather than off the sheet
            title = "\n".join(names)
    title_in = 0.95 + 0.45 * title.count("\n")
    nrows = 3 + sphere_rows
    ratios = [1.65] * max(1, sphere_rows) + [1.0, 1.0] + ([0.8] if sphere_rows else [])
    extra_row = {}  # one more row of time panels each, below the others (a table in a row of its own stays last)
    for j, name in enumerate(extra):
        extra_row[name] = 2 + max(1, sphere_rows) + j
        nrows += 1
        ratios.insert(extra_row[name], 1.0)
    gs = fig.add_gridspec(nrows, 3, left=0.05, right=0.985, top=1 - title_in / figsize[1], bottom=0.5 / figsize[1],
                          hspace=0.36, wspace=0.22, height_ratios=ratios)

    # Sphere panel letters: the paper's (a) constrained and (c) constraint-free for a pair.
    letters = iter(["a"] if n_spheres == 1 else ["a", "c"] if n_spheres == 2 else [f"a{i + 1}" for i in range(n)])
    sphere_specs = []
    if n_spheres == 1:
        sphere_specs = [gs[0, 0]]
        trace_spec, table_spec = gs[0, 1], gs[0, 2]
        row = 1
    elif n_spheres == 2:
        sphere_specs = [gs[0, 0], gs[0, 2]]
        trace_spec, table_spec = gs[0, 1], None
        row = 1
    else:
        for i in range(n):
            sphere_specs.append(gs[i // 3, i % 3])
        row = sphere_rows
        trace_spec, table_spec = gs[row, 0], None
    axes = {}
    spheres = []
    if one_sphere:
        ax = fig.add_subplot(sphere_specs[0], projection="3d")
        spheres.append(draw_overlay_sphere(ax, runs, labels, view, max_points=max_points_3d))
        ax.set_title(f"({next(letters)}) boresight paths of every run\n{runs[0].scenario}", fontsize=10, y=1.1)
        axes["sphere0"] = ax
        sphere_specs = []
    for i, (run, spec) in enumerate(zip(runs, sphere_specs)):
        ax = fig.add_subplot(spec, projection="3d")
        spheres.append(draw_sphere(ax, run, view, max_points=max_points_3d, legend=sphere_legend))
        status = str(run.summary.get("status"))
        stop = "" if status == "ok" else f"  [stopped: {status}]"
        ax.set_title(f"({next(letters)}) {labels[i]}{stop}\n{run.scenario}", fontsize=10, y=1.1)
        axes[f"sphere{i}"] = ax

    ax = fig.add_subplot(trace_spec)
    _plot_panels.panel_trace(ax, runs, labels, xlim, max_points_2d)
    axes["trace"] = ax
    if n_spheres <= 2:
        ew_spec, psi_spec, tau_spec = gs[row, 0], gs[row, 1], gs[row, 2]
        m_spec, s_spec = gs[row + 1, 0], gs[row + 1, 1]
        if table_spec is None:
            table_spec = gs[row + 1, 2]
        else:  # one run: margins and ||S|| share the last row
            sub = gs[row + 1, :].subgridspec(1, 2, wspace=0.18)
            m_spec, s_spec = sub[0, 0], sub[0, 1]
    else:  # spheres on top, then [trace, ew, psi], [torque, margins, ||S||], [table]
        ew_spec, psi_spec = gs[row, 1], gs[row, 2]
        tau_spec, m_spec, s_spec = gs[row + 1, 0], gs[row + 1, 1], gs[row + 1, 2]
        table_spec = gs[row + 2 + len(extra), :]
    ax = fig.add_subplot(ew_spec)
    _plot_panels.panel_ew(ax, runs, labels, xlim, max_points_2d)
    axes["ew"] = ax
    ax = fig.add_subplot(psi_spec)
    _plot_panels.panel_psi(ax, runs, labels, xlim, max_points_2d)
    axes["psi"] = ax
    axes["torque"] = _plot_panels.panel_torque(fig, tau_spec, runs, labels, xlim, max_points_2d)
    ax = fig.add_subplot(m_spec)
    _plot_panels.panel_margin(ax, runs, labels, xlim, max_points_2d)
    axes["margin"] = ax
    ax = fig.add_subplot(s_spec)
    _plot_panels.panel_s(ax, runs, labels, xlim, max_points_2d)
    axes["S"] = ax
    ax = fig.add_subplot(table_spec)
    _plot_panels.panel_table(ax, runs, labels)
    axes["table"] = ax
    # The extra rows, each two time panels side by side across the sheet: (j) wheel speed and
    # (k) wheel torque; (l) the estimate's error and (m) its bias.
    pairs = {
        "wheels": (("wheel_speed", _plot_panels.panel_wheel_speed),
                   ("wheel_torque", _plot_panels.panel_wheel_torque)),
        "sensing": (("est_err", _plot_panels.panel_estimate_error),
                    ("bias_est", _plot_panels.panel_bias_estimate)),
    }
    for name in extra:
        sub = gs[extra_row[name], :].subgridspec(1, 2, wspace=0.18)
        for col, (key, draw) in enumerate(pairs[name]):
            ax = fig.add_subplot(sub[0, col])
            draw(ax, runs, labels, xlim, max_points_2d)
            axes[key] = ax

    fig.suptitle(title, fontsize=14, fontweight="bold", **title_kw)
    fig.keepout = {"runs": runs, "labels": labels, "view": view, "spheres": spheres, "axes": axes}
    return fig


def plot_runs(run_dirs, out_path=None, **kwargs) -> Figure:
    """Load the run directories (or take :class:`RunData` objects), draw the sheet (see :func:`make_figure` for the keyword
    arguments) and, when ``out_path`` is given, save it as PNG, SVG or PDF by its extension
    (parent directories are created). Returns the Figure."""
    if isinstance(run_dirs, (str, Path)):
        run_dirs = [run_dirs]
    out = _plot_data.check_out_path(out_path, FIGURE_FORMATS) if out_path is not None else None
    runs = [d if isinstance(d, RunData) else load_run(d) for d in run_dirs]
    fig = make_figure(runs, **kwargs)
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        # No time stamps in SVG/PDF, so regenerated files only differ when the data do.
        metadata = {".svg": {"Date": None}, ".pdf": {"CreationDate": None}}.get(out.suffix.lower())
        fig.savefig(out, dpi=fig.dpi, metadata=metadata)
    return fig


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        self.exit(2, f"keepout plot: error: {message} (see --help)\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(
        # `keepout plot` sets KEEPOUT_PLOT_PROG, so its --help names the command that was typed.
        prog=os.environ.get("KEEPOUT_PLOT_PROG", "/usr/bin/python3 -m keepout.plot"),
        description="Draw the paper's figure panels (and margins, ||S||, a summary table) from keepout run "
                    "directories, or animate one run's boresight. Reads RUN_DIR/trajectory.csv and "
                    "RUN_DIR/summary.json as written by `keepout simulate`.",
        epilog="Exit codes: 0 success, 2 bad input (one line naming the file), 1 other failure. "
               "See docs/figures.md.")
    p.add_argument("run_dirs", nargs="+", metavar="RUN_DIR", help="run directories (compared on one sheet)")
    p.add_argument("-o", "--out", metavar="FIGURE",
                   help="output file: .png, .svg or .pdf (with --animate: .gif). Default: "
                        "RUN_DIR/figure.png of the first run (with --animate: RUN_DIR/boresight.gif)")
    p.add_argument("--animate", action="store_true", help="write a GIF of the boresight of one run")
    p.add_argument("--dpi", type=float, default=None, help="resolution (default 100; 80 with --animate)")
    p.add_argument("--size", type=float, nargs=2, metavar=("W", "H"), default=None,
                   help=f"figure size in inches (default 16 12, {SPHERE_ROW_IN:g} in taller per extra row of spheres "
                        f"for 3+ runs and {WHEEL_ROW_IN:g} in taller for the wheel panels when a run has reaction "
                        "wheels, and again for the estimator panels when a run read an estimator; "
                        "6.4 6 with --animate)")
    p.add_argument("--view", type=float, nargs=2, metavar=("ELEV", "AZIM"), default=None,
                   help="3-D view angles in degrees (default: looking at the cones and the boresight path)")
    p.add_argument("--tmax", type=float, default=None,
                   help="end of the time axes [s]; with --animate, the last time animated (default: end of the run)")
    p.add_argument("--title", default=None, help="sheet title (default: the scenario names)")
    p.add_argument("--one-sphere", action="store_true",
                   help="draw every run's boresight path on one sphere (as keepout compare does)")
    p.add_argument("--frames", type=int, default=200, help="--animate: at most this many frames (default 200)")
    p.add_argument("--fps", type=float, default=20.0, help="--animate: frames per second (default 20)")
    return p


def _warn_one_line(message, category, filename, lineno, file=None, line=None):
    print(f"keepout plot: warning: {message}", file=sys.stderr)


def main(argv=None) -> int:
    # The CLI's warnings are one line each, like keepout's; restored on return.
    # NaN rows were reported by load_run, once; numpy's own "invalid value"
    # warnings about them would only repeat it.
    with warnings.catch_warnings(), np.errstate(invalid="ignore"):
        warnings.showwarning = _warn_one_line
        return _main(argv)


def _main(argv) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.dpi is not None and not args.dpi > 0:
            raise PlotInputError(f"--dpi {args.dpi:g}: must be > 0")
        if args.size is not None and not (args.size[0] > 0 and args.size[1] > 0):
            raise PlotInputError("--size: width and height must be > 0")
        if args.animate:
            if len(args.run_dirs) != 1:
                raise PlotInputError("--animate takes exactly one RUN_DIR")
            if not 2 <= args.frames <= 300:
                raise PlotInputError(f"--frames {args.frames}: must be in [2, 300]")
            if not args.fps > 0:
                raise PlotInputError(f"--fps {args.fps:g}: must be > 0")
            out = Path(args.out) if args.out else Path(args.run_dirs[0]) / "boresight.gif"
            _plot_data.check_out_path(out, ANIMATION_FORMATS)
            frames = animate_run(args.run_dirs[0], out, max_frames=args.frames, fps=args.fps, view=args.view,
                                 dpi=args.dpi or 80, figsize=tuple(args.size) if args.size else (6.4, 6.0),
                                 tmax=args.tmax)
            print(f"wrote {out} ({len(frames)} frames)")
        else:
            out = Path(args.out) if args.out else Path(args.run_dirs[0]) / "figure.png"
            _plot_data.check_out_path(out, FIGURE_FORMATS)
            plot_runs(args.run_dirs, out, title=args.title, dpi=args.dpi or 100,
                      figsize=tuple(args.size) if args.size else None, view=args.view, tmax=args.tmax,
                      one_sphere=args.one_sphere)
            print(f"wrote {out}")
    except PlotInputError as e:
        print(f"keepout plot: error: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # noqa: BLE001  (exit code 1 for anything else, one line)
        print(f"keepout plot: failed: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
