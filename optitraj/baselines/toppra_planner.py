"""TOPP-RA baseline: time-optimal re-parameterization of the optimized polynomial's path.

The geometric path is the optimized boundary polynomial itself, ``q(s) = y(s; tm)`` with the
path parameter ``s`` = its normalized time in [0, 1] (exact, via a custom
``AbstractGeometricPath``). TOPP-RA then finds the fastest ``s(t)`` under the same joint
velocity/acceleration limits, enforced at its grid points only.

Boundary states: TOPP-RA takes only a scalar path speed at the ends. Because ``q'(0) = tm * v0``
for EVERY joint, ``sd = 1/tm`` at both ends reproduces the boundary velocity vectors exactly;
the boundary ACCELERATIONS ``q'' sd^2 + q' sdd`` are not controlled (TOPP-RA picks ``sdd``), so
nonzero ``a0``/``af`` are generally not met. ``accepts()`` therefore refuses cases with a jerk
limit (none in TOPP-RA), an energy weight, or nonzero boundary accelerations; the baseline
runner still runs it on the latter (``relaxable``) and reports the acceleration mismatch as
the certificate's condition error.

Output: the ``ParametrizeSpline`` cubic spline in time (``.cspl``) converted exactly with
``Trajectory.from_ppoly`` -- that spline is what a controller would execute -- plus a dense
sampled check of the exact path composed with TOPP-RA's piecewise-constant-``sdd`` profile
(``ParametrizeConstAccel``), at the stated resolution.
"""

from __future__ import annotations

import time

import numpy as np

from ..planners import Planner, PlanOutput, planner
from ..status import Status
from ..trajectory import SampledTrajectory, Trajectory
from .ruckig_planner import assemble_groups

GRID = 400      # TOPP-RA grid points along s
SAMPLES = 20001  # dense check of the const-accel composition


def _poly_path(c: np.ndarray):
    """Exact toppra path from ascending coefficients c (n, K) in s on [0, 1]."""
    from numpy.polynomial import polynomial as npoly
    from toppra.interpolator import AbstractGeometricPath

    class PolyPath(AbstractGeometricPath):
        def __call__(self, s, order: int = 0):
            scalar = np.ndim(s) == 0
            s = np.atleast_1d(np.asarray(s, float))
            cc = npoly.polyder(c, order, axis=1) if order else c
            V = s[:, None] ** np.arange(cc.shape[1])[None, :]
            out = V @ cc.T
            return out[0] if scalar else out

        @property
        def dof(self):
            return c.shape[0]

        @property
        def path_interval(self):
            return np.array([0.0, 1.0])

    return PolyPath()


