"""The one adapter to COPP (``copp-py``, import ``copp_py``): grids, the timed solves, conversions.

COPP (Rust; TOPP2-RA, TOPP3-LP/SOCP on Clarabel) takes a path as a callable giving ``q, q',
q'', q'''`` at stations ``s``. Every COPP baseline hands it the SAME path object TOPP-RA gets
(a ``toppra.SplineInterpolator``, or the case's exact pieces) through :class:`PathEvaluator`,
and the SAME station grid (:func:`toppra_default_grid`, :func:`per_segment_grid`).

Clocks: :func:`run_copp` times only COPP's own calls, i.e. its constraint rows on its ``Robot``
(it samples the path through the evaluator, as ``toppra.algorithm.TOPPRA(...)`` does), the
solve(s) including its own warm start, and its ``s -> t`` integration. The shared path, the
conversion to our trajectory (:func:`topp2_trajectory`, :func:`topp3_sampled`) and every
check stay outside.

Conversions: TOPP2's profile ``a = s'^2`` is linear in ``s`` per station interval, i.e. constant
path acceleration, the same law as TOPP-RA's ``ParametrizeConstAccel``; it is converted exactly
by :func:`optitraj.certification.toppra_to_trajectory`. TOPP3's ``a(s)`` is quadratic in ``s``
per interval (``b = s''`` linear): ``s(t)`` is not a polynomial, so the motion is sampled
(:func:`topp3_sampled`, resolution stated by the trajectory).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from ..certification import toppra_to_trajectory
from ..trajectory import SampledTrajectory, Trajectory
from ..verify import Limits

#: fraction of the station spacing before a knot where :func:`with_knot_stations` adds a station
#: (Why 1 %: 1e-4 made Clarabel slower by 2-4x and fail on some paths; 1 % kept the measured
#: jerk excess at 0.0-0.3 %, see benchmarks/bench_copp.py)
KNOT_STATION_FRACTION = 1e-2


class PathEvaluator:
    """COPP's evaluator protocol over a path whose pieces are a scipy ``PPoly`` (``path.cspl``).

    Parameters
    ----------
    path : toppra.SplineInterpolator or optitraj GeometricPath
        Anything with ``cspl`` (a ``PPoly``, values (N, n) at N stations).

    Notes
    -----
    Why ``cspl`` and not ``path(s, order)``: toppra's ``SplineInterpolator`` stops at order 2,
    and COPP's jerk rows need ``q'''``; ``cspl(s, k)`` is the same spline TOPP-RA evaluates.
    """

    def __init__(self, path) -> None:
        pp = getattr(path, "cspl", None)
        if pp is None:
            raise TypeError(f"COPP adapter needs a path with PPoly pieces (cspl), not "
                            f"{type(path).__name__}")
        self.pp = pp
        self.dim = int(np.asarray(pp(pp.x[:1])).reshape(1, -1).shape[1])

    def _eval(self, s: np.ndarray, orders: int) -> tuple[np.ndarray, ...]:
        s = np.asarray(s, float)
        return tuple(np.ascontiguousarray(np.asarray(self.pp(s, k), float).reshape(s.size, -1))
                     for k in range(orders))

    def evaluate_q(self, s: np.ndarray) -> np.ndarray:
        """``q`` at stations ``s`` (N,): shape (N, n)."""
        return self._eval(s, 1)[0]

    def evaluate_up_to_2nd(self, s: np.ndarray) -> tuple[np.ndarray, ...]:
        """``q, q', q''`` at stations ``s`` (N,): each (N, n)."""
        return self._eval(s, 3)

    def evaluate_up_to_3rd(self, s: np.ndarray) -> tuple[np.ndarray, ...]:
        """``q, q', q'', q'''`` at stations ``s`` (N,): each (N, n)."""
        return self._eval(s, 4)


def knots_of(path) -> np.ndarray:
    """Breakpoints (K+1,) of the path's pieces."""
    return np.asarray(path.cspl.x, float)


