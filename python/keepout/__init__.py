"""keepout: constrained geometric fixed-time sliding-mode attitude control on SO(3).

The Python face of the keepout C++ library; every number comes from the C++
code the ``keepout`` CLI runs, so results are bit-identical to the CLI's.

    >>> import keepout
    >>> sc = keepout.load_scenario("scenarios/example1.toml", {"simulation.duration": 20})
    >>> res = keepout.simulate(sc)
    >>> res.summary["min_margin_deg"], res.columns["t"][-1]

Scenarios: :func:`load_scenario`, :meth:`Scenario.from_dict`,
:meth:`Scenario.with_overrides`; runs: :func:`simulate` -> :class:`Result`;
the law at given states: :func:`evaluate`, :func:`margins`,
:func:`is_admissible`, :func:`potential`; the analyses of ``keepout check``:
:func:`check`; SO(3): :mod:`keepout.so3`;
Monte Carlo slices: :func:`montecarlo` -> :class:`McRows` (and
``python3 -m keepout.dask_mc`` on a Dask cluster).
Bad scenario input raises :class:`ScenarioError`, a ``ValueError`` whose
message is the CLI's error line minus ``keepout: error: ``.
See docs/python.md.
"""

__all__ = [
    "Scenario",
    "ScenarioError",
    "Result",
    "McRows",
    "load_scenario",
    "simulate",
    "montecarlo",
    "evaluate",
    "margins",
    "is_admissible",
    "potential",
    "check",
    "so3",
    "trajectory_header",
    "TOLERANCES",
    "__version__",
]

try:
    from . import _core
except ImportError as _core_error:  # the extension is not built or not importable
    # Pure-Python submodules that need only numpy (keepout.plot reads run
    # directories) still import; everything else says what is missing.
    __version__ = "unknown"
    _CORE_ERROR = _core_error

    def __getattr__(name: str):
        if name in __all__:
            raise ImportError(
                f"keepout.{name} needs the compiled extension keepout._core, which failed to import "
                f"({_CORE_ERROR}); build it with cmake (see docs/python.md)"
            )
        raise AttributeError(f"module 'keepout' has no attribute {name!r}")

else:
    from . import so3
    from ._analysis import evaluate, is_admissible, margins, potential
    from ._check import check
    from ._montecarlo import McRows, montecarlo
    from ._result import Result, simulate
    from ._scenario import Scenario, ScenarioError, load_scenario

    ScenarioError.__module__ = "keepout"

    __version__: str = _core.__version__

    #: The library's numerical thresholds (include/keepout/tolerances.hpp), by their C++ names.
    TOLERANCES: dict = _core.tolerances()

    def trajectory_header(n_cones: int) -> list:
        """The trajectory.csv column names for a run with ``n_cones`` cones (``keepout::trajectoryHeader``)."""
        return _core.trajectory_header(int(n_cones)).split(",")
