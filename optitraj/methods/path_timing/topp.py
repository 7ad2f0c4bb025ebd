"""Time-optimal path following without a jerk limit: TOPP-RA's problem, certified exactly.

Formulation: TOPP-RA's discretization (grid ``s_0 < ... < s_N`` containing every spline knot,
state ``x = ds/dt^2``, path acceleration ``u`` constant on each grid interval, so
``x(s) = x_i + 2 u (s - s_i)`` and ``s(t)`` is piecewise quadratic in ``t``). TOPP-RA enforces
the limits at the grid points only, and its output exceeds them in between. Here the SAME
continuous-time limits are collocated inside every interval: at ``s = s_i + theta ds_i`` the
joint velocity and acceleration of the constant-``u`` motion are

    q'  ^2 = p'(s)^2 (x_i + 2 theta ds_i u)
    q''    = (p'(s) + 2 theta ds_i p''(s)) u + p''(s) x_i

-- still linear in ``(u, x_i)``, so they are rows of TOPP-RA's canonical linear constraint and
the reachability algorithm (toppra's own solver, a 2-D LP per stage) solves the problem exactly
as it solves its own. Why reuse toppra's solver: the problem is TOPP-RA's with more rows per
stage; the reachability analysis is optimal for it (Pham & Pham 2018), fast, and already a
dependency; what is new is that the result holds between the grid points.

Between collocation points a peak may still poke out. The composed motion is an exact
piecewise polynomial (degree 6), so :func:`optitraj.verify.verify` finds every peak exactly; a
joint limit that is exceeded is backed off by the measured excess and the problem re-solved,
at most ``max_backoff`` times (then the result is reported as not certified, honestly). When
the path is at rest at both ends and the excess is at most ``STRETCH_MAX``, the whole law is
instead slowed down by the exact factor that removes it (``s(t / lam)``, ``lam = max(r_v,
sqrt(r_a))``): measured excesses are ~1e-4, so this costs ~0.01 % of duration and saves a solve.
"""

from __future__ import annotations

import time

import numpy as np

from ...trajectory import Trajectory
from ...verify import Limits
from .cases import GeometricPath
from .collocation import collocation_points, toppra_collocated
from .dynamics import collocated_torque_constraint, torque_check
from .exact import compose, peaks, stretch

THETAS = (0.0, 0.5, 1.0)  # collocation points per grid interval (fractions of ds)
STRETCH_MAX = 1e-3  # largest excess repaired by a uniform slow-down (at rest at both ends)


def path_grid(path: GeometricPath, per_segment: int) -> np.ndarray:
    """Grid in s: ``per_segment`` equal intervals inside every spline piece (knots included)."""
    k = path.knots
    return np.unique(np.concatenate([np.linspace(a, b, per_segment + 1) for a, b in zip(k[:-1], k[1:])]))


def collocated_constraint(vmax: np.ndarray, amax: np.ndarray, thetas=THETAS):
    """TOPP-RA canonical linear constraint: |q'| <= vmax, |q''| <= amax at each collocation point."""
    n, T = vmax.size, len(thetas)

    def params(path, gridpoints):
        acc_a, acc_b, vel_a, vel_b = [], [], [], []
        for th, sig, s in collocation_points(gridpoints, thetas):
            ps, pss = path(s, 1), path(s, 2)
            acc_a.append(ps + 2 * sig * pss)
            acc_b.append(pss)
            if th > 0:  # theta = 0 is the plain bound on x below
                vel_a.append(2 * sig * ps**2)
                vel_b.append(ps**2)
        a = np.hstack(acc_a + vel_a)
        b = np.hstack(acc_b + vel_b)
        na, nv = n * T, n * len(vel_a)
        F = np.zeros((2 * na + nv, na + nv))
        F[:na, :na] = np.eye(na)
        F[na: 2 * na, :na] = -np.eye(na)
        F[2 * na:, na:] = np.eye(nv)
        g = np.concatenate([np.tile(amax, T), np.tile(amax, T), np.tile(vmax**2, len(vel_a))])
        # Why a bound and not rows: parallel rows (0, b_j) x <= v_j^2 made toppra's Seidel
        # LP return NaN near a zero end speed; the bound is the same constraint.
        ps0 = np.abs(path(gridpoints, 1))
        big = ps0 > 1e-150
        ratio = np.divide(vmax**2, ps0**2, out=np.full(ps0.shape, np.inf), where=big)
        xmax = np.minimum(np.min(ratio, axis=1), 1e300)
        xbound = np.stack([np.zeros_like(xmax), xmax], axis=1)
        return a, b, np.zeros_like(a), F, g, None, xbound

    return toppra_collocated(n, params)


def solve_topp(path: GeometricPath, grid: np.ndarray, vmax: np.ndarray, amax: np.ndarray,
               sd0: float, sd1: float, torque=None) -> np.ndarray | None:
    """One TOPP-RA solve with the collocated limits: path speeds ``sd`` at the grid, or None.

    ``torque``: optional ``(model, tmax)``, the dynamic model and |tau| bound (n,).
    """
    import toppra as ta
    import toppra.algorithm as algo

    ta.setup_logging("WARNING")
    cons = [collocated_constraint(vmax, amax)]
    if torque is not None:
        cons.append(collocated_torque_constraint(torque[0], torque[1], THETAS))
    inst = algo.TOPPRA(cons, path, gridpoints=grid)
    _, sd, _ = inst.compute_parameterization(sd0, sd1)
    if sd is None:
        return None
    return np.maximum(np.asarray(sd, float), 0.0)


