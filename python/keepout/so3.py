"""SO(3) helpers (``keepout::so3``), vectorised over leading dimensions.

Conventions: the hat map x^ v = x cross v (ERRATA E1); rotation matrices
are (..., 3, 3) float64 arrays; quaternions are scalar first, [w, x, y, z];
a rotation vector phi [rad] gives R = exp(phi^).
"""

from __future__ import annotations

from typing import Any, Union

import numpy as np

from . import _core
from ._analysis import _f64, _flat, _tail

ArrayLike = Any


def _map(fn, a: ArrayLike, tail, name: str):
    a = _f64(a, name)
    lead = _tail(a, tail, name)
    out = fn(_flat(a, lead, tail))
    if not lead:
        return out[0].item() if out.ndim == 1 else out[0].copy()
    return out.reshape(lead + out.shape[1:])


def exp(rotvec: ArrayLike) -> np.ndarray:
    """R = exp(rotvec^) by Rodrigues' formula; rotvec [rad], (..., 3) -> (..., 3, 3)."""
    return _map(_core.so3_exp, rotvec, (3,), "rotvec")


def log(R: ArrayLike) -> np.ndarray:
    """The rotation vector of R (angle in [0, pi]) [rad], (..., 3, 3) -> (..., 3). R must be a rotation."""
    return _map(_core.so3_log, R, (3, 3), "R")


def angle(R: ArrayLike) -> Union[float, np.ndarray]:
    """The rotation angle of R in [0, pi] [rad] (atan2 form), (..., 3, 3) -> (...)."""
    return _map(_core.so3_angle, R, (3, 3), "R")


def project(A: ArrayLike) -> np.ndarray:
    """The nearest rotation to A (SVD polar factor with det +1), (..., 3, 3) -> (..., 3, 3)."""
    return _map(_core.so3_project, A, (3, 3), "A")


def from_quaternion(q: ArrayLike) -> np.ndarray:
    """Rotation matrix of the quaternion [w, x, y, z] (normalised first; NaN for q = 0), (..., 4) -> (..., 3, 3).

    With the quaternion columns of trajectory.csv this gives R_NB (body -> inertial).
    """
    return _map(_core.quat_to_matrix, q, (4,), "q")


def to_quaternion(R: ArrayLike) -> np.ndarray:
    """Unit quaternion [w, x, y, z] with w >= 0 of the rotation R, (..., 3, 3) -> (..., 4)."""
    return _map(_core.matrix_to_quat, R, (3, 3), "R")


def hat(x: ArrayLike) -> np.ndarray:
    """x^ = [[0, -x3, x2], [x3, 0, -x1], [-x2, x1, 0]], so x^ v = x cross v; (..., 3) -> (..., 3, 3)."""
    x = _f64(x, "x")
    _tail(x, (3,), "x")
    z = np.zeros_like(x[..., 0])
    return np.stack([np.stack([z, -x[..., 2], x[..., 1]], -1),
                     np.stack([x[..., 2], z, -x[..., 0]], -1),
                     np.stack([-x[..., 1], x[..., 0], z], -1)], -2)
