"""Run directories for keepout.plot: reading and checking them, and what the figures derive per run.

A run directory is what ``keepout simulate SCENARIO -o DIR`` writes: ``DIR/trajectory.csv`` and
``DIR/summary.json``. Bad input raises :class:`PlotInputError`, whose one-line message names the file.

A run with reaction wheels (``[actuator] type = "wheels"``) has the optional columns
``wheel_speed_rpm_<i>`` and ``wheel_torque_Nm_<i>`` (i = 1 .. N): :attr:`RunData.n_wheels` counts them.
A run without wheels has none of them.

Pointing constraints (summary.json ``"cones"``, :attr:`RunData.constraints`) are keep-out cones (the sensor's
boresight stays outside) or keep-in zones (it stays inside), each of one sensor (:attr:`RunData.sensors`); the
margin of each is the column ``margin_<name>_deg``, > 0 where the constraint holds. A run directory written
before sensors and keep-in zones existed (no ``"sensors"``, no ``"kind"``, columns ``margin_1_deg`` ...)
reads as one sensor ``"boresight"`` with keep-out cones only.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

FIGURE_FORMATS = (".png", ".svg", ".pdf")
ANIMATION_FORMATS = (".gif",)

REQUIRED_COLUMNS = (
    "t", "q_w", "q_x", "q_y", "q_z", "tr_Re", "err_angle_deg", "psi", "psi_x",
    "ew_x", "ew_y", "ew_z", "tau_x", "tau_y", "tau_z", "S_x", "S_y", "S_z",
    "b_x", "b_y", "b_z", "margin_deg", "status",
)
REQUIRED_SUMMARY_KEYS = ("law", "scenario", "status", "boresight", "cones")
# The per-wheel columns of a run with reaction wheels, numbered from 1: prefix + "1", ...
WHEEL_SPEED_PREFIX = "wheel_speed_rpm_"
WHEEL_TORQUE_PREFIX = "wheel_torque_Nm_"
# summary.json "kind" of a constraint; a cone without one is a keep-out cone.
CONSTRAINT_KINDS = ("keep_out", "keep_in")
# The sensor of a run directory without "sensors" (and the name keepout gives a scenario's only sensor).
DEFAULT_SENSOR = "boresight"


class PlotInputError(ValueError):
    """Bad input: a missing or malformed run file. The message is one line and names the file."""


# --------------------------------------------------------------------------------------------
# Reading run directories; checking output paths
# --------------------------------------------------------------------------------------------


class Constraint:
    """One entry of summary.json ``"cones"``: ``index`` (0-based, in summary order), ``name``, ``kind``
    (``"keep_out"``: the boresight stays outside the cone; ``"keep_in"``: inside the zone), ``sensor`` (its
    sensor's name), ``axis`` (unit (3,), inertial frame), ``half_angle_deg`` [deg] and ``column`` (its margin
    column in trajectory.csv [deg], > 0 where the constraint holds)."""

    def __init__(self, index: int, name: str, kind: str, sensor: str, axis, half_angle_deg: float, column: str):
        self.index = int(index)
        self.name = str(name)
        self.kind = str(kind)
        self.sensor = str(sensor)
        self.axis = np.asarray(axis, float)
        self.half_angle_deg = float(half_angle_deg)
        self.column = str(column)

    @property
    def keep_in(self) -> bool:
        return self.kind == "keep_in"

    @property
    def kind_text(self) -> str:
        """``"keep-out"`` or ``"keep-in"`` (for labels)."""
        return self.kind.replace("_", "-")

    def __repr__(self) -> str:
        return (f"Constraint({self.name!r}, {self.kind}, sensor={self.sensor!r}, "
                f"half_angle_deg={self.half_angle_deg:g})")


class RunData:
    """One run directory: ``summary`` (the parsed summary.json), ``columns`` (name -> float
    array, empty cells as NaN), ``status`` (the CSV status column, str array) and ``path``.
    ``nonfinite_rows`` lists the rows (0-based) with a cell that is written as NaN or
    infinite: keepout never writes one (an undefined value is an empty cell), so these
    come from a damaged or foreign file, and the figures draw them as gaps."""

    def __init__(self, path: Path, summary: dict, columns: dict, status: np.ndarray,
                 nonfinite_rows: list = ()):
        self.path = Path(path)
        self.summary = summary
        self.columns = columns
        self.status = status
        self.nonfinite_rows = list(nonfinite_rows)

    # Convenience accessors -------------------------------------------------------------------
    @property
    def t(self) -> np.ndarray:
        return self.columns["t"]

    @property
    def n_rows(self) -> int:
        return int(self.t.shape[0])

    def vec(self, prefix: str) -> np.ndarray:
        """The (n, 3) array of columns ``prefix + x|y|z`` (for example ``vec("b_")``)."""
        return np.column_stack([self.columns[prefix + c] for c in "xyz"])

    @property
    def law(self) -> str:
        return str(self.summary.get("law", "?"))

    @property
    def scenario(self) -> str:
        return str(self.summary.get("scenario", self.path.name))

    @property
    def cones(self) -> list:
        """[(unit axis (3,), half angle in deg), ...] from summary.json, keep-out and keep-in alike (see
        :attr:`constraints` for their kind, name and sensor)."""
        return [(c.axis, c.half_angle_deg) for c in self.constraints]

    @property
    def sensors(self) -> list:
        """[(name, body-frame boresight (3,)), ...] from summary.json ``"sensors"``; without it, one sensor
        named ``"boresight"`` with summary.json ``"boresight"``."""
        entries = self.summary.get("sensors") or [{"name": DEFAULT_SENSOR, "boresight": self.summary["boresight"]}]
        return [(str(e["name"]), np.asarray(e["boresight"], float)) for e in entries]

    @property
    def constraints(self) -> list:
        """The :class:`Constraint` of each summary.json ``"cones"`` entry, in that order. Defaults for a
        summary written before keep-in zones: kind ``"keep_out"``, the first sensor, the name
        ``<kind>_<i>`` (i counted within the kind from 1), and the column ``margin_<i>_deg`` when
        trajectory.csv has that rather than ``margin_<name>_deg``."""
        first = self.sensors[0][0]
        out, counts = [], {}
        for i, c in enumerate(self.summary["cones"]):
            kind = c.get("kind", "keep_out")
            counts[kind] = counts.get(kind, 0) + 1
            name = c.get("name")
            column = f"margin_{name}_deg" if name is not None else f"margin_{kind}_{counts[kind]}_deg"
            if name is None and column not in self.columns and f"margin_{i + 1}_deg" in self.columns:
                column = f"margin_{i + 1}_deg"  # an older run directory: margins numbered 1, 2, ...
            out.append(Constraint(i, name if name is not None else f"{kind}_{counts[kind]}", kind,
                                  c.get("sensor", first), c["axis"], c["half_angle_deg"], column))
        return out

    @property
    def margin_columns(self) -> list:
        """Names of the per-constraint margin columns in summary.json ``"cones"`` order
        (``margin_<name>_deg``, ...)."""
        return [c.column for c in self.constraints]

    def sensor_path(self, name: str) -> np.ndarray:
        """(n, 3) inertial boresight of sensor ``name``: the ``b_<name>_x|y|z`` columns; without them, the
        first sensor's ``b_x, b_y, b_z``, and any other sensor's R(t) g from the CSV quaternion."""
        if f"b_{name}_x" in self.columns:
            return self.vec(f"b_{name}_")
        sensors = self.sensors
        if name == sensors[0][0]:
            return self.vec("b_")
        g = dict(sensors)[name]
        return body_axes(self) @ (g / np.linalg.norm(g))

    def numbered_columns(self, prefix: str) -> list:
        """Names of the columns ``prefix + "1"``, ``prefix + "2"``, ..., in number order."""
        names = [k for k in self.columns if k.startswith(prefix) and k[len(prefix):].isdigit()]
        return sorted(names, key=lambda k: int(k[len(prefix):]))

    @property
    def n_wheels(self) -> int:
        """Number of reaction wheels (wheel_speed_rpm_<i> columns); 0 for a run without wheels."""
        return len(self.numbered_columns(WHEEL_SPEED_PREFIX))

    @property
    def estimated(self) -> bool:
        """True when the run's law read an estimator (the est_err_deg column, docs/sensing.md)."""
        return "est_err_deg" in self.columns

    @property
    def unconstrained(self) -> bool:
        """True when the law ignores the cones (Psi == Psi_x)."""
        if self.law.endswith("unconstrained"):
            return True
        psi, psi_x = self.columns["psi"], self.columns["psi_x"]
        return bool(np.allclose(psi, psi_x, rtol=1e-12, atol=0.0, equal_nan=True))

    def __repr__(self) -> str:
        return f"RunData({str(self.path)!r}, law={self.law!r}, rows={self.n_rows})"


