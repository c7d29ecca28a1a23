"""Python values -> TOML text, for ``--set``-style overrides and ``Scenario.from_dict``.

The C++ loader reads TOML only. Rather than a second validation path, keepout
turns Python values into the exact TOML text the CLI would receive and runs
the one loader (``keepout::parseScenario``) on it:

- an override value becomes the text after ``=`` of ``--set key=value``
  (``5 -> "5"``, ``2.5 -> "2.5"``, ``True -> "true"``, ``[0, 0, 1] -> "[0, 0, 1]"``,
  ``{"rotvec": [0, 0, 1]} -> "{rotvec = [0, 0, 1]}"``); a top-level ``str`` is
  passed verbatim, exactly like the CLI's text (so ``"auto"`` stays ``auto``,
  and ``"5"`` is the number 5, as ``--set controller.alpha=5`` would be);
- a dict becomes a TOML document of ``key = <inline value>`` lines.

Floats are written with ``repr`` (shortest round-trip), so the C++ side reads
the very same double; ``nan``/``inf`` are written as TOML's ``nan``/``inf`` and
then rejected by the loader with its usual "must be finite" message.
"""

from __future__ import annotations

import math
import numbers
import re
from typing import Any, Mapping

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def quote(s: str) -> str:
    """A TOML basic string for ``s``."""
    out = []
    for ch in s:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append("\\u%04X" % ord(ch))
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def key(k: Any) -> str:
    """A TOML key: bare when possible, quoted otherwise."""
    if not isinstance(k, str):
        raise TypeError(f"scenario keys must be strings, not {type(k).__name__} ({k!r})")
    return k if _BARE_KEY.match(k) else quote(k)


def _float(x: float) -> str:
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))


def value(v: Any) -> str:
    """``v`` as an inline TOML value (strings quoted)."""
    if isinstance(v, bool):
        return "true" if bool(v) else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        return _float(float(v))
    if isinstance(v, str):
        return quote(v)
    if hasattr(v, "tolist") and not isinstance(v, (list, tuple)):  # numpy arrays and scalars
        return value(v.tolist())
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{key(k)} = {value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(value(x) for x in v) + "]"
    if v is None:
        raise TypeError("None has no TOML form: leave the key out instead")
    raise TypeError(f"cannot write a {type(v).__name__} ({v!r}) as a TOML value")


def override_text(v: Any) -> str:
    """The text after ``=`` in ``--set key=<text>`` for the Python value ``v``.

    A ``str`` is the CLI's text itself (not quoted): ``"auto"`` -> ``auto``.
    """
    if isinstance(v, str):
        return v
    return value(v)


def document(d: Mapping[str, Any]) -> str:
    """A TOML document with one ``key = <inline value>`` line per entry of ``d``."""
    if not isinstance(d, Mapping):
        raise TypeError(f"a scenario must be a dict, not {type(d).__name__}")
    lines = []
    for k, v in d.items():
        if v is None:
            raise TypeError(f"scenario key {k!r} is None: leave the key out instead")
        lines.append(f"{key(k)} = {value(v)}")
    return "\n".join(lines) + "\n"
