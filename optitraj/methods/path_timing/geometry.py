"""The geometric path of a ``path_min_time`` case: ``p(s)``, ``s`` in [0, 1], as polynomial pieces.

:class:`GeometricPath` has the interface TOPP-RA's paths have; :func:`spline_path` (TOPP-RA's
``SplineInterpolator``), :func:`bezier_path` and :func:`bspline_path` build it; its range per
joint (for the position limits) is found exactly (:func:`path_range`).
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline, PPoly

from ...extrema_kernel import COMPILED, _njit, _njit_inline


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
        self._asc = np.ascontiguousarray(self.ascending())  # (what the compiled kernels read)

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
        for j in range(n):
            out[m, j] = piece_sum(c, x, v, j, i)
    return out


@_njit_inline
def piece_sum(c, x, v, j, i):
    """scipy's ``evaluate`` sum of piece ``i`` (already found) of ``c`` (K, P, n) at ``v``,
    joint ``j``: the ``c z`` terms with ``z = (v - x_i)^k``, in scipy's order (bit for bit)."""
    K = c.shape[0]
    d = v - x[i]
    res = 0.0
    z = 1.0
    for kp in range(K):
        res = res + c[K - kp - 1, i, j] * z
        if kp < K - 1:
            z *= d
    return res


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
        if COMPILED and c.shape[2] == 4:
            return _cubic_range_kernel(p._asc, np.diff(p.knots))
        return _cubic_piece_range(c, np.diff(p.knots)[:, None])
    return _ppoly_range(p.cspl)


@_njit
def _cubic_range_kernel(c, h):
    """:func:`_cubic_piece_range` of cubic pieces, compiled: the same candidates and the same
    expressions per piece and joint, so the same extreme values."""
    K, n = c.shape[0], c.shape[1]
    lo = np.full(n, np.inf)
    hi = np.full(n, -np.inf)
    cand = np.empty(5)
    for k in range(K):
        for j in range(n):
            a0, a1, a2, a3 = c[k, j, 0], c[k, j, 1], c[k, j, 2], c[k, j, 3]
            disc = np.sqrt(max((2 * a2) * (2 * a2) - 12 * a3 * a1, 0.0))
            qq = -0.5 * (2 * a2 + np.copysign(disc, a2))
            cand[0], cand[1], cand[2] = 0.0, h[k], qq / (3 * a3)
            cand[3], cand[4] = a1 / qq, -a1 / (2 * a2)
            for r in cand:
                x = r if np.isfinite(r) and r >= 0 and r <= h[k] else 0.0
                v = a0 + x * (a1 + x * (a2 + x * a3))
                lo[j] = min(lo[j], v)
                hi[j] = max(hi[j], v)
    return lo, hi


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


def compose_law(p: GeometricPath, law: np.ndarray, scale: np.ndarray | None = None) -> np.ndarray:
    """Coefficients (P, n, deg + 1) of ``p(s(t))`` for a law (P, d+1) whose pieces each start
    inside one path piece (ascending, local time), each divided by ``scale[k]`` when given.

    Compiled: :func:`optitraj.curves.composition.compose`'s expansion (the same products, added
    in the same order, so the same coefficients bit for bit), reading the path pieces in place
    and writing no intermediate trajectory; ``scale = lam ** arange(deg + 1)`` gives the
    slowed-down law ``s(t / lam)``'s coefficients as the division of the composed ones.
    """
    law = np.ascontiguousarray(law, dtype=float)
    deg = (p._asc.shape[2] - 1) * (law.shape[1] - 1)
    sc = np.ones(deg + 1) if scale is None else np.ascontiguousarray(scale, dtype=float)
    if p._asc.shape[2] == 4 and law.shape[1] == 3:  # a cubic path, the no-jerk law
        return _compose_cubic_quadratic(p._asc, p._x, law, sc, scale is not None)
    return _compose_kernel(p._asc, p._x, law, sc, scale is not None)


