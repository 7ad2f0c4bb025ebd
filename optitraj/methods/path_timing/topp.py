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
the reachability algorithm (a 2-D LP per stage) solves the problem exactly as it solves its
own. The pass is :mod:`.reach` (TOPP-RA's algorithm, compiled; no Python per stage), on the
rows of :func:`.collocation.collocated_rows`; toppra's own solver on the same rows
(:func:`collocated_constraint`) is the fallback when the compiled pass reports numerical
trouble, the warm start of the jerk NLP (``WARM_START_SOLVER``) and the tests' cross-check.
What is new against TOPP-RA is that the result holds between the grid points.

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

from ...extrema_kernel import COMPILED, _njit
from ...trajectory import Trajectory
from ...verify import Limits
from .cases import GeometricPath
from .collocation import collocated_rows, collocation_points, station_derivatives, toppra_collocated
from .dynamics import collocated_torque_constraint, torque_check
from .exact import compose, peaks, stretch
from .geometry import compose_law
from .reach import INFEASIBLE, OK, reachability

THETAS = (0.0, 0.5, 1.0)  # collocation points per grid interval (fractions of ds)
STRETCH_MAX = 1e-3  # largest excess repaired by a uniform slow-down (at rest at both ends)
# The jerk NLP's warm start: the compiled pass, as every other no-jerk law. It used to be
# toppra's solver because the NLP (fatrop, then IPOPT) depended on round-off in its start:
# door_bspline_jerk solved from toppra's profile and failed (IPOPT iteration limit) from the
# compiled pass's, which differs by 4e-14. With the banded IPM and the round-off test
# (tests/test_path_roundoff.py, issue 28 item 4) it no longer does: the door law from either
# start is 0.6571 s +- 0.01 % over six 1e-12 perturbations of its path.
WARM_START_SOLVER = "auto"


def path_grid(path: GeometricPath, per_segment: int) -> np.ndarray:
    """Grid in s: ``per_segment`` equal intervals inside every spline piece (knots included)."""
    k = path.knots
    if COMPILED:
        return _path_grid(np.ascontiguousarray(k, float), int(per_segment))
    # (np.linspace's own arithmetic, all pieces at once: the same grid bit for bit)
    g = (np.arange(per_segment)[None, :] * ((k[1:] - k[:-1]) / per_segment)[:, None]
         + k[:-1, None]).ravel()
    return np.append(g, k[-1])


@_njit
def _path_grid(k, per):
    """:func:`path_grid` in one pass (the same products and sums)."""
    K = k.size - 1
    g = np.empty(K * per + 1)
    for i in range(K):
        w = (k[i + 1] - k[i]) / per
        for m in range(per):
            g[i * per + m] = float(m) * w + k[i]
    g[K * per] = k[K]
    return g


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
               sd0: float, sd1: float, torque=None, solver: str = "auto",
               stations=None) -> np.ndarray | None:
    """One TOPP-RA solve with the collocated limits: path speeds ``sd`` at the grid, or None.

    ``torque``: optional ``(model, tmax)``, the dynamic model and |tau| bound (n,).
    ``solver``: ``"auto"`` (the compiled pass of :mod:`.reach`; toppra's solver when it
    reports numerical trouble), ``"compiled"`` (None on trouble too) or ``"toppra"``.
    ``stations``: the path's :func:`.collocation.station_derivatives` on this grid, if known.
    """
    if solver in ("auto", "compiled"):
        st, sd = solve_reach(path, grid, vmax, amax, sd0, sd1, torque, stations)
        if st == OK:
            return sd
        if st == INFEASIBLE or solver == "compiled":
            return None
    return solve_toppra(path, grid, vmax, amax, sd0, sd1, torque)


def solve_reach(path: GeometricPath, grid: np.ndarray, vmax: np.ndarray, amax: np.ndarray,
                sd0: float, sd1: float, torque=None, stations=None) -> tuple[int, np.ndarray | None]:
    """The compiled reachability pass on the rows of :func:`collocated_rows`: (status, sd)."""
    a, b, lo, hi, xmax = collocated_rows(path, grid, vmax, amax, THETAS, torque, stations)
    st, xs, _ = reachability(a, b, lo, hi, xmax, np.diff(grid), sd0**2, sd1**2)
    return st, (np.sqrt(np.maximum(xs, 0.0)) if st == OK else None)


