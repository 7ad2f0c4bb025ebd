"""Baselines for ``waypoints_min_time`` cases, run on the same inputs as optitraj's planners.

- ``ruckig_chain``: community Ruckig has no intermediate waypoints, so the motion is chained
  state-to-state through them with rest at each waypoint (always feasible). Each piece is
  Ruckig's time-optimal jerk-limited profile, converted exactly to a piecewise cubic. Ruckig
  does not enforce position limits; the certificate shows where that matters.
- ``toppra_path``: TOPP-RA along a cubic spline through the waypoints (parameterized by
  accumulated chord length), with the same velocity/acceleration limits. At rest at both ends by
  default; a nonzero start (end) velocity clamps the spline's tangent there to the velocity's
  direction and sets TOPP-RA's path speed so that ``q'(s) sd`` equals it exactly. Boundary
  accelerations cannot be imposed (TOPP-RA chooses ``sdd``): ``accepts`` refuses them and
  ``relaxable`` lets a comparison run it anyway, the certificate then measures the mismatch.
  TOPP-RA has no jerk limit and enforces its limits only at its grid points; its
  constant-acceleration output is converted exactly (degree-6 pieces) and certified against the
  case's limits like everything else.

``compute_s`` in ``solver_stats`` is each tool's own computation (Ruckig: ``calculate()``
summed over the pieces; TOPP-RA: ``TOPPRA(...)`` + ``compute_trajectory``); our exact
conversion of their output is not on their clock.
"""

from __future__ import annotations

import time

import numpy as np

from ..certification import ruckig_to_trajectory, toppra_to_trajectory
from ..planners import Planner, PlanOutput, planner
from ..status import Status
from ..trajectory import concatenate

GRID_PER_SEGMENT = 101  # TOPP-RA grid points per waypoint segment (ends shared)


def _rest_only(case) -> str | None:
    if not case.at_rest:
        return "supports rest at the start and end only (zero velocity and acceleration)"
    return None


@planner("ruckig_chain")
class RuckigChain(Planner):
    kinds = ("waypoints_min_time",)
    description = "Ruckig (community) chained through the waypoints, rest at each."

    def accepts(self, case) -> str | None:
        r = super().accepts(case) or _rest_only(case)
        if r:
            return r
        if case.limits.jerk is None:
            return "Ruckig needs a jerk limit"
        return None

    def plan(self, case) -> PlanOutput:
        import ruckig

        lim = case.numeric_limits()
        q = case.q()
        n = q.shape[1]
        otg = ruckig.Ruckig(n)
        pieces, calc_s = [], 0.0
        for k in range(q.shape[0] - 1):
            inp = ruckig.InputParameter(n)
            inp.current_position = q[k].tolist()
            inp.target_position = q[k + 1].tolist()
            inp.max_velocity = lim.velocity.tolist()
            inp.max_acceleration = lim.acceleration.tolist()
            inp.max_jerk = lim.jerk.tolist()
            tr = ruckig.Trajectory(n)
            t0 = time.perf_counter()
            res = otg.calculate(inp, tr)
            calc_s += time.perf_counter() - t0
            if res not in (ruckig.Result.Working, ruckig.Result.Finished):
                return PlanOutput(Status.SOLVER_FAILED, None, limits=lim,
                                  message=f"Ruckig returned {res} on segment {k}",
                                  solver_stats={"compute_s": calc_s})
            if tr.duration > 0:
                pieces.append(ruckig_to_trajectory(tr, case.joint_names))
        traj = concatenate(pieces)
        times = np.concatenate([[0.0], np.cumsum([p.duration for p in pieces])])
        return PlanOutput(
            Status.FEASIBLE, traj, limits=lim, objective=traj.duration, solver="ruckig",
            message="rest at every waypoint (community Ruckig has no intermediate waypoints); "
                    "position limits are not enforced by Ruckig",
            conditions=case.waypoint_conditions(times),
            metrics={"segment_durations_s": np.diff(times)},
            solver_stats={"compute_s": calc_s},
        )


def _accel_issue(case) -> str | None:
    if any(np.any(case.boundary(k)) for k in ("start_acceleration", "end_acceleration")):
        return ("TOPP-RA sets only a scalar path speed at the ends: nonzero boundary "
                "accelerations cannot be imposed")
    return None


def spline_path(case):
    """TOPP-RA's spline through the waypoints and its boundary path speeds.

    Returns
    -------
    path : toppra.SplineInterpolator
        Cubic spline in the accumulated chord length normalized to [0, 1]; not-a-knot at an end
        at rest, else its tangent clamped to ``L * v / |v|`` (``L``: total chord length).
    ss : ndarray, shape (M+1,)
        Path parameter of each waypoint.
    sd : tuple of float
        Start and end path speeds ``|v| / L`` (0 at rest): ``q'(s) sd = v`` exactly.
    """
    import toppra as ta

    q = case.q()
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    if np.any(np.diff(chord) <= 0):
        raise ValueError("repeated waypoint")
    L = float(chord[-1])
    bc, sd = [], []
    for key in ("start_velocity", "end_velocity"):
        v = case.boundary(key)
        speed = float(np.linalg.norm(v))
        bc.append("not-a-knot" if speed == 0 else (1, v * (L / speed)))
        sd.append(speed / L)
    bc_type = "not-a-knot" if bc == ["not-a-knot"] * 2 else tuple(bc)
    return ta.SplineInterpolator(chord / L, q, bc_type=bc_type), chord / L, tuple(sd)


@planner("toppra_path")
class ToppraPath(Planner):
    kinds = ("waypoints_min_time",)
    description = "TOPP-RA along a cubic spline through the waypoints (no jerk limit)."

    def accepts(self, case) -> str | None:
        return super().accepts(case) or _accel_issue(case)

    def relaxable(self, case) -> bool:
        """Runs with nonzero boundary accelerations (not imposed; the certificate measures them)."""
        return super().accepts(case) is None

    def plan(self, case) -> PlanOutput:
        from ..adapters import toppra as adapter

        adapter.quiet()
        lim = case.numeric_limits()
        try:
            path, ss, (sd0, sd1) = spline_path(case)
        except ValueError as exc:
            return PlanOutput(Status.INVALID, None, limits=lim, message=str(exc))
        # Why: ~100 grid points per segment keeps the between-grid violations small (they are
        # measured, not assumed away) at a modest cost.
        grid = adapter.segment_grid(ss, GRID_PER_SEGMENT)
        t0 = time.perf_counter()
        inst = adapter.instance(adapter.constraints(lim.velocity, lim.acceleration), path,
                                grid, parametrizer="ParametrizeConstAccel")
        out = inst.compute_trajectory(sd0, sd1)
        stats = {"compute_s": time.perf_counter() - t0}
        if out is None:
            return PlanOutput(Status.SOLVER_FAILED, None, limits=lim, solver_stats=stats,
                              message="TOPP-RA found no parameterization")
        traj = toppra_to_trajectory(out, case.joint_names)
        t_way = np.interp(ss, out._ss, out._ts)  # when the path passes each waypoint
        note = "no jerk limit in TOPP-RA" if lim.jerk is not None else ""
        acc = "boundary accelerations not imposed" if _accel_issue(case) else ""
        return PlanOutput(
            Status.FEASIBLE, traj, limits=lim, objective=traj.duration, solver="toppra",
            message="; ".join(x for x in (note, "limits enforced at grid points only", acc) if x),
            conditions=case.waypoint_conditions(t_way),
            metrics={"gridpoints": int(grid.size)},
            solver_stats=stats,
        )
