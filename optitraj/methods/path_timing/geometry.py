"""The geometric path of a ``path_min_time`` case: ``p(s)``, ``s`` in [0, 1], as polynomial pieces.

:class:`GeometricPath` has the interface TOPP-RA's paths have; :func:`spline_path` (TOPP-RA's
``SplineInterpolator``), :func:`bezier_path` and :func:`bspline_path` build it; its range per
joint (for the position limits) is found exactly (:func:`path_range`).
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline, PPoly

from ...extrema_kernel import COMPILED, _njit


class GeometricPath:
    """A piecewise-cubic path ``p(s)`` on ``[0, 1]`` with the interface TOPP-RA's paths have.

    Parameters
    ----------
    pp : scipy PPoly
        Cubic pieces (``pp.c`` shape (4, K, n), descending powers of ``s - x_k``).

    Notes
    -----
    ``__call__(s, order)``, ``dof``, ``path_interval`` and ``cspl`` are what toppra's
    algorithms and :func:`optitraj.certification.toppra_to_trajectory` read; no toppra class is
    subclassed here, so the core of the case stays importable without toppra.
    """

    def __init__(self, pp: PPoly) -> None:
        """``pp``: pieces of any degree on [0, 1] (cubic for splines and Bezier curves)."""
        c = np.asarray(pp.c, float)
        if c.ndim == 2:
            pp = PPoly(c[:, :, None], pp.x)
        self.cspl = pp
        self._d = [pp, pp.derivative(1), pp.derivative(2), pp.derivative(3)]
        self._c = [np.ascontiguousarray(d.c, float) for d in self._d]
        self._x = np.ascontiguousarray(pp.x, float)

    def __call__(self, s, order: int = 0) -> np.ndarray:
        if not COMPILED:
            return self._d[order](s)
        x = np.asarray(s, float)
        out = _ppoly_eval(self._c[order], self._x, np.ascontiguousarray(x.ravel()))
        return out.reshape(x.shape + (out.shape[1],))

    def eval(self, s) -> np.ndarray:  # the older toppra path interface (JointTorqueConstraint)
        return self._d[0](s)

    def evald(self, s) -> np.ndarray:
        return self._d[1](s)

    def evaldd(self, s) -> np.ndarray:
        return self._d[2](s)

    @property
    def dof(self) -> int:
        return int(self.cspl.c.shape[2])

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([self.cspl.x[0], self.cspl.x[-1]], float)

    @property
    def knots(self) -> np.ndarray:
        return np.asarray(self.cspl.x, float)

    def ascending(self) -> np.ndarray:
        """Coefficients (K, n, 4) in ascending powers of ``s - knot_k`` per piece."""
        return np.transpose(np.asarray(self.cspl.c, float)[::-1], (1, 2, 0))


@_njit
def _ppoly_eval(c, x, s):
    """scipy ``PPoly.__call__`` (extrapolating) of pieces ``c`` (K, P, n) on breaks ``x`` at
    points ``s`` (M,), compiled: the same interval rule and the same sum of ``c z`` terms with
    ``z = (s - x_i)^k`` as scipy's ``evaluate``, so the same values bit for bit, without its
    per-call overhead (~13 us; the planner evaluates the path ~10 times)."""
    K, P, n = c.shape
    out = np.empty((s.size, n))
    for m in range(s.size):
        v = s[m]
        if np.isnan(v):
            out[m, :] = np.nan
            continue
        i = np.searchsorted(x, v, side="right") - 1
        i = min(max(i, 0), P - 1)
        d = v - x[i]
        for j in range(n):
            res = 0.0
            z = 1.0
            for kp in range(K):
                res = res + c[K - kp - 1, i, j] * z
                if kp < K - 1:
                    z *= d
            out[m, j] = res
    return out


def spline_path(ss: np.ndarray, q: np.ndarray) -> GeometricPath:
    """The path TOPP-RA's ``SplineInterpolator(ss, q)`` builds (``CubicSpline``, not-a-knot)."""
    return GeometricPath(CubicSpline(ss, q))


