"""The law, the margins and the potential at given states, vectorised in C++.

Every function takes one state or a batch: the leading dimensions of the
inputs are broadcast together (``R`` of shape ``(..., 3, 3)``, ``omega`` of
``(..., 3)``, ``t`` of ``(...)``), the C++ side loops over the flattened
batch, and the outputs get the broadcast leading shape. A single state is a
batch of one, so batch and one-by-one results are bit-identical.
"""

from __future__ import annotations

from typing import Any, Dict, Iterable, Mapping, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._scenario import Scenario

ArrayLike = Any


def _f64(a: ArrayLike, name: str) -> np.ndarray:
    try:
        return np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name} must be an array of numbers: {e}") from None


def _tail(a: np.ndarray, tail: Tuple[int, ...], name: str) -> Tuple[int, ...]:
    k = len(tail)
    if a.ndim < k or a.shape[a.ndim - k:] != tail:
        want = "(..., " + ", ".join(map(str, tail)) + ")"
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    return a.shape[: a.ndim - k]


def _flat(a: np.ndarray, lead: Tuple[int, ...], tail: Tuple[int, ...]) -> np.ndarray:
    n = int(np.prod(lead, dtype=np.int64)) if lead else 1
    return np.ascontiguousarray(np.broadcast_to(a, lead + tail)).reshape((n,) + tail)


def _unflat(raw: Dict[str, Any], lead: Tuple[int, ...]) -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    for k, v in raw.items():
        if isinstance(v, list):  # status strings
            a = np.array(v, dtype=str) if v else np.array([], dtype="<U1")
            out[k] = str(a[0]) if not lead else a.reshape(lead)
            continue
        a = np.asarray(v)
        if lead:
            out[k] = a.reshape(lead + a.shape[1:])
        elif a.ndim == 1:  # a scalar per item
            out[k] = a[0].item()
        else:
            out[k] = a[0].copy()
    return out


def _scenario(s: Any) -> "_core.Scenario":
    if not isinstance(s, Scenario):
        raise TypeError(f"expected a keepout.Scenario, not {type(s).__name__}")
    return s._c