@planner("toppra")
class ToppraPlanner(Planner):
    kinds = ("min_time_p2p",)
    reference_planner = "min_time_fast"  # the optimized polynomial (needs_reference)
    description = "TOPP-RA time-optimal re-parameterization of the optimized polynomial's path."

    def _hard_reason(self, case) -> str | None:
        r = super().accepts(case)
        if r:
            return r
        lim = case.limits
        if lim.jerk is not None:
            return "TOPP-RA cannot enforce a jerk limit"
        if case.energy_weight > 0:
            return "TOPP-RA is time-optimal only; it cannot minimize tm + w * energy"
        if lim.velocity is None and lim.acceleration is None:
            return "TOPP-RA needs velocity or acceleration limits"
        return None

    def accepts(self, case) -> str | None:
        r = self._hard_reason(case)
        if r:
            return r
        s0, s1 = case.states()
        if s0.shape[1] > 2 and (np.any(s0[:, 2] != 0) or np.any(s1[:, 2] != 0)):
            return ("TOPP-RA sets only a scalar path speed at the ends: nonzero boundary "
                    "accelerations cannot be imposed")
        return None

    def relaxable(self, case) -> bool:
        """True when only the boundary accelerations are unsupported (run, and measure)."""
        return self._hard_reason(case) is None

    def needs_reference(self, case) -> bool:
        """Always: the path TOPP-RA re-times is the optimized polynomial's geometry."""
        return True

    def plan(self, case, reference: Trajectory | None = None) -> PlanOutput:
        from toppra.parametrizer import ParametrizeConstAccel

        from ..adapters import toppra as adapter

        s0, s1 = case.states()
        lim = case.numeric_limits().for_joints(case.n_joints)
        if reference is None:
            raise ValueError("toppra re-times the optimized polynomial's path: it needs that "
                             "polynomial as reference (solve it through optitraj.solve)")
        ref = reference
        trajs, sampled, groups, t_comp = [], [], case.group_index(), 0.0
        for idx in groups:
            # the group's own motion time: where its end state is reached in the reference
            Tg = _group_time(ref, idx)
            path = _poly_path(_to_normalized(ref, idx, Tg))
            cons = adapter.constraints(None if lim.velocity is None else lim.velocity[idx],
                                       None if lim.acceleration is None else lim.acceleration[idx])
            grid = adapter.uniform_grid(GRID)
            # compute_s: TOPP-RA's own work only (instance + compute_trajectory); our exact
            # conversion, the const-accel sampling and its check below are not on its clock
            t = time.perf_counter()
            inst = adapter.instance(cons, path, grid, parametrizer="ParametrizeSpline")
            jnt = inst.compute_trajectory(1.0 / Tg, 1.0 / Tg)
            t_comp += time.perf_counter() - t
            if jnt is None:
                return PlanOutput(Status.INFEASIBLE, None, lim, solver="toppra",
                                  message="TOPP-RA found no parameterization (infeasible at the boundary speeds)",
                                  solver_stats={"compute_s": t_comp})
            names = tuple(case.joint_names[i] for i in idx)
            trajs.append(Trajectory.from_ppoly(jnt.cspl, names))
            sd = inst.problem_data.sd_vec
            ca = ParametrizeConstAccel(path, inst.problem_data.gridpoints, sd)
            ts = np.linspace(0.0, float(ca.duration), SAMPLES)
            sampled.append(SampledTrajectory(ts, ca(ts, 0), ca(ts, 1), ca(ts, 2), None, names))
        traj, conds = assemble_groups(trajs, groups, case, s0, s1)
        metrics = {"toppra_grid_points": GRID + 1,
                   "const_accel_sampled_check": _sampled_checks(sampled, groups, lim, case.n_joints)}
        return PlanOutput(Status.OPTIMAL, traj, lim, objective=traj.duration, solver="toppra",
                          conditions=conds, metrics=metrics, solver_stats={"compute_s": t_comp},
                          message="limits enforced at TOPP-RA grid points only; boundary speed sd = 1/tm "
                          "matches v0, vf exactly; boundary accelerations are not imposed")


def _sampled_checks(sampled: list[SampledTrajectory], groups, lim, n: int) -> list[dict]:
    """The sampled check of each group's const-accel composition against its joints' limits."""
    from ..verify import Limits, verify

    checks = []
    sub = lim.for_joints(n)
    for smp, idx in zip(sampled, groups):
        sl = Limits(None if sub.position is None else sub.position[idx],
                    *(None if getattr(sub, k) is None else getattr(sub, k)[idx]
                      for k in ("velocity", "acceleration", "jerk")))
        vs = verify(smp, sl)
        checks.append({"resolution_s": vs.resolution, "worst_ratio": vs.worst_ratio,
                       "certified": bool(vs.certified), "duration_s": smp.duration,
                       "violations": [x.describe() for x in vs.violations],
                       "note": "exact path composed with TOPP-RA's piecewise-constant sdd, sampled"})
    return checks


def _group_time(ref: Trajectory, idx) -> float:
    """Motion time of a group inside an assembled reference (the last break where it moves)."""
    for s in range(ref.n_segments - 1, -1, -1):
        if np.any(ref.coeffs[s, idx, 1:] != 0):
            return float(ref.breaks[s + 1] - ref.breaks[0])
    return float(ref.duration)


def _to_normalized(ref: Trajectory, idx, Tg: float) -> np.ndarray:
    """Coefficients in u = t/Tg of the group's first polynomial piece, re-expanded over [0, Tg]."""
    c = ref.coeffs[0, idx]  # the first segment's polynomial is the whole group polynomial
    return c * Tg ** np.arange(c.shape[1])[None, :]