@_njit
def _compose_cubic_quadratic(c, knots, law, scale, divide):
    """:func:`_compose_kernel` for cubic pieces and a quadratic law, written out: the same
    products and sums in the same order (``w_m = sigma^m`` by ``_expand``'s convolutions,
    then ``0 + c_0 w_0 + c_1 w_1 + ...`` per coefficient), without loops of varying length."""
    P = law.shape[0]
    n = c.shape[1]
    out = np.empty((P, n, 7))
    last = knots.size - 2
    for p in range(P):
        seg = min(max(np.searchsorted(knots, law[p, 0], side="right") - 1, 0), last)
        s0, s1, s2 = law[p, 0] - knots[seg], law[p, 1], law[p, 2]
        a0, a1, a2 = 0.0 + 1.0 * s0, 0.0 + 1.0 * s1, 0.0 + 1.0 * s2  # w_1
        b0 = 0.0 + a0 * s0  # w_2 = w_1 * sigma
        b1 = 0.0 + a0 * s1 + a1 * s0
        b2 = 0.0 + a0 * s2 + a1 * s1 + a2 * s0
        b3 = 0.0 + a1 * s2 + a2 * s1
        b4 = 0.0 + a2 * s2
        d0 = 0.0 + b0 * s0  # w_3 = w_2 * sigma
        d1 = 0.0 + b0 * s1 + b1 * s0
        d2 = 0.0 + b0 * s2 + b1 * s1 + b2 * s0
        d3 = 0.0 + b1 * s2 + b2 * s1 + b3 * s0
        d4 = 0.0 + b2 * s2 + b3 * s1 + b4 * s0
        d5 = 0.0 + b3 * s2 + b4 * s1
        d6 = 0.0 + b4 * s2
        for j in range(n):
            c0, c1, c2, c3 = c[seg, j, 0], c[seg, j, 1], c[seg, j, 2], c[seg, j, 3]
            o = out[p, j]
            o[0] = 0.0 + c0 * 1.0 + c1 * a0 + c2 * b0 + c3 * d0
            o[1] = 0.0 + c1 * a1 + c2 * b1 + c3 * d1
            o[2] = 0.0 + c1 * a2 + c2 * b2 + c3 * d2
            o[3] = 0.0 + c2 * b3 + c3 * d3
            o[4] = 0.0 + c2 * b4 + c3 * d4
            o[5] = 0.0 + c3 * d5
            o[6] = 0.0 + c3 * d6
            if divide:
                for k in range(7):
                    o[k] /= scale[k]
    return out


@_njit
def _compose_kernel(c, knots, law, scale, divide):
    """:func:`compose_law` in one pass. Per piece, the powers ``sigma^m`` (``sigma = s - knot``)
    by the convolutions of ``composition._expand`` (the same products, in the same order), then
    each coefficient ``k`` of a joint as ``sum_m c_m [sigma^m]_k`` added in ascending ``m``
    from 0 -- ``_expand``'s sums, term for term, kept in a register."""
    P, ks = law.shape
    n, K = c.shape[1], c.shape[2]
    deg = (K - 1) * (ks - 1)
    out = np.empty((P, n, deg + 1))
    pw = np.zeros((K, deg + 1))
    sig = np.empty(ks)
    last = knots.size - 2
    for p in range(P):
        seg = min(max(np.searchsorted(knots, law[p, 0], side="right") - 1, 0), last)
        for k in range(ks):
            sig[k] = law[p, k]
        sig[0] -= knots[seg]
        pw[0, 0] = 1.0
        for m in range(1, K):
            length = (m - 1) * (ks - 1) + 1
            for k in range(length + ks - 1):
                pw[m, k] = 0.0
            for i in range(length):
                for k in range(ks):
                    pw[m, i + k] += pw[m - 1, i] * sig[k]
        for j in range(n):
            for k in range(deg + 1):
                acc = 0.0
                for m in range(K):
                    if k <= m * (ks - 1):
                        acc += c[seg, j, m] * pw[m, k]
                out[p, j, k] = acc / scale[k] if divide else acc
    return out
