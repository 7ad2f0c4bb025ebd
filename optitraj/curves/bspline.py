"""Degree-k B-spline interpolation through timed key points (paper 001 eq. 8-17).

- Knot vector (eq. 8): clamped (``k + 1`` zeros and ones), interior knots at the normalized
  key-point parameters, from the time allocation (``u_i = t_i / T``) or from the accumulated
  chord length (:func:`chord_parameters`).
- Basis (eq. 9-12): de Boor-Cox recursion with derivatives (Piegl & Tiller A2.3), written in
  plain arithmetic on the knots so that it also runs on CasADi symbols (knots that depend on
  decision variables) as long as the knot span of each evaluation point is known.
- Collocation (eq. 13-17): ``C_N d = p`` with rows ``[p_0 .. p_n, w_s, w_e, a_s, a_e, j_s, j_e]``
  (positions at the key points, then the end derivatives the degree carries: ``k - 1`` of them,
  derivative orders ``1 .. (k-1)/2`` at both ends, in the parameter ``u``).
- Exact conversion to an optitraj :class:`~optitraj.trajectory.Trajectory` through scipy's
  ``PPoly.from_spline`` (one polynomial per knot span, in time ``t = u T``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..trajectory import Trajectory


def chord_parameters(points: np.ndarray) -> np.ndarray:
    """Accumulated chord-length parameters in [0, 1], shape (n+1,), of points (n+1, dim)."""
    p = np.asarray(points, float)
    d = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(d)])
    return s / s[-1]


def clamped_knots(params, k: int):
    """Clamped knot vector (eq. 8): ``[0]*(k+1) + params[1:-1] + [1]*(k+1)``.

    Parameters
    ----------
    params : sequence, length n+1
        Normalized, increasing key-point parameters with ``params[0] = 0``, ``params[-1] = 1``
        (numbers or CasADi expressions).
    k : int
        Degree.

    Returns
    -------
    list of length n + 2k + 1 (numbers or expressions).
    """
    inner = list(params[1:-1])
    return [0.0] * (k + 1) + inner + [1.0] * (k + 1)


def n_end_conditions(k: int) -> int:
    """Derivative orders fixed at each end: ``(k - 1) / 2`` (1 for cubic, 2 quintic, 3 septic)."""
    if k < 1 or k % 2 == 0:
        raise ValueError(f"degree must be odd and >= 1, got {k}")
    return (k - 1) // 2


def basis_derivatives(U, k: int, span: int, u, nder: int):
    """Non-zero basis functions and derivatives at ``u`` in knot span ``span`` (P&T A2.3).

    Parameters
    ----------
    U : sequence of knots (numbers or CasADi expressions)
    k : int
        Degree.
    span : int
        Index with ``U[span] <= u <= U[span+1]`` and ``U[span] < U[span+1]``.
    u : number or expression
    nder : int
        Highest derivative order (w.r.t. ``u``).

    Returns
    -------
    ders : list of nder+1 lists of k+1 values: ``ders[r][j] = d^r N_{span-k+j,k}/du^r (u)``.
    """
    left = [0.0] * (k + 1)
    right = [0.0] * (k + 1)
    ndu = [[0.0] * (k + 1) for _ in range(k + 1)]
    ndu[0][0] = 1.0 + 0.0 * u
    for j in range(1, k + 1):
        left[j] = u - U[span + 1 - j]
        right[j] = U[span + j] - u
        saved = 0.0
        for r in range(j):
            ndu[j][r] = right[r + 1] + left[j - r]       # lower triangle: knot differences
            temp = ndu[r][j - 1] / ndu[j][r]
            ndu[r][j] = saved + right[r + 1] * temp      # upper triangle: basis values
            saved = left[j - r] * temp
        ndu[j][j] = saved
    ders = [[0.0] * (k + 1) for _ in range(nder + 1)]
    for j in range(k + 1):
        ders[0][j] = ndu[j][k]
    for r in range(k + 1):
        s1, s2 = 0, 1
        a = [[0.0] * (k + 1) for _ in range(2)]
        a[0][0] = 1.0
        for q in range(1, nder + 1):
            d = 0.0
            rk, pk = r - q, k - q
            if r >= q:
                a[s2][0] = a[s1][0] / ndu[pk + 1][rk]
                d = a[s2][0] * ndu[rk][pk]
            j1 = 1 if rk >= -1 else -rk
            j2 = q - 1 if r - 1 <= pk else k - r
            for j in range(j1, j2 + 1):
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j]
                d = d + a[s2][j] * ndu[rk + j][pk]
            if r <= pk:
                a[s2][q] = -a[s1][q - 1] / ndu[pk + 1][r]
                d = d + a[s2][q] * ndu[r][pk]
            ders[q][r] = d
            s1, s2 = s2, s1
    fac = k
    for q in range(1, nder + 1):
        for j in range(k + 1):
            ders[q][j] = ders[q][j] * fac
        fac *= k - q
    return ders


def key_spans(n_segments: int, k: int) -> list[int]:
    """Knot span used to evaluate each of the n+1 key points (the last one from the left)."""
    return [k + min(i, n_segments - 1) for i in range(n_segments + 1)]


def collocation_rows(params, k: int):
    """Rows of ``C_N`` (eq. 13-15) as lists (numbers or CasADi expressions).

    Row order: positions at the ``n+1`` key points, then for ``r = 1 .. (k-1)/2`` the r-th
    u-derivative at the start and at the end (``w_s, w_e, a_s, a_e, j_s, j_e``).
    """
    n = len(params) - 1
    U = clamped_knots(params, k)
    m = n + k
    ne = n_end_conditions(k)
    rows_p, rows_d = [], []
    for i, span in enumerate(key_spans(n, k)):
        ders = basis_derivatives(U, k, span, params[i], ne if i in (0, n) else 0)
        full = [[0.0] * m for _ in range(len(ders))]
        for r in range(len(ders)):
            for j in range(k + 1):
                full[r][span - k + j] = ders[r][j]
        rows_p.append(full[0])
        if i == 0:
            start = full[1:]
        if i == n:
            end = full[1:]
    for r in range(ne):
        rows_d.append(start[r])
        rows_d.append(end[r])
    return rows_p + rows_d


def collocation_matrix(params, k: int) -> np.ndarray:
    """``C_N`` (n+k, n+k) for numeric parameters (see :func:`collocation_rows`)."""
    return np.array(collocation_rows([float(p) for p in params], k), dtype=float)


def rhs_vector(points: np.ndarray, k: int, end_derivatives=None) -> np.ndarray:
    """``p`` of eq. (15): key points then end derivatives (u-units; zero by default, eq. 16)."""
    pts = np.asarray(points, float)
    ne = n_end_conditions(k)
    extra = np.zeros((2 * ne, pts.shape[1]))
    if end_derivatives is not None:
        extra = np.asarray(end_derivatives, float).reshape(2 * ne, pts.shape[1])
    return np.vstack([pts, extra])


@dataclass(frozen=True)
class BSplineCurve:
    """A clamped B-spline ``p(t) = sum_i d_i N_{i,k}(t / T)`` (representation only).

    Attributes
    ----------
    knots : array, shape (n + 2k + 1,)
        Normalized knot vector in [0, 1].
    degree : int
    control : array, shape (n + k, dim)
        Control points ``d``.
    duration : float
        ``T``: the curve is traversed for ``t in [0, T]`` with ``u = t / T``.
    """

    knots: np.ndarray
    degree: int
    control: np.ndarray
    duration: float = 1.0

    def scipy(self):
        """scipy ``BSpline`` in time (knots scaled by the duration)."""
        from scipy.interpolate import BSpline

        return BSpline(np.asarray(self.knots) * self.duration, np.asarray(self.control),
                       self.degree, extrapolate=False)

    def __call__(self, t, order: int = 0) -> np.ndarray:
        """Position (or ``order``-th time derivative) at times ``t``, shape (N, dim)."""
        bs = self.scipy()
        return (bs.derivative(order) if order else bs)(np.clip(np.asarray(t, float), 0.0,
                                                                self.duration))

    def to_trajectory(self, joint_names: tuple[str, ...] = ()) -> Trajectory:
        """Exact piecewise-polynomial form (one piece per non-empty knot span)."""
        from scipy.interpolate import BSpline, PPoly

        # Why per column: PPoly.from_spline only takes 1-D coefficient arrays.
        t = np.asarray(self.knots) * self.duration
        cols = [PPoly.from_spline(BSpline(t, self.control[:, j], self.degree))
                for j in range(self.control.shape[1])]
        c = np.stack([pp.c for pp in cols], axis=-1)  # (K+1, S, dim)
        return Trajectory.from_ppoly(PPoly(c, cols[0].x), joint_names)


def interpolate(points, times, k: int, end_derivatives=None,
                params=None) -> tuple[BSplineCurve, np.ndarray]:
    """Degree-k B-spline through ``points`` at ``times`` with zero end derivatives (eq. 13-17).

    Parameters
    ----------
    points : array, shape (n+1, dim)
    times : array, shape (n+1,)
        Increasing key times, ``times[0] = 0``; the duration is ``times[-1]``.
    k : int
        Odd degree (3, 5, 7, ...).
    end_derivatives : array, shape (k-1, dim), optional
        ``[w_s, w_e, a_s, a_e, ...]`` as TIME derivatives (default zero, eq. 16).
    params : array, shape (n+1,), optional
        Normalized knot parameters (default ``times / T``, eq. 8); e.g. :func:`chord_parameters`.
        With parameters that are not proportional to time the curve is still traversed with
        ``u = t / T``, so it passes the points at ``T params`` instead of ``times``.

    Returns
    -------
    curve : BSplineCurve
    C_N : array, shape (n+k, n+k)
        The collocation matrix, so that ``C_N @ curve.control == p``.
    """
    t = np.asarray(times, float)
    T = float(t[-1])
    if t[0] != 0.0 or np.any(np.diff(t) <= 0):
        raise ValueError("times must start at 0 and strictly increase")
    u = t / T if params is None else np.asarray(params, float)
    C = collocation_matrix(u, k)
    ed = None
    if end_derivatives is not None:
        ne = n_end_conditions(k)
        ed = np.asarray(end_derivatives, float).copy()
        for r in range(ne):  # time -> u derivatives: d^r/du^r = T^r d^r/dt^r
            ed[2 * r: 2 * r + 2] *= T ** (r + 1)
    p = rhs_vector(points, k, ed)
    d = np.linalg.solve(C, p)
    return BSplineCurve(np.asarray(clamped_knots(u, k), float), k, d, T), C