def evaluate(scenario: Scenario, R: ArrayLike, omega: ArrayLike, t: ArrayLike = 0.0) -> Dict[str, Any]:
    """The scenario's control law at the state (R, omega) with the reference at time t.

    This is the law the simulator runs: ``keepout::makeController`` over the
    scenario's ``[controller]`` (its law, gains and cones), then
    ``AttitudeController::update``, for every law (ftsmc,
    ftsmc-unconstrained, ftsmc-tracking, kulumani-lee, geometric-pd). At the
    initial state and t = 0, ``tau`` is bit for bit the simulation's step-0
    ``tau_cmd``. A law with an internal state is evaluated at its reset
    value: kulumani-lee's disturbance estimate delta_hat = 0 (the
    trajectory's ``dhat`` at t = 0), whatever t is.

    Inputs (broadcast over leading dimensions):
      - ``R``: attitude R_NB, body -> inertial, shape (..., 3, 3); a rotation
        (not checked; see :func:`keepout.so3.project`);
      - ``omega``: body rate w.r.t. inertial, body frame [rad/s], (..., 3);
      - ``t``: time [s] of the reference R_ND(t), (...).

    Returns a dict; for one state scalars are floats, for a batch every
    entry has the leading shape:
      - ``status`` (str): ok | antipodal | inside_cone | psi_max_reached | non_finite;
      - ``cone`` (int): the cone with the smallest margin (0-based; -1 none,
        and always -1 for geometric-pd, which ignores the cones);
      - ``tr_Re``: tr(R_e), R_e = R_ND(t)^T R (body -> desired);
      - ``psi``, ``psi_x``, ``psi_y``: Psi of the law, its attractive part and
        barrier sum [-] (kulumani-lee: A (1 + B), A, -B; geometric-pd:
        1 - cos(angle), the same, 0);
      - ``e_r`` (3,): the law's attitude error vector (grad Psi), body frame [-];
      - ``J`` (3, 3): d e_r = J d for body-frame perturbations R -> R exp(d^) [1/rad];
      - ``e_r_dot`` (3,): de_r/dt [1/s];  ``e_w`` (3,): omega - R_e^T omega_d, body [rad/s];
      - ``S`` (3,): sliding variable [rad/s] (kulumani-lee: its update law's
        error e_W + c e_R);
      - ``rho`` [rad/s], ``rho_dot`` [rad/s^2], ``gamma`` [N m], ``h`` = psi_max - Psi [-];
      - ``tau`` (3,): commanded torque, body frame [N m] (zero when status != ok);
      - ``tau_applied`` (3,): after the actuator's per-axis saturation (= tau without ``[actuator]``).

    NaN marks what is undefined, never 0:
      - ``J``, ``e_r_dot``, ``rho``, ``rho_dot``, ``gamma`` and ``h`` belong
        to the ftsmc laws and are NaN for kulumani-lee and geometric-pd;
      - ``S`` is NaN for geometric-pd, which has no sliding variable (the
        CSV's ``S_*`` columns write it as 0);
      - where ``status != "ok"`` every law quantity (psi .. h, e_r, J, S) is
        NaN; ``e_w``, ``tr_Re`` and the (zero) torque are still given.
    """
    c = _scenario(scenario)
    R = _f64(R, "R")
    omega = _f64(omega, "omega")
    t = _f64(t, "t")
    lead = np.broadcast_shapes(_tail(R, (3, 3), "R"), _tail(omega, (3,), "omega"), t.shape)
    raw = _core.evaluate(c, _flat(R, lead, (3, 3)), _flat(omega, lead, (3,)), _flat(t, lead, ()))
    return _unflat(raw, lead)


def margins(scenario: Scenario, R: ArrayLike) -> Dict[str, Any]:
    """Per-cone admissibility margins at attitude R (R_NB, body -> inertial, shape (..., 3, 3)).

    Returns ``{"deg": (..., K), "cos": (..., K), "min_deg": (...)}`` for the
    scenario's K constraints (index i, in the order of ``Scenario.cones``):
      - ``deg``: angle from the constraint's inertial boresight R g_i to the axis minus the
        half-angle [deg] (atan2 form; the CSV's ``margin_<name>_deg``); for a keep-in zone the
        half-angle minus that angle; > 0 where the constraint holds;
      - ``cos``: m_i = cos(theta_i) - y'_i . R g_i [-] for a keep-out cone,
        y'_i . R g_i - cos(theta_i) for a keep-in zone (> 0 where it holds);
      - ``min_deg``: the smallest ``deg`` (the CSV's ``margin_deg``), NaN without cones
        and NaN wherever a ``deg`` is (an R with a NaN in it).
    Turning axes (``axis_rate``) are taken where they are at t = 0; :func:`is_admissible`
    takes them at its t.
    """
    c = _scenario(scenario)
    R = _f64(R, "R")
    lead = _tail(R, (3, 3), "R")
    raw = _core.margins(c, _flat(R, lead, (3, 3)))
    return _unflat(raw, lead)


def is_admissible(scenario: Scenario, R: ArrayLike, t: ArrayLike = 0.0) -> Union[bool, np.ndarray]:
    """Whether attitude R (R_NB, (..., 3, 3)) is in the admissible set.

    Admissible means: every constraint margin ``margins(...)["cos"]`` is > 0 (turning axes at time t), and
    R_e = R_ND(t)^T R is not antipodal (1 + tr R_e > ``tol kMinS2`` = 1e-24,
    the law's guard), with the desired attitude at time t [s] (default 0).
    Non-finite R is not admissible. Returns a bool for one attitude, else a
    bool array of the leading shape.
    """
    c = _scenario(scenario)
    R = _f64(R, "R")
    t = _f64(t, "t")
    lead = np.broadcast_shapes(_tail(R, (3, 3), "R"), t.shape)
    out = _core.admissible(c, _flat(R, lead, (3, 3)), _flat(t, lead, ()))
    return bool(out[0]) if not lead else out.reshape(lead)