def _load_summary(path: Path) -> dict:
    if not path.is_file():
        raise PlotInputError(f"{path}: not found (a run directory holds summary.json and trajectory.csv "
                             f"written by `keepout simulate`)")
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as e:
        raise PlotInputError(f"{path}: invalid JSON: {e.msg} at line {e.lineno} column {e.colno}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise PlotInputError(f"{path}: cannot read: {e}") from None
    if not isinstance(summary, dict):
        raise PlotInputError(f"{path}: expected a JSON object")
    for key in REQUIRED_SUMMARY_KEYS:
        if key not in summary:
            raise PlotInputError(f"{path}: missing key '{key}'")
    try:
        g = np.asarray(summary["boresight"], float)
        if g.shape != (3,):
            raise ValueError
    except (TypeError, ValueError):
        raise PlotInputError(f"{path}: 'boresight' must be a list of 3 numbers") from None
    names = _check_sensors(path, summary)
    if not isinstance(summary["cones"], list):
        raise PlotInputError(f"{path}: 'cones' must be a list")
    for i, c in enumerate(summary["cones"]):
        try:
            a = np.asarray(c["axis"], float)
            h = float(c["half_angle_deg"])
            if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) == 0 or not np.isfinite(h):
                raise ValueError
        except (TypeError, ValueError, KeyError):
            raise PlotInputError(f"{path}: cones[{i}] must be {{\"axis\": [x, y, z] (nonzero), "
                                 f"\"half_angle_deg\": number}}") from None
        c["axis"] = list(a / np.linalg.norm(a))
        if c.get("kind", "keep_out") not in CONSTRAINT_KINDS:
            raise PlotInputError(f"{path}: cones[{i}].kind must be \"keep_out\" or \"keep_in\", not {c['kind']!r}")
        if c.get("name") is not None and not isinstance(c["name"], str):
            raise PlotInputError(f"{path}: cones[{i}].name must be a string")
        if c.get("sensor", names[0]) not in names:
            raise PlotInputError(f"{path}: cones[{i}].sensor {c['sensor']!r} is not one of 'sensors' "
                                 f"({', '.join(names)})")
    q = summary.get("desired_quaternion")
    if q is not None:
        try:
            if np.asarray(q, float).shape != (4,):
                raise ValueError
        except (TypeError, ValueError):
            raise PlotInputError(f"{path}: 'desired_quaternion' must be [w, x, y, z]") from None
    return summary


