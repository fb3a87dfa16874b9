"""One manifest row's fields, read and checked.

Numbers, the order, the state, the weigh-in-motion axles and the deck temperature; every
problem is a :class:`ManifestError` naming the row."""

from __future__ import annotations

import math
from collections.abc import Mapping
from datetime import datetime
from typing import Any

from vbishm.errors import ParameterError
from vbishm.states import HEALTHY

UNKNOWN = "unknown"
"""State label of monitoring records: distances are charted, not scored against a truth."""


class ManifestError(ParameterError):
    """A manifest row, or the record it names, that cannot be ingested."""

    def __init__(self, where: str, problem: str):
        ValueError.__init__(self, f"{where}: {problem}")
        self.name, self.value, self.allowed = where, None, problem


def number(value: Any, where: str, name: str, positive: bool = True) -> float | None:
    """The field ``name`` as a finite number (``positive``: > 0); None where it is empty."""
    if value is None or str(value).strip() == "":
        return None
    try:
        x = float(value)
    except ValueError:
        raise ManifestError(where, f"{name} {value!r} is not a number") from None
    if not math.isfinite(x) or (positive and x <= 0):
        raise ManifestError(where, f"{name} {value!r} must be a finite number > 0")
    return x


def order(value: Any, where: str) -> tuple[str, float, str]:
    """(text, sort key, kind): a number, or an ISO 8601 time (key: POSIX seconds)."""
    text = str(value).strip()
    try:
        return text, float(text), "number"
    except ValueError:
        pass
    try:
        return text, datetime.fromisoformat(text.replace("Z", "+00:00")).timestamp(), "time"
    except ValueError:
        raise ManifestError(where, f"order {text!r} is neither a number nor an ISO 8601 time") from None


def state(text: str, where: str) -> tuple[str, float]:
    """The record's state: (case, severity); (healthy, 0) or (unknown, NaN)."""
    text = str(text).strip()
    if text in (HEALTHY, UNKNOWN):
        return text, 0.0 if text == HEALTHY else math.nan
    case, _, sev = text.partition("/")
    try:
        severity = float(sev)
    except ValueError:
        severity = math.nan
    if not case or not 0 < severity < 1 or case in (HEALTHY, UNKNOWN) or not case[0].isalpha():
        raise ManifestError(
            where,
            f"state {text!r} must be {HEALTHY!r}, {UNKNOWN!r} or <case>/<severity> with a case name "
            "starting with a letter and a severity in (0, 1), e.g. D1/0.3",
        )
    return case, severity


def axles(fields: Mapping[str, Any], where: str) -> tuple[tuple[float, ...] | None, tuple[float, ...] | None]:
    """The row's weigh-in-motion axle spacings (m) and loads (kN); None where the manifest has neither."""
    present = [k for k in ("axle_spacings", "axle_loads") if k in fields]
    if not present:
        return None, None
    if len(present) == 1:
        raise ManifestError(
            where, f"{present[0]} without {({'axle_spacings', 'axle_loads'} - set(present)).pop()}"
        )
    lists = []
    for key in ("axle_spacings", "axle_loads"):
        value = fields[key]
        text = " ".join(str(v) for v in value) if isinstance(value, list | tuple) else str(value or "")
        words = text.replace(";", " ").split()
        if not words:
            raise ManifestError(where, f"{key} missing: a manifest with axle columns needs them on every row")
        numbers = [number(w, where, key) for w in words]
        lists.append(tuple(numbers))
    spacings, loads = lists
    if len(loads) != len(spacings) + 1:
        raise ManifestError(
            where,
            f"{len(loads)} axle loads and {len(spacings)} spacings: a load per axle, one more than spacings",
        )
    return spacings, loads


TEMPERATURE_RANGE_C = (-60.0, 60.0)
"""°C: a deck temperature outside it is a unit or sign mistake (vbishm.simulation.environment's range)."""


def temperature(fields: Mapping[str, Any], where: str) -> float | None:
    """The row's measured deck temperature, °C; None where the manifest has no such column."""
    if "temperature" not in fields:
        return None
    value = fields["temperature"]
    t = number(value, where, "temperature", positive=False)
    if t is None:
        raise ManifestError(
            where, "temperature missing: a manifest with a temperature column needs it on every row"
        )
    lo, hi = TEMPERATURE_RANGE_C
    if not lo <= t <= hi:
        raise ManifestError(
            where, f"temperature {value!r} °C outside [{lo:g}, {hi:g}] (a unit or sign mistake?)"
        )
    return t
