"""Plausibility checks of valid specs: warnings, not errors (the spec is still solved).

``units: deg`` with values that are plainly radians (every position within one turn in rad and
rate limits like 2.0) is the classic silent mistake: the motion then spans a few degrees and
the limits are 57 times tighter than meant.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

from ..errors import SpecWarning

#: fields holding positions (or position rows / boundary states) in the case's units
POSITION_FIELDS = ("positions", "start", "end", "points", "q_start", "q_end")
RATE_LIMITS = ("velocity", "acceleration")


def _numbers(x: Any) -> list[float]:
    if isinstance(x, bool):
        return []
    if isinstance(x, (int, float)):
        return [float(x)] if math.isfinite(x) else []
    if isinstance(x, (list, tuple)):
        return [v for item in x for v in _numbers(item)]
    return []


def radians_in_degrees(item: dict) -> str | None:
    """Why a ``units: deg`` case looks like radians, or None."""
    if item.get("units") != "deg":
        return None
    pos = [v for f in POSITION_FIELDS for v in _numbers(item.get(f))]
    limits = item.get("limits") if isinstance(item.get("limits"), dict) else {}
    rates = [v for f in RATE_LIMITS for v in _numbers(limits.get(f))]
    if not pos or not any(pos) or not rates:
        return None
    if max(abs(v) for v in pos) < 2 * math.pi and max(rates) <= 10.0:
        return (f"units: deg, but every position is within ±2π ({max(abs(v) for v in pos):.3g} at "
                f"most) and the rate limits are at most {max(rates):g} deg/s(²): these look like "
                "radians (write units: rad, or give the values in degrees)")
    return None


def warn_implausible(item: dict, where: str, source: str) -> None:
    """Emit a :class:`~optitraj.errors.SpecWarning` for each plausibility problem of a case."""
    why = radians_in_degrees(item)
    if why:
        warnings.warn(SpecWarning(f"{source}: {where}: {why}"), stacklevel=3)
