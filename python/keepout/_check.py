"""``check(scenario) -> dict``: the analyses of ``keepout check`` (docs/python.md, "check").

The numbers come from ``keepout::checkProblem`` (campaign/check.hpp), the
function the CLI prints: each constraint's margins at the start and at the
target, the start's viability for the braking barrier (docs/safety.md), the
torque box against the law (docs/gains.md) and a wheel set's sizing with the
shortest rest-to-rest slew it allows (docs/actuators.md).
"""

from __future__ import annotations

from typing import Any, Dict

from . import _core
from ._scenario import Scenario


def check(scenario: Scenario) -> Dict[str, Any]:
    """The analyses of ``keepout check`` for a scenario, as a dict.

    Keys (angles in degrees where the name ends in ``_deg``, every other value
    in the SI unit its name carries):

    - ``constraints``: one dict per constraint, in the order of
      ``Scenario.cones``: ``name``, ``kind``, ``sensor``, ``half_angle_deg``,
      ``initial_margin_deg`` and ``desired_margin_deg`` (> 0 where it holds),
      ``initial_m`` and ``desired_m`` (cos units);
    - ``viability``: None without cones, else ``viable`` (the start's
      barrier H' >= 0, the run summary's ``viable_start``), ``barrier_deg``
      (H'; -inf with nothing to brake with), ``constraint`` (the name of
      the one that binds), ``braking`` (``"unbounded"`` without a torque
      bound, ``"none"`` when the bound leaves nothing after the disturbance
      bound, ``"bounded"``), ``min_max_torque_Nm`` and
      ``guaranteed_brake_Nm`` (inf without a bound), and, when bounded,
      ``kinetic_energy_J``, ``stopping_angle_deg``,
      ``margin_minus_buffer_deg`` and ``closing_share`` (0 otherwise);
    - ``torque_limit``: None without ``actuator.max_torque``, else
      ``max_torque_Nm``, ``initial_torque_Nm`` (the law's at t = 0) and
      ``peak_torque_Nm`` (per axis along the run without the box), arrays of 3,
      ``binds`` and ``ratio`` (the largest peak over the box);
    - ``wheels``: None without wheels, else ``wheels``, ``working``,
      ``max_torque_Nm``, ``max_momentum_Nms``, ``max_speed_rpm``, what the
      nominal slew needs (``momentum_need_Nms``, ``momentum_ratio``,
      ``momentum_t_s``, ``torque_need_Nm``, ``torque_ratio``,
      ``torque_t_s``; a ratio > 1 is over the capacity) and ``slew``: None
      at the target, else ``angle_deg``, ``axis`` (body), ``inertia_kgm2``,
      ``torque_capacity_Nm``, ``torque_Nm`` (after the disturbance bound),
      ``momentum_Nms``, ``min_time_s`` (None when no slew is guaranteed) and
      ``fits`` (within ``simulation.duration``).

    The torque-limit and wheel analyses each run the nominal simulation once,
    in C++ with the GIL released.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"check() needs a keepout.Scenario, not {type(scenario).__name__}")
    return _core.check(scenario._c)
