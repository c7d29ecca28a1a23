"""The unit-sphere panels of keepout.plot: keep-out cone caps, keep-in zones, the view, and the 3-D paths.

Each path is drawn in two parts: the hemisphere facing the viewer solid, the far one thin and dashed.
A keep-out cone is an opaque shaded cap with a solid rim; a keep-in zone (the boresight must stay
inside) is a translucent light cap with a dashed rim. Each sensor's boresight path has its own colour.
"""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ._plot_data import RunData, body_axes, desired_boresight
from ._plot_style import (COMPONENT_COLOURS, KEEP_IN_ALPHA, KEEP_IN_RIM, cone_colour, run_colour, sensor_colour,
                          tint)


# --------------------------------------------------------------------------------------------
# Geometry
# --------------------------------------------------------------------------------------------


def _perpendicular_basis(a: np.ndarray):
    a = np.asarray(a, float)
    a = a / np.linalg.norm(a)
    helper = np.eye(3)[int(np.argmin(np.abs(a)))]
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    return a, u, v


def cone_cap(axis, half_angle_deg: float, n_around: int = 73, n_radial: int = 4) -> dict:
    """Geometry of a keep-out cone (or a keep-in zone) on the unit sphere, as drawn.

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


def cap_rows(half_angle_deg: float) -> int:
    """Rings of a drawn cap: 4, or one per 15 deg of a wider one (keep-in zones can be wide)."""
    return max(4, int(np.ceil(float(half_angle_deg) / 15.0)) + 1)


def auto_view(runs) -> tuple:
    """(elev, azim) in degrees for the sphere panels: looking at the sphere from the mean of the
    cone axes and of the boresight paths of every sensor of all runs (the same view for every run)."""
    d = np.zeros(3)
    for run in runs:
        for name, _ in run.sensors:
            b = run.sensor_path(name)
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


def view_direction(elev: float, azim: float) -> np.ndarray:
    e, a = np.deg2rad(elev), np.deg2rad(azim)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


# --------------------------------------------------------------------------------------------
# Decimation (keeps extremes)
# --------------------------------------------------------------------------------------------


def path_indices(n: int, max_points, keep=()) -> np.ndarray:
    """Row indices for a 3-D path: all rows, or about max_points evenly spread, always with the
    first and last row and the rows in ``keep`` (such as the smallest-margin row)."""
    if max_points is None or n <= max_points:
        return np.arange(n)
    idx = np.unique(np.concatenate([np.linspace(0, n - 1, int(max_points)).round().astype(int),
                                    np.asarray([i for i in keep if 0 <= i < n], dtype=int)]))
    return idx


# --------------------------------------------------------------------------------------------
# Drawing
# --------------------------------------------------------------------------------------------


def draw_sphere_frame(ax, view_dir, zoom=1.55):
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


def draw_path(ax, points, view_dir, colour, lw, label, zfront, zback, alpha=1.0, ls="-", far_ls=(0, (2, 2))):
    """A path (m, 3) as two Line3D: the near-hemisphere part (line style ``ls``) and the far part, thinner,
    fainter and in ``far_ls``. Returns (near, far)."""
    near, far = _split_front_back(points, view_dir)
    (l_near,) = ax.plot(near[:, 0], near[:, 1], near[:, 2], color=colour, lw=lw, alpha=alpha, ls=ls,
                        label=label, zorder=zfront, solid_capstyle="round")
    (l_far,) = ax.plot(far[:, 0], far[:, 1], far[:, 2], color=colour, lw=max(0.6, lw * 0.6),
                       alpha=0.35 * alpha, ls=far_ls, zorder=zback)
    return l_near, l_far


def _label_point(geo: dict, keep_in: bool, view_dir) -> np.ndarray:
    """Where a constraint's name goes: beyond its axis for a keep-out cone; for a keep-in zone (often
    around the same axis as a keep-out cone) beyond the rim point nearest the viewer."""
    if not keep_in:
        return 1.06 * geo["axis"]
    return 1.06 * geo["rim"][int(np.argmax(geo["rim"] @ view_dir))]


def draw_constraints(ax, constraints, view_dir, fontsize=8) -> list:
    """Each constraint (:class:`Constraint`) as a cap with its rim and its name. A keep-out cone: an
    opaque shaded cap, solid rim; a keep-in zone: a translucent light cap (alpha ``KEEP_IN_ALPHA``),
    dashed rim, under the keep-out caps. Far caps go under the far paths, near caps under the near paths.
    Returns ``[{"constraint", "name", "kind", "sensor", "colour", "geometry": cone_cap(..), "cap": Poly3D,
    "rim": (near, far), "label": Text}]``."""
    out = []
    for c in constraints:
        geo = cone_cap(c.axis, c.half_angle_deg, n_radial=cap_rows(c.half_angle_deg))
        near_cap = float(geo["axis"] @ view_dir) >= 0.0
        colour = cone_colour(c.index)
        X, Y, Z = geo["surface"]
        if c.keep_in:
            cap = ax.plot_surface(X, Y, Z, color=tint(colour, 0.35), alpha=KEEP_IN_ALPHA * (1.0 if near_cap else 0.5),
                                  linewidth=0, edgecolor="none", antialiased=False, shade=False,
                                  zorder=2.5 if near_cap else 1.5)
            rim = draw_path(ax, geo["rim"], view_dir, colour, 1.3, None, 3, 2, ls=KEEP_IN_RIM, far_ls=(0, (1, 2)))
        else:
            cap = ax.plot_surface(X, Y, Z, color=tint(colour, 0.45 if near_cap else 0.8), linewidth=0,
                                  edgecolor="none", antialiased=False, shade=False, zorder=3 if near_cap else 2)
            rim = draw_path(ax, geo["rim"], view_dir, colour, 1.2, None, 3, 2)
        tip = _label_point(geo, c.keep_in, view_dir)
        label = ax.text(tip[0], tip[1], tip[2], c.name, color=colour, fontsize=fontsize, fontweight="bold",
                        fontstyle="italic" if c.keep_in else "normal", ha="center", va="center", zorder=6)
        out.append({"constraint": c, "name": c.name, "kind": c.kind, "sensor": c.sensor, "colour": colour,
                    "geometry": geo, "cap": cap, "rim": rim, "label": label})
    return out


def constraint_handles(constraints) -> list:
    """Legend patches for the kinds of constraint drawn: keep-out cone, keep-in zone."""
    handles = []
    if any(not c.keep_in for c in constraints):
        handles.append(Patch(color=tint(cone_colour(0), 0.45), label="keep-out cone"))
    first_in = next((c for c in constraints if c.keep_in), None)
    if first_in is not None:
        colour = cone_colour(first_in.index)
        handles.append(Patch(facecolor=(*tint(colour, 0.35), KEEP_IN_ALPHA), edgecolor=colour, ls="--",
                             label="keep-in zone (stay inside)"))
    return handles


def _smallest_margin_row(run: RunData) -> list:
    m = run.columns["margin_deg"]
    return [int(np.nanargmin(m))] if np.any(np.isfinite(m)) else []


def _sensor_label(name: str, n_sensors: int) -> str:
    return "boresight $b = Rg$" if n_sensors == 1 else f"{name}: $b = Rg$"


def draw_sphere(ax, run: RunData, view, max_points=1500, legend=True) -> dict:
    """Draw one run on a 3-D axes: unit sphere, keep-out caps and keep-in zones (from summary.json
    cones) with their names, every sensor's boresight path (b_<name>_* columns, or b_* for a run with
    one sensor) in its own colour, the body-axis paths (columns of R(t)), start/end markers.

    Returns the artists and the data they were drawn from:
    ``{"boresight": (near_line, far_line), "boresight_points": (m, 3)`` (both of the first sensor)
    ``, "sensors": [{"name", "colour", "lines": (near, far), "points": (m, 3)}]`` (every sensor, in
    summary.json order) ``, "indices": rows used, "axes": {"x_b": (near, far), ...}, "cones":``
    :func:`draw_constraints` ``, "view": (elev, azim)}``. The far-hemisphere part of each path is drawn
    thin and dashed."""
    elev, azim = view
    view_dir = view_direction(elev, azim)
    ax.computed_zorder = False
    ax.view_init(elev=elev, azim=azim)
    draw_sphere_frame(ax, view_dir)

    constraints = run.constraints
    out = {"view": (elev, azim), "cones": draw_constraints(ax, constraints, view_dir), "axes": {}, "sensors": []}

    idx = path_indices(run.n_rows, max_points, _smallest_margin_row(run))
    R = body_axes(run)[idx]
    for k, name in enumerate(("x_b", "y_b", "z_b")):
        pts = R[:, :, k]
        out["axes"][name] = draw_path(ax, pts, view_dir, COMPONENT_COLOURS[k], 1.1, f"${name[0]}_b$", 5, 2)
        ax.scatter(*pts[0], s=22, facecolors="white", edgecolors=COMPONENT_COLOURS[k], linewidths=1.2,
                   zorder=7, depthshade=False)
        ax.scatter(*pts[-1], s=22, color=COMPONENT_COLOURS[k], zorder=7, depthshade=False)
    sensors = run.sensors
    for i, (name, g) in enumerate(sensors):
        colour = sensor_colour(i)
        bp = run.sensor_path(name)[idx]
        lines = draw_path(ax, bp, view_dir, colour, 3.2, _sensor_label(name, len(sensors)), 4, 2, alpha=0.55)
        ax.scatter(*bp[0], s=50, facecolors="white", edgecolors=colour, linewidths=1.5, zorder=8, depthshade=False)
        ax.scatter(*bp[-1], s=50, color=colour, zorder=8, depthshade=False)
        out["sensors"].append({"name": name, "colour": colour, "lines": lines, "points": bp})
        bd = desired_boresight(run, g)
        if bd is not None:
            ax.scatter(*bd, s=70, marker="x", color="tab:purple", linewidths=2, zorder=9, depthshade=False)
    out["boresight"] = out["sensors"][0]["lines"]
    out["boresight_points"] = out["sensors"][0]["points"]
    out["indices"] = idx

    if legend:
        handles = [
            *[Line2D([], [], color=s["colour"], lw=3.2, alpha=0.55, label=_sensor_label(s["name"], len(sensors)))
              for s in out["sensors"]],
            *[Line2D([], [], color=COMPONENT_COLOURS[k], lw=1.1, label=f"${n}_b$") for k, n in enumerate("xyz")],
            Line2D([], [], ls="none", marker="o", mfc="white", mec="black", label="start"),
            Line2D([], [], ls="none", marker="o", color="black", label="end"),
            Line2D([], [], ls="none", marker="x", color="tab:purple", mew=2, label="target $R_d g$"),
            Line2D([], [], color="0.4", lw=0.8, ls=(0, (2, 2)), label="far side"),
            *constraint_handles(constraints),
        ]
        leg = ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.03), fontsize=7.5, ncol=5,
                        frameon=False, handlelength=1.5, columnspacing=1.0, labelspacing=0.3,
                        title="unit sphere; vectors in the inertial frame N (dimensionless)", title_fontsize=7.5)
        leg.get_title().set_color("0.35")
    return out


def draw_overlay_sphere(ax, runs, labels, view, max_points=1500) -> dict:
    """Draw several runs on one sphere: the constraints of the first run (all runs of a comparison
    share them) and each run's boresight path b(t) of every sensor, each (run, sensor) in its own
    colour, start and end marked. Body axes are left out so that the paths stay readable. Returns
    ``{"boresight_points": [(m, 3) of the first sensor, per run], "sensors": [{"run": index, "name",
    "colour", "points": (m, 3)}], "cones": [...], "view": (elev, azim)}``."""
    elev, azim = view
    view_dir = view_direction(elev, azim)
    ax.computed_zorder = False
    ax.view_init(elev=elev, azim=azim)
    draw_sphere_frame(ax, view_dir)
    constraints = runs[0].constraints
    out = {"view": (elev, azim), "cones": draw_constraints(ax, constraints, view_dir), "boresight_points": [],
           "sensors": []}
    handles = []
    for i, run in enumerate(runs):
        idx = path_indices(run.n_rows, max_points, _smallest_margin_row(run))
        sensors = run.sensors
        for j, (name, _) in enumerate(sensors):
            bp = run.sensor_path(name)[idx]
            colour = run_colour(len(out["sensors"]))
            draw_path(ax, bp, view_dir, colour, 2.2, None, 4, 2, alpha=0.8)
            ax.scatter(*bp[0], s=40, facecolors="white", edgecolors=colour, linewidths=1.5, zorder=8,
                       depthshade=False)
            ax.scatter(*bp[-1], s=40, color=colour, zorder=8, depthshade=False)
            if j == 0:
                out["boresight_points"].append(bp)
            out["sensors"].append({"run": i, "name": name, "colour": colour, "points": bp})
            what = "boresight" if len(sensors) == 1 else name
            handles.append(Line2D([], [], color=colour, lw=2.2, label=f"{what}, {labels[i]}"))
    for _, g in runs[0].sensors:
        bd = desired_boresight(runs[0], g)
        if bd is not None:
            ax.scatter(*bd, s=70, marker="x", color="tab:purple", linewidths=2, zorder=9, depthshade=False)
    handles += [Line2D([], [], ls="none", marker="o", mfc="white", mec="black", label="start"),
                Line2D([], [], ls="none", marker="o", color="black", label="end"),
                Line2D([], [], ls="none", marker="x", color="tab:purple", mew=2, label="target $R_d g$"),
                *(constraint_handles(constraints) if any(c.keep_in for c in constraints) else [])]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.03), fontsize=7.5, ncol=3,
              frameon=False, handlelength=1.5, columnspacing=1.0, labelspacing=0.3,
              title="unit sphere; inertial frame N", title_fontsize=7.5)
    return out