ConeSpec = Union[Mapping[str, Any], Tuple[ArrayLike, float]]


def _cone_arrays(cones: Iterable[ConeSpec], boresight: np.ndarray):
    """Axes (K, 3), half-angles (K,) [deg], keep-in flags (K,) and boresights (K, 3)."""
    axes, half, keep_in, bores = [], [], [], []
    for c in cones:
        if isinstance(c, Mapping):
            axes.append(c["axis"])
            half.append(c["half_angle_deg"])
            kind = c.get("kind", "keep_out")
            if kind not in ("keep_out", "keep_in"):
                raise ValueError(f"cone kind must be 'keep_out' or 'keep_in', not {kind!r}")
            keep_in.append(1 if kind == "keep_in" else 0)
            bores.append(c.get("boresight", boresight))
        else:
            a, h = c
            axes.append(a)
            half.append(h)
            keep_in.append(0)
            bores.append(boresight)
    k = len(axes)
    ax = _f64(axes, "cone axes").reshape(k, 3) if axes else np.zeros((0, 3))
    bo = _f64(bores, "cone boresights").reshape(k, 3) if bores else np.zeros((0, 3))
    return (np.ascontiguousarray(ax), np.ascontiguousarray(_f64(half, "half_angle_deg").reshape(k)),
            np.asarray(keep_in, dtype=np.int64).reshape(k), np.ascontiguousarray(bo))


def potential(R_e: ArrayLike, cones: Sequence[ConeSpec] = (), alpha: float = 20.0,
              boresight: ArrayLike = (1.0, 0.0, 0.0), barrier: bool = True) -> Dict[str, Any]:
    """The barrier potential Psi, its gradient e_r and the Jacobian J at error attitudes R_e.

    ``evaluatePotential`` of the C++ library, for explicit constraints:
      - ``R_e``: error attitude R_d^T R, body -> desired, (..., 3, 3);
      - ``cones``: ``[{"axis": (3,), "half_angle_deg": float}]`` or ``[(axis, half_angle_deg)]``
        with the axes **in the desired frame** (y_i = R_ND^T y'_i; equal to the
        inertial axes of ``Scenario.cones`` when R_ND = I); axes are normalised.
        A dict may also give ``"kind"``: ``"keep_out"`` (the default) or
        ``"keep_in"`` (the boresight must stay within the half-angle of the
        axis), and ``"boresight"``: that constraint's sensor g_i, body frame
        (default: the ``boresight`` argument). ``Scenario.cones`` has every
        one of these keys, so ``potential(R_e, scenario.cones)`` is the
        scenario's Psi over every (sensor, constraint) pair when R_ND = I;
      - ``alpha``: barrier weight (> 0); ``boresight``: g, body frame
        (normalised), for the cones that name none;
      - ``barrier=False`` (or no cones) gives Psi = Psi_x.

    Returns ``status``, ``worst_cone`` (0-based, -1 none), ``s2`` = 1 + tr R_e
    (stable form), ``psi``, ``psi_x``, ``psi_y``, ``e_r`` (3,), ``e_b`` (3,)
    (barrier part of e_r), ``J`` (3, 3) [1/rad]; NaN where status != "ok".
    """
    R_e = _f64(R_e, "R_e")
    lead = _tail(R_e, (3, 3), "R_e")
    g = np.ascontiguousarray(_f64(boresight, "boresight").reshape(3))
    axes, half, keep_in, bores = _cone_arrays(cones, g)
    raw = _core.potential(_flat(R_e, lead, (3, 3)), axes, half, keep_in, bores, float(alpha), bool(barrier))
    return _unflat(raw, lead)
