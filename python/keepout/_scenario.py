"""Scenarios: loading, ``--set``-style overrides, read-only properties."""

from __future__ import annotations

import os
from typing import Any, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core, _toml

ScenarioError = _core.ScenarioError

#: What ``overrides`` may be: a mapping ``{"controller.alpha": 5}``, or a
#: sequence of CLI strings ``["controller.alpha=5"]`` or of pairs
#: ``[("controller.alpha", 5)]``. Applied in order.
Overrides = Union[Mapping[str, Any], Sequence[Union[str, Tuple[str, Any]]], None]


def _override_args(overrides: Overrides) -> List[str]:
    """The overrides as the CLI's ``key.path=value`` strings."""
    if overrides is None:
        return []
    if isinstance(overrides, str):
        overrides = [overrides]
    items: Iterable[Any] = overrides.items() if isinstance(overrides, Mapping) else overrides
    out = []
    for item in items:
        if isinstance(item, str):
            out.append(item)  # already "key.path=value"
            continue
        try:
            path, v = item
        except (TypeError, ValueError):
            raise TypeError(f"an override must be 'key.path=value' or a (path, value) pair, not {item!r}") from None
        if not isinstance(path, str):
            raise TypeError(f"an override path must be a string, not {type(path).__name__} ({path!r})")
        out.append(f"{path}={_toml.override_text(v)}")
    return out