def _check_sensors(path: Path, summary: dict) -> list:
    """Check summary.json ``"sensors"`` (optional: a list of {"name": str, "boresight": [x, y, z]});
    returns the sensor names (``["boresight"]`` without it)."""
    sensors = summary.get("sensors")
    if sensors is None:
        return [DEFAULT_SENSOR]
    if not isinstance(sensors, list) or not sensors:
        raise PlotInputError(f"{path}: 'sensors' must be a non-empty list")
    for i, e in enumerate(sensors):
        try:
            g = np.asarray(e["boresight"], float)
            if not isinstance(e["name"], str) or g.shape != (3,) or not np.all(np.isfinite(g)) or not g.any():
                raise ValueError
        except (TypeError, ValueError, KeyError):
            raise PlotInputError(f"{path}: sensors[{i}] must be {{\"name\": string, \"boresight\": [x, y, z] "
                                 f"(nonzero)}}") from None
    return [e["name"] for e in sensors]


def _float_or_nan(cell: str) -> float:
    cell = cell.strip()
    return float(cell) if cell else np.nan


def _nonfinite_rows(path: Path) -> list:
    """The data rows (0-based) with a cell written as nan or inf, of either sign."""
    rows = []
    with path.open("r", encoding="utf-8") as f:
        next(f)
        for k, line in enumerate(f):
            cells = line.rstrip("\n").split(",")[:-1]  # the status column is text
            if any(c.strip().lstrip("+-").lower() in ("nan", "inf", "infinity") for c in cells):
                rows.append(k)
    return rows


