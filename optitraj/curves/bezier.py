"""Cubic Bezier curves for real-time replanning (paper 004 §3.1) and their spherical twin (§3.2).

Position: from ``(P0, V0)`` to ``(P3, V1)`` the control points are ``P0, A = P0 + kA V0,
B = P3 - kB V1, P3`` (eq. 1 with ``kA = kB = k``). With ``X = P0 - 2A + B`` and
``Y = A - 2B + P3`` the second derivative is ``C''(mu) = 6((1-mu) X + mu Y)``, so the bending
energy (eq. 2) is exactly::

    J = int_0^1 C''.C'' dmu = 12 (|X|^2 + X.Y + |Y|^2)

and with ``D = P3 - P0``, for one k (derivation in docs/reproduction/004.md)::

    J(k) = 12 |D|^2 - 36 k D.(V0 + V1) + 36 k^2 (|V0|^2 + V0.V1 + |V1|^2)

whose minimizer ``k* = D.(V0+V1) / (2 (|V0|^2 + V0.V1 + |V1|^2))`` is eq. (3). With two handles
``J(kA, kB) = 12 (|D|^2 + g.k + k^T H k)``, ``g = -3 [D.V0, D.V1]``,
``H = [[3|V0|^2, 1.5 V0.V1], [1.5 V0.V1, 3|V1|^2]]`` (a convex quadratic: H is PSD).

Time: a cubic in ``mu`` composed with a polynomial time law ``mu(t)`` is a polynomial in ``t``,
so :func:`compose` returns an exact :class:`~optitraj.trajectory.Trajectory`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as npoly

from ..trajectory import Trajectory
from . import quaternion as qt


@dataclass(frozen=True)
class CubicBezier:
    """Cubic Bezier curve in R^d.

    Parameters
    ----------
    points : array, shape (4, d)
        Control points ``P0, P1, P2, P3``.
    """

    points: np.ndarray

    def __post_init__(self) -> None:
        p = np.array(self.points, dtype=float)
        if p.ndim != 2 or p.shape[0] != 4 or not np.all(np.isfinite(p)):
            raise ValueError("points must be a finite array of shape (4, d)")
        p.setflags(write=False)
        object.__setattr__(self, "points", p)

    @property
    def power_coeffs(self) -> np.ndarray:
        """Coefficients in ascending powers of mu, shape (4, d)."""
        p0, p1, p2, p3 = self.points
        return np.stack([p0, 3 * (p1 - p0), 3 * (p0 - 2 * p1 + p2), p3 - 3 * p2 + 3 * p1 - p0])

    def evaluate(self, mu, order: int = 0) -> np.ndarray:
        """C^(order)(mu), shape (len(mu), d)."""
        c = self.power_coeffs
        for _ in range(order):
            c = c[1:] * np.arange(1, c.shape[0])[:, None]
        mu = np.atleast_1d(np.asarray(mu, float))
        out = np.zeros((mu.size, c.shape[1]))
        for row in c[::-1]:
            out = out * mu[:, None] + row
        return out

    def bending_energy(self) -> float:
        """Exact ``J = int_0^1 C''(mu).C''(mu) dmu`` (eq. 2)."""
        p0, p1, p2, p3 = self.points
        X, Y = p0 - 2 * p1 + p2, p1 - 2 * p2 + p3
        return float(12.0 * (X @ X + X @ Y + Y @ Y))


def bending_quadratic(p0, p1, v0, v1) -> tuple[float, np.ndarray, np.ndarray]:
    """``J(kA, kB) = c + g.k + k^T H k`` for handles ``A = p0 + kA v0``, ``B = p1 - kB v1``.

    Returns
    -------
    c : float
    g : array, shape (2,)
    H : array, shape (2, 2)
        Symmetric positive semidefinite.
    """
    D = np.asarray(p1, float) - np.asarray(p0, float)
    v0, v1 = np.asarray(v0, float), np.asarray(v1, float)
    c = 12.0 * (D @ D)
    g = -36.0 * np.array([D @ v0, D @ v1])
    H = 12.0 * np.array([[3 * (v0 @ v0), 1.5 * (v0 @ v1)], [1.5 * (v0 @ v1), 3 * (v1 @ v1)]])
    return float(c), g, H


def bending_energy_k(p0, p1, v0, v1, k) -> float:
    """J for one handle parameter k (exact, via :func:`bending_quadratic`)."""
    c, g, H = bending_quadratic(p0, p1, v0, v1)
    kk = np.array([k, k], float)
    return float(c + g @ kk + kk @ H @ kk)


@dataclass(frozen=True)
class KChoice:
    """Result of the closed-form k (eq. 3) and its clamp (eq. 5)."""

    k: float
    k_raw: float | None  # None when eq. (3) is undefined (both end velocities zero)
    clamped: bool
    note: str = ""


def optimal_k(p0, p1, v0, v1, k_min: float) -> KChoice:
    """Closed-form minimizer of J(k) (eq. 3) clamped to ``k >= k_min`` (eq. 5).

    J(k) is a convex parabola, so the clamp is also the minimizer over ``k >= k_min``.
    """
    D = np.asarray(p1, float) - np.asarray(p0, float)
    v0, v1 = np.asarray(v0, float), np.asarray(v1, float)
    den = 2.0 * (v0 @ v0 + v0 @ v1 + v1 @ v1)
    if den <= 1e-300:
        return KChoice(k_min, None, True, "both end velocities are zero: J does not depend on "
                       f"k (eq. 3 is 0/0); k_min = {k_min:g} used")
    k = float(D @ (v0 + v1) / den)
    if k <= k_min:
        return KChoice(k_min, k, True, f"eq. (3) gives k = {k:.6g} <= k_min; clamped to "
                       f"k_min = {k_min:g} (eq. 5)")
    return KChoice(k, k, False)


def position_bezier(p0, p1, v0, v1, ka: float, kb: float | None = None) -> CubicBezier:
    """Control polygon of eq. (1): ``P0, P0 + kA V0, P3 - kB V1, P3`` (kB = kA by default)."""
    p0, p1, v0, v1 = (np.asarray(x, float) for x in (p0, p1, v0, v1))
    kb = ka if kb is None else kb
    return CubicBezier(np.stack([p0, p0 + ka * v0, p1 - kb * v1, p1]))


def compose(curve: CubicBezier, law: Trajectory, names: tuple[str, ...] = ()) -> Trajectory:
    """Exact ``C(mu(t))`` for a piecewise-polynomial time law ``mu(t)`` (1 joint).

    Returns
    -------
    Trajectory with the law's breaks, d joints, degree ``3 * deg(mu)``.
    """
    c = curve.power_coeffs  # (4, d)
    S, _, K1 = law.coeffs.shape
    out = np.zeros((S, c.shape[1], 3 * (K1 - 1) + 1))
    for s in range(S):
        m = law.coeffs[s, 0]
        powers = [np.array([1.0])]
        for _ in range(3):
            powers.append(npoly.polymul(powers[-1], m))
        for j in range(4):
            pj = powers[j]
            out[s, :, : pj.size] += c[j][:, None] * pj[None, :]
    return Trajectory(law.breaks, out, names)


# ------------------------------------------------------------------------- orientation
@dataclass(frozen=True)
class SphericalBezier:
    """Cubic spherical Bezier of unit quaternions, evaluated by de Casteljau with slerp.

    Parameters
    ----------
    points : array, shape (4, 4)
        Control orientations ``o_i, o_A, o_B, o_{i+1}``; each is put in the hemisphere of the
        previous one (same rotations, short arcs).

    Notes
    -----
    Eq. (7) prints ``o_i^{B0} o_A^{B1} o_B^{B2} o_{i+1}^{B3}`` with Bernstein exponents. Read
    literally (a product of powers of non-commuting quaternions) it depends on the frame and is
    not a Bezier curve; we read it, as ref. [18] (Shoemake) defines it, as the cubic Bezier on
    the unit sphere built by repeated slerp. It has the same ends and the same end tangents
    ``3 log(o_i^-1 o_A)`` and ``3 log(o_B^-1 o_{i+1})``.
    """

    points: np.ndarray

    def __post_init__(self) -> None:
        p = qt.normalize(np.array(self.points, dtype=float))
        if p.shape != (4, 4):
            raise ValueError("points must have shape (4, 4)")
        for i in range(1, 4):
            if p[i] @ p[i - 1] < 0:
                p[i] = -p[i]
        p.setflags(write=False)
        object.__setattr__(self, "points", p)

    def evaluate(self, mu) -> np.ndarray:
        """Unit quaternions, shape (len(mu), 4)."""
        mu = np.atleast_1d(np.asarray(mu, float))
        level = [np.broadcast_to(p, (mu.size, 4)) for p in self.points]
        while len(level) > 1:
            level = [qt.slerp(level[i], level[i + 1], mu) for i in range(len(level) - 1)]
        return level[0]

    def rate(self, mu, h: float = 1e-6) -> np.ndarray:
        """World angular velocity per unit mu, ``2 vec(dq/dmu ⊗ q*)``, shape (len(mu), 3).

        Central differences (one-sided second order at the ends), error O(h^2).
        """
        mu = np.atleast_1d(np.asarray(mu, float))
        lo = np.clip(mu - h, 0.0, 1.0)
        hi = np.clip(mu + h, 0.0, 1.0)
        q0 = self.evaluate(mu)
        ql, qh = self.evaluate(lo), self.evaluate(hi)
        ends = (hi - lo) < 1.5 * h
        dq = (qh - ql) / np.maximum(hi - lo, 1e-300)[:, None]
        if np.any(ends):  # one-sided 3-point formula at mu = 0 or 1
            sgn = np.where(mu[ends] < 0.5, 1.0, -1.0)
            m1 = self.evaluate(mu[ends] + sgn * h)
            m2 = self.evaluate(mu[ends] + 2 * sgn * h)
            dq[ends] = sgn[:, None] * (-3 * q0[ends] + 4 * m1 - m2) / (2 * h)
        return 2.0 * qt.mul(dq, qt.conj(q0))[:, 1:]


def deceleration_angle(omega: float, dec_max: float, jerk_max: float) -> float:
    """Angle (rad) to bring an angular speed ``omega`` to 0 with jerk-limited deceleration.

    Starting and ending at zero angular acceleration; with ``omega >= dec^2/jerk`` the
    deceleration profile is a trapezoid lasting ``omega/dec + dec/jerk``, else a triangle of
    peak ``sqrt(omega jerk)`` lasting ``2 sqrt(omega/jerk)``. The speed falls symmetrically
    about mid-stop, so the angle is ``omega * duration / 2``.
    """
    w = abs(float(omega))
    if w == 0.0:
        return 0.0
    if w / dec_max >= dec_max / jerk_max:  # (w >= dec^2 / jerk, without squaring dec)
        return 0.5 * w * (w / dec_max + dec_max / jerk_max)
    return w * math.sqrt(w / jerk_max)


def inner_orientations(o0, o1, w0, w1, phi0: float, phi1: float) -> tuple[np.ndarray, np.ndarray]:
    """``o_A``, ``o_B`` of eq. (6)/(8): ``o_i`` turned by ``phi0`` about ``z_i = w0/|w0|``, and
    ``o_{i+1}`` turned by ``-phi1`` about ``z_{i+1}`` (world axes; identity when ``w = 0``).

    Notes
    -----
    The printed ``o_A = o_{i,A} o_i o_{i,A}^{-1}`` (a conjugation) would rotate the AXIS of
    ``o_i`` and keep its angle; the text says "turning o_i around z_i by angle k w_i", which is
    the left product ``o_{i,A} ⊗ o_i`` with ``o_{i,A} = [cos(phi/2), sin(phi/2) z_i]``.
    """
    def turn(w, phi):
        w = np.asarray(w, float)
        n = np.linalg.norm(w)
        return np.array([1.0, 0, 0, 0]) if n == 0 or phi == 0 else qt.from_rotvec(w / n * phi)

    oa = qt.mul(turn(w0, phi0), o0)
    ob = qt.mul(turn(w1, -phi1), o1)
    return oa, ob


def boundary_feasible_k(p0, p1, v0, v1, amax, k_lo: float, margin: float = 0.8,
                        n: int = 400, span: float = 100.0) -> float | None:
    """Smallest k in ``[k_lo, span * k_lo]`` (geometric grid) for which the boundary
    accelerations can respect per-axis limits ``margin * amax``.

    At an end with velocity V the path rate is fixed (``1/(3k)``), so the acceleration there is
    ``C''/(9k^2) + t V/|V|`` with only ``t`` (the path acceleration) free: feasible iff the
    per-axis intervals for t intersect. Not in the paper (extension; ``k_floor: limits``).
    Returns None if no grid value works.
    """
    p0, p1, v0, v1 = (np.asarray(x, float) for x in (p0, p1, v0, v1))
    a = margin * np.broadcast_to(np.asarray(amax, float), (3,))
    ks = k_lo * np.geomspace(1.0, span, n)
    D = p1 - p0
    ok = np.ones(n, bool)
    for v, X in ((v0, D[None] - ks[:, None] * (2 * v0 + v1)),          # P0 - 2A + B
                 (v1, -D[None] + ks[:, None] * (v0 + 2 * v1))):         # A - 2B + P3
        nv = np.linalg.norm(v)
        if nv == 0:
            continue
        c = 6 * X / (9 * ks[:, None] ** 2)
        u = v / nv
        lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
        for i in range(3):
            if abs(u[i]) < 1e-12:
                ok &= np.abs(c[:, i]) <= a[i]
                continue
            t1, t2 = (-a[i] - c[:, i]) / u[i], (a[i] - c[:, i]) / u[i]
            lo, hi = np.maximum(lo, np.minimum(t1, t2)), np.minimum(hi, np.maximum(t1, t2))
        ok &= lo <= hi
    idx = np.nonzero(ok)[0]
    return float(ks[idx[0]]) if idx.size else None