class Scenario:
    """A validated scenario (``keepout::Scenario``), immutable.

    Build one with :func:`load_scenario` (a TOML file, as the CLI reads it),
    :meth:`Scenario.from_dict` (a dict with the TOML file's structure) or
    :meth:`Scenario.from_toml` (TOML text). :meth:`with_overrides` returns a
    new scenario. Every array property returns a fresh float64 copy.

    Units are SI (kg m^2, rad, rad/s, N m, s) except keys ending in ``_deg``.
    Frames: ``R`` maps body vectors to inertial ones (``R_NB``); ``omega`` is
    the body rate w.r.t. inertial in the body frame; the desired rate is in
    the desired frame; cone axes are inertial.
    """

    __slots__ = ("_c",)

    def __init__(self, core: "_core.Scenario") -> None:
        if not isinstance(core, _core.Scenario):
            raise TypeError("use keepout.load_scenario, Scenario.from_dict or Scenario.from_toml")
        self._c = core

    # ---- construction --------------------------------------------------------
    @classmethod
    def from_dict(cls, d: Mapping[str, Any], overrides: Overrides = None, source: str = "<dict>") -> "Scenario":
        """A scenario from a dict with the same structure as the TOML file.

        ``d`` is written as TOML text (floats in shortest round-trip form,
        numpy arrays as lists) and read by the same loader as the CLI, so the
        validation and every message are the CLI's, with ``source`` in place
        of the file name (and as the default ``name``). Raises
        :class:`ScenarioError` (a ``ValueError``) on bad input, ``TypeError``
        for values TOML cannot hold (``None``, objects).
        """
        return cls(_core.parse_text(_toml.document(d), source, _override_args(overrides)))

    @classmethod
    def from_toml(cls, text: str, overrides: Overrides = None, source: str = "<string>") -> "Scenario":
        """A scenario from TOML text; ``source`` names it in messages."""
        return cls(_core.parse_text(text, source, _override_args(overrides)))

    def with_overrides(self, overrides: Overrides) -> "Scenario":
        """A new scenario: this one's text with more ``--set`` overrides.

        ``overrides``: ``{"controller.alpha": 5, "initial.omega": [0, 0, 0]}``
        (each value converted to the CLI's text: ``5 -> "5"``,
        ``[0, 0, 1] -> "[0, 0, 1]"``, a ``str`` verbatim, so ``"auto"`` ->
        ``auto``), or ``["controller.alpha=5"]``. They are applied after this
        scenario's own overrides, to the parsed text, before validation.
        Raises :class:`ScenarioError` with the CLI's message.
        """
        return Scenario(_core.with_overrides(self._c, _override_args(overrides)))

    # ---- identity -------------------------------------------------------------
    @property
    def name(self) -> str:
        """``name`` from the file, or the file stem (``source`` for from_dict)."""
        return self._c.name

    @property
    def source(self) -> str:
        """The file path as given, or the ``source`` label of from_dict/from_toml."""
        return self._c.source

    @property
    def text(self) -> str:
        """The TOML text the scenario was parsed from (before overrides)."""
        return self._c.text

    @property
    def overrides(self) -> Tuple[str, ...]:
        """The overrides applied, as the CLI's ``key.path=value`` strings."""
        return tuple(self._c.overrides)

    @property
    def law(self) -> str:
        """``controller.law``: ``"ftsmc"``, ``"ftsmc-unconstrained"``, ``"ftsmc-tracking"``,
        ``"kulumani-lee"`` or ``"geometric-pd"``."""
        return self._c.law

    @property
    def warnings(self) -> List[str]:
        """Every warning raised while loading (the CLI prints them as ``keepout: warning: ...``)."""
        return list(self._c.warnings)

    # ---- spacecraft and cones -----------------------------------------------------
    @property
    def inertia(self) -> np.ndarray:
        """Inertia matrix I, (3, 3) [kg m^2], body frame (the symmetric part of the input)."""
        return self._c.inertia

    @property
    def boresight(self) -> np.ndarray:
        """Unit boresight g, (3,), body frame: the first sensor's (``spacecraft.boresight`` or the first ``[[sensor]]``)."""
        return self._c.boresight

    @property
    def sensors(self) -> List[dict]:
        """The sensors: ``[{"name": str, "boresight": (3,) unit, body frame}]``, file order
        (one, named ``"boresight"``, without ``[[sensor]]`` tables)."""
        return self._c.sensors

    @property
    def cones(self) -> List[dict]:
        """The constraints, ``[[keep_out]]`` tables first, then ``[[keep_in]]``, each in file order:
        ``[{"name": str, "kind": "keep_out" | "keep_in", "sensor": str, "boresight": (3,) the
        sensor's, body frame, "axis": (3,) unit inertial axis, "half_angle_deg": float}]``; a
        keep-in zone keeps its own axis and half-angle. :func:`keepout.potential` takes the list
        as it is."""
        return self._c.cones

    @property
    def assumption3_holds(self) -> bool:
        """Whether the cones are pairwise disjoint (Assumption 3, ERRATA E9)."""
        return self._c.assumption3_holds

    @property
    def strict_assumption3(self) -> bool:
        """``constraints.strict_assumption3``."""
        return self._c.strict_assumption3

    # ---- states ---------------------------------------------------------------------
    @property
    def initial_R(self) -> np.ndarray:
        """Initial attitude R_NB(0), (3, 3), body -> inertial."""
        return self._c.initial_R

    @property
    def initial_omega(self) -> np.ndarray:
        """Initial body rate omega_BN_B(0), (3,) [rad/s], body frame."""
        return self._c.initial_omega

    @property
    def desired_R(self) -> np.ndarray:
        """Desired attitude at t = 0, R_ND0, (3, 3), desired -> inertial."""
        return self._c.desired_R

    @property
    def desired_omega(self) -> np.ndarray:
        """Constant desired rate omega_DN_D, (3,) [rad/s], desired frame."""
        return self._c.desired_omega

    def reference_at(self, t: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The reference at time t [s] of whichever ``[desired]`` model the scenario has (constant,
        spin, slew, sequence or an imported table): ``(R_ND(t), omega_d(t), d omega_d/dt (t))``, with R_ND desired ->
        inertial and the rates in the desired frame [rad/s, rad/s^2]; the simulator's
        ``ReferenceTrajectory::at``."""
        return self._c.reference_at(float(t))

    # ---- controller -------------------------------------------------------------------
    @property
    def controller(self) -> dict:
        """Every ``[controller]`` key as the run uses it (schema order, with the nested ``kulumani-lee`` and
        ``geometric-pd`` tables), ``lambda`` [1/s] resolved when ``"auto"``, plus lambda_auto,
        lambda_smallest [1/s], tau_bar_d [N m] and constrained."""
        return self._c.controller

    @property
    def lambda_(self) -> float:
        """lambda [1/s] as used by the law (``controller.lambda``, resolved when ``"auto"``)."""
        return self._c.controller["lambda"]

    @property
    def lambda_smallest(self) -> float:
        """The smallest lambda [1/s] with ||S(0)|| <= rho(0)."""
        return self._c.controller["lambda_smallest"]

    @property
    def lambda_auto(self) -> bool:
        """Whether ``controller.lambda = "auto"``."""
        return self._c.controller["lambda_auto"]

    @property
    def alpha(self) -> float:
        """The barrier weight alpha [-]."""
        return self._c.controller["alpha"]

    @property
    def disturbance(self) -> dict:
        """``{"model": none|paper|constant|sinusoid, "bound": tau_bar_d [N m], ...}`` plus the model's vectors [N m, rad/s, rad]."""
        return self._c.disturbance

    @property
    def max_torque(self) -> Optional[np.ndarray]:
        """Per-axis actuator limit (3,) [N m], or None for an unlimited actuator."""
        return self._c.max_torque

    # ---- simulation settings ---------------------------------------------------------
    @property
    def simulation(self) -> dict:
        """``{"duration", "control_period", "substeps", "output_every", "settle_tol_deg", "steps"}``."""
        return self._c.simulation

    @property
    def duration(self) -> float:
        """Run length [s]."""
        return self._c.simulation["duration"]

    @property
    def control_period(self) -> float:
        """Control period [s] (zero-order hold)."""
        return self._c.simulation["control_period"]

    @property
    def substeps(self) -> int:
        """RK4 steps per control period."""
        return self._c.simulation["substeps"]

    @property
    def output_every(self) -> int:
        """Every N-th control step is recorded."""
        return self._c.simulation["output_every"]

    @property
    def settle_tol_deg(self) -> float:
        """Error angle that counts as settled [deg]."""
        return self._c.simulation["settle_tol_deg"]

    @property
    def steps(self) -> int:
        """Control steps of a full run, duration / control_period."""
        return self._c.simulation["steps"]

    def bounds(self) -> dict:
        """The paper's bounds (``keepout check``): delta, m_lemma7, alpha1_star, alpha2_star, T_r_bound_s,
        T_s_bound_s, T_s_bound_printed_s (None without cones)."""
        return self._c.bounds()

    def __reduce__(self):
        """Pickles as (text, source, overrides): unpickling re-runs the loader on them, so the copy is the
        same scenario (a Dask worker rebuilds it without the file)."""
        return (_rebuild, (self.text, self.source, self.overrides))

    def __repr__(self) -> str:
        return (f"<keepout.Scenario {self.name!r} law={self.law} cones={len(self.cones)} "
                f"source={self.source!r} overrides={len(self.overrides)}>")


def _rebuild(text: str, source: str, overrides: Sequence[str]) -> Scenario:
    return Scenario(_core.parse_text(text, source, list(overrides)))


def load_scenario(path: Union[str, "os.PathLike[str]"], overrides: Overrides = None) -> Scenario:
    """Loads, overrides and validates a scenario file, exactly as ``keepout simulate PATH --set ...``.

    ``overrides``: ``{"controller.alpha": 5}`` or ``["controller.alpha=5"]``
    (see :meth:`Scenario.with_overrides`). Raises :class:`ScenarioError`
    (a ``ValueError``) whose message is the CLI's error line without the
    ``keepout: error: `` prefix, e.g. ``"ex1.toml: controller.p = 1.5: must be in (0, 1)"``.
    """
    return Scenario(_core.load_file(os.fspath(path), _override_args(overrides)))
