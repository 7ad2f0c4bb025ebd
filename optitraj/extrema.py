"""Exact extrema of a trajectory, found once and kept on it.

For a piecewise polynomial the extrema of position..jerk on every piece come from the compiled
cascade of :mod:`optitraj.extrema_kernel` (why its candidate set is safe is said there); for a
sampled trajectory they are taken over the samples. :func:`piece_extrema` and
:func:`derivative_stack` keep their arrays on the (immutable) trajectory, so the verdict, the
peaks, the overshoot per motion segment, the integral metrics and the report read the same
numbers instead of finding them again.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .trajectory import ORDER_NAMES, SampledTrajectory, Trajectory


@dataclass(frozen=True)
class Extrema:
    """Per-joint extrema of position..jerk and when they occur (arrays of shape (n,))."""

    peak: dict[str, np.ndarray]          # max |x^(k)|
    peak_time: dict[str, np.ndarray]
    minimum: dict[str, np.ndarray]       # min x^(k)
    minimum_time: dict[str, np.ndarray]
    maximum: dict[str, np.ndarray]       # max x^(k)
    maximum_time: dict[str, np.ndarray]


MAX_ORDER = 3  # position..jerk: what every check and metric reads


def piece_extrema(traj: Trajectory):
    """Exact per-piece extrema of position..jerk, computed once per trajectory and kept.

    Returns
    -------
    vmin, tmin, vmax, tmax : arrays, shape (4, S, n)
        Min / max of each derivative on each piece and the LOCAL time where it occurs.

    Why kept on the trajectory: a ``Trajectory`` is immutable, and the verdict, the peaks,
    the overshoot per motion segment and the report all read the same extrema; finding them
    once is what makes the certificate cheap next to the planner.
    """
    cached = traj.__dict__.get("_piece_extrema")
    if cached is None:
        from .extrema_kernel import piece_extrema as kernel

        cached = kernel(traj.coeffs, traj.durations, MAX_ORDER)
        for a in cached:
            a.setflags(write=False)
        object.__setattr__(traj, "_piece_extrema", cached)
    return cached


def keep_extrema(traj: Trajectory, arrays) -> None:
    """Keep extrema found for ``traj`` elsewhere by the same kernel (a batched call over many
    trajectories, :func:`optitraj.many.solve_many`), so :func:`piece_extrema` does not find
    them again. ``arrays``: ``(vmin, tmin, vmax, tmax)``, each (4, S, n) for this trajectory.
    """
    shape = (MAX_ORDER + 1,) + traj.coeffs.shape[:2]
    kept = tuple(np.array(a, dtype=float) for a in arrays)
    if len(kept) != 4 or any(a.shape != shape for a in kept):
        raise ValueError(f"keep_extrema: four arrays of shape {shape} expected")
    for a in kept:
        a.setflags(write=False)
    object.__setattr__(traj, "_piece_extrema", kept)


@lru_cache(maxsize=64)
def _falling(K: int, max_order: int = MAX_ORDER) -> np.ndarray:
    """``(i + m)! / i!`` for m = 0..max_order, i = 0..K-1 (exact integers up to 2^53);
    read-only, kept per shape."""
    i = np.arange(K, dtype=float)
    out = np.ones((max_order + 1, K))
    for m in range(1, max_order + 1):
        out[m] = out[m - 1] * (i + m)
    out.setflags(write=False)
    return out


def evaluate(traj: Trajectory, t: np.ndarray, order: np.ndarray) -> np.ndarray:
    """``d^order q / dt^order`` at times ``t`` (C,), one order (<= 3) per time: (C, n).

    Right-continuous at breakpoints, extrapolating at the ends; only the pieces that hold the
    times are differentiated (coefficient ``i`` of the m-th derivative is
    ``c_{i+m} (i+m)!/i!``, one rounding of an exact integer factor), then Horner.
    """
    c = traj.coeffs
    K = c.shape[-1]
    fall = _falling(K)
    if t.size and order.max() <= MAX_ORDER and order.min() >= 0:
        from .extrema_kernel import evaluate_at

        got = evaluate_at(c, traj.breaks, np.asarray(t, float), order, fall)
        if got is not None:  # (Why compiled: ~40 us in numpy for the 6 boundary values of a
            return got       # one-piece motion, a tenth of its certified solve)
    return _evaluate_numpy(traj, t, order, fall)


def _evaluate_numpy(traj: Trajectory, t: np.ndarray, order: np.ndarray, fall) -> np.ndarray:
    """:func:`evaluate` in numpy: the reference of the compiled one, used without numba."""
    seg = traj.segment_index(t)
    tau = t - traj.breaks[seg]
    c = traj.coeffs
    K = c.shape[-1]
    out = np.zeros((t.size, c.shape[1]))
    for m in np.unique(order):  # a few orders: one pass each
        m = int(m)
        at = slice(None) if order.min() == order.max() else order == m
        if m >= K:
            continue
        d = c[seg[at], :, m:] * fall[m, : K - m]
        v = d[..., -1].copy()
        x = tau[at][:, None]
        for k in range(K - m - 2, -1, -1):
            v *= x
            v += d[..., k]
        out[at] = v
    return out


def _reduce_pieces(traj: Trajectory, lo: int = 0, hi: int | None = None):
    """Per-joint (vmin, tmin, vmax, tmax, peak, tpeak), each (4, n), over pieces ``lo:hi``."""
    got = piece_extrema(traj)
    # (Why not sliced when the range is every piece: four slices were ~1 us of a ~10 us call)
    vmin_p, tmin_p, vmax_p, tmax_p = got if lo == 0 and hi is None else (a[:, lo:hi] for a in got)
    if vmin_p.shape[1] == 1:  # one piece: its own extrema (Why: the gathers below cost ~8 us)
        t0 = traj.breaks[lo]
        vmin, vmax, tmin, tmax = vmin_p[:, 0], vmax_p[:, 0], t0 + tmin_p[:, 0], t0 + tmax_p[:, 0]
        amax, amin = np.abs(vmax), np.abs(vmin)
        return vmin, tmin, vmax, tmax, np.maximum(amax, amin), np.where(amax >= amin, tmax, tmin)
    imin, imax = vmin_p.argmin(axis=1), vmax_p.argmax(axis=1)  # (4, n)
    k = np.arange(vmin_p.shape[0])[:, None]
    j = np.arange(vmin_p.shape[2])[None, :]
    vmin, vmax = vmin_p[k, imin, j], vmax_p[k, imax, j]
    start = traj.breaks[lo:]
    tmin = start[imin] + tmin_p[k, imin, j]
    tmax = start[imax] + tmax_p[k, imax, j]
    peak = np.maximum(np.abs(vmax), np.abs(vmin))
    tpeak = np.where(np.abs(vmax) >= np.abs(vmin), tmax, tmin)
    return vmin, tmin, vmax, tmax, peak, tpeak


def _sampled_extrema(traj: SampledTrajectory, max_order: int):
    """The same six arrays (max_order + 1, n) over the samples."""
    a = np.stack([traj.sample(traj.t, k) for k in range(max_order + 1)])  # (k, N, n)
    imin, imax = np.argmin(a, axis=1)[:, None], np.argmax(a, axis=1)[:, None]
    vmin = np.take_along_axis(a, imin, 1)[:, 0]
    vmax = np.take_along_axis(a, imax, 1)[:, 0]
    tmin, tmax = traj.t[imin[:, 0]], traj.t[imax[:, 0]]
    peak = np.maximum(np.abs(vmin), np.abs(vmax))
    return vmin, tmin, vmax, tmax, peak, np.where(np.abs(vmax) >= np.abs(vmin), tmax, tmin)


def extrema(traj: Trajectory | SampledTrajectory, max_order: int = 3) -> Extrema:
    """Per-joint extrema of position..jerk: exact for ``Trajectory``, over samples otherwise."""
    if isinstance(traj, Trajectory):
        arrays = _reduce_pieces(traj)
    else:
        arrays = _sampled_extrema(traj, max_order)
    names = ORDER_NAMES[: max_order + 1]
    # (zip with the rows of each (4, n) array: the same row views as a[k], ~1 us less)
    vmin, tmin, vmax, tmax, pk, tpk = (dict(zip(names, a)) for a in arrays)
    return Extrema(pk, tpk, vmin, tmin, vmax, tmax)


def exact_peaks(traj: Trajectory, max_order: int = 3) -> dict[str, np.ndarray]:
    """Exact max |x^(k)(t)| over the continuous time range, per joint, k = 0..max_order."""
    return extrema(traj, max_order).peak