def solve_toppra(path: GeometricPath, grid: np.ndarray, vmax: np.ndarray, amax: np.ndarray,
                 sd0: float, sd1: float, torque=None) -> np.ndarray | None:
    """The same problem by toppra's own solver (Python per stage, Seidel 2-D LPs), through
    the project's one TOPP-RA adapter (:mod:`optitraj.adapters.toppra`)."""
    from ...adapters import toppra as adapter
    from ...backends import quiet_toppra

    quiet_toppra()  # (not toppra.setup_logging: it adds a handler on every call)
    cons = [collocated_constraint(vmax, amax)]
    if torque is not None:
        cons.append(collocated_torque_constraint(torque[0], torque[1], THETAS))
    inst = adapter.instance(cons, path, grid)
    _, sd, _ = inst.compute_parameterization(sd0, sd1)
    if sd is None or not np.all(np.isfinite(sd)):
        return None
    return np.maximum(np.asarray(sd, float), 0.0)


def const_accel_law(grid: np.ndarray, sd: np.ndarray):
    """Piecewise-quadratic ``s(t)`` of a grid profile: (breaks, ascending coeffs (N, 3)).

    Same as TOPP-RA's ``ParametrizeConstAccel``: ``u_i = (sd_{i+1}^2 - sd_i^2) / (2 ds_i)`` and
    ``dt_i = 2 ds_i / (sd_i + sd_{i+1})`` on each grid interval (compiled: the same
    expressions and the same running sum, bit for bit).
    """
    if COMPILED:
        return _const_accel_law(np.ascontiguousarray(grid, float), np.ascontiguousarray(sd, float))
    ds = np.diff(grid)
    x = sd**2
    u = (x[1:] - x[:-1]) / (2 * ds)
    dt = 2 * ds / (sd[1:] + sd[:-1])
    breaks = np.concatenate([[0.0], np.cumsum(dt)])
    return breaks, np.stack([grid[:-1], sd[:-1], u / 2], axis=1)


@_njit
def _const_accel_law(grid, sd):
    """:func:`const_accel_law` in one pass."""
    N = grid.size - 1
    breaks = np.empty(N + 1)
    law = np.empty((N, 3))
    breaks[0] = 0.0
    t = 0.0
    for i in range(N):
        ds = grid[i + 1] - grid[i]
        u = (sd[i + 1] * sd[i + 1] - sd[i] * sd[i]) / (2 * ds)
        t = t + 2 * ds / (sd[i + 1] + sd[i])
        breaks[i + 1] = t
        law[i, 0], law[i, 1], law[i, 2] = grid[i], sd[i], u / 2
    return breaks, law


def compose_on_path(path: GeometricPath, breaks: np.ndarray, law: np.ndarray,
                    names: tuple[str, ...] = (), lam: float | None = None) -> Trajectory:
    """Exact ``p(s(t))`` for a law whose pieces each start inside one path piece; with ``lam``,
    of the slowed-down law ``s(t / lam)`` (breaks times ``lam``, local coefficient ``k`` of
    the composition over ``lam^k``, as :func:`_stretched` computes it).

    Compiled (:func:`.geometry.compose_law`) for a :class:`GeometricPath`: the coefficients of
    :func:`.exact.compose` bit for bit, without its copies of the pieces.
    """
    if COMPILED and hasattr(path, "_asc"):
        scale = None
        if lam is not None:
            breaks = np.asarray(breaks, float) * lam
            scale = lam ** np.arange((path._asc.shape[2] - 1) * (law.shape[1] - 1) + 1)
        return Trajectory(np.asarray(breaks, float), compose_law(path, law, scale), names)
    if lam is not None:
        t = compose_on_path(path, breaks, law, names)
        c = np.asarray(t.coeffs, float)
        return Trajectory(np.asarray(t.breaks, float) * lam, c / lam ** np.arange(c.shape[2]), names)
    k = path.knots
    seg = np.clip(np.searchsorted(k, law[:, 0], side="right") - 1, 0, k.size - 2)
    return compose(path.ascending(), k, seg, law, breaks, names)


