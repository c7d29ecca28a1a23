"""Monte Carlo campaigns: ``montecarlo(scenario, runs, seed) -> McRows``.

Run k of a campaign depends only on (scenario, seed, k) (docs/montecarlo.md,
"Determinism"), so a campaign can be run in slices, anywhere, and merged:
the merged rows are the rows ``keepout montecarlo`` computes, and the C++
writers turn them into the same runs.csv and summary.json bytes.
"""

from __future__ import annotations

import json
import os
from typing import Dict, Iterable, List, Optional, Union

import numpy as np

from . import _core
from ._result import import_pandas
from ._scenario import Scenario

_SEED_MAX = 2**64 - 1

#: The runs.csv columns that hold text (the others are numbers; ``run`` is
#: int64, ``violated`` bool, the rest float64).
_TEXT_COLUMNS = ("status", "detail", "epoch_utc")


def _check_seed(seed: object, what: str = "seed") -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"{what} must be an int in [0, 2**64 - 1], not {type(seed).__name__}")
    seed = int(seed)
    if not 0 <= seed <= _SEED_MAX:
        raise ValueError(f"{what} = {seed}: must be in [0, 2**64 - 1]")
    return seed


def _run_range(runs: Union[int, range]) -> range:
    if isinstance(runs, (int, np.integer)) and not isinstance(runs, bool):
        runs = range(int(runs))
    if not isinstance(runs, range):
        raise TypeError(f"runs must be an int N (runs 0..N-1) or a range, not {type(runs).__name__}")
    if len(runs) > 0 and runs.step != 1:
        raise ValueError(f"runs = {runs!r}: the step must be 1 (run the slices you need and merge them)")
    if len(runs) > 0 and runs.start < 0:
        raise ValueError(f"runs = {runs!r}: run indices must be >= 0")
    return runs