def const_accel_law(grid: np.ndarray, sd: np.ndarray):
    """Piecewise-quadratic ``s(t)`` of a grid profile: (breaks, ascending coeffs (N, 3)).

    Same as TOPP-RA's ``ParametrizeConstAccel``: ``u_i = (sd_{i+1}^2 - sd_i^2) / (2 ds_i)`` and
    ``dt_i = 2 ds_i / (sd_i + sd_{i+1})`` on each grid interval.
    """
    ds = np.diff(grid)
    x = sd**2
    u = (x[1:] - x[:-1]) / (2 * ds)
    dt = 2 * ds / (sd[1:] + sd[:-1])
    breaks = np.concatenate([[0.0], np.cumsum(dt)])
    return breaks, np.stack([grid[:-1], sd[:-1], u / 2], axis=1)


def compose_on_path(path: GeometricPath, breaks: np.ndarray, law: np.ndarray,
                    names: tuple[str, ...] = ()) -> Trajectory:
    """Exact ``p(s(t))`` for a law whose pieces each start inside one path piece."""
    k = path.knots
    seg = np.clip(np.searchsorted(k, law[:, 0], side="right") - 1, 0, k.size - 2)
    return compose(path.ascending(), k, seg, law, breaks, names)


def backoff(ratio: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
    """Per-joint factor on a limit: 1, or the measured excess inverted (slightly more)."""
    return np.where(ratio > 1 + rtol, (1 - 1e-6) / np.maximum(ratio, 1.0), 1.0)


def time_optimal(path: GeometricPath, lim: Limits, sd0: float, sd1: float,
                 per_segment: int, max_backoff: int, names: tuple[str, ...], torque=None):
    """The certified time-optimal law without a jerk limit.

    ``torque``: optional ``(model, tmax, resolution_s)``; torque is collocated like the other
    limits and checked by :func:`.dynamics.torque_check` (sampled) on each composed result; a
    joint whose sampled torque exceeds its limit has that limit backed off and the law re-solved.

    Returns
    -------
    (Trajectory or None, info dict) -- ``info`` has ``rounds``, ``backoff`` (the factor applied
    to each joint's velocity and acceleration limit), ``grid_points``, ``compute_s`` and, for
    the jerk-limited law, the grid profile (``grid``, ``sd``).
    """
    grid = path_grid(path, per_segment)
    vf = np.ones(lim.velocity.size)
    af = np.ones(lim.velocity.size)
    tf = np.ones(lim.velocity.size)
    info: dict = {"grid_points": int(grid.size), "rounds": 0}
    t0 = time.perf_counter()
    traj: Trajectory | None = None
    for rnd in range(max_backoff + 1):
        info["rounds"] = rnd + 1
        tq = None if torque is None else (torque[0], torque[1] * tf)
        sd = solve_topp(path, grid, lim.velocity * vf, lim.acceleration * af, sd0, sd1, tq)
        if sd is None:
            info.update(compute_s=time.perf_counter() - t0, sd=None)
            return None, info
        breaks, law = const_accel_law(grid, sd)
        traj = compose_on_path(path, breaks, law, names)
        pv, pa = peaks(traj, 2)
        rv, ra = pv / lim.velocity, pa / lim.acceleration
        rt = _torque_ratio(torque, traj)
        info.update(sd=sd, grid=grid, s_law=(breaks, law), worst_ratio=float(max(rv.max(), ra.max())),
                    torque_ratio=float(rt.max()) if torque is not None else None)
        if rv.max() <= 1 + 1e-9 and ra.max() <= 1 + 1e-9 and rt.max() <= 1 + 1e-9:
            break
        lam = max(rv.max(), np.sqrt(ra.max())) * (1 + 1e-9)
        if sd0 == 0 and sd1 == 0 and lam <= 1 + STRETCH_MAX and rt.max() <= 1 + 1e-9:
            # Why: a small excess costs less duration as an exact uniform slow-down than a
            # re-solve costs time; the end speeds are 0, so the slow-down keeps them. Torque
            # does not scale with the slow-down (gravity does not), so it is checked again.
            sb, sl = stretch(breaks, law, lam)
            st = compose_on_path(path, sb, sl, names)
            rt2 = _torque_ratio(torque, st)
            if rt2.max() <= 1 + 1e-9:
                traj, breaks, law = st, sb, sl
                info.update(sd=sd / lam, s_law=(breaks, law), time_stretch=float(lam),
                            torque_ratio=float(rt2.max()) if torque is not None else None)
                break
        vf, af, tf = vf * backoff(rv), af * backoff(ra), tf * backoff(rt)
    info.update(compute_s=time.perf_counter() - t0,
                backoff={"velocity": vf.tolist(), "acceleration": af.tolist()})
    if torque is not None:
        info["backoff"]["torque"] = tf.tolist()
    return traj, info


def _torque_ratio(torque, traj: Trajectory) -> np.ndarray:
    """Sampled |tau| / limit per joint (zeros without a torque limit)."""
    if torque is None:
        return np.zeros(1)
    return torque_check(torque[0], traj, torque[1], torque[2]).ratio