def backoff(ratio: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
    """Per-joint factor on a limit: 1, or the measured excess inverted (slightly more)."""
    return np.where(ratio > 1 + rtol, (1 - 1e-6) / np.maximum(ratio, 1.0), 1.0)


def time_optimal(path: GeometricPath, lim: Limits, sd0: float, sd1: float,
                 per_segment: int, max_backoff: int, names: tuple[str, ...], torque=None,
                 warm_start: bool = False):
    """The certified time-optimal law without a jerk limit.

    ``torque``: optional ``(model, tmax, resolution_s)``; torque is collocated like the other
    limits and checked by :func:`.dynamics.torque_check` (sampled) on each composed result; a
    joint whose sampled torque exceeds its limit has that limit backed off and the law re-solved.
    ``warm_start``: the law is the jerk NLP's warm start (solved by ``WARM_START_SOLVER``).

    Returns
    -------
    (Trajectory or None, info dict) -- ``info`` has ``rounds``, ``backoff`` (the factor applied
    to each joint's velocity and acceleration limit), ``grid_points``, ``compute_s`` and, for
    the jerk-limited law, the grid profile (``grid``, ``sd``).
    """
    t0 = time.perf_counter()
    grid = path_grid(path, per_segment)
    stations = station_derivatives(path, grid, THETAS)  # (the same in every round)
    vf = np.ones(lim.velocity.size)
    af = np.ones(lim.velocity.size)
    tf = np.ones(lim.velocity.size)
    info: dict = {"grid_points": int(grid.size), "rounds": 0}
    solver = WARM_START_SOLVER if warm_start else "auto"
    traj: Trajectory | None = None
    for rnd in range(max_backoff + 1):
        info["rounds"] = rnd + 1
        tq = None if torque is None else (torque[0], torque[1] * tf)
        sd = solve_topp(path, grid, lim.velocity * vf, lim.acceleration * af, sd0, sd1, tq, solver,
                        stations)
        if sd is None:
            info.update(compute_s=time.perf_counter() - t0, sd=None)
            return None, info
        breaks, law = const_accel_law(grid, sd)
        rv, ra, traj = _ratios(path, grid, sd, breaks, law, names, lim, torque is None, stations)
        rt = _torque_ratio(torque, traj)
        info.update(sd=sd, grid=grid, s_law=(breaks, law), worst_ratio=float(max(rv.max(), ra.max())),
                    torque_ratio=float(rt.max()) if torque is not None else None)
        if rv.max() <= 1 + 1e-9 and ra.max() <= 1 + 1e-9 and rt.max() <= 1 + 1e-9:
            break
        lam = max(rv.max(), np.sqrt(ra.max())) * (1 + 1e-9)
        if sd0 == 0 and sd1 == 0 and lam <= 1 + STRETCH_MAX and rt.max() <= 1 + 1e-9:
            st = _stretched(torque, path, traj, breaks, law, lam, info, names)
            if st is not None:
                traj = st
                break
        vf, af, tf = vf * backoff(rv), af * backoff(ra), tf * backoff(rt)
    if traj is None:  # the last round's law, not composed by _ratios (not certified)
        traj = compose_on_path(path, *info["s_law"], names)
    info.update(compute_s=time.perf_counter() - t0,
                backoff={"velocity": vf.tolist(), "acceleration": af.tolist()})
    if torque is not None:
        info["backoff"]["torque"] = tf.tolist()
    return traj, info


def _ratios(path: GeometricPath, grid: np.ndarray, sd: np.ndarray, breaks: np.ndarray,
            law: np.ndarray, names: tuple[str, ...], lim: Limits, lazy: bool, stations=None):
    """Exact peak/limit ratios per joint of the composed law (velocity, acceleration), and the
    composed law ``p(s(t))`` -- None when ``lazy`` and the law is not accepted as it is.

    Why two sources: :func:`grid_law_peaks` (closed form along ``s``) is ~10x cheaper than the
    extrema of the degree-6 composition, and a law that is backed off or slowed down is
    certified on ANOTHER trajectory, so the composition's extrema would be found for nothing.
    A law accepted as it is, is confirmed on the certificate's own extrema
    (:func:`.exact.peaks`, kept on the trajectory for the certificate to reuse).
    Why ``lazy`` (no torque limit): then nothing else reads a law that is backed off or slowed
    down, so it is composed only when it is the answer (:func:`_stretched` composes the
    slowed-down law itself; the last round's law is composed by the caller).
    """
    pk = grid_law_peaks(path, grid, sd, stations)
    if pk is not None:
        rv, ra = pk[0] / lim.velocity, pk[1] / lim.acceleration
        if rv.max() > 1 + 1e-9 or ra.max() > 1 + 1e-9:
            return rv, ra, None if lazy else compose_on_path(path, breaks, law, names)
    traj = compose_on_path(path, breaks, law, names)
    pv, pa = peaks(traj, 2)
    return pv / lim.velocity, pa / lim.acceleration, traj


def grid_law_peaks(path: GeometricPath, grid: np.ndarray, sd: np.ndarray, stations=None):
    """Exact max |q'|, |q''| per joint of ``p(s(t))`` for a grid profile on a cubic path.

    With ``p1, p2, p3`` the path's derivatives at ``s_i``, on interval ``i`` (``sigma = s - s_i``,
    ``x = x_i + 2 u sigma``) the joint acceleration ``A = p'(s) u + p''(s) x`` is the quadratic
    ``A0 + A1 sigma + A2 sigma^2``, ``A0 = p1 u + p2 x_i``, ``A1 = 3 u p2 + p3 x_i``,
    ``A2 = 5/2 u p3``; and ``d(q'^2)/ds = d(p'^2 x)/ds = 2 p' A``: the speed peaks at the ends
    or at a root of ``A``. Candidates are clipped into the interval (a point inside never
    raises a maximum). Returns ``(pv (n,), pa (n,))``, or None for a path of another degree.
    ``stations``: :func:`.collocation.station_derivatives` on this grid (``THETAS[0] = 0``:
    their first point is ``s_i``, the same derivatives bit for bit), if known.
    """
    if (path._asc if hasattr(path, "_asc") else path.ascending()).shape[2] != 4:
        return None
    s0, ds = grid[:-1], np.diff(grid)[:, None]
    x = sd**2
    if stations is not None and THETAS[0] == 0:
        P1, P2, P3 = stations[0][:, 0], stations[1][:, 0], stations[2]  # (views: the kernel
        # reads them joint-major anyway)
    else:
        P1, P2, P3 = path(s0, 1), path(s0, 2), path(s0, 3)
    if COMPILED:
        pv, pa = _grid_peaks(P1, P2, P3, np.ascontiguousarray(x, float), np.ascontiguousarray(ds[:, 0]))
        return np.sqrt(pv), pa
    xi = x[:-1, None]
    u = (x[1:, None] - xi) / (2 * ds)
    A0, A1, A2 = P1 * u + P2 * xi, 3 * u * P2 + P3 * xi, 2.5 * u * P3
    with np.errstate(divide="ignore", invalid="ignore"):
        vert = -A1 / (2 * A2)
        q = -0.5 * (A1 + np.copysign(np.sqrt(np.maximum(A1**2 - 4 * A2 * A0, 0.0)), A1))
        roots = (q / A2, A0 / q, -A0 / A1)  # stable quadratic roots; the linear root
    acc = [np.abs(A0), np.abs(A0 + ds * (A1 + ds * A2))]
    vel = [P1**2 * xi, (P1 + ds * (P2 + ds * P3 / 2)) ** 2 * x[1:, None]]
    sg = np.clip(np.nan_to_num(vert, nan=0.0), 0.0, ds)
    acc.append(np.abs(A0 + sg * (A1 + sg * A2)))
    for r in roots:
        sg = np.clip(np.nan_to_num(r, nan=0.0), 0.0, ds)
        vel.append((P1 + sg * (P2 + sg * P3 / 2)) ** 2 * (xi + 2 * u * sg))
    return np.sqrt(np.max(np.maximum.reduce(vel), axis=0)), np.max(np.maximum.reduce(acc), axis=0)


@_njit
def _grid_peaks(P1, P2, P3, x, ds):
    """:func:`grid_law_peaks`' candidates in one compiled pass: (max q'^2, max |q''|) per joint.

    The same expressions as the array version; a candidate root whose denominator is zero (or
    that is not finite) is replaced by ``0``, the interval's start, whose candidate is there
    anyway (the array version clips it onto an end). Why joint-major and without branches:
    the loop over the intervals of one joint then runs on vector units (its divisions and
    square roots were the cost: ~4x less time); the maxima are taken after it.
    """
    N, n = P1.shape
    vel = np.empty((n, N))
    acc = np.empty((n, N))
    Q1, Q2, Q3 = np.ascontiguousarray(P1.T), np.ascontiguousarray(P2.T), np.ascontiguousarray(P3.T)
    for j in range(n):
        for i in range(N):
            h = ds[i]
            xi = x[i]
            u = (x[i + 1] - xi) / (2 * h)
            p1, p2, p3 = Q1[j, i], Q2[j, i], Q3[j, i]
            A0 = p1 * u + p2 * xi
            A1 = 3 * u * p2 + p3 * xi
            A2 = 2.5 * u * p3
            a = max(abs(A0), abs(A0 + h * (A1 + h * A2)))
            e = p1 + h * (p2 + h * p3 / 2)
            v = max(p1 * p1 * xi, e * e * x[i + 1])
            r = min(max(-A1 / (2 * A2), 0.0), h) if A2 != 0.0 else 0.0
            a = max(a, abs(A0 + r * (A1 + r * A2)))
            q = -0.5 * (A1 + np.copysign(np.sqrt(max(A1 * A1 - 4 * A2 * A0, 0.0)), A1))
            r = q / A2  # the two quadratic roots, then the linear one
            r = min(max(r, 0.0), h) if A2 != 0.0 and abs(r) < np.inf else 0.0
            e = p1 + r * (p2 + r * p3 / 2)
            v = max(v, e * e * (xi + 2 * u * r))
            r = A0 / q
            r = min(max(r, 0.0), h) if q != 0.0 and abs(r) < np.inf else 0.0
            e = p1 + r * (p2 + r * p3 / 2)
            v = max(v, e * e * (xi + 2 * u * r))
            r = -A0 / A1
            r = min(max(r, 0.0), h) if A1 != 0.0 and abs(r) < np.inf else 0.0
            e = p1 + r * (p2 + r * p3 / 2)
            vel[j, i] = max(v, e * e * (xi + 2 * u * r))
            acc[j, i] = a
    pv = np.zeros(n)
    pa = np.zeros(n)
    for j in range(n):
        for i in range(N):
            pv[j] = max(pv[j], vel[j, i])
            pa[j] = max(pa[j], acc[j, i])
    return pv, pa


def _stretched(torque, path: GeometricPath, traj: Trajectory | None, breaks: np.ndarray,
               law: np.ndarray, lam: float, info: dict, names: tuple[str, ...]) -> Trajectory | None:
    """The law slowed down by ``lam`` (``info`` updated), or None when torque then fails.

    Why: a small excess costs less duration as an exact uniform slow-down than a re-solve
    costs time; the end speeds are 0, so the slow-down keeps them. Torque does not scale with
    the slow-down (gravity does not), so it is checked again. ``q(t / lam)`` is the composed
    motion with its breaks times ``lam`` and local coefficient ``k`` over ``lam^k`` -- the
    composition of the stretched law, without composing again (``traj`` None: the law was not
    composed yet; :func:`compose_on_path` gives the same coefficients directly).
    """
    sb, sl = stretch(breaks, law, lam)
    if traj is None:
        st = compose_on_path(path, breaks, law, names, lam)
    else:
        c = np.asarray(traj.coeffs, float)
        st = Trajectory(np.asarray(traj.breaks, float) * lam, c / lam ** np.arange(c.shape[2]),
                        traj.joint_names)
    rt2 = _torque_ratio(torque, st)
    if rt2.max() > 1 + 1e-9:
        return None
    info.update(sd=info["sd"] / lam, s_law=(sb, sl), time_stretch=float(lam),
                torque_ratio=float(rt2.max()) if torque is not None else None)
    return st


def _torque_ratio(torque, traj: Trajectory) -> np.ndarray:
    """Sampled |tau| / limit per joint (zeros without a torque limit)."""
    if torque is None:
        return np.zeros(1)
    return torque_check(torque[0], traj, torque[1], torque[2]).ratio


@_njit
def quadratic_excursion(knots, breaks, law):
    """:func:`.planner.law_stays_on_path` of a quadratic law (P, 3) whose speed is >= 0 at both
    ends of every piece (so monotone: its extrema are its end values), compiled; NaN when a
    piece's speed is negative at an end (the caller then finds the extrema exactly)."""
    worst = -np.inf
    last = knots.size - 2
    for p in range(law.shape[0]):
        h = breaks[p + 1] - breaks[p]
        if not (law[p, 1] >= 0 and law[p, 1] + 2 * law[p, 2] * h >= 0):
            return np.nan
        seg = min(max(np.searchsorted(knots, law[p, 0], side="right") - 1, 0), last)
        lo = law[p, 0]
        hi = lo + h * (law[p, 1] + h * law[p, 2])
        worst = max(worst, knots[seg] - lo, hi - knots[seg + 1])
    return max(worst, 0.0)
