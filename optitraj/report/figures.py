"""Drawers of the method-specific figures: ``kind -> drawer(path, **data)``.

A planner returns ``PlanOutput.artifacts["figures"] = {file name: Figure(kind, data)}``;
:func:`draw` looks the kind up here. Each drawer module registers its kinds with
:func:`drawer` and imports matplotlib only inside the drawing functions (``import optitraj``
stays free of matplotlib).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path

DRAWERS: dict[str, Callable[..., None]] = {}
#: report modules holding drawers (imported on first use)
DRAWER_MODULES = ("bezier", "bspline", "compliance", "control", "min_time", "mixing")


def drawer(kind: str):
    """Register a drawer for a figure kind."""
    def deco(fn):
        if kind in DRAWERS and DRAWERS[kind] is not fn:
            raise TypeError(f"figure kind {kind!r} registered twice")
        DRAWERS[kind] = fn
        return fn
    return deco


def draw(figure, path: str | Path) -> None:
    """Draw ``figure`` (an :class:`optitraj.planners.Figure`) into ``path``."""
    if not DRAWERS:
        for m in DRAWER_MODULES:
            importlib.import_module(f"{__package__}.{m}")
    try:
        fn = DRAWERS[figure.kind]
    except KeyError:
        raise KeyError(f"no drawer for figure kind {figure.kind!r}; known: {sorted(DRAWERS)}") from None
    fn(Path(path), **figure.data)


def mpl():
    """matplotlib.pyplot with the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
