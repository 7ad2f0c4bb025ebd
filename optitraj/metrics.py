"""Metrics computed from a trajectory (exactly for piecewise polynomials).

- ``kappa_jerk = sqrt((1/n) sum_i int j_i(t)^2 dt)`` (paper 001 eq. 18): exact polynomial
  integration per segment for a ``Trajectory``; trapezoidal rule over the samples otherwise.
- overshoot: per motion segment (between consecutive ``breaks``: the waypoints), travel beyond
  the segment's end value in the direction of motion and travel back past its start value, as
  a percentage of the segment's displacement; and whether each joint moves monotonically (no
  velocity sign reversal) on each segment. Segments may span many polynomial pieces.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .extrema import _falling
from .extrema_kernel import COMPILED, _njit, evaluate_at, writable
from .trajectory import SampledTrajectory, Trajectory
from .verify import evaluate, extrema, piece_extrema


def _sampled_square_integral(traj: SampledTrajectory, order: int) -> np.ndarray:
    """Per joint ``int (d^order q / dt^order)^2 dt`` over the samples (trapezoidal rule)."""
    x = traj.sample(traj.t, order)
    return np.trapezoid(x**2, traj.t, axis=0)


def square_integrals(traj: Trajectory | SampledTrajectory) -> tuple[np.ndarray, np.ndarray]:
    """Per joint ``int a^2 dt`` and ``int j^2 dt`` in one pass, each shape (n,)."""
    if isinstance(traj, Trajectory):
        out = np.zeros((2, traj.n_joints))
        _square_integrals(writable(traj.coeffs), writable(traj.durations), out)
        return out[0], out[1]
    return _sampled_square_integral(traj, 2), _sampled_square_integral(traj, 3)


@_njit
def _square_integrals(c, h, out):
    """``out[m - 2, j] += int_0^h (d^m p / dt^m)^2 dt`` for m = 2, 3 over every piece: with
    ``d`` the derivative's coefficients, the integral is the quadratic form
    ``sum_ik d_i d_k h^(i+k+1) / (i+k+1)``, summed over its upper triangle (half the products).

    Why compiled: on thousands of pieces the array form spends more in temporaries than in
    arithmetic (~3 ms at 1,500 pieces x 7 joints, about the whole certificate). Why the
    triangle and the joints in the inner loop: 180 -> 78 us on the 450 degree-6 pieces of a
    10-waypoint no-jerk path law (~15 % of its solve outside the planner); the same sums up
    to round-off (2e-16 relative)."""
    S, n, K = c.shape
    fall = np.ones((2, K))  # (i + m)! / i! for m = 2, 3 (exact small integers)
    for mi in range(2):
        for i in range(K):
            for r in range(mi + 2):
                fall[mi, i] *= i + mi + 2 - r
    hp = np.zeros(2 * K)  # h^(p+1) / (p+1) of the piece
    d = np.zeros((n, K))
    acc = np.zeros((2, n))
    for s in range(S):
        x = h[s]
        for p in range(2 * K):
            hp[p] = x / (p + 1)
            x *= h[s]
        for m in (2, 3):
            if K <= m:
                continue
            L = K - m
            for j in range(n):
                for i in range(L):
                    d[j, i] = c[s, j, i + m] * fall[m - 2, i]
            for j in range(n):
                a = 0.0
                for i in range(L):
                    t = d[j, i] * hp[2 * i]
                    for k in range(i + 1, L):
                        t += 2.0 * d[j, k] * hp[i + k]
                    a += d[j, i] * t
                acc[m - 2, j] += a
    for m in range(2):
        for j in range(n):
            out[m, j] += acc[m, j]


def jerk_integral(traj: Trajectory | SampledTrajectory) -> np.ndarray:
    """Per joint ``int j(t)^2 dt`` over the whole trajectory, shape (n,)."""
    return square_integrals(traj)[1]


def kappa_jerk(traj: Trajectory | SampledTrajectory) -> float:
    """Paper 001 eq. (18): sqrt of the joint-averaged integral of squared jerk."""
    return float(np.sqrt(np.mean(jerk_integral(traj))))


def acceleration_energy(traj: Trajectory | SampledTrajectory) -> np.ndarray:
    """Per joint ``int a(t)^2 dt`` (energy proxy without a dynamic model)."""
    return square_integrals(traj)[0]


@dataclass(frozen=True)
class Overshoot:
    """Overshoot per joint (worst segment): percent of the displacement, and monotonicity."""

    percent: np.ndarray      # (n,) travel beyond target (or behind start), % of |displacement|
    absolute: np.ndarray     # (n,) same in joint units
    monotone: np.ndarray     # (n,) bool, no reversal on any segment

    def to_dict(self) -> dict[str, Any]:
        return {"overshoot_percent": self.percent.tolist(),
                "overshoot_abs": self.absolute.tolist(),
                "monotone": [bool(m) for m in self.monotone]}


def overshoot(traj: Trajectory | SampledTrajectory, breaks=None, rtol: float = 1e-9) -> Overshoot:
    """Overshoot of each joint on each segment between consecutive ``breaks``.

    For a ``Trajectory`` the segments default to its own polynomial pieces and the extrema are
    exact; for a sampled one, ``breaks`` defaults to the start and end (one motion).
    A joint with zero displacement on a segment counts its whole excursion as overshoot
    (absolute only; percent is reported as inf if it moves at all).
    """
    if breaks is None:
        breaks = traj.breaks if isinstance(traj, Trajectory) else np.array([traj.t0, traj.tf])
    breaks = np.asarray(breaks, dtype=float)
    two = breaks.size == 2 and breaks[0] <= breaks[1]  # (start and end: min and max, no reduction)
    lo, hi = (breaks[0], breaks[1]) if two else (breaks.min(), breaks.max())
    exact = isinstance(traj, Trajectory) and traj.t0 <= lo and hi <= traj.tf
    if exact:  # (position, order 0: straight to evaluate()'s kernel, without its argument tests)
        zero = np.zeros(breaks.size, np.int64)
        ends = evaluate_at(traj.coeffs, traj.breaks, breaks, zero, _falling(traj.coeffs.shape[-1])) \
            if COMPILED and breaks.size else None
        ends = evaluate(traj, breaks, zero) if ends is None else ends
    else:
        ends = traj.sample(breaks, 0)
    seg = _piece_groups(traj, breaks) if exact else None
    if seg is not None:  # the motion segments are runs of whole pieces: the kept extrema,
        vmin, _, vmax, _ = piece_extrema(traj)  # reduced over each run in the kernel
        # (Why there and not by np.minimum.reduceat: ~4 us of a ~0.15 ms point-to-point solve)
        pct, ab, mono = _overshoot_runs(writable(ends), writable(vmin[:2]), writable(vmax[:2]),
                                        np.ascontiguousarray(seg, dtype=np.int64), float(rtol))
        return Overshoot(pct, ab, mono)
    (pmin, pmax), (vmin, vmax) = (_segment_extrema(traj, breaks, k) for k in range(2))
    pct, ab, mono = _overshoot_core(*(writable(a) for a in (ends, pmin, pmax, vmin, vmax)),
                                    float(rtol))
    return Overshoot(pct, ab, mono)


@_njit
def _overshoot_runs(ends, vmin, vmax, seg, rtol):
    """:func:`_overshoot_core` of motion segments that are runs of whole pieces: ``vmin``,
    ``vmax`` (2, S, n) the per-piece extrema of position and velocity, segment ``s`` the pieces
    ``seg[s]:seg[s + 1]``; their minimum / maximum as ``np.minimum.reduceat`` (NaN kept)."""
    M, n = seg.shape[0] - 1, vmin.shape[2]
    red = np.empty((4, M, n))  # position min, max; velocity min, max
    for s in range(M):
        for j in range(n):
            for k in range(2):
                lo, hi = vmin[k, seg[s], j], vmax[k, seg[s], j]
                for i in range(seg[s] + 1, seg[s + 1]):
                    a, b = vmin[k, i, j], vmax[k, i, j]
                    lo = a if (a < lo or a != a) else lo
                    hi = b if (b > hi or b != b) else hi
                red[2 * k, s, j], red[2 * k + 1, s, j] = lo, hi
    return _overshoot_core(ends, red[0], red[1], red[2], red[3], rtol)


@_njit
def _overshoot_core(ends, pmin, pmax, vmin, vmax, rtol):
    """Worst overshoot (percent, absolute) and monotonicity per joint over the motion
    segments: ``ends`` (M+1, n) positions at the segment ends, the rest (M, n) extrema.

    Why compiled: ~25 small array operations in numpy cost ~40 us on a one-piece motion,
    more than the rest of its certificate; the arithmetic is the same.
    """
    M, n = pmin.shape
    pct, ab = np.zeros(n), np.zeros(n)
    mono = np.ones(n, np.bool_)
    for s in range(M):
        for j in range(n):
            x0, xf = ends[s, j], ends[s + 1, j]
            d = xf - x0
            up = d >= 0
            beyond = pmax[s, j] - xf if up else xf - pmin[s, j]
            behind = x0 - pmin[s, j] if up else pmax[s, j] - x0
            exc = max(0.0, beyond, behind)
            if not exc > rtol * max(1.0, abs(d)):
                exc = 0.0
            if abs(d) > 0:
                p = 100.0 * exc / max(abs(d), 1e-300)
            else:
                p = np.inf if exc > 0 else 0.0
            ab[j] = max(ab[j], exc)
            pct[j] = max(pct[j], p)
            vtol = rtol * max(1.0, abs(vmin[s, j]), abs(vmax[s, j]))
            if (vmin[s, j] < -vtol) if up else (vmax[s, j] > vtol):
                mono[j] = False
    return pct, ab, mono


def _piece_groups(traj: Trajectory, breaks: np.ndarray) -> np.ndarray | None:
    """Index of the first piece of each motion segment (and S at the end) when every motion
    segment is a run of whole pieces (the same test as :func:`_restrict`), else None."""
    if breaks.size == 2 and breaks[0] == traj.t0 and breaks[-1] == traj.tf:
        return np.array([0, traj.n_segments])  # the whole motion (Why: the common case, cheap)
    a, b = breaks[:-1], breaks[1:]
    i0 = traj.segment_index(a)
    i1 = traj.segment_index(b - 1e-12 * np.maximum(1.0, np.abs(b)))
    whole = np.isclose(traj.breaks[i0], a) & np.isclose(traj.breaks[i1 + 1], b)
    runs = np.all(i1 >= i0) and np.all(i1[:-1] + 1 == i0[1:]) and i1[-1] == traj.n_segments - 1
    if a.size == 0 or not whole.all() or not runs:
        return None
    return np.append(i0, traj.n_segments)


def _segment_extrema(traj, breaks: np.ndarray, order: int):
    """(min, max) of one order on each motion segment, one sub-trajectory per segment."""
    lo, hi = [], []
    name = ("position", "velocity")[order]
    for a, b in zip(breaks[:-1], breaks[1:]):
        if isinstance(traj, Trajectory):
            piece = _restrict(traj, a, b)
        else:
            m = (traj.t >= a) & (traj.t <= b)
            piece = SampledTrajectory(traj.t[m], traj.position[m], traj.velocity[m],
                                      traj.acceleration[m], traj.jerk[m], traj.joint_names)
        ex = extrema(piece, max_order=1)
        lo.append(ex.minimum[name])
        hi.append(ex.maximum[name])
    return np.array(lo), np.array(hi)


def _restrict(traj: Trajectory, a: float, b: float) -> Trajectory:
    """Sub-trajectory on [a, b] when a, b are breakpoints (the common case) or inside one."""
    i0 = int(traj.segment_index(np.array([a]))[0])
    i1 = int(traj.segment_index(np.array([b - 1e-12 * max(1.0, abs(b))]))[0])
    if np.isclose(traj.breaks[i0], a) and np.isclose(traj.breaks[i1 + 1], b):
        return Trajectory(traj.breaks[i0 : i1 + 2], traj.coeffs[i0 : i1 + 1], traj.joint_names)
    # general case: re-expand the covering segments (rare; exact by polynomial shift)
    from numpy.polynomial import polynomial as P

    new_b, new_c = [a], []
    for s in range(i0, i1 + 1):
        lo, hi = max(a, traj.breaks[s]), min(b, traj.breaks[s + 1])
        shift = lo - traj.breaks[s]
        rows = []
        for c in traj.coeffs[s]:
            # p(tau + shift) in powers of tau
            q = np.zeros_like(c)
            for k in range(c.size - 1, -1, -1):
                q = P.polyadd(P.polymul(q, [shift, 1.0]), [c[k]])[: c.size]
            rows.append(np.pad(q, (0, c.size - q.size)))
        new_c.append(rows)
        new_b.append(hi)
    return Trajectory(np.array(new_b), np.array(new_c), traj.joint_names)