class McRows:
    """Rows of a Monte Carlo campaign (a ``std::vector<keepout::McRow>``), in run order.

    Returned by :func:`montecarlo` for a slice of runs. The rows carry the
    seed they were drawn with. They are immutable, and

    - pickle exactly (every field, doubles by their bits), as a dict of
      numpy columns (:meth:`to_dict`), so they travel between Dask workers
      and processes;
    - merge: :meth:`merge` (or ``a + b``) sorts the runs of several slices
      into run order and refuses duplicates and mixed seeds;
    - give the CLI's files: :meth:`to_csv` (``keepout::monteCarloCsv``),
      :meth:`summary` / :meth:`summary_json` (``keepout::monteCarloSummaryJson``)
      and :meth:`write` (``keepout::writeMonteCarlo``). For the rows of runs
      0..N-1 these are the bytes ``keepout montecarlo --runs N`` writes;
    - :attr:`columns`: ``{runs.csv column: 1-D array}`` for analysis.
    """

    __slots__ = ("_c", "_columns")

    def __init__(self, core: "_core.McRows") -> None:
        if not isinstance(core, _core.McRows):
            raise TypeError("McRows come from keepout.montecarlo, McRows.merge or McRows.from_dict")
        self._c = core
        self._columns: Optional[Dict[str, np.ndarray]] = None

    # ---- pickling: a dict of numpy columns ---------------------------------------------
    def __getstate__(self) -> dict:
        return self._c.to_dict()

    def __setstate__(self, state: dict) -> None:
        self._c = _core.McRows.from_dict(state)
        self._columns = None

    def to_dict(self) -> dict:
        """The exact transport form that pickling stores (docs/python.md, "Pickling").

        ``{"format": "keepout.McRows/5", "seed": int, "columns": {field: numpy array}}`` with one
        column per field of ``keepout::McRow`` (generated from ``keepout::forEachMcRowField``), each
        with the rows along its first axis: ``float64`` by the doubles' bits, ``int64``, ``bool``,
        (n, 3) vectors, (n, 4) quaternions [w, x, y, z], (n, 3, 3) matrices, (n, 16) per-constraint
        margins, object arrays of str; an optional value as NaN where unset plus ``<field>_set``.
        These are the fields of the C++ row (``q0_NB``, ``inertia_B``, ...), not runs.csv's columns
        (:attr:`columns`).
        """
        return self._c.to_dict()

    @classmethod
    def from_dict(cls, state: dict) -> "McRows":
        """The inverse of :meth:`to_dict`; ``ValueError`` naming the column on a dict that is not one
        (a missing, unknown or mistyped column, another format)."""
        if not isinstance(state, dict):
            raise TypeError(f"McRows.from_dict takes a dict, not {type(state).__name__}")
        return cls(_core.McRows.from_dict(state))

    # ---- merging and indexing -----------------------------------------------------
    @classmethod
    def merge(cls, *parts: Union["McRows", Iterable["McRows"]], seed: Optional[int] = None) -> "McRows":
        """The rows of all ``parts``, sorted by run index.

        ``parts`` are McRows, or iterables of them: ``McRows.merge(a, b)`` or
        ``McRows.merge(list_of_parts)``. Raises ``ValueError`` when a run
        appears twice or when the parts were drawn with different seeds
        (or with another seed than ``seed``). With no parts, ``seed`` is
        needed and the result is empty.
        """
        flat: List[McRows] = []
        for p in parts:
            if isinstance(p, McRows):
                flat.append(p)
            else:
                for q in p:
                    if not isinstance(q, McRows):
                        raise TypeError(f"McRows.merge takes McRows, not {type(q).__name__}")
                    flat.append(q)
        s = None if seed is None else _check_seed(seed)
        return cls(_core.McRows.merge([p._c for p in flat], s))

    def __add__(self, other: "McRows") -> "McRows":
        if not isinstance(other, McRows):
            return NotImplemented
        return McRows.merge(self, other)

    def __len__(self) -> int:
        return len(self._c)

    def __getitem__(self, index: Union[int, slice]) -> Union["McRows", dict]:
        """``rows[i]``: one row as a dict (column name -> value; empty cells are NaN);
        ``rows[a:b]``: a McRows with those rows (positions, not run indices)."""
        n = len(self)
        if isinstance(index, slice):
            return McRows(self._c.take(list(range(n))[index]))
        if isinstance(index, (int, np.integer)) and not isinstance(index, bool):
            i = int(index)
            if i < 0:
                i += n
            if not 0 <= i < n:
                raise IndexError("McRows index out of range")
            return {k: (v[i].item() if isinstance(v[i], np.generic) else v[i]) for k, v in self.columns.items()}
        raise TypeError(f"McRows indices must be integers or slices, not {type(index).__name__}")

    def __eq__(self, other: object) -> bool:
        """Equal when the seeds and every field of every row are equal, bit for bit."""
        if not isinstance(other, McRows):
            return NotImplemented
        return bool(self._c.same(other._c))

    __hash__ = None  # type: ignore[assignment]

    # ---- content ----------------------------------------------------------------------
    @property
    def seed(self) -> int:
        """The campaign seed the rows were drawn with."""
        return int(self._c.seed)

    @property
    def runs(self) -> np.ndarray:
        """The run indices, int64, in row order."""
        return self.columns["run"]

    @property
    def column_names(self) -> List[str]:
        """The runs.csv header, in order."""
        return list(self.columns)

    @property
    def columns(self) -> Dict[str, np.ndarray]:
        """``{runs.csv column: read-only 1-D array}``, in the CSV's order.

        ``run`` is int64, ``violated`` bool, ``status``, ``detail`` and
        ``epoch_utc`` arrays of str (``detail`` as the C++ row holds it; the CSV turns ',' into
        ';'), every other column float64 with the exact doubles of the row.
        Cells the CSV leaves empty are NaN: ``min_margin_deg`` and
        ``min_margin_t_s`` without cones, ``settle_time_s`` and
        ``reach_time_s`` when not reached.
        """
        if self._columns is None:
            names, arrays = self._c.columns()
            cols: Dict[str, np.ndarray] = {}
            for n in names:
                a = arrays[n]
                if n in _TEXT_COLUMNS:
                    a = np.array(a, dtype=str) if len(a) else np.array([], dtype="<U1")
                a.flags.writeable = False
                cols[n] = a
            self._columns = cols
        return dict(self._columns)

    def status_counts(self) -> Dict[str, int]:
        """``{"ok", "violated", "not_settled", "error": count}``, as in summary.json."""
        st = self.columns["status"]
        return {k: int(np.count_nonzero(st == k)) for k in ("ok", "violated", "not_settled", "error")}

    def to_pandas(self):
        """The rows as a ``pandas.DataFrame`` with the :attr:`columns`; ImportError without pandas."""
        return import_pandas("McRows").DataFrame(self.columns)

    # ---- the CLI's files ----------------------------------------------------------------
    def to_csv(self) -> str:
        """runs.csv text (``keepout::monteCarloCsv``): the header, then one line per row, in this order."""
        return self._c.csv()

    def summary_json(self, scenario: Scenario, seed: Optional[int] = None) -> str:
        """summary.json text, byte for byte (``keepout::monteCarloSummaryJson(...).dump(2)`` and a newline).

        ``scenario`` is the nominal scenario of the campaign. ``seed`` defaults
        to the rows' own; another value raises ``ValueError``.
        """
        if not isinstance(scenario, Scenario):
            raise TypeError(f"summary needs a keepout.Scenario, not {type(scenario).__name__}")
        return self._c.summary_json(scenario._c, None if seed is None else _check_seed(seed))

    def summary(self, scenario: Scenario, seed: Optional[int] = None) -> dict:
        """summary.json as a dict: status counts, metric statistics with worst runs, dispersion settings."""
        return json.loads(self.summary_json(scenario, seed))

    def write(self, directory: Union[str, "os.PathLike[str]"], scenario: Scenario, seed: Optional[int] = None) -> None:
        """Writes ``directory/runs.csv`` and ``directory/summary.json`` as ``keepout montecarlo`` does
        (``keepout::writeMonteCarlo``: parents created, each file written atomically)."""
        if not isinstance(scenario, Scenario):
            raise TypeError(f"write needs a keepout.Scenario, not {type(scenario).__name__}")
        self._c.write(os.fspath(directory), scenario._c, None if seed is None else _check_seed(seed))

    def __repr__(self) -> str:
        n = len(self)
        span = f"runs {int(self.runs[0])}..{int(self.runs[-1])}" if n else "no runs"
        return f"<keepout.McRows {n} rows, {span}, seed {self.seed}>"


def montecarlo(scenario: Scenario, runs: Union[int, range], seed: int = 1,
               threads: Optional[int] = None) -> McRows:
    """Runs a slice of a Monte Carlo campaign in C++ (``keepout::runMonteCarlo``) and returns its rows.

    ``runs``: ``range(a, b)`` (step 1) for runs a..b-1, or an int N for
    0..N-1. ``seed`` in [0, 2**64 - 1], as ``--seed`` (default 1, as the
    CLI). ``threads``: C++ threads (default: the machine's core count, as
    the CLI); the GIL is released meanwhile. Row k depends only on
    (scenario, seed, k): any slicing, any thread count, any machine running
    the same build gives the same rows.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"montecarlo() needs a keepout.Scenario, not {type(scenario).__name__}")
    r = _run_range(runs)
    s = _check_seed(seed)
    if threads is None:
        t = int(_core.hardware_threads())
    else:
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)):
            raise TypeError(f"threads must be an int >= 1 or None, not {type(threads).__name__}")
        t = int(threads)
        if t < 1:
            raise ValueError(f"threads = {t}: must be >= 1")
    first, last = (r.start, r.stop) if len(r) else (0, 0)
    return McRows(_core.montecarlo(scenario._c, first, last, s, t))