def toppra_default_grid(path) -> np.ndarray:
    """The grid ``toppra.algorithm.TOPPRA`` proposes when given none (``toppra_path_min_time``):
    ``propose_gridpoints`` with TOPPRA's default ``max_err_threshold=1e-3, min_nb_points=100``."""
    from toppra.interpolator import propose_gridpoints

    return np.asarray(propose_gridpoints(path, max_err_threshold=1e-3, min_nb_points=100), float)


def per_segment_grid(ss: np.ndarray, per_segment: int) -> np.ndarray:
    """``per_segment`` equal intervals on every waypoint segment ``[ss[i], ss[i+1]]`` (the
    ``toppra_path`` waypoint baseline's grid with ``per_segment=100``)."""
    ss = np.asarray(ss, float)
    return np.unique(np.concatenate([np.linspace(a, b, per_segment + 1)
                                     for a, b in zip(ss[:-1], ss[1:])]))


def with_knot_stations(grid: np.ndarray, knots: np.ndarray,
                       fraction: float = KNOT_STATION_FRACTION) -> np.ndarray:
    """``grid`` plus every interior knot and one station just before it.

    Why: a station's jerk row uses ``q'''`` there, and at a knot a ``PPoly`` gives the right
    piece's value; the interval ending at the knot then has no row with the left piece's
    ``q'''``. The extra station ``fraction`` of the local spacing before the knot gives it one.
    """
    inner = np.asarray(knots, float)[1:-1]
    g = np.union1d(grid, inner)
    i = np.searchsorted(g, inner)
    return np.union1d(g, inner - fraction * (g[i] - g[i - 1]))


@dataclass(frozen=True)
class CoppRun:
    """One COPP solve on a station grid.

    Attributes
    ----------
    grid : (N,) stations.
    a : (N,) ``s'^2`` at the stations.
    b : (N-1,) TOPP2: path acceleration per interval; (N,) TOPP3: ``s''`` at the stations.
    t_s : (N,) COPP's arrival time at each station.
    num_stationary : (start, end) stationary intervals of a TOPP3 profile ((0, 0) for TOPP2).
    stats : solver_stats entries: ``compute_s`` (COPP's calls), ``setup_s``, ``solve_s`` ...
    """

    grid: np.ndarray
    a: np.ndarray
    b: np.ndarray
    t_s: np.ndarray
    num_stationary: tuple[int, int] = (0, 0)
    stats: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return float(self.t_s[-1] - self.t_s[0])


def _robot(evaluator: PathEvaluator, grid: np.ndarray, lim: Limits, jerk: bool,
           torque=None, inverse_dynamics=None):
    """COPP's station buffer with the velocity, acceleration (jerk, torque) rows on ``grid``."""
    import copp_py as copp

    n = grid.size
    cpath = copp.Path.from_evaluator_3rd(evaluator, float(grid[0]), float(grid[-1]))
    robot = copp.Robot(evaluator.dim, capacity=n, inverse_dynamics=inverse_dynamics)
    robot.append_s(grid)
    (robot.set_q_from_path_3rd if jerk else robot.set_q_from_path_2nd)(cpath, 0, n)
    v, a = np.asarray(lim.velocity, float), np.asarray(lim.acceleration, float)
    robot.add_velocity_limits(v, -v, start_idx_s=0, length=n)
    robot.add_acceleration_limits(a, -a, start_idx_s=0, length=n)
    if jerk:
        j = np.asarray(lim.jerk, float)
        robot.add_jerk_limits(j, -j, start_idx_s=0, length=n)
    if torque is not None:
        tau = np.asarray(torque, float)
        robot.add_torque_limits(tau, -tau, start_idx_s=0, length=n)
    return robot


def _topp2(constraints, n: int, a_boundary: tuple[float, float]) -> np.ndarray:
    import copp_py as copp

    ra = copp.solver.topp2_ra
    return np.asarray(ra.solve(ra.Problem(constraints, (0, n - 1), a_boundary)), float)


