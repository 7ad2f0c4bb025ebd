"""TOPP-RA canonical linear constraints evaluated at collocation points inside every grid interval.

Shared by the joint-limit and the torque constraints of the no-jerk planner: both bound
quantities that are linear in ``(u, x) = (s'', s'^2)`` at the points ``s_i + theta ds_i`` of each
interval, written in terms of the stage's ``(u_i, x_i)`` (``x(s_i + sigma) = x_i + 2 sigma u_i``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np


def collocation_points(gridpoints: np.ndarray, thetas) -> Iterator[tuple[float, np.ndarray, np.ndarray]]:
    """Per theta: ``(theta, sigma (N, 1), s (N,))`` with ``sigma = theta ds_i`` and the point ``s``
    (the last stage has ``ds = 0``: its end point only)."""
    ds = np.append(np.diff(gridpoints), 0.0)
    for th in thetas:
        sig = (th * ds)[:, None]
        yield th, sig, np.minimum(gridpoints + sig[:, 0], gridpoints[-1])


def toppra_collocated(dof: int, params: Callable):
    """A toppra ``LinearConstraint`` (collocation discretization, identical stages) whose
    ``compute_constraint_params(path, gridpoints)`` is ``params(path, gridpoints)``."""
    from toppra.constraint import DiscretizationType, LinearConstraint

    class Collocated(LinearConstraint):
        def __init__(self) -> None:
            super().__init__()
            self.identical = True
            self.discretization_type = DiscretizationType.Collocation
            self.dof = dof

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            return params(path, gridpoints)

    return Collocated()
