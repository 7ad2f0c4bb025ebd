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


def collocated_rows(path, gridpoints: np.ndarray, vmax: np.ndarray, amax: np.ndarray, thetas,
                    torque=None):
    """The rows of :func:`.topp.collocated_constraint` (and of
    :func:`.dynamics.collocated_torque_constraint` with ``torque = (model, tmax)``) for the
    stages ``0..N-1``, all at once, two-sided: ``lo <= a u + b x <= hi``.

    Parameters
    ----------
    path : GeometricPath
    gridpoints : array, shape (N + 1,)
    vmax, amax : arrays, shape (n,)
    thetas : sequence of T fractions of each interval (0 first: its velocity is the bound ``xmax``)
    torque : optional ``(model, tmax (n,))``

    Returns
    -------
    a, b, lo, hi : arrays, shape (N, m)
        ``m = n T`` acceleration rows, ``n (T - 1)`` velocity rows (``lo = -inf``), and
        ``n T`` torque rows with a torque limit.
    xmax : array, shape (N,)
        The velocity bound at each stage's own grid point (``theta = 0``), ``x <= xmax``.
    """
    ds = np.diff(gridpoints)
    N, n, T = ds.size, vmax.size, len(thetas)
    th = np.asarray(thetas, float)
    sg = 2 * (ds[:, None] * th[None, :])[:, :, None]  # (N, T, 1): 2 sigma per point
    s = np.minimum(gridpoints[:-1, None] + sg[:, :, 0] / 2, gridpoints[-1]).ravel()
    ps = path(s, 1).reshape(N, T, n)  # stage-major: every block below is a free reshape
    pss = path(s, 2).reshape(N, T, n)
    v = th > 0  # theta = 0 is the bound on x below
    p2 = ps[:, v] ** 2
    a = [ps + sg * pss, sg[:, v] * p2]
    b = [pss, p2]
    lo = [np.broadcast_to(-amax, (N, T, n)), np.full(p2.shape, -np.inf)]
    hi = [np.broadcast_to(amax, (N, T, n)), np.broadcast_to(vmax**2, p2.shape)]
    if torque is not None:
        model, tmax = torque
        A, B, C = (x.reshape(N, T, n) for x in model.path_coefficients(
            path(s), ps.reshape(-1, n), pss.reshape(-1, n)))
        a.append(A + sg * B)
        b.append(B)
        lo.append(-tmax - C)
        hi.append(tmax - C)
    p0 = np.abs(ps[:, 0]) if th[0] == 0 else np.abs(path(gridpoints[:-1], 1))
    ratio = np.divide(vmax**2, p0**2, out=np.full(p0.shape, np.inf), where=p0 > 1e-150)
    xmax = np.minimum(np.min(ratio, axis=1), 1e300)
    return (*(np.concatenate([x.reshape(N, -1) for x in blk], axis=1) for blk in (a, b, lo, hi)),
            xmax)
