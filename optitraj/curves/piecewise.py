"""Multi-segment polynomials through waypoints with a degree per segment (paper 002 §4-6).

Continuity rule (documented in docs/methods.md): every waypoint carries prescribed derivative
values (given in the spec, zero by default). Segment ``s`` of degree ``2m_s + 1`` is the unique
boundary polynomial matching the first ``m_s`` prescribed derivatives at both of its ends.
Two neighbouring segments therefore agree on every derivative order up to ``min(m_s, m_{s+1})``
-- the continuity the lower degree can carry -- and on nothing above it. A 5-3-5 profile is C1 at
its waypoints (cubic: position and velocity), a 5-7-5 profile C2 (quintic: up to acceleration).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..trajectory import Trajectory
from .polynomial import _check_degree, normalized_coefficients


def waypoint_polynomial(times, positions, degrees: int | Sequence[int] = 5, velocities=None,
                        accelerations=None, jerks=None,
                        joint_names: tuple[str, ...] = ()) -> Trajectory:
    """Piecewise polynomial through waypoints.

    Parameters
    ----------
    times : array, shape (M+1,)
        Strictly increasing waypoint times in seconds.
    positions : array, shape (M+1, n) or (M+1,)
        Waypoint positions per joint.
    degrees : int or sequence of M ints
        Odd degree of every segment (``5`` or ``[5, 7, 5]``).
    velocities, accelerations, jerks : array, shape (M+1, n), optional
        Prescribed derivatives at the waypoints; zero when omitted.

    Returns
    -------
    Trajectory with M segments.
    """
    t = np.asarray(times, dtype=float)
    q = np.asarray(positions, dtype=float)
    if q.ndim == 1:
        q = q[:, None]
    if t.ndim != 1 or t.size < 2:
        raise ValueError("need at least 2 waypoint times")
    if q.shape[0] != t.size:
        raise ValueError(f"{q.shape[0]} waypoint positions for {t.size} times")
    if np.any(np.diff(t) <= 0):
        raise ValueError("waypoint times must strictly increase")
    M, n = t.size - 1, q.shape[1]
    degs = [int(degrees)] * M if np.ndim(degrees) == 0 else [int(d) for d in degrees]
    if len(degs) != M:
        raise ValueError(f"{len(degs)} segment degrees for {M} segments")
    for d in degs:
        _check_degree(d)

    def deriv(a):
        if a is None:
            return np.zeros_like(q)
        a = np.asarray(a, dtype=float)
        a = a[:, None] if a.ndim == 1 else a
        if a.shape != q.shape:
            raise ValueError(f"waypoint derivatives have shape {a.shape}, expected {q.shape}")
        return a

    states = np.stack([q, deriv(velocities), deriv(accelerations), deriv(jerks)], axis=2)
    K = max(degs) + 1
    coeffs = np.zeros((M, n, K))
    for s, d in enumerate(degs):
        T = t[s + 1] - t[s]
        b = normalized_coefficients(states[s], states[s + 1], T, d)
        coeffs[s, :, : d + 1] = b / T ** np.arange(d + 1)[None, :]
    return Trajectory(t, coeffs, joint_names)


def continuity_orders(degrees: Sequence[int]) -> list[int]:
    """Derivative order up to which the profile is continuous at each interior waypoint."""
    ms = [_check_degree(d) for d in degrees]
    return [min(a, b) for a, b in zip(ms[:-1], ms[1:])]
