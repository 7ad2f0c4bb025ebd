"""Joint-space variant of paper 001 (§ 'trajectory planning in the joint space'): the IK of the
key poses is interpolated by the same B-spline law in joint space (an exact piecewise
polynomial), and the end-effector deviation it causes is measured by forward kinematics
(Newton on the IK map, ``dx = J^-1 (q - th(x))``) against the operating-space spline."""

from __future__ import annotations

import numpy as np

from ...curves.bspline import interpolate
from ...planners import PlanOutput
from ...status import Status
from ...verify import Limits


def forward_kinematics(robot, q: np.ndarray, x0: np.ndarray, iters: int = 30,
                       tol: float = 1e-12) -> tuple[np.ndarray, float]:
    """Poses (N, 6) with IK(pose) = q (N, 6), Newton from the guesses x0 (N, 6)."""
    x = np.array(x0, float)
    for _ in range(iters):
        th = np.array(robot.ik(tuple(x.T))).T
        r = q - th
        if np.max(np.abs(r)) < tol:
            break
        J = robot.jacobian_batch(x, th)
        x = x + np.linalg.solve(J, r[..., None])[..., 0]
    th = np.array(robot.ik(tuple(x.T))).T
    return x, float(np.max(np.abs(q - th)))


def joint_space_plan(case, robot, jet, P: np.ndarray, h: np.ndarray) -> PlanOutput:
    times = np.concatenate([[0.0], np.cumsum(h)])
    q_key = np.array(robot.ik(tuple(P.T))).T
    curve_q, _ = interpolate(q_key, times, case.degree)
    traj = curve_q.to_trajectory(tuple(f"theta{i + 1}" for i in range(6)))
    curve_x, _ = interpolate(P, times, case.degree)
    t = np.linspace(0.0, case.T_total, 801)
    x_ref = curve_x(t)
    x_fk, res = forward_kinematics(robot, traj.sample(t), x_ref)
    dev = np.linalg.norm(x_fk[:, :3] - x_ref[:, :3], axis=1)
    ang = np.abs(x_fk[:, 3:] - x_ref[:, 3:]).max()
    L = case.limits
    limits = Limits(np.tile(np.deg2rad(L.position_deg), (6, 1)), np.full(6, L.velocity),
                    np.full(6, L.acceleration))
    conds = [(float(tk), 0, q_key[i]) for i, tk in enumerate(times)]
    m = {"T1_s": float(h[0]), "T2_s": float(h[1]),
         "ee_max_deviation_mm": float(dev.max() * 1e3),
         "ee_max_z_deviation_mm": float(np.abs(x_fk[:, 2] - x_ref[:, 2]).max() * 1e3),
         "ee_max_angle_deviation_deg": float(np.rad2deg(ang)),
         "kappa_dz_mm": float((x_fk[:, 2].max() - P[2, 2]) * 1e3),
         "fk_residual_rad": res, "deviation_grid_s": float(t[1] - t[0])}
    return PlanOutput(Status.FEASIBLE, traj, limits=limits, solver="closed-form",
                      conditions=conds, continuity_order=case.degree - 1, fixed_timing=True,
                      metrics=m, artifacts={"unit": "rad"})
