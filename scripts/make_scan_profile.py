#!/usr/bin/python3
"""Writes scenarios/profiles/scan.csv, the imported profile of
scenarios/profile_scan.toml (docs/tracking.md, "Imported profiles").

A survey scan, as a mission planner would export it: the boresight (body x)
sweeps in azimuth, psi(t) = 0.5 sin(2 pi t / 120) rad, while its elevation
climbs from +17.2 deg to -17.2 deg, theta(t) = -0.3 + 0.6 t / 300 rad, with
R_ND(t) = Rz(psi) Ry(theta). Rows every 0.5 s over 300 s, with the exact
rates omega_DN_D = (-psi' sin theta, theta', psi' cos theta) [rad/s].

    /usr/bin/python3 scripts/make_scan_profile.py > scenarios/profiles/scan.csv
"""
import math

PERIOD, SWEEP, SPAN, THETA0, CLIMB, DT = 120.0, 0.5, 300.0, -0.3, 0.6, 0.5


def row(t):
    w = 2.0 * math.pi / PERIOD
    psi, dpsi = SWEEP * math.sin(w * t), SWEEP * w * math.cos(w * t)
    theta, dtheta = THETA0 + CLIMB * t / SPAN, CLIMB / SPAN
    cz, sz = math.cos(psi / 2), math.sin(psi / 2)
    cy, sy = math.cos(theta / 2), math.sin(theta / 2)
    q = (cz * cy, -sz * sy, cz * sy, cy * sz)  # q(Rz(psi)) * q(Ry(theta)), Hamilton
    omega = (-dpsi * math.sin(theta), dtheta, dpsi * math.cos(theta))
    return (t,) + q + omega


print("# scenarios/profiles/scan.csv: written by scripts/make_scan_profile.py (see there)")
print("# q_ND: Hamilton, scalar first, desired -> inertial; omega: rad/s, desired frame")
print("t, q_w, q_x, q_y, q_z, omega_x, omega_y, omega_z")
for k in range(int(SPAN / DT) + 1):
    print(", ".join(f"{x:.12g}" for x in row(k * DT)))
