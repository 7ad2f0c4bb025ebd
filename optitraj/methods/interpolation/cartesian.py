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


#: poses solved per call of ``ik_path`` (a failing pose costs ~20 ms of IK iterations)
IK_CHUNK = 50
MAX_JOINT_STEP = 0.2  # rad between neighbouring samples (a larger one: a branch change)


def ik_along(robot, Ts: np.ndarray, t: np.ndarray, q0: np.ndarray):
    """IK of the poses ``Ts`` (N, 4, 4) at times ``t`` (N,), warm-started from ``q0``:
    (the path's IKPathResult-like record, '' or the user-level reason it failed).

    Why in chunks: an out-of-reach stretch of the line fails at every one of its samples
    (measured: 31 s for 1400 samples); the solve stops in the chunk where it first fails.
    """
    from types import SimpleNamespace

    parts, q = [], q0
    for a in range(0, len(Ts), IK_CHUNK):
        r = robot.ik_path(Ts[a:a + IK_CHUNK], q, max_joint_step=np.inf)
        bad = np.flatnonzero(np.hypot(r.pos_error, r.rot_error) > 1e-12)  # (ik's own tol)
        if bad.size:
            k = a + int(bad[0])
            return None, (f"the end effector cannot follow the line from start to end: inverse "
                          f"kinematics fails at t = {t[k]:.6g} s (sample {k + 1} of {len(Ts)}), "
                          "where the pose is out of reach or at a joint limit; move start or "
                          "end, or choose another q_seed")
        parts.append(r)
        q = r.q[-1]
    Q = np.vstack([r.q for r in parts])
    steps = np.abs(np.diff(Q, axis=0)).max(axis=1) if len(Q) > 1 else np.zeros(1)
    k = int(np.argmax(steps))
    if steps[k] > MAX_JOINT_STEP:
        return None, (f"the joints jump by {steps[k]:.3g} rad between t = {t[k]:.6g} s and "
                      f"{t[k + 1]:.6g} s (more than {MAX_JOINT_STEP:g} rad between samples): the "
                      "line passes a singularity or changes the arm's branch; raise samples, "
                      "move start or end, or choose another q_seed")
    pos, rot = np.concatenate([r.pos_error for r in parts]), np.concatenate([r.rot_error for r in parts])
    return SimpleNamespace(q=Q, max_pos_error=float(pos.max()), max_rot_error=float(rot.max()),
                           max_joint_step=float(steps.max())), ""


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
        path, why = ik_along(robot, Ts, t, start.q)
        if why:
            return PlanOutput(Status.INFEASIBLE, None, message=why)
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
