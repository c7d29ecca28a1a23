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
  Figs. 1 and 2 plus margins, ``||S||`` and a summary table) and returns the
  matplotlib ``Figure``. ``fig.keepout`` holds the drawn artists and the
  data they were drawn from (see :func:`make_figure`).
* :func:`animate_run` writes a GIF of the boresight moving among the cones.
* :func:`cone_cap` is the keep-out cap geometry that the drawing uses;
  :func:`body_axes` turns the CSV quaternions into the body axes in the
  inertial frame.

Exit codes of :func:`main`: 0 success, 2 bad input (one line on stderr that
names the file), 1 any other failure. See docs/figures.md.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from matplotlib import animation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers projection="3d")

__all__ = [
    "PlotInputError",
    "RunData",
    "load_run",
    "body_axes",
    "cone_cap",
    "auto_view",
    "make_figure",
    "plot_runs",
    "animate_run",
    "main",
]

FIGURE_FORMATS = (".png", ".svg", ".pdf")
ANIMATION_FORMATS = (".gif",)

# Components x, y, z (and the body axes x_b, y_b, z_b) by colour.
COMPONENT_COLOURS = ("tab:red", "tab:green", "tab:blue")
# Runs by line style (and, where one quantity is drawn per run, by colour).
RUN_STYLES = ("-", "--", ":", "-.")
RUN_COLOURS = ("black", "tab:purple", "tab:brown", "tab:cyan", "tab:olive", "tab:pink")
CONE_COLOURS = ("tab:orange", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray")
BORESIGHT_COLOUR = "black"

REQUIRED_COLUMNS = (
    "t", "q_w", "q_x", "q_y", "q_z", "tr_Re", "err_angle_deg", "psi", "psi_x",
    "ew_x", "ew_y", "ew_z", "tau_x", "tau_y", "tau_z", "S_x", "S_y", "S_z",
    "b_x", "b_y", "b_z", "margin_deg", "status",
)
REQUIRED_SUMMARY_KEYS = ("law", "scenario", "status", "boresight", "cones")


class PlotInputError(ValueError):
    """Bad input: a missing or malformed run file. The message is one line and names the file."""


def _run_style(i: int) -> str:
    return RUN_STYLES[i % len(RUN_STYLES)]


def _run_colour(i: int) -> str:
    return RUN_COLOURS[i % len(RUN_COLOURS)]


def _cone_colour(i: int) -> str:
    return CONE_COLOURS[i % len(CONE_COLOURS)]


def _tint(colour, white: float):
    """colour mixed with white (0: the colour, 1: white), opaque: the caps are drawn opaque so
    that their facets do not show seams."""
    r, g, b = to_rgb(colour)
    return (r + (1 - r) * white, g + (1 - g) * white, b + (1 - b) * white)


# --------------------------------------------------------------------------------------------
# Reading run directories
# --------------------------------------------------------------------------------------------


class RunData:
    """One run directory: ``summary`` (the parsed summary.json), ``columns`` (name -> float
    array, empty cells as NaN), ``status`` (the CSV status column, str array) and ``path``."""

    def __init__(self, path: Path, summary: dict, columns: dict, status: np.ndarray):
        self.path = Path(path)
        self.summary = summary
        self.columns = columns
        self.status = status

    # Convenience accessors -------------------------------------------------------------------
    @property
    def t(self) -> np.ndarray:
        return self.columns["t"]

    @property
    def n_rows(self) -> int:
        return int(self.t.shape[0])

    def vec(self, prefix: str) -> np.ndarray:
        """The (n, 3) array of columns ``prefix + x|y|z`` (for example ``vec("b_")``)."""
        return np.column_stack([self.columns[prefix + c] for c in "xyz"])

    @property
    def law(self) -> str:
        return str(self.summary.get("law", "?"))

    @property
    def scenario(self) -> str:
        return str(self.summary.get("scenario", self.path.name))

    @property
    def cones(self) -> list:
        """[(unit axis (3,), half angle in deg), ...] from summary.json."""
        return [(np.asarray(c["axis"], float), float(c["half_angle_deg"])) for c in self.summary["cones"]]

    @property
    def margin_columns(self) -> list:
        """Names of the per-cone margin columns, in cone order (margin_1_deg, ...)."""
        names = [k for k in self.columns if k.startswith("margin_") and k != "margin_deg"]
        return sorted(names, key=lambda k: int(k.split("_")[1]))

    @property
    def unconstrained(self) -> bool:
        """True when the law ignores the cones (Psi == Psi_x)."""
        if self.law.endswith("unconstrained"):
            return True
        psi, psi_x = self.columns["psi"], self.columns["psi_x"]
        return bool(np.allclose(psi, psi_x, rtol=1e-12, atol=0.0, equal_nan=True))

    def __repr__(self) -> str:
        return f"RunData({str(self.path)!r}, law={self.law!r}, rows={self.n_rows})"


def _load_summary(path: Path) -> dict:
    if not path.is_file():
        raise PlotInputError(f"{path}: not found (a run directory holds summary.json and trajectory.csv "
                             f"written by `keepout simulate`)")
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as e:
        raise PlotInputError(f"{path}: invalid JSON: {e.msg} at line {e.lineno} column {e.colno}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise PlotInputError(f"{path}: cannot read: {e}") from None
    if not isinstance(summary, dict):
        raise PlotInputError(f"{path}: expected a JSON object")
    for key in REQUIRED_SUMMARY_KEYS:
        if key not in summary:
            raise PlotInputError(f"{path}: missing key '{key}'")
    try:
        g = np.asarray(summary["boresight"], float)
        if g.shape != (3,):
            raise ValueError
    except (TypeError, ValueError):
        raise PlotInputError(f"{path}: 'boresight' must be a list of 3 numbers") from None
    if not isinstance(summary["cones"], list):
        raise PlotInputError(f"{path}: 'cones' must be a list")
    for i, c in enumerate(summary["cones"]):
        try:
            a = np.asarray(c["axis"], float)
            h = float(c["half_angle_deg"])
            if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) == 0 or not np.isfinite(h):
                raise ValueError
        except (TypeError, ValueError, KeyError):
            raise PlotInputError(f"{path}: cones[{i}] must be {{\"axis\": [x, y, z] (nonzero), "
                                 f"\"half_angle_deg\": number}}") from None
        c["axis"] = list(a / np.linalg.norm(a))
    q = summary.get("desired_quaternion")
    if q is not None:
        try:
            if np.asarray(q, float).shape != (4,):
                raise ValueError
        except (TypeError, ValueError):
            raise PlotInputError(f"{path}: 'desired_quaternion' must be [w, x, y, z]") from None
    return summary


def _float_or_nan(cell: str) -> float:
    cell = cell.strip()
    return float(cell) if cell else np.nan


def _load_trajectory(path: Path):
    if not path.is_file():
        raise PlotInputError(f"{path}: not found (a run directory holds summary.json and trajectory.csv "
                             f"written by `keepout simulate`)")
    try:
        with path.open("r", encoding="utf-8") as f:
            header = f.readline().strip().split(",")
    except (OSError, UnicodeDecodeError) as e:
        raise PlotInputError(f"{path}: cannot read: {e}") from None
    if header == [""]:
        raise PlotInputError(f"{path}: empty file (no header)")
    for name in REQUIRED_COLUMNS:
        if name not in header:
            raise PlotInputError(f"{path}: missing column '{name}'")
    if header[-1] != "status":
        raise PlotInputError(f"{path}: the last column must be 'status'")
    n = len(header)
    try:
        # numpy's C reader; empty cells (undefined psi/S, no cones) become NaN.
        values = np.loadtxt(path, delimiter=",", skiprows=1, usecols=range(n - 1), ndmin=2,
                            converters=_float_or_nan, dtype=float, encoding="utf-8")
        status = np.loadtxt(path, delimiter=",", skiprows=1, usecols=[n - 1], ndmin=1,
                            dtype=str, encoding="utf-8")
    except ValueError as e:
        msg = str(e).strip().splitlines()[0] if str(e).strip() else "malformed row"
        raise PlotInputError(f"{path}: cannot parse: {msg}") from None
    if values.shape[0] == 0:
        raise PlotInputError(f"{path}: no data rows")
    columns = {name: values[:, i] for i, name in enumerate(header[:-1])}
    return columns, np.asarray(status, dtype=str)


def load_run(run_dir) -> RunData:
    """Read ``run_dir/summary.json`` and ``run_dir/trajectory.csv``.

    Raises :class:`PlotInputError` (one-line message naming the file) when the directory or a
    file is missing or malformed."""
    p = Path(run_dir)
    if not p.exists():
        raise PlotInputError(f"{p}: run directory not found")
    if not p.is_dir():
        raise PlotInputError(f"{p}: not a directory (expected a run directory written by `keepout simulate`)")
    summary = _load_summary(p / "summary.json")
    columns, status = _load_trajectory(p / "trajectory.csv")
    return RunData(p, summary, columns, status)


# --------------------------------------------------------------------------------------------
# Geometry
# --------------------------------------------------------------------------------------------


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) from unit quaternions (n, 4) [w, x, y, z] (body -> inertial)."""
    q = np.atleast_2d(np.asarray(q, float))
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    R = np.empty((q.shape[0], 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def body_axes(run: RunData) -> np.ndarray:
    """(n, 3, 3): ``[:, :, k]`` is body axis k (x_b, y_b, z_b) in the inertial frame, i.e. the
    columns of R(t) from the CSV quaternion."""
    q = np.column_stack([run.columns[k] for k in ("q_w", "q_x", "q_y", "q_z")])
    return quat_to_matrix(q)


def desired_boresight(run: RunData):
    """R_d g in the inertial frame (from summary desired_quaternion and boresight), or None."""
    q = run.summary.get("desired_quaternion")
    if q is None:
        return None
    g = np.asarray(run.summary["boresight"], float)
    g = g / np.linalg.norm(g)
    return quat_to_matrix(np.asarray(q, float))[0] @ g


def _perpendicular_basis(a: np.ndarray):
    a = np.asarray(a, float)
    a = a / np.linalg.norm(a)
    helper = np.eye(3)[int(np.argmin(np.abs(a)))]
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    return a, u, v


def cone_cap(axis, half_angle_deg: float, n_around: int = 73, n_radial: int = 4) -> dict:
    """Geometry of a keep-out cone on the unit sphere, as drawn.

    Returns a dict with ``axis`` (unit, (3,)), ``half_angle_deg``, ``rim`` ((n_around, 3): the
    circle of directions exactly ``half_angle_deg`` from the axis) and ``surface`` (X, Y, Z
    arrays of shape (n_radial, n_around): the spherical cap, i.e. the directions inside the
    cone, shaded in the figure)."""
    a, u, v = _perpendicular_basis(axis)
    theta_max = np.deg2rad(float(half_angle_deg))
    phi = np.linspace(0.0, 2.0 * np.pi, n_around)
    theta = np.linspace(0.0, theta_max, n_radial)
    ring = np.cos(phi)[None, :, None] * u + np.sin(phi)[None, :, None] * v          # (1, n_around, 3)
    pts = np.cos(theta)[:, None, None] * a + np.sin(theta)[:, None, None] * ring     # (n_radial, n_around, 3)
    rim = pts[-1]
    return {
        "axis": a,
        "half_angle_deg": float(half_angle_deg),
        "rim": rim,
        "surface": (pts[..., 0], pts[..., 1], pts[..., 2]),
    }


def auto_view(runs) -> tuple:
    """(elev, azim) in degrees for the sphere panels: looking at the sphere from the mean of the
    cone axes and of the boresight paths of all runs (the same view for every run)."""
    d = np.zeros(3)
    for run in runs:
        b = run.vec("b_")
        b = b[np.all(np.isfinite(b), axis=1)]
        if b.size:
            m = b.mean(axis=0)
            if np.linalg.norm(m) > 1e-9:
                d += m / np.linalg.norm(m)
        for a, _ in run.cones:
            d += a / np.linalg.norm(a) / max(1, len(runs))
    if np.linalg.norm(d) < 1e-9:
        d = np.array([1.0, 1.0, 1.0])
    d /= np.linalg.norm(d)
    elev = float(np.degrees(np.arcsin(np.clip(d[2], -1, 1))))
    azim = float(np.degrees(np.arctan2(d[1], d[0])))
    # A little from above, so paths along a great circle through the centre are not edge-on.
    elev = float(np.clip(elev + 12.0, -75.0, 75.0))
    return elev, azim


def _view_direction(elev: float, azim: float) -> np.ndarray:
    e, a = np.deg2rad(elev), np.deg2rad(azim)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


# --------------------------------------------------------------------------------------------
# Decimation (keeps extremes)
# --------------------------------------------------------------------------------------------


def _path_indices(n: int, max_points, keep=()) -> np.ndarray:
    """Row indices for a 3-D path: all rows, or about max_points evenly spread, always with the
    first and last row and the rows in ``keep`` (such as the smallest-margin row)."""
    if max_points is None or n <= max_points:
        return np.arange(n)
    idx = np.unique(np.concatenate([np.linspace(0, n - 1, int(max_points)).round().astype(int),
                                    np.asarray([i for i in keep if 0 <= i < n], dtype=int)]))
    return idx


def _envelope(t: np.ndarray, y: np.ndarray, max_points):
    """Min/max envelope decimation for a 2-D line: each bin keeps its smallest and largest sample
    in time order, so peaks and minima (torque peaks, smallest margin) survive."""
    n = t.shape[0]
    if max_points is None or n <= max_points:
        return t, y
    k = int(np.ceil(n / (max_points // 2)))
    nb = n // k
    head = y[: nb * k].reshape(nb, k)
    lo = np.where(np.isnan(head), np.inf, head).argmin(axis=1)
    hi = np.where(np.isnan(head), -np.inf, head).argmax(axis=1)
    base = np.arange(nb) * k
    idx = np.concatenate([base + np.minimum(lo, hi), base + np.maximum(lo, hi), np.arange(nb * k, n)])
    nan_bins = np.isnan(head).any(axis=1)
    # Keep gaps: a bin with an empty cell contributes its first NaN too.
    if nan_bins.any():
        first_nan = np.isnan(head).argmax(axis=1)
        idx = np.concatenate([idx, (base + first_nan)[nan_bins]])
    idx = np.unique(idx)
    return t[idx], y[idx]


# --------------------------------------------------------------------------------------------
# Labels
# --------------------------------------------------------------------------------------------


def run_labels(runs) -> list:
    """Legend label per run: the law, plus the directory name when two runs share a law."""
    laws = [r.law for r in runs]
    labels = []
    for r in runs:
        if laws.count(r.law) > 1:
            labels.append(f"{r.law} ({r.path.name})")
        else:
            labels.append(r.law)
    return labels


def _fmt(x, fmt="{:.3g}", none="-"):
    if x is None:
        return none
    try:
        return fmt.format(float(x))
    except (TypeError, ValueError):
        return str(x)


# --------------------------------------------------------------------------------------------
# The sphere panel
# --------------------------------------------------------------------------------------------


def _draw_sphere_frame(ax, view_dir, zoom=1.55):
    """Unit-sphere wireframe (meridians every 30 deg, parallels every 30 deg), axis labels."""
    u = np.linspace(0, 2 * np.pi, 121)
    for lat in np.deg2rad([-60, -30, 0, 30, 60]):
        ax.plot(np.cos(lat) * np.cos(u), np.cos(lat) * np.sin(u), np.full_like(u, np.sin(lat)),
                color="0.75" if lat else "0.55", lw=0.5, zorder=1)
    v = np.linspace(-np.pi / 2, np.pi / 2, 61)
    for lon in np.deg2rad(np.arange(0, 180, 30)):
        ax.plot(np.cos(v) * np.cos(lon), np.cos(v) * np.sin(lon), np.sin(v), color="0.8", lw=0.5, zorder=1)
        ax.plot(-np.cos(v) * np.cos(lon), -np.cos(v) * np.sin(lon), np.sin(v), color="0.8", lw=0.5, zorder=1)
    # Limb (the silhouette circle seen from the view direction).
    _, p, q = _perpendicular_basis(view_dir)
    limb = np.cos(u)[:, None] * p + np.sin(u)[:, None] * q
    ax.plot(limb[:, 0], limb[:, 1], limb[:, 2], color="0.45", lw=0.8, zorder=1)
    # Inertial axes as short arrows from the origin (the 3-D box itself is hidden); each label
    # sits beyond its arrow tip, on the side away from the centre of the picture.
    e_az, e_el = np.deg2rad(ax.azim), np.deg2rad(ax.elev)
    right = np.array([-np.sin(e_az), np.cos(e_az), 0.0])
    up = np.array([-np.sin(e_el) * np.cos(e_az), -np.sin(e_el) * np.sin(e_az), np.cos(e_el)])
    for k in range(3):
        e = np.eye(3)[k]
        ax.plot([0, 1.05 * e[0]], [0, 1.05 * e[1]], [0, 1.05 * e[2]], color="0.35", lw=0.7, zorder=1)
        ha = "left" if e @ right >= 0 else "right"
        ax.text(1.05 * e[0], 1.05 * e[1], 1.05 * e[2], f" ${'xyz'[k]}_N$ ", color="0.25", fontsize=9,
                ha=ha, va="top" if e @ up < -0.5 else "center", zorder=1)
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.set_zlim(-1, 1)
    ax.set_box_aspect((1, 1, 1), zoom=zoom)
    # Labels for the record (the box is not drawn): unit vectors in the inertial frame N.
    ax.set_xlabel("inertial x [-]")
    ax.set_ylabel("inertial y [-]")
    ax.set_zlabel("inertial z [-]")
    ax.set_axis_off()


def _split_front_back(points: np.ndarray, view_dir: np.ndarray):
    """Two copies of a path (m, 3): the near-hemisphere part and the far part, NaN elsewhere.
    Crossing points appear in both so the two pieces join."""
    front = points @ view_dir >= 0.0
    near, far = points.copy(), points.copy()
    f_keep = front | np.r_[front[1:], False] | np.r_[False, front[:-1]]
    b_keep = (~front) | np.r_[~front[1:], False] | np.r_[False, ~front[:-1]]
    near[~f_keep] = np.nan
    far[~b_keep] = np.nan
    return near, far


def _draw_path(ax, points, view_dir, colour, lw, label, zfront, zback, alpha=1.0):
    near, far = _split_front_back(points, view_dir)
    (l_near,) = ax.plot(near[:, 0], near[:, 1], near[:, 2], color=colour, lw=lw, alpha=alpha,
                        label=label, zorder=zfront, solid_capstyle="round")
    (l_far,) = ax.plot(far[:, 0], far[:, 1], far[:, 2], color=colour, lw=max(0.6, lw * 0.6),
                       alpha=0.35 * alpha, ls=(0, (2, 2)), zorder=zback)
    return l_near, l_far


def _draw_cones(ax, cones, view_dir) -> list:
    """Each keep-out cone as a shaded cap with its rim and number: far caps under the far
    paths, near caps under the near paths. Returns ``[{"geometry", "cap", "rim"}]``."""
    out = []
    for i, (a, half) in enumerate(cones):
        geo = cone_cap(a, half)
        near_cap = float(geo["axis"] @ view_dir) >= 0.0
        colour = _cone_colour(i)
        X, Y, Z = geo["surface"]
        cap = ax.plot_surface(X, Y, Z, color=_tint(colour, 0.45 if near_cap else 0.8), linewidth=0,
                              edgecolor="none", antialiased=False, shade=False, zorder=3 if near_cap else 2)
        rim = _draw_path(ax, geo["rim"], view_dir, colour, 1.2, None, 3, 2)
        tip = 1.06 * geo["axis"]
        ax.text(tip[0], tip[1], tip[2], f"{i + 1}", color=colour, fontsize=8, fontweight="bold",
                ha="center", va="center", zorder=6)
        out.append({"geometry": geo, "cap": cap, "rim": rim})
    return out


def draw_sphere(ax, run: RunData, view, max_points=1500, legend=True) -> dict:
    """Draw one run on a 3-D axes: unit sphere, keep-out caps (from summary.json cones), the
    boresight path (b_* columns), the body-axis paths (columns of R(t)), start/end markers.

    Returns the artists and the data they were drawn from:
    ``{"boresight": (near_line, far_line), "boresight_points": (m, 3), "indices": rows used,
    "axes": {"x_b": (near, far), ...}, "cones": [{"geometry": cone_cap(..), "cap": Poly3D,
    "rim": (near, far)}], "view": (elev, azim)}``. The far-hemisphere part of each path is drawn
    thin and dashed."""
    elev, azim = view
    view_dir = _view_direction(elev, azim)
    ax.computed_zorder = False
    ax.view_init(elev=elev, azim=azim)
    _draw_sphere_frame(ax, view_dir)

    out = {"view": (elev, azim), "cones": _draw_cones(ax, run.cones, view_dir), "axes": {}}

    b = run.vec("b_")
    keep = []
    m = run.columns["margin_deg"]
    if np.any(np.isfinite(m)):
        keep.append(int(np.nanargmin(m)))
    idx = _path_indices(run.n_rows, max_points, keep)
    R = body_axes(run)[idx]
    for k, name in enumerate(("x_b", "y_b", "z_b")):
        pts = R[:, :, k]
        out["axes"][name] = _draw_path(ax, pts, view_dir, COMPONENT_COLOURS[k], 1.1, f"${name[0]}_b$", 5, 2)
        ax.scatter(*pts[0], s=22, facecolors="white", edgecolors=COMPONENT_COLOURS[k], linewidths=1.2,
                   zorder=7, depthshade=False)
        ax.scatter(*pts[-1], s=22, color=COMPONENT_COLOURS[k], zorder=7, depthshade=False)
    bp = b[idx]
    out["boresight"] = _draw_path(ax, bp, view_dir, BORESIGHT_COLOUR, 3.2, "boresight $b = Rg$", 4, 2, alpha=0.55)
    out["boresight_points"] = bp
    out["indices"] = idx
    ax.scatter(*bp[0], s=50, facecolors="white", edgecolors="black", linewidths=1.5, zorder=8,
               depthshade=False)
    ax.scatter(*bp[-1], s=50, color="black", zorder=8, depthshade=False)
    bd = desired_boresight(run)
    if bd is not None:
        ax.scatter(*bd, s=70, marker="x", color="tab:purple", linewidths=2, zorder=9, depthshade=False)

    if legend:
        handles = [
            Line2D([], [], color=BORESIGHT_COLOUR, lw=3.2, alpha=0.55, label="boresight $b=Rg$"),
            *[Line2D([], [], color=COMPONENT_COLOURS[k], lw=1.1, label=f"${n}_b$") for k, n in enumerate("xyz")],
            Line2D([], [], ls="none", marker="o", mfc="white", mec="black", label="start"),
            Line2D([], [], ls="none", marker="o", color="black", label="end"),
            Line2D([], [], ls="none", marker="x", color="tab:purple", mew=2, label="target $R_d g$"),
            Line2D([], [], color="0.4", lw=0.8, ls=(0, (2, 2)), label="far side"),
        ]
        if run.cones:
            handles.append(Patch(color=_tint(_cone_colour(0), 0.45), label="keep-out cone"))
        leg = ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.03), fontsize=7.5, ncol=5,
                        frameon=False, handlelength=1.5, columnspacing=1.0, labelspacing=0.3,
                        title="unit sphere; vectors in the inertial frame N (dimensionless)", title_fontsize=7.5)
        leg.get_title().set_color("0.35")
    return out


def draw_overlay_sphere(ax, runs, labels, view, max_points=1500) -> dict:
    """Draw several runs on one sphere: the cones of the first run (all runs of a comparison
    share them) and each run's boresight path b(t) in its own colour, start and end marked.
    Body axes are left out so that the paths stay readable. Returns ``{"boresight_points": [(m, 3)
    per run], "cones": [...], "view": (elev, azim)}``."""
    elev, azim = view
    view_dir = _view_direction(elev, azim)
    ax.computed_zorder = False
    ax.view_init(elev=elev, azim=azim)
    _draw_sphere_frame(ax, view_dir)
    out = {"view": (elev, azim), "cones": _draw_cones(ax, runs[0].cones, view_dir), "boresight_points": []}
    handles = []
    for i, run in enumerate(runs):
        b = run.vec("b_")
        keep = []
        m = run.columns["margin_deg"]
        if np.any(np.isfinite(m)):
            keep.append(int(np.nanargmin(m)))
        bp = b[_path_indices(run.n_rows, max_points, keep)]
        colour = _run_colour(i)
        _draw_path(ax, bp, view_dir, colour, 2.2, None, 4, 2, alpha=0.8)
        ax.scatter(*bp[0], s=40, facecolors="white", edgecolors=colour, linewidths=1.5, zorder=8, depthshade=False)
        ax.scatter(*bp[-1], s=40, color=colour, zorder=8, depthshade=False)
        out["boresight_points"].append(bp)
        handles.append(Line2D([], [], color=colour, lw=2.2, label=f"boresight, {labels[i]}"))
    bd = desired_boresight(runs[0])
    if bd is not None:
        ax.scatter(*bd, s=70, marker="x", color="tab:purple", linewidths=2, zorder=9, depthshade=False)
    handles += [Line2D([], [], ls="none", marker="o", mfc="white", mec="black", label="start"),
                Line2D([], [], ls="none", marker="o", color="black", label="end"),
                Line2D([], [], ls="none", marker="x", color="tab:purple", mew=2, label="target $R_d g$")]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.03), fontsize=7.5, ncol=3,
              frameon=False, handlelength=1.5, columnspacing=1.0, labelspacing=0.3,
              title="unit sphere; inertial frame N", title_fontsize=7.5)
    return out


# --------------------------------------------------------------------------------------------
# Time panels
# --------------------------------------------------------------------------------------------


def _style_time_axis(ax, xlim, ylabel, title):
    ax.set_xlim(*xlim)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10, loc="left")
    ax.grid(True, lw=0.4, alpha=0.5)


def _run_handles(labels, extra=None):
    return [Line2D([], [], color="0.2", ls=_run_style(i), lw=1.4,
                   label=labels[i] + ((extra[i]) if extra else "")) for i in range(len(labels))]


def _component_handles(names):
    return [Line2D([], [], color=COMPONENT_COLOURS[k], lw=1.4, label=n) for k, n in enumerate(names)]


def _stop_lines(ax, runs):
    for i, r in enumerate(runs):
        ts = r.summary.get("terminated_t_s")
        if ts is not None:
            ax.axvline(float(ts), color=_run_colour(i), ls=_run_style(i), lw=0.9, alpha=0.7)


def _panel_trace(ax, runs, labels, xlim, max_points):
    for i, r in enumerate(runs):
        t, y = _envelope(r.t, r.columns["tr_Re"], max_points)
        ax.plot(t, y, color=_run_colour(i), ls=_run_style(i), lw=1.5, label=labels[i])
    ax.axhline(3.0, color="0.5", lw=0.7, ls=":", label="3 ($R_e = I$)")
    _stop_lines(ax, runs)
    _style_time_axis(ax, xlim, r"$\mathrm{tr}(R_e)$ [-]", r"(b) $\mathrm{tr}(R_e)$")
    ax.legend(fontsize=8, loc="lower right")


def _panel_ew(ax, runs, labels, xlim, max_points):
    for i, r in enumerate(runs):
        for k, c in enumerate("xyz"):
            t, y = _envelope(r.t, r.columns["ew_" + c], max_points)
            ax.plot(t, y, color=COMPONENT_COLOURS[k], ls=_run_style(i), lw=1.2)
    _stop_lines(ax, runs)
    _style_time_axis(ax, xlim, r"$e_\omega$ [rad/s]", r"(d) angular velocity error $e_\omega$")
    ax.legend(handles=_component_handles([r"$e_{\omega,x}$", r"$e_{\omega,y}$", r"$e_{\omega,z}$"])
              + _run_handles(labels), fontsize=8, loc="best", ncol=2)


def _panel_psi(ax, runs, labels, xlim, max_points):
    psi_c, psix_c = "tab:purple", "tab:orange"
    handles = []
    for i, r in enumerate(runs):
        tx, yx = _envelope(r.t, r.columns["psi_x"], max_points)
        if r.unconstrained:
            ax.plot(tx, yx, color=psix_c, ls=_run_style(i), lw=1.5)
            handles.append(Line2D([], [], color=psix_c, ls=_run_style(i), lw=1.5,
                                  label=rf"$\Psi = \Psi_x$, {labels[i]}"))
        else:
            t, y = _envelope(r.t, r.columns["psi"], max_points)
            ax.plot(t, y, color=psi_c, ls=_run_style(i), lw=1.5)
            ax.plot(tx, yx, color=psix_c, ls=_run_style(i), lw=1.1)
            handles.append(Line2D([], [], color=psi_c, ls=_run_style(i), lw=1.5, label=rf"$\Psi$, {labels[i]}"))
            handles.append(Line2D([], [], color=psix_c, ls=_run_style(i), lw=1.1,
                                  label=rf"$\Psi_x$, {labels[i]}"))
    _stop_lines(ax, runs)
    _style_time_axis(ax, xlim, r"$\Psi$, $\Psi_x$ [-]", r"(e) configuration error functions $\Psi$ and $\Psi_x$")
    ax.set_ylim(bottom=0)
    ax.legend(handles=handles, fontsize=8, loc="best")


def _moving_mean(t: np.ndarray, y: np.ndarray, window_s: float) -> np.ndarray:
    """Centred moving mean of y over about window_s seconds (NaN stays NaN)."""
    if t.shape[0] < 3:
        return y.copy()
    dt = float(np.nanmedian(np.diff(t)))
    h = int(round(0.5 * window_s / dt)) if dt > 0 else 0
    if h < 1:
        return y.copy()
    ok = np.isfinite(y)
    c = np.concatenate([[0.0], np.cumsum(np.where(ok, y, 0.0))])
    cn = np.concatenate([[0], np.cumsum(ok)])
    i = np.arange(y.shape[0])
    lo, hi = np.clip(i - h, 0, y.shape[0]), np.clip(i + h + 1, 0, y.shape[0])
    cnt = cn[hi] - cn[lo]
    with np.errstate(invalid="ignore", divide="ignore"):
        m = (c[hi] - c[lo]) / cnt
    m[~ok] = np.nan
    return m


def _panel_torque(fig, spec, runs, labels, xlim, max_points, mean_window_s=1.0):
    sub = spec.subgridspec(len(runs), 1, hspace=0.08)
    axes = []
    lo = min(float(np.nanmin(r.vec("tau_"))) for r in runs)
    hi = max(float(np.nanmax(r.vec("tau_"))) for r in runs)
    span = hi - lo if hi > lo else 1.0
    for i, r in enumerate(runs):
        ax = fig.add_subplot(sub[i, 0], sharex=axes[0] if axes else None)
        for k, c in enumerate("xyz"):
            t, y = _envelope(r.t, r.columns["tau_" + c], max_points)
            ax.plot(t, y, color=COMPONENT_COLOURS[k], ls="-", lw=0.6, alpha=0.35)
        for k, c in enumerate("xyz"):
            t, y = _envelope(r.t, _moving_mean(r.t, r.columns["tau_" + c], mean_window_s), max_points)
            ax.plot(t, y, color=COMPONENT_COLOURS[k], ls=_run_style(i), lw=1.5)
        peak = r.summary.get("peak_torque_Nm")
        if peak is None:
            peak = float(np.nanmax(np.abs(r.vec("tau_"))))
        ax.text(0.99, 0.95, f"{labels[i]}: peak $|\\tau_k|$ = {float(peak):.2f} N·m", transform=ax.transAxes,
                ha="right", va="top", fontsize=8, bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.7"))
        ax.set_ylim(lo - 0.08 * span, hi + 0.3 * span)  # headroom for the legend and the peak
        ax.set_xlim(*xlim)
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.set_ylabel(r"$\tau$ [N·m]")
        _stop_lines(ax, runs[i:i + 1])
        if i < len(runs) - 1:
            ax.tick_params(labelbottom=False)
        axes.append(ax)
    axes[0].set_title(r"(f) applied torque $\tau$ (thin: every step; bold: " + f"{mean_window_s:g}-s mean)",
                      fontsize=10, loc="left")
    axes[-1].set_xlabel("time t [s]")
    axes[0].legend(handles=_component_handles([r"$\tau_x$", r"$\tau_y$", r"$\tau_z$"]), fontsize=8,
                   loc="upper left", ncol=3, framealpha=0.85, handlelength=1.4, columnspacing=0.8)
    return axes


def _panel_margin(ax, runs, labels, xlim, max_points):
    """(g) every margin_i_deg column, the zero line, and the smallest margin of summary.json."""
    any_cone = False
    run_handles = []
    ylo, yhi = 0.0, 0.0
    for i, r in enumerate(runs):
        for j, name in enumerate(r.margin_columns):
            any_cone = True
            t, y = _envelope(r.t, r.columns[name], max_points)
            ax.plot(t, y, color=_cone_colour(j), ls=_run_style(i), lw=1.3)
            if np.any(np.isfinite(y)):
                ylo, yhi = min(ylo, float(np.nanmin(y))), max(yhi, float(np.nanmax(y)))
        label = labels[i]
        mm = r.summary.get("min_margin_deg")
        if mm is not None and r.margin_columns:
            tm = r.summary.get("min_margin_t_s")
            if tm is None:
                tm = float(r.t[int(np.nanargmin(r.columns["margin_deg"]))])
            cone = r.summary.get("min_margin_cone")
            ax.plot([tm], [mm], marker="v", ms=8, color=_run_colour(i), mec="white", zorder=5)
            ylo = min(ylo, float(mm))
            label += f": min {float(mm):.3f}° at {float(tm):.1f} s" + (f", cone {cone}" if cone is not None else "")
        run_handles.append(Line2D([], [], color="0.2", ls=_run_style(i), lw=1.3, marker="v", ms=7,
                                  mfc=_run_colour(i), mec="white", label=label))
    _style_time_axis(ax, xlim, "margin [deg]", "(g) angular margin to each keep-out cone (< 0: inside it)")
    _stop_lines(ax, runs)
    ax.axhline(0.0, color="black", lw=1.0)
    if not any_cone:
        ax.text(0.5, 0.5, "no keep-out cones in these runs", transform=ax.transAxes, ha="center",
                va="center", fontsize=10, color="0.4")
        ax.set_ylim(-1.0, 1.0)
        return
    top = yhi + 0.05 * (yhi - ylo + 1)
    bottom = min(-1.0, ylo - 0.05 * (yhi - ylo + 1))
    ax.set_ylim(bottom, top)
    ax.axhspan(bottom, 0.0, color="tab:red", alpha=0.08)
    cone_handles = [Line2D([], [], color=_cone_colour(j), lw=1.4, label=f"cone {j + 1}")
                    for j in range(max((len(r.margin_columns) for r in runs), default=0))]
    ax.legend(handles=cone_handles + run_handles, fontsize=7.5, loc="best")


def _panel_s(ax, runs, labels, xlim, max_points):
    """(h) ||S|| on a log scale, the measured reaching times and the T_r bound of summary.json."""
    handles = []
    tr_seen = {}
    for i, r in enumerate(runs):
        s = np.linalg.norm(r.vec("S_"), axis=1)
        s = np.where(s > 0, s, np.nan)
        t, y = _envelope(r.t, s, max_points)
        ax.plot(t, y, color=_run_colour(i), ls=_run_style(i), lw=1.0, zorder=2 + len(runs) - i)
        tr = r.summary.get("reach_time_s")
        if tr is not None:
            ax.axvline(float(tr), color=_run_colour(i), ls=_run_style(i), lw=1.2, alpha=0.9)
            text = f"{labels[i]}: reached at {float(tr):.2f} s"
        else:
            text = f"{labels[i]}: not reached"
        handles.append(Line2D([], [], color=_run_colour(i), ls=_run_style(i), lw=1.2, label=text))
        bound = r.summary.get("T_r_bound_s")
        if bound is not None:
            tr_seen.setdefault(round(float(bound), 6), []).append(i)
    tol = [r.summary.get("reach_tol") for r in runs if r.summary.get("reach_tol") is not None]
    if tol:
        ax.axhline(float(tol[0]), color="0.4", lw=0.8, ls=":")
        handles.append(Line2D([], [], color="0.4", lw=0.8, ls=":",
                              label=f"reach_tol = {float(tol[0]):g} rad/s (vertical lines: reaching time)"))
    for bound, who in tr_seen.items():
        whom = "" if len(who) == len(runs) else " (" + ", ".join(labels[i] for i in who) + ")"
        if xlim[0] <= bound <= xlim[1]:
            ax.axvline(bound, color="tab:red", ls="-.", lw=1.2)
            handles.append(Line2D([], [], color="tab:red", ls="-.", lw=1.2,
                                  label=f"$T_r$ bound = {bound:.0f} s{whom}"))
        else:
            handles.append(Line2D([], [], ls="none", label=f"$T_r$ bound = {bound:.0f} s (off axis){whom}"))
    _stop_lines(ax, runs)
    ax.set_yscale("log")
    _style_time_axis(ax, xlim, r"$\Vert S\Vert$ [rad/s]", r"(h) sliding variable $\Vert S\Vert$")
    ax.legend(handles=handles, fontsize=7.5, loc="best")


def _panel_table(ax, runs, labels):
    ax.axis("off")
    rows = [
        ("run directory", lambda r: r.path.name),
        ("status", lambda r: str(r.summary.get("status"))),
        ("min margin [deg]", lambda r: _fmt(r.summary.get("min_margin_deg"), "{:.3f}")),
        ("violated", lambda r: {True: "yes", False: "no"}.get(r.summary.get("violated"), "-")),
        ("settle time [s]", lambda r: _fmt(r.summary.get("settle_time_s"), "{:.2f}")),
        ("reach time [s]", lambda r: _fmt(r.summary.get("reach_time_s"), "{:.2f}")),
        ("$T_r$ bound [s]", lambda r: _fmt(r.summary.get("T_r_bound_s"), "{:.0f}")),
        ("peak $|\\tau_k|$ [N·m]", lambda r: _fmt(r.summary.get("peak_torque_Nm"), "{:.3f}")),
        ("effort [N·m·s]", lambda r: _fmt(r.summary.get("effort_Nms"), "{:.1f}")),
        ("final error [deg]", lambda r: _fmt(r.summary.get("final_err_angle_deg"), "{:.2g}")),
        ("warnings", lambda r: str(len(r.summary.get("warnings") or []))),
    ]
    cell = [[name] + [f(r) for r in runs] for name, f in rows]
    table = ax.table(cellText=cell, colLabels=["(i) summary.json"] + labels, loc="center", cellLoc="center",
                     colLoc="center")
    table.auto_set_font_size(False)
    table.set_fontsize(8.5 if len(runs) <= 2 else 7)
    table.scale(1.0, 1.35)
    table.auto_set_column_width(list(range(len(runs) + 1)))
    for (row, col), c in table.get_celld().items():
        c.set_edgecolor("0.75")
        if row == 0:
            c.set_facecolor("0.9")
            c.set_text_props(fontweight="bold")
        if col == 0:
            c.set_text_props(ha="left")
    return table


# --------------------------------------------------------------------------------------------
# The sheet
# --------------------------------------------------------------------------------------------


def make_figure(runs, *, title=None, figsize=None, dpi=100, view=None, tmax=None,
                max_points_3d=1500, max_points_2d=4000, sphere_legend=True, one_sphere=False) -> Figure:
    """Draw the comparison sheet for already loaded runs (a list of :class:`RunData`).

    Panels: (a)/(c) one sphere per run (same view), (b) tr(R_e), (d) e_omega, (e) Psi and
    Psi_x, (f) applied torque (one strip per run, common y scale), (g) per-cone margins,
    (h) ||S|| (log) with reaching times and the T_r bound, (i) summary table.

    ``view`` is (elev, azim) in degrees (default :func:`auto_view`); ``tmax`` limits the time
    axes (default: the longest run). ``max_points_3d`` / ``max_points_2d`` bound the points
    per drawn line (None: every row); 2-D lines use a min/max envelope and 3-D paths keep the
    smallest-margin row, so extremes are never decimated away.

    With ``one_sphere`` every run's boresight path is drawn on a single sphere
    (:func:`draw_overlay_sphere`), as `keepout compare` does for its laws.

    The returned figure has ``fig.keepout``: ``{"runs", "labels", "view", "spheres"`` (one
    :func:`draw_sphere` result per run, or the one overlay) ``, "axes"`` (name -> Axes) ``}``."""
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
    if figsize is None:
        figsize = (16.0, 12.0 + 4.0 * sphere_rows)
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
    _panel_trace(ax, runs, labels, xlim, max_points_2d)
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
        table_spec = gs[row + 2, :]
    ax = fig.add_subplot(ew_spec)
    _panel_ew(ax, runs, labels, xlim, max_points_2d)
    axes["ew"] = ax
    ax = fig.add_subplot(psi_spec)
    _panel_psi(ax, runs, labels, xlim, max_points_2d)
    axes["psi"] = ax
    axes["torque"] = _panel_torque(fig, tau_spec, runs, labels, xlim, max_points_2d)
    ax = fig.add_subplot(m_spec)
    _panel_margin(ax, runs, labels, xlim, max_points_2d)
    axes["margin"] = ax
    ax = fig.add_subplot(s_spec)
    _panel_s(ax, runs, labels, xlim, max_points_2d)
    axes["S"] = ax
    ax = fig.add_subplot(table_spec)
    _panel_table(ax, runs, labels)
    axes["table"] = ax

    fig.suptitle(title, fontsize=14, fontweight="bold")
    fig.keepout = {"runs": runs, "labels": labels, "view": view, "spheres": spheres, "axes": axes}
    return fig


def _check_out_path(out_path, formats) -> Path:
    p = Path(out_path)
    if p.suffix.lower() not in formats:
        raise PlotInputError(f"{p}: unsupported extension '{p.suffix}' (use " + ", ".join(formats) + ")")
    return p


def plot_runs(run_dirs, out_path=None, **kwargs) -> Figure:
    """Load the run directories (or take :class:`RunData` objects), draw the sheet (see :func:`make_figure` for the keyword
    arguments) and, when ``out_path`` is given, save it as PNG, SVG or PDF by its extension
    (parent directories are created). Returns the Figure."""
    if isinstance(run_dirs, (str, Path)):
        run_dirs = [run_dirs]
    out = _check_out_path(out_path, FIGURE_FORMATS) if out_path is not None else None
    runs = [d if isinstance(d, RunData) else load_run(d) for d in run_dirs]
    fig = make_figure(runs, **kwargs)
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        # No time stamps in SVG/PDF, so regenerated files only differ when the data do.
        metadata = {".svg": {"Date": None}, ".pdf": {"CreationDate": None}}.get(out.suffix.lower())
        fig.savefig(out, dpi=fig.dpi, metadata=metadata)
    return fig


# --------------------------------------------------------------------------------------------
# Animation
# --------------------------------------------------------------------------------------------


def frame_indices(n_rows: int, max_frames: int = 200) -> np.ndarray:
    """Rows shown by :func:`animate_run`: every ``stride``-th row from row 0 with
    ``stride = ceil(n_rows / (max_frames - 1))``, plus the last row; at most ``max_frames``."""
    if n_rows <= 0:
        return np.zeros(0, dtype=int)
    max_frames = max(2, int(max_frames))
    stride = int(np.ceil(n_rows / (max_frames - 1)))
    idx = np.arange(0, n_rows, max(1, stride))
    if idx[-1] != n_rows - 1:
        idx = np.append(idx, n_rows - 1)
    return idx


def animate_run(run_dir, out_gif, *, max_frames=200, fps=20, view=None, dpi=80, figsize=(6.4, 6.0), tmax=None):
    """Write a GIF (matplotlib.animation's Pillow writer) of the boresight moving on the sphere
    among the cones. ``run_dir`` is a run directory or a :class:`RunData`.

    At most ``max_frames`` frames, evenly spaced in time (:func:`frame_indices`) over the rows
    with ``t <= tmax`` (default: the whole run); each frame shows the time, the smallest margin,
    the status and the body axes at that instant. Returns the row indices that became frames."""
    out = _check_out_path(out_gif, ANIMATION_FORMATS)
    run = run_dir if isinstance(run_dir, RunData) else load_run(run_dir)
    view = tuple(view) if view is not None else auto_view([run])
    view_dir = _view_direction(*view)

    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.9)
    ax.computed_zorder = False
    ax.view_init(elev=view[0], azim=view[1])
    _draw_sphere_frame(ax, view_dir)
    for i, (a, half) in enumerate(run.cones):
        geo = cone_cap(a, half)
        near = float(geo["axis"] @ view_dir) >= 0
        ax.plot_surface(*geo["surface"], color=_tint(_cone_colour(i), 0.45 if near else 0.8), linewidth=0,
                        edgecolor="none", antialiased=False, shade=False, zorder=3 if near else 2)
        _draw_path(ax, geo["rim"], view_dir, _cone_colour(i), 1.2, None, 3, 2)
        tip = 1.06 * geo["axis"]
        ax.text(tip[0], tip[1], tip[2], f"{i + 1}", color=_cone_colour(i), fontsize=9, fontweight="bold",
                ha="center", va="center", zorder=6)
    b = run.vec("b_")
    full = b[_path_indices(run.n_rows, 1500)]
    _draw_path(ax, full, view_dir, "0.6", 1.0, None, 4, 2)
    bd = desired_boresight(run)
    if bd is not None:
        ax.scatter(*bd, s=70, marker="x", color="tab:purple", linewidths=2, zorder=9, depthshade=False)
    R = body_axes(run)
    (trail,) = ax.plot([], [], [], color="black", lw=2.2, zorder=5)
    (dot,) = ax.plot([], [], [], ls="none", marker="o", ms=8, color="black", zorder=8)
    body = [ax.plot([], [], [], color=COMPONENT_COLOURS[k], lw=1.6, zorder=6)[0] for k in range(3)]
    label = run_labels([run])[0]
    fig.suptitle(f"{run.scenario}\n{label}: boresight $b(t)$", fontsize=10)
    clock = fig.text(0.02, 0.02, "", fontsize=10, family="monospace")
    fig.legend(handles=[Line2D([], [], color="black", lw=2.2, label="boresight path so far"),
                        *[Line2D([], [], color=COMPONENT_COLOURS[k], lw=1.6, label=f"${c}_b$")
                          for k, c in enumerate("xyz")]],
               loc="lower right", fontsize=8, framealpha=0.8)

    n_use = run.n_rows if tmax is None else max(1, int(np.searchsorted(run.t, float(tmax), side="right")))
    frames = frame_indices(n_use, max_frames)
    margin = run.columns["margin_deg"]
    trail_idx = _path_indices(run.n_rows, 3000)

    def update(j):
        k = frames[j]
        past = trail_idx[trail_idx <= k]
        pts = np.vstack([b[past], b[k]])
        trail.set_data_3d(pts[:, 0], pts[:, 1], pts[:, 2])
        dot.set_data_3d([b[k, 0]], [b[k, 1]], [b[k, 2]])
        for c in range(3):
            e = R[k, :, c]
            body[c].set_data_3d([0, e[0]], [0, e[1]], [0, e[2]])
        m = margin[k]
        mtxt = f"   margin {m:7.2f} deg" if np.isfinite(m) else ""
        clock.set_text(f"t = {run.t[k]:7.2f} s{mtxt}   {run.status[k]}")
        return [trail, dot, clock, *body]

    # The Pillow writer of matplotlib.animation, fed frame by frame (FuncAnimation would draw
    # every frame twice on a pyplot-free canvas).
    writer = animation.PillowWriter(fps=fps)
    out.parent.mkdir(parents=True, exist_ok=True)
    with writer.saving(fig, str(out), dpi):
        for j in range(len(frames)):
            update(j)
            writer.grab_frame()
    return frames


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        self.exit(2, f"keepout plot: error: {message} (see --help)\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="python3 -m keepout.plot",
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
                   help="figure size in inches (default 16 12, 4 in taller per extra row of spheres for 3+ runs; "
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


def main(argv=None) -> int:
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
            _check_out_path(out, ANIMATION_FORMATS)
            frames = animate_run(args.run_dirs[0], out, max_frames=args.frames, fps=args.fps, view=args.view,
                                 dpi=args.dpi or 80, figsize=tuple(args.size) if args.size else (6.4, 6.0),
                                 tmax=args.tmax)
            print(f"wrote {out} ({len(frames)} frames)")
        else:
            out = Path(args.out) if args.out else Path(args.run_dirs[0]) / "figure.png"
            _check_out_path(out, FIGURE_FORMATS)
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
