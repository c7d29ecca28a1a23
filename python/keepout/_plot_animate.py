"""The keepout.plot animation: a GIF of one run's boresight moving on the sphere among the cones."""

from __future__ import annotations

import numpy as np
from matplotlib import animation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers projection="3d")

from ._plot_data import ANIMATION_FORMATS, RunData, body_axes, check_out_path, desired_boresight, load_run, run_labels
from ._plot_sphere import auto_view, cone_cap, draw_path, draw_sphere_frame, path_indices, view_direction
from ._plot_style import COMPONENT_COLOURS, cone_colour, tint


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
    for i, (a, half) in enumerate(run.cones):
        geo = cone_cap(a, half)
        near = float(geo["axis"] @ view_dir) >= 0
        ax.plot_surface(*geo["surface"], color=tint(cone_colour(i), 0.45 if near else 0.8), linewidth=0,
                        edgecolor="none", antialiased=False, shade=False, zorder=3 if near else 2)
        draw_path(ax, geo["rim"], view_dir, cone_colour(i), 1.2, None, 3, 2)
        tip = 1.06 * geo["axis"]
        ax.text(tip[0], tip[1], tip[2], f"{i + 1}", color=cone_colour(i), fontsize=9, fontweight="bold",
                ha="center", va="center", zorder=6)
    b = run.vec("b_")
    full = b[path_indices(run.n_rows, 1500)]
    draw_path(ax, full, view_dir, "0.6", 1.0, None, 4, 2)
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
    trail_idx = path_indices(run.n_rows, 3000)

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
