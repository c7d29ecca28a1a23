"""Closed-loop runs: ``simulate(scenario) -> Result``."""

from __future__ import annotations

import json
import os
from typing import Dict, List, Union

import numpy as np

from . import _core
from ._scenario import Scenario



def import_pandas(owner: str):
    """pandas, imported on demand; ImportError naming ``owner.to_pandas()`` when it is missing."""
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - pandas is installed on the project's machines
        raise ImportError(
            f"keepout.{owner}.to_pandas() needs pandas, which is not installed "
            f"(Debian: apt-get install python3-pandas); {owner}.columns gives the same data as numpy arrays"
        ) from e
    return pd

class Result:
    """One closed-loop run (``keepout::SimulationResult``), from :func:`simulate`.

    - :attr:`columns`: ``{name: 1-D ndarray}`` for every trajectory.csv column,
      in the CSV's order (``keepout::trajectoryHeader``). Numeric columns are
      float64 with exactly the values the CSV prints (shortest round-trip);
      cells the CSV leaves empty are NaN (``psi``, ``psi_x``, ``S_*`` where
      the status is not ``ok``; ``margin_deg`` when the scenario has no
      cones). ``status`` is an array of str.
    - :attr:`summary`: the summary.json content as a dict.
    - :meth:`write`: the CLI's two files.
    """

    __slots__ = ("_r", "_scenario", "_names", "_columns", "_summary_text")

    def __init__(self, core: "_core.Result", scenario: Scenario) -> None:
        self._r = core
        self._scenario = scenario
        self._names: List[str] = []
        self._columns: Dict[str, np.ndarray] = {}
        self._summary_text = core.summary_json()

    def _load_columns(self) -> None:
        if self._names:
            return
        names, arrays, status = self._r.columns()
        cols: Dict[str, np.ndarray] = {}
        for n in names[:-1]:
            a = arrays[n]
            a.flags.writeable = False
            cols[n] = a
        st = np.array(status, dtype=str) if status else np.array([], dtype="<U1")
        st.flags.writeable = False
        cols["status"] = st
        self._columns = cols
        self._names = list(names)

    @property
    def scenario(self) -> Scenario:
        """The scenario that ran."""
        return self._scenario

    @property
    def column_names(self) -> List[str]:
        """The trajectory.csv header, in order."""
        self._load_columns()
        return list(self._names)

    @property
    def columns(self) -> Dict[str, np.ndarray]:
        """``{column name: read-only 1-D ndarray}``, in trajectory.csv order; see the class docstring.

        Units follow the CSV: t [s], q_* (body -> inertial, w >= 0), omega_* [rad/s] body,
        tr_Re, err_angle_deg [deg], psi, psi_x, ew_* [rad/s], tau_cmd_*, tau_*, taud_* [N m] body,
        S_* [rad/s], b_* (boresight, inertial), margin_deg and margin_<i>_deg [deg] (i from 1), status.
        """
        self._load_columns()
        return dict(self._columns)

    def __getitem__(self, name: str) -> np.ndarray:
        """One column, ``result["t"]``."""
        self._load_columns()
        return self._columns[name]

    def __len__(self) -> int:
        """The number of trajectory rows."""
        return int(self._r.n_rows)

    @property
    def summary(self) -> dict:
        """The summary.json content (``keepout::summaryJson``) as a fresh dict; ``wall_time_s`` is the only
        non-deterministic entry."""
        return json.loads(self._summary_text)

    @property
    def status(self) -> str:
        """``"ok"``, or why the run stopped: antipodal | inside_cone | psi_max_reached | non_finite."""
        return self._r.status

    @property
    def ok(self) -> bool:
        """The run ended normally (the CLI's exit code 0; otherwise it exits with 3)."""
        return self._r.status == "ok"

    def to_pandas(self):
        """The trajectory as a ``pandas.DataFrame`` (one column per CSV column, same order).

        Raises ImportError when pandas is not installed.
        """
        pd = import_pandas("Result")
        self._load_columns()
        return pd.DataFrame({n: self._columns[n] for n in self._names})

    def write(self, directory: Union[str, "os.PathLike[str]"]) -> None:
        """Writes ``directory/trajectory.csv`` and ``directory/summary.json`` exactly as the CLI does
        (``keepout::writeRun``; parents created, each file written atomically)."""
        self._r.write(os.fspath(directory))

    def __repr__(self) -> str:
        return f"<keepout.Result {self._scenario.name!r} status={self.status} rows={len(self)}>"


def simulate(scenario: Scenario, trajectory: bool = True) -> Result:
    """Runs the scenario's closed loop (``keepout::simulate``), the CLI's ``simulate`` without the files.

    Deterministic: the same scenario gives bit-identical columns and summary
    (except ``wall_time_s``) to ``keepout simulate``. ``trajectory=False``
    keeps only the metrics (empty columns), as for Monte Carlo.
    The GIL is released while the run executes.

    Raises :class:`ScenarioError` before the run when the trajectory would
    keep more than 2e6 rows (docs/scenario.md, "Limits"): raise
    ``simulation.output_every``, or pass ``trajectory=False``.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"simulate() needs a keepout.Scenario, not {type(scenario).__name__}")
    return Result(_core.simulate(scenario._c, bool(trajectory)), scenario)
