"""Drawers of the method-specific figures: ``kind -> drawer(path, **data)``.

A planner returns ``PlanOutput.artifacts["figures"] = {file name: Figure(kind, data)}``;
:func:`draw` looks the kind up here. Each drawer module registers its kinds with
:func:`drawer` and imports matplotlib only inside the drawing functions (``import optitraj``
stays free of matplotlib).

Registration by discovery: on the first :func:`draw`, every module of ``optitraj.report`` is
imported once (as :func:`optitraj.planners.load_planners` does for the methods), so a new
family's drawers are a new module here and no list is edited.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from pathlib import Path

DRAWERS: dict[str, Callable[..., None]] = {}
_LOADED: list[bool] = []


def drawer(kind: str):
    """Register a drawer for a figure kind."""
    def deco(fn):
        if kind in DRAWERS and DRAWERS[kind] is not fn:
            raise TypeError(f"figure kind {kind!r} registered twice")
        DRAWERS[kind] = fn
        return fn
    return deco


def load_drawers() -> dict[str, Callable[..., None]]:
    """Import every module of the report package once (registering its drawers); return
    :data:`DRAWERS`."""
    if not _LOADED:
        pkg = importlib.import_module(__package__)
        for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
            if not info.name.startswith("_"):
                importlib.import_module(f"{__package__}.{info.name}")
        _LOADED.append(True)
    return DRAWERS


def draw(figure, path: str | Path) -> None:
    """Draw ``figure`` (an :class:`optitraj.planners.Figure`) into ``path``."""
    load_drawers()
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
