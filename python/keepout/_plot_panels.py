"""The time-series panels of the keepout.plot sheet, (b) and (d) to (h), the summary table (i), and
the reaction-wheel panels (j) wheel speed and (k) wheel torque, which the sheet has only when a run
has wheels, and the estimator panels (l) estimation error and (m) bias estimate, only when a run
read an estimator.

Each ``panel_*`` function draws every run into its place on the sheet; :func:`envelope` bounds
the points per line without losing its extremes.
"""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D

from ._plot_data import WHEEL_SPEED_PREFIX, WHEEL_TORQUE_PREFIX
from ._plot_style import COMPONENT_COLOURS, cone_colour, run_colour, run_style, wheel_colour


# --------------------------------------------------------------------------------------------
# Decimation (keeps extremes)
# --------------------------------------------------------------------------------------------


def envelope(t: np.ndarray, y: np.ndarray, max_points):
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
# Helpers
# --------------------------------------------------------------------------------------------


def _fmt(x, fmt="{:.3g}", none="-"):
    if x is None:
        return none
    try:
        return fmt.format(float(x))
    except (TypeError, ValueError):
        return str(x)


def _style_time_axis(ax, xlim, ylabel, title):
    ax.set_xlim(*xlim)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10, loc="left")
    ax.grid(True, lw=0.4, alpha=0.5)


def _run_handles(labels, extra=None):
    return [Line2D([], [], color="0.2", ls=run_style(i), lw=1.4,
                   label=labels[i] + ((extra[i]) if extra else "")) for i in range(len(labels))]


def _component_handles(names):
    return [Line2D([], [], color=COMPONENT_COLOURS[k], lw=1.4, label=n) for k, n in enumerate(names)]


def _stop_lines(ax, runs):
    for i, r in enumerate(runs):
        ts = r.summary.get("terminated_t_s")
        if ts is not None:
            ax.axvline(float(ts), color=run_colour(i), ls=run_style(i), lw=0.9, alpha=0.7)


# --------------------------------------------------------------------------------------------
# The panels
# --------------------------------------------------------------------------------------------


def panel_trace(ax, runs, labels, xlim, max_points):
    for i, r in enumerate(runs):
        t, y = envelope(r.t, r.columns["tr_Re"], max_points)
        ax.plot(t, y, color=run_colour(i), ls=run_style(i), lw=1.5, label=labels[i])
    ax.axhline(3.0, color="0.5", lw=0.7, ls=":", label="3 ($R_e = I$)")
    _stop_lines(ax, runs)
    _style_time_axis(ax, xlim, r"$\mathrm{tr}(R_e)$ [-]", r"(b) $\mathrm{tr}(R_e)$")
    ax.legend(fontsize=8, loc="lower right")


def panel_ew(ax, runs, labels, xlim, max_points):
    for i, r in enumerate(runs):
        for k, c in enumerate("xyz"):
            t, y = envelope(r.t, r.columns["ew_" + c], max_points)
            ax.plot(t, y, color=COMPONENT_COLOURS[k], ls=run_style(i), lw=1.2)
    _stop_lines(ax, runs)
    _style_time_axis(ax, xlim, r"$e_\omega$ [rad/s]", r"(d) angular velocity error $e_\omega$")
    ax.legend(handles=_component_handles([r"$e_{\omega,x}$", r"$e_{\omega,y}$", r"$e_{\omega,z}$"])
              + _run_handles(labels), fontsize=8, loc="best", ncol=2)


