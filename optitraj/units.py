"""SI units of results, per joint: what every CSV column, table cell and plot axis is in.

Inputs may be in deg or mm (a case's ``units``); results are always SI, so a joint's unit is
``rad`` (revolute: rad, deg) or ``m`` (prismatic / Cartesian: m, mm), and its derivatives add
``/s``, ``/s^2``, ``/s^3``. ``SI`` stands for a unit nobody declared.
"""

from __future__ import annotations

from collections.abc import Sequence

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

