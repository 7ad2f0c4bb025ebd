"""COPP (``copp-py``: Rust TOPP2-RA and TOPP3-SOCP) as baselines, on TOPP-RA's inputs.

Every planner here gives COPP the SAME path object and the SAME station grid as the TOPP-RA
baseline of its case kind, through :mod:`.copp_adapter`:

- ``copp_path_min_time``: TOPP2-RA on a ``path_min_time`` case without a jerk limit; path and
  grid those of ``toppra_path_min_time`` (toppra's ``SplineInterpolator`` or the case's exact
  pieces; toppra's default grid). Its constant-acceleration law is converted exactly.
- ``copp_path_jerk``: COPP's TOPP3 recipe (TOPP2-RA, ``amax_substitute``, TOPP3-SOCP linearized
  at that profile, ``force_positive_a``, ``s_to_t_topp3``) on the same grid plus every knot and
  one station just before it (the jerk rows then see ``q'''`` from both sides of a knot).
- ``copp_path_jerk_plain``: the same on the plain grid; without the knot stations its law is
  known to exceed the jerk limit near knots: the certificate reports it, nothing corrects it.
- ``copp_waypoints``: ``waypoints_min_time`` at rest, on ``toppra_path``'s spline through the
  waypoints and its grid (100 intervals per segment): TOPP2-RA, or the knot-station TOPP3
  when the case has a jerk limit.

TOPP3's ``s(t)`` is not polynomial: its motion is a :class:`~optitraj.trajectory.SampledTrajectory`
(:func:`.copp_adapter.topp3_sampled`; the certificate states its resolution).
``solver_stats["compute_s"]`` holds COPP's own calls only (:func:`.copp_adapter.run_copp`).
Torque limits (a case with a robot) are COPP's own ``add_torque_limits`` with the case's inverse
dynamics as COPP's callback (the same model and call as TOPP-RA's ``JointTorqueConstraint``).
"""

from __future__ import annotations

import importlib.util
import time

import numpy as np

from ..backends import quiet_toppra
from ..planners import Planner, PlanOutput, planner
from ..status import Status
from .copp_adapter import (
    knots_of,
    per_segment_grid,
    run_copp,
    topp2_trajectory,
    topp3_sampled,
    toppra_default_grid,
    with_knot_stations,
)

#: grid intervals per waypoint segment of the ``toppra_path`` waypoint baseline
WAYPOINT_GRID_PER_SEGMENT = 100


def _copp_missing() -> str | None:
    if importlib.util.find_spec("copp_py") is None:
        return "copp-py is not installed (pip install copp-py)"
    return None


def _solve_failed(exc: Exception, lim) -> PlanOutput:
    return PlanOutput(Status.SOLVER_FAILED, None, lim, solver="copp",
                      message=f"COPP found no parameterization: {exc}")


def _shared_path(case):
    """The path ``toppra_path_min_time`` builds for the case: toppra's ``SplineInterpolator``
    through the waypoints at the case's path parameter, else the case's exact pieces."""
    import toppra as ta

    if case.positions is not None:
        return ta.SplineInterpolator(case.ss(), case.q())
    return case.path()


def _motion(path, run, jerk: bool, names):
    return topp3_sampled(path, run, names) if jerk else topp2_trajectory(path, run, names)


