"""The keepout.plot animation: a GIF of one run's boresight (of every sensor) moving on the sphere among the
keep-out cones and keep-in zones."""

from __future__ import annotations

import numpy as np
from matplotlib import animation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers projection="3d")

from ._plot_data import ANIMATION_FORMATS, RunData, body_axes, check_out_path, desired_boresight, load_run, run_labels
from ._plot_sphere import (auto_view, constraint_handles, draw_constraints, draw_path, draw_sphere_frame,
                           path_indices, view_direction)
from ._plot_style import COMPONENT_COLOURS, sensor_colour, tint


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


def _margin_text(run: RunData, k: int) -> str:
    """The smallest margin at row k [deg] and, with several constraints, the name of the one it is of."""
    m = run.columns["margin_deg"][k]
    if not np.isfinite(m):
        return ""
    constraints = run.constraints
    values = np.array([run.columns[c.column][k] for c in constraints])
    if len(constraints) < 2 or not np.any(np.isfinite(values)):
        return f"   margin {m:7.2f} deg"
    return f"   margin {m:7.2f} deg ({constraints[int(np.nanargmin(values))].name})"


def animate_run(run_dir, out_gif, *, max_frames=200, fps=20, view=None, dpi=80, figsize=(6.4, 6.0), tmax=None):
    """Write a GIF (matplotlib.animation's Pillow writer) of the boresight moving on the sphere
    among the keep-out cones and keep-in zones, drawn and named as in the sheet's spheres
    (:func:`draw_constraints`). ``run_dir`` is a run directory or a :class:`RunData`.

    Every sensor's boresight has its own colour: its whole path faint, the path flown so far and the
    current point in the sensor's colour. At most ``max_frames`` frames, evenly spaced in time
    (:func:`frame_indices`) over the rows with ``t <= tmax`` (default: the whole run); each frame shows
    the time, the smallest margin [deg] (with the constraint it is of), the status and the body axes at
    that instant. Returns the row indices that became frames."""
    out = check_out_path(out_gif, ANIMATION_FORMATS)
    run = run_dir if isinstance(run_dir, RunData) else load_run(run_dir)
    view = tuple(view) if view is not None else auto_view([run])
    view_dir = view_direction(*view)

    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.9)
    ax.computed_zorder = False
    ax.view_init(elev=view[0], azim=view[1])
    draw_sphere_frame(ax, view_dir)
    constraints = run.constraints
    draw_constraints(ax, constraints, view_dir, fontsize=9)
    sensors = run.sensors
    paths = [run.sensor_path(name) for name, _ in sensors]
    colours = [sensor_colour(i) for i in range(len(sensors))]
    full_idx = path_indices(run.n_rows, 1500)
    for b, colour in zip(paths, colours):
        draw_path(ax, b[full_idx], view_dir, tint(colour, 0.6), 1.0, None, 4, 2)
    for _, g in sensors:
        bd = desired_boresight(run, g)
        if bd is not None:
            ax.scatter(*bd, s=70, marker="x", color="tab:purple", linewidths=2, zorder=9, depthshade=False)
    R = body_axes(run)
    trails = [ax.plot([], [], [], color=colour, lw=2.2, zorder=5)[0] for colour in colours]
    dots = [ax.plot([], [], [], ls="none", marker="o", ms=8, color=colour, zorder=8)[0] for colour in colours]
    body = [ax.plot([], [], [], color=COMPONENT_COLOURS[k], lw=1.6, zorder=6)[0] for k in range(3)]
    label = run_labels([run])[0]
    fig.suptitle(f"{run.scenario}\n{label}: boresight $b(t)$", fontsize=10)
    clock = fig.text(0.02, 0.02, "", fontsize=10, family="monospace")
    what = ["boresight"] if len(sensors) == 1 else [name for name, _ in sensors]
    fig.legend(handles=[*[Line2D([], [], color=colour, lw=2.2, label=f"{w} path so far")
                          for w, colour in zip(what, colours)],
                        *[Line2D([], [], color=COMPONENT_COLOURS[k], lw=1.6, label=f"${c}_b$")
                          for k, c in enumerate("xyz")],
                        *(constraint_handles(constraints) if any(c.keep_in for c in constraints) else [])],
               loc="lower right", fontsize=8, framealpha=0.8)

    n_use = run.n_rows if tmax is None else max(1, int(np.searchsorted(run.t, float(tmax), side="right")))
    frames = frame_indices(n_use, max_frames)
    trail_idx = path_indices(run.n_rows, 3000)

    def update(j):
        k = frames[j]
        past = trail_idx[trail_idx <= k]
        for b, trail, dot in zip(paths, trails, dots):
            pts = np.vstack([b[past], b[k]])
            trail.set_data_3d(pts[:, 0], pts[:, 1], pts[:, 2])
            dot.set_data_3d([b[k, 0]], [b[k, 1]], [b[k, 2]])
        for c in range(3):
            e = R[k, :, c]
            body[c].set_data_3d([0, e[0]], [0, e[1]], [0, e[2]])
        clock.set_text(f"t = {run.t[k]:7.2f} s{_margin_text(run, k)}   {run.status[k]}")
        return [*trails, *dots, clock, *body]

    # The Pillow writer of matplotlib.animation, fed frame by frame (FuncAnimation would draw
    # every frame twice on a pyplot-free canvas).
    writer = animation.PillowWriter(fps=fps)
    out.parent.mkdir(parents=True, exist_ok=True)
    with writer.saving(fig, str(out), dpi):
        for j in range(len(frames)):
            update(j)
            writer.grab_frame()
    return frames
