"""Paper formulations and baselines; importing this package registers every case kind and
planner.

Why auto-discovery: each formulation (and each baseline in ``optitraj.baselines``) registers
itself on import, so adding a method means adding one module -- no central list to edit.
"""

import importlib
import pkgutil

from .base import DEFAULT_PLANNER, PLANNERS, Planner, PlanOutput, planner, register_planner


def _import_all(package: str, path) -> None:
    for info in sorted(pkgutil.iter_modules(path), key=lambda m: m.name):
        if not info.name.startswith("_") and info.name != "base":
            importlib.import_module(f"{package}.{info.name}")


_import_all(__name__, __path__)
from .. import baselines as _baselines  # noqa: E402

_import_all(_baselines.__name__, _baselines.__path__)

__all__ = ["DEFAULT_PLANNER", "PLANNERS", "PlanOutput", "Planner", "planner", "register_planner"]
