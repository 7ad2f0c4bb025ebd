"""Cartesian-space polynomial interpolation through numeric inverse kinematics (paper 002 §5.3).

The end effector moves on the straight line between two poses E and F while its orientation
turns about the fixed axis of ``R_E^T R_F``; both follow one scalar time law ``s(t)``, the
rest-to-rest odd-degree polynomial (quintic, septic, ...) from 0 to 1 with zero velocity,
acceleration and jerk at both ends (paper Table 4)::

    p(t) = p_E + s(t) (p_F - p_E),        R(t) = R_E exp(s(t) [w]x),  w = log(R_E^T R_F)

The joint trajectory is the numeric IK of this pose on a dense time grid (warm-started along
the path, so the branch does not jump). Joint velocities and accelerations are computed
exactly at each sample from the Cartesian twist and its derivative,
``qd = J^-1 xd`` and ``qdd = J^-1 (xdd - Jd qd)``; only the joint jerk is estimated by finite
differences. The result is a sampled trajectory: its certificate is ``sampled`` at the grid's
resolution, and the IK residual along the path is reported.
"""

from __future__ import annotations

import numpy as np

from ...curves.polynomial import boundary_polynomial
from ...planners import Planner, PlanOutput, planner
from ...spec.pose import PoseSpec, Vec3  # noqa: F401 (old import path)
from ...status import Status
from ...trajectory import SampledTrajectory
from ...verify import Limits
from .cases import ROBOTS, CartesianCase  # noqa: F401 (old import path)


def time_law(duration: float, degree: int):
    """Rest-to-rest scalar law s(t): 0 -> 1 in ``duration`` s, as an exact Trajectory."""
    return boundary_polynomial([[0.0, 0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0, 0.0]], duration, degree)


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _expm_so3(w: np.ndarray) -> np.ndarray:
    th = float(np.linalg.norm(w))
    K = _skew(w / th) if th > 0 else np.zeros((3, 3))
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


@planner("cartesian_polynomial", default_for=("cartesian",))
class CartesianPolynomial(Planner):
    kinds = ("cartesian",)
    description = "Straight-line pose interpolation with a polynomial time law + numeric IK."

    def plan(self, case: CartesianCase) -> PlanOutput:
        from ...robots.pose import rotvec_from_matrix
        from ...robots.puma560 import puma560

        robot = puma560(joint_limits=case.joint_limits)
        TE, TF = case.start.matrix(), case.end.matrix()
        law = time_law(case.duration, case.degree)
        t = np.linspace(0.0, case.duration, case.samples)
        s, sd, sdd = (law.sample(t, k)[:, 0] for k in range(3))
        dp = TF[:3, 3] - TE[:3, 3]
        w = rotvec_from_matrix(TE[:3, :3].T @ TF[:3, :3])
        Ts = np.empty((t.size, 4, 4))
        Ts[:] = np.eye(4)
        for i, si in enumerate(s):
            Ts[i, :3, :3] = TE[:3, :3] @ _expm_so3(si * w)
            Ts[i, :3, 3] = TE[:3, 3] + si * dp
        w_base = TE[:3, :3] @ w  # constant rotation axis in the base frame
        xd = np.hstack([sd[:, None] * dp, sd[:, None] * w_base])
        xdd = np.hstack([sdd[:, None] * dp, sdd[:, None] * w_base])
        seed = np.asarray(case.q_seed, float) if case.q_seed is not None else np.mean(robot.qlim, axis=1)
        start = robot.ik(TE, seed)
        if not start.success:
            return PlanOutput(Status.INFEASIBLE, None, message="start pose: inverse kinematics "
                              f"failed from q_seed ({start.message}); the pose may be out of "
                              "reach or need another q_seed")
        path = robot.ik_path(Ts, start.q)
        if not path.success:
            return PlanOutput(Status.INFEASIBLE, None,
                              message=f"inverse kinematics along the path failed: {path.message}")
        try:
            qd = robot.joint_rates(path.q, xd)
            qdd = robot.joint_accelerations(path.q, qd, xd, xdd)
        except ValueError as exc:
            return PlanOutput(Status.INFEASIBLE, None, message=f"path crosses a singularity: {exc}")
        names = tuple(f"q{i + 1}" for i in range(6))
        traj = SampledTrajectory(t, path.q, qd, qdd, joint_names=names)
        lim = case.limits.to_limits(6) if case.limits else Limits()
        if lim.position is None:
            lim = Limits(robot.qlim, lim.velocity, lim.acceleration, lim.jerk)
        return PlanOutput(
            status=Status.FEASIBLE, trajectory=traj, limits=lim, solver="numeric-ik",
            fixed_timing=True,
            conditions=[(0.0, 0, path.q[0]), (case.duration, 0, path.q[-1]),
                        (0.0, 1, np.zeros(6)), (case.duration, 1, np.zeros(6))],
            metrics={"ik_max_position_error_m": path.max_pos_error,
                     "ik_max_rotation_error_rad": path.max_rot_error,
                     "ik_max_joint_step_rad": path.max_joint_step,
                     "path_length_m": float(np.linalg.norm(dp)),
                     "rotation_angle_rad": float(np.linalg.norm(w)),
                     "time_law_degree": case.degree,
                     "q_start": path.q[0], "q_end": path.q[-1]},
            artifacts={"unit": "rad"},
        )