class _CoppPathCase(Planner):
    """COPP on a ``path_min_time`` case; subclasses choose the law and the grid."""

    kinds = ("path_min_time",)
    jerk_law = False
    knot_stations = False

    def accepts(self, case) -> str | None:
        r = super().accepts(case) or _copp_missing()
        if r:
            return r
        if self.jerk_law and case.limits.jerk is None:
            return "COPP TOPP3 needs a jerk limit (without one use copp_path_min_time)"
        if not self.jerk_law and case.limits.jerk is not None:
            return "COPP TOPP2-RA cannot enforce a jerk limit (use copp_path_jerk)"
        return None

    def warm_up(self) -> None:
        """Load COPP's compiled module once per process (outside the timed solve)."""
        import copp_py  # noqa: F401

    def plan(self, case, reference=None) -> PlanOutput:
        quiet_toppra()
        lim = case.numeric_limits()
        path = _shared_path(case)
        t0 = time.perf_counter()
        grid = toppra_default_grid(path)
        if self.knot_stations:
            grid = with_knot_stations(grid, knots_of(path))
        # Why recorded: TOPPRA(...) proposes this grid inside its own clock; COPP is given it
        grid_s = time.perf_counter() - t0
        ends = (case.start_path_velocity ** 2, case.end_path_velocity ** 2)
        tl = case.torque_limits()
        model = None if tl is None else case.dynamics()
        try:
            run = run_copp(path, grid, lim, ends, jerk=self.jerk_law, torque=tl,
                           inverse_dynamics=None if model is None else
                           (lambda q, qd, qdd: model.rne(q, qd, qdd)))
        except Exception as exc:  # copp_py.CoppError or no accepted Clarabel status
            return _solve_failed(exc, lim)
        traj = _motion(path, run, self.jerk_law, case.joint_names)
        return PlanOutput(
            Status.FEASIBLE, traj, lim, objective=traj.duration, solver=self.solver_name,
            message=self.note(lim), conditions=case.end_conditions(traj),
            metrics={"gridpoints": int(grid.size), "path_deviation": 0.0,
                     "copp_duration_s": run.duration},
            solver_stats={**run.stats, "grid_s": grid_s})

    solver_name = "copp TOPP2-RA"

    def note(self, lim) -> str:
        """What the result's message says about where the limits hold."""
        extra = "; no jerk limit in TOPP2-RA" if lim.jerk is not None else ""
        return "limits enforced at COPP's stations only" + extra


@planner("copp_path_min_time")
class CoppPathMinTime(_CoppPathCase):
    description = "COPP TOPP2-RA on TOPP-RA's path and grid; no jerk limit."

    def relaxable(self, case) -> bool:
        """Runs without the jerk limit (the certificate then measures the jerk), as TOPP-RA."""
        return Planner.accepts(self, case) is None and _copp_missing() is None


@planner("copp_path_jerk")
class CoppPathJerk(_CoppPathCase):
    description = "COPP TOPP3-SOCP on TOPP-RA's path and grid plus a station before each knot."
    jerk_law = True
    knot_stations = True
    solver_name = "copp TOPP3-SOCP"

    def note(self, lim) -> str:
        return ("limits enforced at COPP's stations (a station before each knot); motion "
                "sampled (TOPP3's s(t) is not polynomial)")


@planner("copp_path_jerk_plain")
class CoppPathJerkPlain(CoppPathJerk):
    description = "COPP TOPP3-SOCP on TOPP-RA's plain grid (exceeds jerk near knots)."
    knot_stations = False

    def note(self, lim) -> str:
        return ("limits enforced at COPP's stations only, no station before the knots (known "
                "to exceed the jerk limit near knots); motion sampled")


@planner("copp_waypoints")
class CoppWaypoints(Planner):
    kinds = ("waypoints_min_time",)
    description = "COPP along toppra_path's cubic spline through the waypoints (TOPP3 with jerk)."

    def accepts(self, case) -> str | None:
        r = super().accepts(case) or _copp_missing()
        if r:
            return r
        if not case.at_rest:
            return "supports rest at the start and end only (zero velocity and acceleration)"
        return None

    def warm_up(self) -> None:
        """Load COPP's compiled module once per process (outside the timed solve)."""
        import copp_py  # noqa: F401

    def plan(self, case) -> PlanOutput:
        import toppra as ta

        lim = case.numeric_limits()
        q = case.q()
        chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
        if np.any(np.diff(chord) <= 0):
            return PlanOutput(Status.INVALID, None, limits=lim, message="repeated waypoint")
        ss = chord / chord[-1]
        path = ta.SplineInterpolator(ss, q)
        jerk = lim.jerk is not None
        grid = per_segment_grid(ss, WAYPOINT_GRID_PER_SEGMENT)
        if jerk:
            grid = with_knot_stations(grid, ss)
        try:
            run = run_copp(path, grid, lim, jerk=jerk)
        except Exception as exc:  # copp_py.CoppError or no accepted Clarabel status
            return _solve_failed(exc, lim)
        traj = _motion(path, run, jerk, case.joint_names)
        t_way = np.interp(ss, run.grid, run.t_s - run.t_s[0])  # the waypoints are stations
        law = "TOPP3-SOCP, a station before each knot; motion sampled" if jerk else "TOPP2-RA"
        return PlanOutput(
            Status.FEASIBLE, traj, limits=lim, objective=traj.duration, solver=f"copp {law}",
            message=f"COPP {law}; limits enforced at its stations only",
            conditions=case.waypoint_conditions(t_way),
            metrics={"gridpoints": int(grid.size)}, solver_stats=run.stats)