def bezier_path(points: np.ndarray) -> GeometricPath:
    """One cubic Bezier with control points (4, n) as a single-piece path on [0, 1]."""
    P = np.asarray(points, float)
    # power basis: B(s) = P0 + 3(P1-P0) s + 3(P2-2P1+P0) s^2 + (P3-3P2+3P1-P0) s^3
    asc = np.stack([P[0], 3 * (P[1] - P[0]), 3 * (P[2] - 2 * P[1] + P[0]),
                    P[3] - 3 * P[2] + 3 * P[1] - P[0]])
    return GeometricPath(PPoly(asc[::-1][:, None, :], np.array([0.0, 1.0])))


def bspline_path(knots: np.ndarray, control: np.ndarray, degree: int) -> GeometricPath:
    """A clamped B-spline (knots (M,), control points (M-degree-1, n)) as a path on [0, 1].

    Exact: scipy's ``PPoly.from_spline`` gives the polynomial of every non-empty knot span; the
    spline parameter ``u`` in ``[knots[0], knots[-1]]`` maps to ``s = (u - u0) / (u1 - u0)``,
    so the coefficient of power ``m`` is multiplied by ``(u1 - u0)^m``.
    """
    from scipy.interpolate import BSpline

    t, c = np.asarray(knots, float), np.asarray(control, float)
    cols = [PPoly.from_spline(BSpline(t, c[:, j], degree)) for j in range(c.shape[1])]
    x = cols[0].x
    keep = np.flatnonzero((np.diff(x) > 0) & (x[:-1] >= t[0]) & (x[1:] <= t[-1]))
    L = t[-1] - t[0]
    coef = np.stack([pp.c[:, keep] for pp in cols], axis=2)  # (degree+1, K, n), descending
    coef = coef * (L ** np.arange(degree, -1, -1.0))[:, None, None]
    brk = (np.append(x[keep], x[keep[-1] + 1]) - t[0]) / L
    brk[0], brk[-1] = 0.0, 1.0
    return GeometricPath(PPoly(coef, brk))


def path_parameter(q: np.ndarray, how: str) -> np.ndarray:
    """Path positions of the waypoints in [0, 1]: normalized chord length, or equal steps."""
    if how == "uniform":
        return np.linspace(0.0, 1.0, q.shape[0])
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    return chord / chord[-1]


def path_range(p: GeometricPath) -> tuple[np.ndarray, np.ndarray]:
    """Min and max of the path per joint, (n,) each: each piece's values at its ends and at the
    real roots of its derivative inside it (closed form up to cubic pieces, all pieces and
    joints at once; scipy's PPoly roots for a path of higher degree)."""
    c = p.ascending()  # (K, n, d+1) in s - knot_k
    if c.shape[2] <= 4:
        return _cubic_piece_range(c, np.diff(p.knots)[:, None])
    return _ppoly_range(p.cspl)


def _cubic_piece_range(c: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Min and max per joint of pieces ``c`` (K, n, <= 4 ascending) on ``[0, h_k]`` (K, 1)."""
    c = np.concatenate([c, np.zeros(c.shape[:2] + (4 - c.shape[2],))], axis=2)
    a0, a1, a2, a3 = (c[..., i] for i in range(4))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # q' = a1 + 2 a2 x + 3 a3 x^2: stable quadratic roots, the linear root when a3 = 0
        disc = np.sqrt(np.maximum((2 * a2) ** 2 - 12 * a3 * a1, 0.0))
        qq = -0.5 * (2 * a2 + np.copysign(disc, a2))
        cand = [np.zeros_like(a0), np.broadcast_to(h, a0.shape), qq / (3 * a3), a1 / qq, -a1 / (2 * a2)]
    x = np.stack([np.where(np.isfinite(r) & (r >= 0) & (r <= h), r, 0.0) for r in cand])
    v = a0 + x * (a1 + x * (a2 + x * a3))
    return v.min(axis=(0, 1)), v.max(axis=(0, 1))


def _ppoly_range(pp: PPoly) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = [], []
    for j in range(pp.c.shape[2]):
        one = PPoly(pp.c[:, :, j], pp.x)
        cand = np.concatenate([pp.x, one.derivative().roots(extrapolate=False)])
        vals = one(cand[np.isfinite(cand)])
        lo.append(vals.min())
        hi.append(vals.max())
    return np.array(lo), np.array(hi)