def panel_psi(ax, runs, labels, xlim, max_points):
    psi_c, psix_c = "tab:purple", "tab:orange"
    handles = []
    for i, r in enumerate(runs):
        tx, yx = envelope(r.t, r.columns["psi_x"], max_points)
        if r.unconstrained:
            ax.plot(tx, yx, color=psix_c, ls=run_style(i), lw=1.5)
            handles.append(Line2D([], [], color=psix_c, ls=run_style(i), lw=1.5,
                                  label=rf"$\Psi = \Psi_x$, {labels[i]}"))
        else:
            t, y = envelope(r.t, r.columns["psi"], max_points)
            ax.plot(t, y, color=psi_c, ls=run_style(i), lw=1.5)
            ax.plot(tx, yx, color=psix_c, ls=run_style(i), lw=1.1)
            handles.append(Line2D([], [], color=psi_c, ls=run_style(i), lw=1.5, label=rf"$\Psi$, {labels[i]}"))
            handles.append(Line2D([], [], color=psix_c, ls=run_style(i), lw=1.1,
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


def panel_torque(fig, spec, runs, labels, xlim, max_points, mean_window_s=1.0):
    sub = spec.subgridspec(len(runs), 1, hspace=0.08)
    axes = []
    lo = min(float(np.nanmin(r.vec("tau_"))) for r in runs)
    hi = max(float(np.nanmax(r.vec("tau_"))) for r in runs)
    span = hi - lo if hi > lo else 1.0
    for i, r in enumerate(runs):
        ax = fig.add_subplot(sub[i, 0], sharex=axes[0] if axes else None)
        for k, c in enumerate("xyz"):
            t, y = envelope(r.t, r.columns["tau_" + c], max_points)
            ax.plot(t, y, color=COMPONENT_COLOURS[k], ls="-", lw=0.6, alpha=0.35)
        for k, c in enumerate("xyz"):
            t, y = envelope(r.t, _moving_mean(r.t, r.columns["tau_" + c], mean_window_s), max_points)
            ax.plot(t, y, color=COMPONENT_COLOURS[k], ls=run_style(i), lw=1.5)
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


def constraint_label(c, n_sensors: int) -> str:
    """Legend text of a constraint's margin line: its name and kind, and its sensor when the run has
    several, e.g. ``sun (keep-out, tracker)``."""
    return f"{c.name} ({c.kind_text}" + (f", {c.sensor})" if n_sensors > 1 else ")")


def _constraint_handles(runs) -> list:
    """One legend line per constraint position (colour = position in summary.json "cones"); runs that
    name it differently are listed together, ``a / b``."""
    texts = []
    for r in runs:
        n_sensors = len(r.sensors)
        for j, c in enumerate(r.constraints):
            if j == len(texts):
                texts.append([])
            text = constraint_label(c, n_sensors)
            if text not in texts[j]:
                texts[j].append(text)
    return [Line2D([], [], color=cone_colour(j), lw=1.4, label=" / ".join(t)) for j, t in enumerate(texts)]


def panel_margin(ax, runs, labels, xlim, max_points):
    """(g) every constraint's margin column margin_<name>_deg [deg] (> 0: the constraint holds), labelled
    with its name and kind, the zero line, and the smallest margin of summary.json with the constraint it
    is of; with the safety filter, its barrier h_min (dotted) and the steps where it acted (shaded)."""
    any_cone = False
    any_keep_in = False
    run_handles = []
    barrier_handles = []
    ylo, yhi = 0.0, 0.0
    for i, r in enumerate(runs):
        for c in r.constraints:
            any_cone = True
            any_keep_in = any_keep_in or c.keep_in
            t, y = envelope(r.t, r.columns[c.column], max_points)
            ax.plot(t, y, color=cone_colour(c.index), ls=run_style(i), lw=1.3)
            if np.any(np.isfinite(y)):
                ylo, yhi = min(ylo, float(np.nanmin(y))), max(yhi, float(np.nanmax(y)))
        h = r.columns.get("h_min")
        if h is not None and np.any(np.isfinite(h)):
            # The safety filter's braking barrier (docs/safety.md, S3) and the steps where it acted.
            t, y = envelope(r.t, h, max_points)
            ax.plot(t, y, color=run_colour(i), ls=":", lw=1.4, zorder=4)
            ylo = min(ylo, float(np.nanmin(y)))
            active = r.columns.get("filter_active")
            if active is not None and np.any(active > 0):
                ax.fill_between(r.t, 0.0, 1.0, where=active > 0, step="post", color=run_colour(i), alpha=0.15,
                                lw=0, transform=ax.get_xaxis_transform())
            barrier_handles.append(Line2D([], [], color=run_colour(i), ls=":", lw=1.4,
                                          label=f"{labels[i]}: barrier H (shaded: filter active)"))
        label = labels[i]
        mm = r.summary.get("min_margin_deg")
        if mm is not None and r.margin_columns:
            tm = r.summary.get("min_margin_t_s")
            if tm is None:
                tm = float(r.t[int(np.nanargmin(r.columns["margin_deg"]))])
            ax.plot([tm], [mm], marker="v", ms=8, color=run_colour(i), mec="white", zorder=5)
            ylo = min(ylo, float(mm))
            label += f": min {float(mm):.3f}° at {float(tm):.1f} s" + _smallest_of(r.summary)
        run_handles.append(Line2D([], [], color="0.2", ls=run_style(i), lw=1.3, marker="v", ms=7,
                                  mfc=run_colour(i), mec="white", label=label))
    title = ("(g) angular margin to each constraint (< 0: violated)" if any_keep_in
             else "(g) angular margin to each keep-out cone (< 0: inside it)")
    _style_time_axis(ax, xlim, "margin [deg]", title)
    _stop_lines(ax, runs)
    ax.axhline(0.0, color="black", lw=1.0)
    if not any_cone:
        ax.text(0.5, 0.5, "no pointing constraints in these runs", transform=ax.transAxes, ha="center",
                va="center", fontsize=10, color="0.4")
        ax.set_ylim(-1.0, 1.0)
        return
    top = yhi + 0.05 * (yhi - ylo + 1)
    bottom = min(-1.0, ylo - 0.05 * (yhi - ylo + 1))
    ax.set_ylim(bottom, top)
    ax.axhspan(bottom, 0.0, color="tab:red", alpha=0.08)
    ax.legend(handles=_constraint_handles(runs) + run_handles + barrier_handles, fontsize=7.5, loc="best")


def _smallest_of(summary: dict) -> str:
    """``, <constraint name>`` from summary.json min_margin_constraint (``, cone <i>`` from an older
    summary's min_margin_cone), or ``""``."""
    name = summary.get("min_margin_constraint")
    if name is not None:
        return f", {name}"
    cone = summary.get("min_margin_cone")
    return f", cone {cone}" if cone is not None else ""


def panel_s(ax, runs, labels, xlim, max_points):
    """(h) ||S|| on a log scale, the measured reaching times and the T_r bound of summary.json."""
    handles = []
    tr_seen = {}
    for i, r in enumerate(runs):
        s = np.linalg.norm(r.vec("S_"), axis=1)
        s = np.where(s > 0, s, np.nan)
        t, y = envelope(r.t, s, max_points)
        ax.plot(t, y, color=run_colour(i), ls=run_style(i), lw=1.0, zorder=2 + len(runs) - i)
        tr = r.summary.get("reach_time_s")
        if tr is not None:
            ax.axvline(float(tr), color=run_colour(i), ls=run_style(i), lw=1.2, alpha=0.9)
            text = f"{labels[i]}: reached at {float(tr):.2f} s"
        else:
            text = f"{labels[i]}: not reached"
        handles.append(Line2D([], [], color=run_colour(i), ls=run_style(i), lw=1.2, label=text))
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


def _wheel_handles(runs, labels, describe):
    """Legend: one colour per wheel, then one line style per run, ``describe(run)`` after its label;
    a run without wheels (ideal actuator) is listed without a line."""
    n = max(r.n_wheels for r in runs)
    handles = [Line2D([], [], color=wheel_colour(j), lw=1.4, label=f"wheel {j + 1}") for j in range(n)]
    for i, r in enumerate(runs):
        if r.n_wheels:
            handles.append(Line2D([], [], color="0.2", ls=run_style(i), lw=1.3, label=f"{labels[i]}: {describe(r)}"))
        else:
            handles.append(Line2D([], [], ls="none", label=f"{labels[i]}: ideal actuator, no wheels"))
    return handles


def panel_wheel_speed(ax, runs, labels, xlim, max_points):
    """(j) each wheel's speed relative to the body [rpm] (colour = wheel, style = run), the speed
    limits dashed, with the peak |speed| and the steps the speed limit cut the torque from
    summary.json."""
    for i, r in enumerate(runs):
        for j, name in enumerate(r.numbered_columns(WHEEL_SPEED_PREFIX)):
            t, y = envelope(r.t, r.columns[name], max_points)
            ax.plot(t, y, color=wheel_colour(j), ls=run_style(i), lw=1.3)
    # The speed limits of summary.json's "wheels" (one dashed pair per distinct limit).
    limits = {w["max_speed_rpm"] for r in runs for w in r.summary.get("wheels", [])}
    for lim in sorted(limits):
        for sign in (1.0, -1.0):
            ax.axhline(sign * lim, color="0.35", ls="--", lw=0.8)
    ax.axhline(0.0, color="0.5", lw=0.7)
    _stop_lines(ax, runs)
    _style_time_axis(ax, xlim, r"wheel speed $\Omega_i$ [rpm]", "(j) wheel speed [rpm], relative to the body")

    def describe(r):
        peak, cut = r.summary.get("max_wheel_speed_rpm"), r.summary.get("wheel_speed_saturated_steps")
        return f"peak {_fmt(peak, '{:.0f}')} rpm, speed limit hit on {_fmt(cut, '{:.0f}')} steps"

    ax.legend(handles=_wheel_handles(runs, labels, describe), fontsize=7.5, loc="best", ncol=2)


def panel_wheel_torque(ax, runs, labels, xlim, max_points, mean_window_s=1.0):
    """(k) the net torque on each wheel [N·m] (motor torque after the limits, plus friction): thin
    lines every step, bold lines the centred moving mean, as in (f)."""
    for i, r in enumerate(runs):
        for j, name in enumerate(r.numbered_columns(WHEEL_TORQUE_PREFIX)):
            t, y = envelope(r.t, r.columns[name], max_points)
            ax.plot(t, y, color=wheel_colour(j), ls="-", lw=0.6, alpha=0.35)
        for j, name in enumerate(r.numbered_columns(WHEEL_TORQUE_PREFIX)):
            t, y = envelope(r.t, _moving_mean(r.t, r.columns[name], mean_window_s), max_points)
            ax.plot(t, y, color=wheel_colour(j), ls=run_style(i), lw=1.4)
    ax.axhline(0.0, color="0.5", lw=0.7)
    _stop_lines(ax, runs)
    _style_time_axis(ax, xlim, r"wheel torque [N·m]",
                     "(k) wheel torque [N·m]: net torque on each wheel (thin: every step; bold: "
                     f"{mean_window_s:g}-s mean)")

    def describe(r):
        cut = r.summary.get("wheel_torque_saturated_steps")
        return f"torque limit hit on {_fmt(cut, '{:.0f}')} steps"

    ax.legend(handles=_wheel_handles(runs, labels, describe), fontsize=7.5, loc="best", ncol=2)


def panel_estimate_error(ax, runs, labels, xlim, max_points):
    """(l) the estimate's attitude error est_err_deg (solid) and its 3-sigma bound est_3sigma_deg
    (dotted), log scale [deg], with each run's RMS, largest error and blind time from summary.json.
    A run that read the truth has no line and says so."""
    for i, r in enumerate(runs):
        if not r.estimated:
            continue
        for name, ls in (("est_err_deg", run_style(i)), ("est_3sigma_deg", ":")):
            t, y = envelope(r.t, np.maximum(r.columns[name], 1e-12), max_points)
            ax.plot(t, y, color=run_colour(i), ls=ls, lw=1.3 if ls != ":" else 1.0)
    ax.set_yscale("log")
    _stop_lines(ax, runs)
    _style_time_axis(ax, xlim, "attitude error of the estimate [deg]",
                     r"(l) estimation error $\angle(\hat R^T R)$ [deg] (dotted: its $3\sigma$ bound)")
    handles = []
    for i, r in enumerate(runs):
        if r.estimated:
            s = r.summary
            handles.append(Line2D([], [], color=run_colour(i), ls=run_style(i), lw=1.4,
                                  label=f"{labels[i]}: RMS {_fmt(s.get('est_err_rms_deg'), '{:.2g}')} deg, max "
                                        f"{_fmt(s.get('est_err_max_deg'), '{:.2g}')} deg, tracker blind "
                                        f"{_fmt(s.get('tracker_blind_s'), '{:.4g}')} s"))
        else:
            handles.append(Line2D([], [], ls="none", label=f"{labels[i]}: reads the true state"))
    ax.legend(handles=handles, fontsize=7.5, loc="best")


def panel_bias_estimate(ax, runs, labels, xlim, max_points):
    """(m) the estimated gyro bias b_hat [deg/h], one colour per axis, one style per run."""
    to_deg_h = 180.0 / np.pi * 3600.0
    for i, r in enumerate(runs):
        if not r.estimated:
            continue
        for k, c in enumerate("xyz"):
            t, y = envelope(r.t, r.columns["bias_est_" + c] * to_deg_h, max_points)
            ax.plot(t, y, color=COMPONENT_COLOURS[k], ls=run_style(i), lw=1.2)
    ax.axhline(0.0, color="0.5", lw=0.7)
    _stop_lines(ax, runs)
    _style_time_axis(ax, xlim, r"$\hat b$ [deg/h]", r"(m) estimated gyro bias $\hat b$ [deg/h], body frame")
    ax.legend(handles=_component_handles([r"$\hat b_x$", r"$\hat b_y$", r"$\hat b_z$"])
              + _run_handles([lab for lab, r in zip(labels, runs) if r.estimated]), fontsize=8, loc="best", ncol=2)


def panel_table(ax, runs, labels):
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
