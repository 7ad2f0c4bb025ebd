"""TOPP-RA canonical linear constraints evaluated at collocation points inside every grid interval.

Shared by the joint-limit and the torque constraints of the no-jerk planner: both bound
quantities that are linear in ``(u, x) = (s'', s'^2)`` at the points ``s_i + theta ds_i`` of each
interval, written in terms of the stage's ``(u_i, x_i)`` (``x(s_i + sigma) = x_i + 2 sigma u_i``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np

from ...extrema_kernel import COMPILED, _njit
from .geometry import piece_sum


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
                    torque=None, stations=None):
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
    stations : optional, :func:`station_derivatives` of the same path, grid and thetas (they
        do not depend on the limits: a caller that re-solves reuses them)

    Returns
    -------
    a, b, lo, hi : arrays, shape (N, m)
        ``m = n T`` acceleration rows, ``n (T - 1)`` velocity rows (``lo = -inf``), and
        ``n T`` torque rows with a torque limit.
    xmax : array, shape (N,)
        The velocity bound at each stage's own grid point (``theta = 0``), ``x <= xmax``.

    Notes
    -----
    Without torque and with numba, the rows are written by one compiled pass
    (:func:`_kinematic_rows`: the same expressions, the same rows bit for bit), and ``lo``,
    ``hi`` (the same in every stage) are read-only views of one row each. Why: at 40 waypoints
    four written (N, m) arrays are 2.2 MB, more than the L2 cache; the reachability pass reads
    them twice. The array version :func:`collocated_rows_numpy` is the reference and the torque
    path.
    """
    th = np.asarray(thetas, float)
    if not COMPILED or torque is not None or th[0] != 0 or not hasattr(path, "_c"):
        return collocated_rows_numpy(path, gridpoints, vmax, amax, thetas, torque)
    if stations is None:
        stations = station_derivatives(path, gridpoints, th)
    vm, am = (np.ascontiguousarray(v, dtype=float) for v in (vmax, amax))
    a, b, lo, hi, xmax = _kinematic_rows(stations[0], stations[1], np.diff(gridpoints), th, vm, am)
    return a, b, np.broadcast_to(lo, a.shape), np.broadcast_to(hi, a.shape), xmax


def station_derivatives(path, gridpoints: np.ndarray, thetas):
    """First and second path derivatives (N, T, n) at the collocation points
    ``s_i + theta ds_i`` (clipped to the last grid point), and the third (N, n) at ``s_i``:
    what the rows and the grid law's peaks read.

    Compiled for a :class:`.geometry.GeometricPath`: the same points, the same piece rule
    and the same sums as its ``__call__``, so the same values bit for bit.
    """
    th = np.asarray(thetas, float)
    g = np.ascontiguousarray(gridpoints, dtype=float)
    if COMPILED and hasattr(path, "_c"):
        return _stations(path._c[1], path._c[2], path._c[3], path._x, g, th)
    ds = np.diff(g)
    N, T, n = ds.size, th.size, path.dof
    s = np.minimum(g[:-1, None] + (2 * (ds[:, None] * th[None, :])) / 2, g[-1]).ravel()
    return path(s, 1).reshape(N, T, n), path(s, 2).reshape(N, T, n), path(g[:-1], 3)


@_njit
def _stations(c1, c2, c3, x, g, th):
    """:func:`station_derivatives` in one compiled pass (pieces ``c1, c2, c3`` of ``p', p'',
    p'''`` on breaks ``x``, scipy's layout)."""
    N, T, P, n = g.size - 1, th.size, c1.shape[1], c1.shape[2]
    ps = np.empty((N, T, n))
    pss = np.empty((N, T, n))
    p3 = np.empty((N, n))
    end = g[N]
    cubic = c1.shape[0] == 3 and c2.shape[0] == 2
    for i in range(N):
        ds = g[i + 1] - g[i]
        for t in range(T):
            v = min(g[i] + (2.0 * (ds * th[t])) / 2.0, end)
            k = min(max(np.searchsorted(x, v, side="right") - 1, 0), P - 1)
            if cubic:  # the same sums written out (z = 1, 1 d, 1 d d)
                d = v - x[k]
                z2 = 1.0 * d * d
                for j in range(n):
                    ps[i, t, j] = 0.0 + c1[2, k, j] * 1.0 + c1[1, k, j] * d + c1[0, k, j] * z2
                    pss[i, t, j] = 0.0 + c2[1, k, j] * 1.0 + c2[0, k, j] * d
                continue
            for j in range(n):
                ps[i, t, j] = piece_sum(c1, x, v, j, k)
                pss[i, t, j] = piece_sum(c2, x, v, j, k)
        k = min(max(np.searchsorted(x, g[i], side="right") - 1, 0), P - 1)
        for j in range(n):
            p3[i, j] = piece_sum(c3, x, g[i], j, k)
    return ps, pss, p3


@_njit
def _kinematic_rows(ps, pss, ds, th, vmax, amax):
    """The rows of :func:`collocated_rows_numpy` without torque (``th[0] == 0``) in one pass:
    the acceleration row of point ``t``, joint ``j`` in column ``t n + j``, then the velocity
    rows of the points ``t >= 1``; ``lo``, ``hi`` (m,): one stage's (they are every stage's)."""
    N, T, n = ps.shape
    m = n * T + n * (T - 1)
    a = np.empty((N, m))
    b = np.empty((N, m))
    lo = np.empty(m)
    hi = np.empty(m)
    xmax = np.empty(N)
    v2 = vmax * vmax
    for t in range(T):
        for j in range(n):
            lo[t * n + j], hi[t * n + j] = -amax[j], amax[j]
            if t > 0:
                lo[n * T + (t - 1) * n + j], hi[n * T + (t - 1) * n + j] = -np.inf, v2[j]
    for i in range(N):
        for t in range(T):
            sg = 2.0 * (ds[i] * th[t])
            for j in range(n):
                p1, p2 = ps[i, t, j], pss[i, t, j]
                c = t * n + j
                a[i, c] = p1 + sg * p2
                b[i, c] = p2
                if t > 0:
                    q = p1 * p1
                    c = n * T + (t - 1) * n + j
                    a[i, c] = sg * q
                    b[i, c] = q
        r = np.inf
        for j in range(n):
            p0 = abs(ps[i, 0, j])
            if p0 > 1e-150:
                r = min(r, v2[j] / (p0 * p0))
        xmax[i] = min(r, 1e300)
    return a, b, lo, hi, xmax


def collocated_rows_numpy(path, gridpoints: np.ndarray, vmax: np.ndarray, amax: np.ndarray,
                          thetas, torque=None):
    """:func:`collocated_rows` by arrays: the reference, and the torque rows."""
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
