#!/usr/bin/python3
"""Independent continuous-time solution of the Kulumani-Lee scenario.

The reference values pinned in tests/test_baselines.cpp (KulumaniLeeScenario.*)
come from this script. It shares no code with keepout: the equations of
docs/theory.md B1-B3 written in numpy, continuous control (no sampling), and
scipy's DOP853 at rtol 1e-11, atol 1e-13, with R integrated as 9 numbers.

    /usr/bin/python3 tests/reference/kulumani_lee_scipy.py [--no-adaptation] [--csv FILE]

prints Psi and delta_hat at t = 1, 2, 5, 10 s and the smallest margin to each
cone on a 10 ms grid; --csv writes t, psi, the four margins [deg] and
delta_hat every 10 ms, to compare with a run's trajectory.csv.
"""
import argparse
import csv

import numpy as np
from scipy.integrate import solve_ivp

J = np.array([[5.5710504e-3, 6.176577e-5, -2.502846e-5],
              [6.176577e-5, 5.5757461e-3, 1.006760e-5],
              [-2.502846e-5, 1.006760e-5, 1.05053760e-2]])
G = np.diag([0.9, 1.0, 1.1])
KP, KV, ALPHA, KD, C = 0.4, 0.296, 15.0, 0.5, 1.0
SENSOR = np.array([1.0, 0.0, 0.0])
AXES = np.array([[0.174, -0.934, -0.034], [0.4, 0.7071, 0.7071], [-0.853, 0.436, -0.286], [-0.122, -0.140, -0.983]])
AXES = AXES / np.linalg.norm(AXES, axis=1)[:, None]
HALF = np.radians([40.0, 40.0, 40.0, 20.0])
TAU_D = np.array([0.2, 0.2, 0.2])


def hat(x):
    return np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])


def vee(m):
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def law(R, w, dhat, adaptive):
    """Torque, e_R and Psi for R_d = I, Omega_d = 0."""
    A = 0.5 * np.trace(G @ (np.eye(3) - R))
    e_RA = 0.5 * vee(G @ R - R.T @ G)
    B, e_RB = 0.0, np.zeros(3)
    for v, th in zip(AXES, HALF):
        m = np.cos(th) - v @ R @ SENSOR
        B += -np.log(m / (1.0 + np.cos(th))) / ALPHA
        e_RB += np.cross(SENSOR, R.T @ v) / (ALPHA * m)
    e_R = e_RA * (1.0 + B) + A * e_RB
    u = -KP * e_R - KV * w + np.cross(w, J @ w) - (dhat if adaptive else 0.0)
    return u, e_R, A * (1.0 + B)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--no-adaptation", action="store_true")
    p.add_argument("--csv")
    a = p.parse_args()
    adaptive = not a.no_adaptation

    def f(t, y):
        R, w, dhat = y[:9].reshape(3, 3), y[9:12], y[12:]
        u, e_R, _ = law(R, w, dhat, adaptive)
        w_dot = np.linalg.solve(J, u + TAU_D - np.cross(w, J @ w))
        return np.hstack(((R @ hat(w)).ravel(), w_dot, KD * (w + C * e_R)))

    c, s = np.cos(np.radians(225.0)), np.sin(np.radians(225.0))
    R0 = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    ts = np.linspace(0.0, 10.0, 1001)
    sol = solve_ivp(f, (0.0, 10.0), np.hstack((R0.ravel(), np.zeros(6))), t_eval=ts, rtol=1e-11, atol=1e-13,
                    method="DOP853")
    rows = []
    for k, t in enumerate(sol.t):
        y = sol.y[:, k]
        R = y[:9].reshape(3, 3)
        _, _, psi = law(R, y[9:12], y[12:], adaptive)
        b = R @ SENSOR
        margins = [np.degrees(np.arctan2(np.linalg.norm(np.cross(v, b)), v @ b) - th) for v, th in zip(AXES, HALF)]
        rows.append([t, psi] + margins + list(y[12:]))
    for t in (1.0, 2.0, 5.0, 10.0):
        r = rows[int(round(t * 100))]
        print(f"t = {t:4.1f} s  Psi = {r[1]!r}  delta_hat = [{r[6]!r}, {r[7]!r}, {r[8]!r}]")
    for i in range(4):
        print(f"cone {i + 1}: smallest margin {min(r[2 + i] for r in rows):.6f} deg (10 ms grid)")
    if a.csv:
        with open(a.csv, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["t", "psi", "margin_1_deg", "margin_2_deg", "margin_3_deg", "margin_4_deg",
                        "dhat_x", "dhat_y", "dhat_z"])
            w.writerows(rows)


if __name__ == "__main__":
    main()
