"""optitraj: trajectory methods from the literature as real optimization problems, verified
exactly and compared with TOPP-RA and Ruckig.

Typical use::

    import optitraj as ot
    spec = ot.load_spec("problems/puma560_polynomial_joint.yaml")
    results = ot.solve(spec)              # list of SolveResult
    r = results[0]; r.status, r.certified, r.trajectory.sample(1.0, order=1)
"""

__version__ = "0.1.0"

import logging as _logging  # noqa: E402

# Why a NullHandler: a library logs, the application decides where it goes (``optitraj -v``)
_logging.getLogger("optitraj").addHandler(_logging.NullHandler())

from .errors import OptitrajError, SpecError, UserError  # noqa: E402
from .status import Status  # noqa: E402
from .trajectory import SampledTrajectory, Trajectory  # noqa: E402
from .trajectory_io import read_csv  # noqa: E402
from .verify import Limits, Verification, exact_peaks, verify  # noqa: E402

_LAZY = {
    "load_spec": ("optitraj.spec.loader", "load_spec"),
    "parse_spec": ("optitraj.spec.loader", "parse_spec"),
    "json_schema": ("optitraj.spec.loader", "json_schema"),
    "solve": ("optitraj.solving", "solve"),
    "solve_many": ("optitraj.many", "solve_many"),
    "solve_arrays": ("optitraj.many.arrays", "solve_arrays"),
    "SolveResult": ("optitraj.solving", "SolveResult"),
    "certify": ("optitraj.certification", "certify"),
    "PLANNERS": ("optitraj.planners", "load_planners"),
    "boundary_polynomial": ("optitraj.curves.polynomial", "boundary_polynomial"),
    "waypoint_polynomial": ("optitraj.curves.piecewise", "waypoint_polynomial"),
    "kappa_jerk": ("optitraj.metrics", "kappa_jerk"),
    "overshoot": ("optitraj.metrics", "overshoot"),
    "draw_figure": ("optitraj.report.figures", "draw"),
}


def __getattr__(name):
    # Why: keeps ``import optitraj`` fast (no pydantic/solver imports until needed).
    if name in _LAZY:
        import importlib

        mod, attr = _LAZY[name]
        value = getattr(importlib.import_module(mod), attr)
        if name == "PLANNERS":  # the registry, with every method and baseline loaded
            value = value()
        globals()[name] = value
        return value
    raise AttributeError(f"module 'optitraj' has no attribute {name!r}")


def __dir__():
    # Why: the lazy names are public too; dir() and tab completion should show them
    return sorted(set(globals()) | set(_LAZY))


__all__ = ["Limits", "OptitrajError", "SampledTrajectory", "SpecError", "Status", "Trajectory",
           "UserError", "Verification", "exact_peaks", "read_csv", "verify", *_LAZY]