def _topp3(constraints, grid: np.ndarray, a_ra: np.ndarray, a_boundary, solver: str):
    """COPP's TOPP3 recipe: TOPP2-RA's profile caps ``a`` (``amax_substitute``) and is the
    linearization point; then ``force_positive_a`` before the time integration."""
    import copp_py as copp

    mod = {"socp": copp.solver.topp3_socp, "lp": copp.solver.topp3_lp}[solver]
    a_ra = np.maximum(a_ra, 0.0)
    constraints.amax_substitute(a_ra, 0)
    prob = mod.Problem(constraints, a_ra, idx_s_start=0, a_boundary=a_boundary,
                       b_boundary=(0.0, 0.0), num_stationary_max=1)
    res = mod.solve_expert(prob, mod.Options(allow_almost_solved=True))
    if res.profile is None:
        raise RuntimeError(f"COPP TOPP3-{solver.upper()}: Clarabel status {res.solver_status}")
    profile = res.profile
    positive = bool(profile.force_positive_a(grid))
    return profile, {"clarabel_iterations": int(res.iterations),
                     "clarabel_status": str(res.solver_status), "force_positive_a_ok": positive}


def run_copp(path, grid: np.ndarray, lim: Limits, a_boundary: tuple[float, float] = (0.0, 0.0),
             *, jerk: bool = False, solver: str = "socp", torque=None,
             inverse_dynamics=None) -> CoppRun:
    """COPP's TOPP2-RA (``jerk=False``) or TOPP3 (``jerk=True``) on ``grid``, timed.

    Parameters
    ----------
    path : the path object TOPP-RA gets (``cspl`` pieces).
    grid : (N,) strictly increasing stations from the path's start to its end.
    lim : limits with velocity and acceleration (and jerk when ``jerk``), shape (n,) each.
    a_boundary : ``s'^2`` at the start and the end.
    solver : ``"socp"`` or ``"lp"`` (TOPP3 only).
    torque, inverse_dynamics : ``|tau| <= torque`` (n,) with ``tau = inverse_dynamics(q, dq, ddq)``
        (COPP's ``add_torque_limits``: the callback runs on COPP's clock, as TOPP-RA's does).

    Raises
    ------
    copp_py.CoppError or RuntimeError
        COPP found no profile (infeasible, or its solver failed).
    """
    import copp_py as copp

    grid = np.ascontiguousarray(grid, float)
    evaluator = PathEvaluator(path)
    t0 = time.perf_counter()
    robot = _robot(evaluator, grid, lim, jerk, torque, inverse_dynamics)
    t1 = time.perf_counter()
    cons = robot.constraints
    a = _topp2(cons, grid.size, a_boundary)
    extra: dict = {}
    if jerk:
        profile, extra = _topp3(cons, grid, a, a_boundary, solver)
        _, t_s = copp.interpolation.s_to_t_topp3(grid, profile)
        a, b, stationary = profile.a, profile.b, tuple(profile.num_stationary)
    else:
        _, t_s = copp.interpolation.s_to_t_topp2(grid, a)
        b, stationary = copp.interpolation.a_to_b_topp2(grid, a), (0, 0)
    t2 = time.perf_counter()
    stats = {"compute_s": t2 - t0, "setup_s": t1 - t0, "solve_s": t2 - t1,
             "stations": int(grid.size), **extra}
    return CoppRun(grid, np.asarray(a, float), np.asarray(b, float), np.asarray(t_s, float),
                   stationary, stats)


def topp2_trajectory(path, run: CoppRun, names: tuple[str, ...] = ()) -> Trajectory:
    """Exact ``q(s(t))`` of a TOPP2 run: its constant-acceleration law in TOPP-RA's layout,
    converted by :func:`optitraj.certification.toppra_to_trajectory` (cut at path knots)."""
    law = SimpleNamespace(_path=path, _ss=run.grid, _velocities=np.sqrt(np.maximum(run.a, 0.0)),
                          _ts=run.t_s, _us=run.b)
    return toppra_to_trajectory(law, names)