def _load_trajectory(path: Path):
    if not path.is_file():
        raise PlotInputError(f"{path}: not found (a run directory holds summary.json and trajectory.csv "
                             f"written by `keepout simulate`)")
    try:
        with path.open("r", encoding="utf-8") as f:
            header = f.readline().strip().split(",")
    except (OSError, UnicodeDecodeError) as e:
        raise PlotInputError(f"{path}: cannot read: {e}") from None
    if header == [""]:
        raise PlotInputError(f"{path}: empty file (no header)")
    for name in REQUIRED_COLUMNS:
        if name not in header:
            raise PlotInputError(f"{path}: missing column '{name}'")
    if header[-1] != "status":
        raise PlotInputError(f"{path}: the last column must be 'status'")
    # Wheel columns are optional, but come as a complete set: speed and torque of wheels 1 .. N.
    n_wheels = max((int(name[len(prefix):]) for name in header for prefix in (WHEEL_SPEED_PREFIX, WHEEL_TORQUE_PREFIX)
                    if name.startswith(prefix) and name[len(prefix):].isdigit()), default=0)
    for i in range(1, n_wheels + 1):
        for prefix in (WHEEL_SPEED_PREFIX, WHEEL_TORQUE_PREFIX):
            if f"{prefix}{i}" not in header:
                raise PlotInputError(f"{path}: missing column '{prefix}{i}' (wheel columns come for wheels 1 .. "
                                     f"{n_wheels})")
    n = len(header)
    try:
        # numpy's C reader; empty cells (undefined psi/S, no cones) become NaN.
        values = np.loadtxt(path, delimiter=",", skiprows=1, usecols=range(n - 1), ndmin=2,
                            converters=_float_or_nan, dtype=float, encoding="utf-8")
        status = np.loadtxt(path, delimiter=",", skiprows=1, usecols=[n - 1], ndmin=1,
                            dtype=str, encoding="utf-8")
    except ValueError as e:
        msg = str(e).strip().splitlines()[0] if str(e).strip() else "malformed row"
        raise PlotInputError(f"{path}: cannot parse: {msg}") from None
    if values.shape[0] == 0:
        raise PlotInputError(f"{path}: no data rows")
    columns = {name: values[:, i] for i, name in enumerate(header[:-1])}
    # Empty cells are the only NaN keepout writes, so a written nan or inf is
    # looked for, in a second textual pass, only when some value is not finite.
    nonfinite = [] if np.isfinite(values).all() else _nonfinite_rows(path)
    return columns, np.asarray(status, dtype=str), nonfinite


def load_run(run_dir) -> RunData:
    """Read ``run_dir/summary.json`` and ``run_dir/trajectory.csv``.

    Raises :class:`PlotInputError` (one-line message naming the file) when the directory or a
    file is missing or malformed; warns (RuntimeWarning) when trajectory.csv holds a written NaN
    or infinity (``RunData.nonfinite_rows``)."""
    p = Path(run_dir)
    if not p.exists():
        raise PlotInputError(f"{p}: run directory not found")
    if not p.is_dir():
        raise PlotInputError(f"{p}: not a directory (expected a run directory written by `keepout simulate`)")
    summary = _load_summary(p / "summary.json")
    columns, status, nonfinite = _load_trajectory(p / "trajectory.csv")
    run = RunData(p, summary, columns, status, nonfinite)
    for c in run.constraints:  # every constraint of summary.json has its margin column
        if c.column not in columns:
            raise PlotInputError(f"{p / 'trajectory.csv'}: missing column '{c.column}' (the margin of "
                                 f"{c.kind_text} constraint '{c.name}' of summary.json)")
    if nonfinite:
        warnings.warn(f"{p / 'trajectory.csv'}: {len(nonfinite)} of {len(status)} rows hold a NaN or infinite "
                      f"value (the first is data row {nonfinite[0] + 1}); keepout never writes one, so the file is "
                      f"damaged or not keepout's; the figures draw those rows as gaps", RuntimeWarning, stacklevel=2)
    return run


def check_out_path(out_path, formats) -> Path:
    """``out_path`` as a Path; :class:`PlotInputError` unless its extension is one of ``formats``."""
    p = Path(out_path)
    if p.suffix.lower() not in formats:
        raise PlotInputError(f"{p}: unsupported extension '{p.suffix}' (use " + ", ".join(formats) + ")")
    return p


# --------------------------------------------------------------------------------------------
# Rotations and labels
# --------------------------------------------------------------------------------------------


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) from unit quaternions (n, 4) [w, x, y, z] (body -> inertial)."""
    q = np.atleast_2d(np.asarray(q, float))
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    R = np.empty((q.shape[0], 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def body_axes(run: RunData) -> np.ndarray:
    """(n, 3, 3): ``[:, :, k]`` is body axis k (x_b, y_b, z_b) in the inertial frame, i.e. the
    columns of R(t) from the CSV quaternion."""
    q = np.column_stack([run.columns[k] for k in ("q_w", "q_x", "q_y", "q_z")])
    return quat_to_matrix(q)


def desired_boresight(run: RunData, boresight=None):
    """R_d g in the inertial frame (from summary desired_quaternion and ``boresight``, a body-frame
    vector; default summary.json "boresight", the first sensor's), or None."""
    q = run.summary.get("desired_quaternion")
    if q is None:
        return None
    g = np.asarray(run.summary["boresight"] if boresight is None else boresight, float)
    g = g / np.linalg.norm(g)
    return quat_to_matrix(np.asarray(q, float))[0] @ g


def run_labels(runs) -> list:
    """Legend label per run: the law, plus the directory name when two runs share a law."""
    laws = [r.law for r in runs]
    labels = []
    for r in runs:
        if laws.count(r.law) > 1:
            labels.append(f"{r.law} ({r.path.name})")
        else:
            labels.append(r.law)
    return labels
