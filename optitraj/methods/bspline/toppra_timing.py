"""TOPP-RA baseline for paper 001's door path: the same operating-space B-spline path (the
no-opt allocation fixes its geometry), mapped to joint space by the IK on a dense grid of the
path parameter, time-parameterized optimally under the same joint velocity/acceleration limits.
Its duration and jerk are reported beside the B-spline results at T_total; the returned
trajectory is TOPP-RA's cubic spline in time, certified exactly (``as_trajectory`` of its
``cspl``). Torque limits are not wired (documented)."""

from __future__ import annotations

import numpy as np

from ...certification import as_trajectory
from ...curves.bspline import interpolate
from ...planners import Planner, PlanOutput, planner
from ...status import Status
from ...verify import Limits
from .door import DEG, door_key_poses

GRID = 1000  # TOPP-RA grid steps along the path parameter s in [0, 1]
JOINTS = tuple(f"theta{i + 1}" for i in range(6))


@planner("bspline_toppra")
class BSplineToppra(Planner):
    kinds = ("door_bspline",)
    description = "TOPP-RA on the operating-space door path mapped to joint space (baseline)."

    def accepts(self, case):
        base = super().accepts(case)
        if base is None and case.space != "operating":
            return "TOPP-RA baseline needs space: operating"
        return base

    def plan(self, case) -> PlanOutput:
        import toppra as ta

        from ...adapters import toppra as adapter
        from ...robots.rss_parallel import RSSParallel
        from ...verify import verify

        adapter.quiet()
        robot = RSSParallel()
        P = door_key_poses(case.path.b_a, case.path.h_a, case.path.blend, case.path.z0,
                           np.asarray(case.path.rotations_deg))
        h = np.array([case.T1, case.T2, case.T2, case.T1])
        curve, _ = interpolate(P, np.r_[0.0, np.cumsum(h)], case.degree)
        # path parameter s = t / T of the B-spline (its geometry, not its timing)
        s = np.linspace(0.0, 1.0, 401)
        q = np.array(robot.ik(tuple(curve(s * curve.duration).T))).T
        path = ta.SplineInterpolator(s, q)
        L = case.limits
        v, a = np.full(6, L.velocity), np.full(6, L.acceleration)
        limits = Limits(np.tile(np.deg2rad(L.position_deg), (6, 1)), v, a)
        grid = adapter.uniform_grid(GRID)

        def run(factor):
            jt = adapter.instance(adapter.constraints(v, a, scale=factor), path, grid
                                  ).compute_trajectory(0.0, 0.0)
            return None if jt is None else (jt, as_trajectory(jt, JOINTS))

        # Why the back-off: TOPP-RA enforces the limits at its grid points only and its
        # spline overshoots between them; we shrink the limits it sees by the exact worst
        # ratio until the exact certificate passes, and report the factor and the first excess.
        out = adapter.back_off(run, lambda r: verify(r[1], limits).worst_ratio, tries=6)
        if out.result is None:
            return PlanOutput(Status.INFEASIBLE, None, solver="toppra",
                              message="TOPP-RA found no parameterization")
        jt, traj = out.result
        factor, first_ratio = out.scale, out.first_ratio
        return PlanOutput(Status.FEASIBLE, traj, limits=limits, solver="toppra",
                          conditions=[(0.0, 0, q[0]), (traj.tf, 0, q[-1])],
                          metrics={"toppra_duration_s": float(jt.duration),
                                   "toppra_limit_backoff": factor,
                                   "toppra_raw_worst_ratio": first_ratio,
                                   # jerk is constant on each cubic piece
                                   "max_j_deg_s3": float(np.abs(traj.derivative(3).coeffs[..., 0])
                                                         .max() * DEG),
                                   "bspline_T_total_s": case.T_total,
                                   "path_grid_points": int(s.size)},
                          artifacts={"unit": "rad"})