def _sample_times(t_s: np.ndarray, per_interval: int,
                  max_step: float) -> tuple[np.ndarray, np.ndarray]:
    """Times (M,) and their station interval (M,): equal steps in each interval, at least
    ``per_interval`` and at most ``max_step`` apart, plus one just before the interval's end
    (the left limit there: the jerk jumps at stations)."""
    dt = np.diff(t_s)
    count = np.maximum(per_interval, np.ceil(dt / max_step)).astype(int) + 1
    k = np.repeat(np.arange(dt.size), count)
    j = np.arange(k.size) - np.repeat(np.cumsum(count) - count, count)
    frac = np.where(j == count[k] - 1, 1.0 - 1e-7, j / (count[k] - 1))
    return np.append(t_s[k] + frac * dt[k], t_s[-1]), np.append(k, dt.size - 1)


def _law_derivatives(run: CoppRun, tt: np.ndarray, k: np.ndarray, s: np.ndarray):
    """``s', s'', s'''`` at times ``tt`` in intervals ``k`` from the TOPP3 profile:
    ``a(x) = a_k + 2 b_k x + beta x^2`` (``x = s - s_k``, ``beta = (b_{k+1} - b_k) / h_k``), so
    ``s' = sqrt(a)``, ``s'' = b_k + beta x``, ``s''' = beta s'``; in a stationary block COPP's law
    is ``s0 + c tau^3`` (``c = a_m^1.5 / (27 (s_m - s0)^2)``, ``m`` the block's last station)."""
    g, a, b = run.grid, run.a, run.b
    x = s - g[k]
    beta = (b[k + 1] - b[k]) / np.diff(g)[k]
    sd = np.sqrt(np.maximum(a[k] + 2 * b[k] * x + beta * x * x, 0.0))
    sdd = b[k] + beta * x
    sddd = beta * sd
    n0, n1 = run.num_stationary
    blocks = []
    if n0:
        blocks.append((k < n0, n0, g[0], run.t_s[0]))
    if n1:
        m = g.size - n1 - 1
        blocks.append((k >= m, m, g[-1], run.t_s[-1]))
    for inside, m, s_end, t_end in blocks:
        c = a[m] ** 1.5 / (27.0 * (g[m] - s_end) ** 2)
        tau = tt[inside] - t_end
        sd[inside], sdd[inside], sddd[inside] = 3 * c * tau**2, 6 * c * tau, 6 * c
    return sd, sdd, sddd


def topp3_sampled(path, run: CoppRun, names: tuple[str, ...] = (), per_interval: int = 8,
                  max_step: float = 2e-3) -> SampledTrajectory:
    """``q(s(t))`` of a TOPP3 run sampled at least ``per_interval`` times per station interval
    and at most ``max_step`` seconds apart (+1 just before each interval's end), with the
    chain-rule velocity, acceleration and jerk at every sample.

    ``s(t)`` at the samples is COPP's own inverse (``t_to_s_topp3_samples``); the derivatives
    come from the profile (:func:`_law_derivatives`). The check made on it is sampled: its
    resolution is ``SampledTrajectory.resolution`` (largest sample spacing).
    """
    import copp_py as copp

    tt, k = _sample_times(run.t_s, per_interval, max_step)
    profile = copp.Profile3rd(run.a, run.b, run.num_stationary)
    s = np.asarray(copp.interpolation.t_to_s_topp3_samples(run.grid, profile, run.t_s, tt), float)
    if not np.all(np.isfinite(s)):
        raise RuntimeError("COPP's s(t) is not finite at some samples")
    s = np.clip(s, run.grid[0], run.grid[-1])
    sd, sdd, sddd = (x[:, None] for x in _law_derivatives(run, tt, k, s))
    pp = path.cspl
    q, d1, d2, d3 = (np.asarray(pp(s, m), float).reshape(s.size, -1) for m in range(4))
    return SampledTrajectory(
        tt - tt[0], q, velocity=d1 * sd, acceleration=d2 * sd**2 + d1 * sdd,
        jerk=d3 * sd**3 + 3 * d2 * sd * sdd + d1 * sddd, joint_names=names)
