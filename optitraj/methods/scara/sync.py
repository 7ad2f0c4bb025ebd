"""Paper 003 §1.1-1.4: minimum-time synchronized rest-to-rest polynomials (closed form).

Rest-to-rest law of odd degree ``2m+1`` (quintic: ``r(u) = 10u^3 - 15u^4 + 6u^5``,
``u = t/T``) moving joint ``j`` by ``D_j = q_end,j - q_start,j``::

    qd_j(t)  = D_j r'(u) / T,    max |qd_j|  = f_v |D_j| / T      (quintic f_v = 15/8 at u = 1/2)
    qdd_j(t) = D_j r''(u) / T^2, max |qdd_j| = f_a |D_j| / T^2    (quintic f_a = 10/sqrt(3) at
                                                                   u = 1/2 -+ sqrt(3)/6)

so the smallest admissible time of joint ``j`` is

    T_j = max( f_v |D_j| / k_v,j ,  sqrt(f_a |D_j| / k_a,j) [, cbrt(f_j |D_j| / k_j,j)] )

and the synchronized time is ``T = max_j T_j`` (the report's printed ``3|D|/(2 k_v)`` and
``sqrt(6|D|/k_a)`` are the CUBIC law's factors; see docs/reproduction/003.md). The limiting
joint then touches its binding limit exactly; the others stay below.

Case kinds: ``sync_min_time`` (one move), ``multipoint_stop`` (a chain of such moves, at rest
at every intermediate point). The no-stop degree-6 motion is in ``scara_lab_nostop.py`` and
the tracking cases in ``scara_lab_tracking.py``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...curves import boundary_polynomial, rest_to_rest_peak_factors
from ...planners import Planner, PlanOutput, planner
from ...status import Status
from ...trajectory import Trajectory
from ...verify import Limits
from .cases import AngleUnit, MultipointStopCase, SyncMinTimeCase, _AngleCase  # noqa: F401 (old import path)

QUANTITY = {1: "velocity", 2: "acceleration", 3: "jerk"}


# the rest-to-rest factors (exact constants for degrees 3 and 5) live in optitraj.curves
peak_factors = rest_to_rest_peak_factors


@dataclass(frozen=True)
class MinTimeSizing:
    """Closed-form sizing of one synchronized rest-to-rest move.

    Attributes
    ----------
    T : float
        Synchronized minimum time (s).
    per_joint : array, shape (n,)
        ``T_j``, each joint's own minimum time.
    per_limit : array, shape (n, 3)
        Time required by the velocity, acceleration and jerk limit of each joint (0 if no
        limit or no motion).
    joint : int
        Index of the limiting joint; ``quantity`` its binding limit.
    """

    T: float
    per_joint: np.ndarray
    per_limit: np.ndarray
    joint: int
    quantity: str


def min_time_sizing(D, kv, ka, kj=None, degree: int = 5) -> MinTimeSizing:
    """Minimum synchronized time of a rest-to-rest move (see the module docstring).

    Parameters
    ----------
    D : array, shape (n,)
        Joint displacements (rad).
    kv, ka : array, shape (n,)
        Velocity and acceleration bounds (> 0).
    kj : array, shape (n,), optional
        Jerk bounds.
    degree : int
        Odd degree of the rest-to-rest law (5 for paper 003).
    """
    D = np.abs(np.asarray(D, float))
    n = D.size
    fv, fa, fj = peak_factors(degree)
    per = np.zeros((n, 3))
    per[:, 0] = fv * D / np.broadcast_to(kv, (n,))
    per[:, 1] = np.sqrt(fa * D / np.broadcast_to(ka, (n,)))
    if kj is not None:
        per[:, 2] = np.cbrt(fj * D / np.broadcast_to(kj, (n,)))
    if not np.any(per > 0):
        raise ValueError("start and end positions are equal: there is nothing to move")
    j, k = np.unravel_index(int(np.argmax(per)), per.shape)
    return MinTimeSizing(float(per[j, k]), per.max(axis=1), per, int(j), QUANTITY[k + 1])


def rest_to_rest(q_start, q_end, T: float, degree: int = 5, t0: float = 0.0,
                 joint_names: tuple[str, ...] = ()) -> Trajectory:
    """Synchronized rest-to-rest polynomial from ``q_start`` to ``q_end`` (n,) in ``T`` s."""
    qs, qe = np.asarray(q_start, float), np.asarray(q_end, float)
    z = np.zeros((qs.size, (degree - 1) // 2))
    return boundary_polynomial(np.c_[qs, z], np.c_[qe, z], T, degree, t0, joint_names)


def rest_conditions(t: float, q) -> list[tuple[float, int, np.ndarray]]:
    """Position ``q`` with zero velocity and acceleration at time ``t``."""
    q = np.asarray(q, float)
    return [(float(t), 0, q), (float(t), 1, np.zeros_like(q)), (float(t), 2, np.zeros_like(q))]


def _sizing_metrics(s: MinTimeSizing, names, prefix: str = "") -> dict:
    return {f"{prefix}min_time_s": s.T, f"{prefix}per_joint_min_time_s": s.per_joint.tolist(),
            f"{prefix}limiting_joint": names[s.joint], f"{prefix}limiting_quantity": s.quantity}


# ---------------------------------------------------------------------------- planners
@planner("sync_polynomial_min_time", default_for=("sync_min_time",))
class SyncPolynomialMinTime(Planner):
    kinds = ("sync_min_time",)
    description = "Closed-form minimum-time synchronized rest-to-rest polynomial (paper 003)."

    def plan(self, case: SyncMinTimeCase) -> PlanOutput:
        n = case.n_joints
        qs, qe = case.positions()
        lim = case.numeric_limits(n)
        s = min_time_sizing(qe - qs, lim.velocity, lim.acceleration, lim.jerk, case.degree)
        names = case.names(n)
        traj = rest_to_rest(qs, qe, s.T, case.degree, 0.0, names)
        return PlanOutput(status=Status.OPTIMAL, trajectory=traj, limits=lim, objective=s.T,
                          solver="closed-form",
                          conditions=rest_conditions(0.0, qs) + rest_conditions(s.T, qe),
                          metrics=_sizing_metrics(s, names))


def multipoint_stop_trajectory(points: np.ndarray, lim: Limits, degree: int = 5,
                               joint_names: tuple[str, ...] = ()):
    """Chain of minimum-time rest-to-rest moves through ``points`` (M+1, n).

    Returns
    -------
    (Trajectory with M segments, list of MinTimeSizing)
    """
    sizings = [min_time_sizing(b - a, lim.velocity, lim.acceleration, lim.jerk, degree)
               for a, b in zip(points[:-1], points[1:])]
    breaks = np.concatenate([[0.0], np.cumsum([s.T for s in sizings])])
    coeffs = np.concatenate([rest_to_rest(a, b, s.T, degree, 0.0, joint_names).coeffs
                             for a, b, s in zip(points[:-1], points[1:], sizings)])
    return Trajectory(breaks, coeffs, joint_names), sizings


@planner("multipoint_stop", default_for=("multipoint_stop",))
class MultipointStop(Planner):
    kinds = ("multipoint_stop",)
    description = "Minimum-time rest-to-rest polynomial per leg, stopping at every point."

    def plan(self, case: MultipointStopCase) -> PlanOutput:
        n = case.n_joints
        pts = case.point_array()
        lim = case.numeric_limits(n)
        names = case.names(n)
        traj, sizings = multipoint_stop_trajectory(pts, lim, case.degree, names)
        conds = [c for t, p in zip(traj.breaks, pts) for c in rest_conditions(t, p)]
        metrics = {"leg_times_s": [s.T for s in sizings],
                   "leg_limiting": [f"{names[s.joint]} {s.quantity}" for s in sizings]}
        return PlanOutput(status=Status.OPTIMAL, trajectory=traj, limits=lim,
                          objective=float(traj.duration), solver="closed-form",
                          conditions=conds, continuity_order=2, metrics=metrics)
