"""SI units of results, per joint: what every CSV column, table cell and plot axis is in.

Inputs may be in deg or mm (a case's ``units``); results are always SI, so a joint's unit is
``rad`` (revolute: rad, deg) or ``m`` (prismatic / Cartesian: m, mm), and its derivatives add
``/s``, ``/s^2``, ``/s^3``. ``SI`` stands for a unit nobody declared.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

SI_OF = {"rad": "rad", "deg": "rad", "m": "m", "mm": "m"}
#: unit suffix of the time derivative of order k (0..3)
SUFFIX = ("", "/s", "/s^2", "/s^3")
UNKNOWN = "SI"


def si_units(declared, n: int) -> tuple[str, ...]:
    """SI unit of each of ``n`` joints from a declared unit (one for all, or one per joint).

    Parameters
    ----------
    declared : str, sequence of str or None
        Input units (``rad``, ``deg``, ``m``, ``mm``) or SI units; None when unknown.
    n : int
    """
    if declared is None or n == 0:
        return (UNKNOWN,) * n
    if isinstance(declared, str):
        declared = [declared] * n
    declared = list(declared)
    if len(declared) != n:
        return (UNKNOWN,) * n
    return tuple(SI_OF.get(u, UNKNOWN) for u in declared)


def unit(base: str, order: int) -> str:
    """Unit of the order-``order`` derivative of a quantity in ``base`` (e.g. ``rad/s^2``)."""
    return f"{base}{SUFFIX[order]}"


def by_unit(values: Sequence[float], units: Sequence[str]) -> dict[str, float]:
    """Largest value per unit (Why: a maximum over a rad joint and an m joint means nothing)."""
    out: dict[str, float] = {}
    for v, u in zip(values, units):
        out[u] = max(out.get(u, float("-inf")), float(v))
    return out


def with_units(per_unit: dict[str, float] | None, order: int, fmt=lambda x: f"{x:.5g}") -> str:
    """``'0.8156 rad/s'`` or, for mixed units, ``'0.8156 rad/s, 0.31 m/s'`` ('–' if none)."""
    if not per_unit:
        return "–"
    return ", ".join(f"{fmt(v)} {unit(u, order)}" for u, v in per_unit.items())


def peak_text(metrics: dict, quantity: str, order: int, nd: int = 5) -> str:
    """A result's largest peak of ``quantity`` with its unit (per unit when joints differ)."""
    per = metrics.get(f"max_peak_{quantity}_by_unit")
    if per:
        return with_units(per, order, lambda x: f"{x:.{nd}g}")
    v = metrics.get(f"max_peak_{quantity}")  # records written before units were recorded
    return "–" if v is None else f"{v:.{nd}g}"


KAPPA_DEFINITION = ("κ_jerk = sqrt((1/n) Σ_i ∫ j_i(t)² dt) over the n joints (paper 001 eq. 18), "
                    "in (joint unit)/s^2.5; lower is smoother.")


def kappa_text(metrics: dict, units, nd: int = 4) -> str:
    """kappa_jerk with its unit (``u/s^2.5``; no unit when the joints' units differ)."""
    k = metrics.get("kappa_jerk")
    if k is None:
        return "–"
    us = set(units or ())
    return f"{k:.{nd}g} {us.pop()}/s^2.5" if len(us) == 1 and UNKNOWN not in us else f"{k:.{nd}g}"



# --- units written in CSV headers (``q_a[deg]``, ``qd_a[deg/s]``, ``t[s]``) -----------------

#: SI scale of each position unit a header may name, and the SI unit it converts to
INPUT_UNITS = {"rad": (1.0, "rad"), "deg": (math.pi / 180.0, "rad"),
               "m": (1.0, "m"), "mm": (1e-3, "m"), "si": (1.0, UNKNOWN)}
TIME_UNITS = {"s": 1.0, "ms": 1e-3}
_POWER = re.compile(r"^(?P<base>[a-z]+)(?:/s(?P<pow>\^?[1-3]|\*\*[1-3]|[²³])?)?$")


@dataclass(frozen=True)
class ColumnUnit:
    """A unit read from a CSV header: ``deg/s^2`` is ``base='deg'``, ``order=2``.

    Attributes
    ----------
    base : str
        Position unit (``rad``, ``deg``, ``m``, ``mm``).
    order : int
        Time-derivative order, 0..3.
    scale : float
        Factor to SI (``deg/s`` -> ``pi/180``; time is always seconds after conversion).
    """

    base: str
    order: int
    scale: float

    @property
    def si(self) -> str:
        """The SI unit of the converted values (``rad/s^2``)."""
        return unit(INPUT_UNITS[self.base][1], self.order)

    @property
    def kind(self) -> str | None:
        """``angle`` (rad, deg), ``length`` (m, mm) or None (``SI``: not declared)."""
        si = INPUT_UNITS[self.base][1]
        return {"rad": "angle", "m": "length"}.get(si)

    @property
    def text(self) -> str:
        """The unit, normalised (``deg/s^2``)."""
        return unit(self.base if self.base != "si" else UNKNOWN, self.order)


def parse_unit(text: str) -> ColumnUnit:
    """Read a header unit: ``deg``, ``rad/s``, ``mm/s^2`` (also ``s2``, ``s**2``, ``s²``).

    Raises
    ------
    ValueError
        An unknown unit (the message lists the known ones).
    """
    norm = text.strip().replace(" ", "").lower()
    m = _POWER.match(norm)
    if m and m.group("base") in INPUT_UNITS:
        p = m.group("pow")
        order = 0 if "/s" not in norm else (1 if p is None else
                                            int({"²": "2", "³": "3"}.get(p, p.lstrip("^*"))))
        return ColumnUnit(m.group("base"), order, INPUT_UNITS[m.group("base")][0])
    raise ValueError(f"unknown unit [{text}] (known: {', '.join(list(INPUT_UNITS)[:4])} and their "
                     "derivatives, e.g. [deg/s], [mm/s^2])")


def in_user_unit(value: float, si_base: str, user_base: str | None, order: int,
                 nd: int = 6) -> str:
    """``'0.7069 rad/s'``, or ``'0.7069 rad/s (40.5 deg/s)'`` when the user wrote deg/mm."""
    text = f"{value:.{nd}g} {unit(si_base, order)}"
    if user_base and user_base in INPUT_UNITS and INPUT_UNITS[user_base][1] == si_base \
            and user_base != si_base:
        text += f" ({value / INPUT_UNITS[user_base][0]:.{nd}g} {unit(user_base, order)})"
    return text
