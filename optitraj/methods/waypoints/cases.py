"""The case models of the waypoints family: ``waypoints_min_time`` (joint waypoints, or
Cartesian poses through numeric IK, ``from_poses``), the problem every waypoint planner
answers on the same inputs (:mod:`.planner` re-exports them: the old import path works)."""

from __future__ import annotations

from functools import cached_property
from typing import Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from ...spec.common import (
    UNIT_SCALE,
    CaseBase,
    LimitsSpec,
    NumberOrList,
    StrictModel,
    Unit,
    raise_problems,
)
from ...spec.loader import register_case
from ...spec.pose import PoseSpec
from ...spec.robot import RobotSpec, UrdfRobotCase
from ...verify import Limits


class PosePath(StrictModel):
    """Cartesian waypoints for a robot; joint waypoints come from numeric IK, warm-started
    from ``q_seed`` and then from the previous waypoint (so the branch is kept).

    The robot: ``puma560`` (our model, its closed-form IK; the default) or, when the case names a
    URDF robot (``robot: {model: panda}``), that robot through Pinocchio (damped least squares,
    :mod:`optitraj.robots.pinocchio_kinematics`), placing ``frame``."""

    robot: Literal["puma560"] | None = Field(
        None, description="puma560 (the default without the case's robot); leave out to use the case's URDF robot.")
    frame: str | None = Field(None, description="With a URDF robot: the frame the poses place (default: the link of the last chosen joint).")
    poses: list[PoseSpec] = Field(min_length=2)
    q_seed: list[float] = Field(description="Joint configuration (rad) selecting the IK branch.")

    def joint_waypoints(self, kinematics=None) -> tuple[np.ndarray, dict]:
        """Joint waypoints (M+1, n) and the IK's largest residuals (position m, orientation rad).

        Raises
        ------
        ValueError
            A pose the IK cannot reach (named by its index, with the errors left).
        """
        if kinematics is None:
            from ...robots.puma560 import puma560

            robot = puma560(joint_limits="corke")
        q, out, worst = np.asarray(self.q_seed, float), [], [0.0, 0.0]
        for i, pose in enumerate(self.poses):
            if kinematics is None:
                res = robot.ik(pose.matrix(), q)
                if not res.success:
                    raise ValueError(f"from_poses.poses[{i}]: inverse kinematics failed ({res.message})")
            else:
                res = kinematics.ik(pose.matrix(), q)
                if not res.success:
                    raise ValueError(
                        f"from_poses.poses[{i}]: inverse kinematics did not reach the pose "
                        f"(position error {res.position_error_m:.3g} m, orientation error "
                        f"{res.orientation_error_rad:.3g} rad after {res.iterations} steps from the "
                        "previous pose): out of reach, or beyond the joint limits")
                worst = [max(worst[0], res.position_error_m), max(worst[1], res.orientation_error_rad)]
            q = res.q
            out.append(q)
        return np.array(out), {"ik_position_error_m": worst[0], "ik_orientation_error_rad": worst[1]}


@register_case
class WaypointsMinTimeCase(UrdfRobotCase, CaseBase):
    """Pass through joint-space waypoints as fast as the v/a/j limits allow, from any start state (beyond the papers); locally optimal (IPOPT) over piecewise polynomials with free knots."""

    kind: Literal["waypoints_min_time"] = "waypoints_min_time"
    units: Unit = "rad"
    joints: list[str] | None = None
    positions: list[NumberOrList] | None = Field(None, description="M+1 waypoints (rows), one value per joint.")
    from_poses: PosePath | None = Field(None, description="Instead of positions: end-effector poses mapped to joint waypoints by numeric IK.")
    start_velocity: NumberOrList | None = Field(None, description="Start velocity per joint (default 0).")
    start_acceleration: NumberOrList | None = Field(None, description="Start acceleration per joint (default 0).")
    end_velocity: NumberOrList | None = Field(None, description="End velocity per joint (default 0).")
    end_acceleration: NumberOrList | None = Field(None, description="End acceleration per joint (default 0).")
    degree: int = Field(5, description="Odd polynomial degree per segment: 5 (C2 at waypoints) or 7 (C3).")
    limits: LimitsSpec = Field(description="velocity and acceleration are required; jerk and position optional.")
    robot: RobotSpec | None = Field(
        None, description="A URDF robot, {urdf: PATH} or {model: NAME}: joint names, position and velocity "
        "limits (where limits leaves them out), IK for from_poses, and joint torque checked on samples "
        "against its efforts.")
    torque_check_resolution_s: float = Field(
        1e-3, ge=1e-4, le=0.1, description="With a robot: time step of the sampled torque check [s].")
    method: Literal["waypoints_ipopt", "min_time_rest_chain", "ruckig_chain", "toppra_path", "copp_waypoints"] | None = Field(
        None, description="Planner for this case (default waypoints_ipopt).")
    baselines: list[Literal["ruckig_chain", "toppra_path", "copp_waypoints", "min_time_rest_chain"]] = Field(
        [], description="Also run these planners on the same waypoints and limits and report them in "
        "metrics.baselines (each certified by the same check).")
    objective: Literal["min_time", "time_jerk"] = Field(
        "min_time", description="waypoints_ipopt: minimum total time, or time + jerk_weight * kappa_jerk^2.")
    jerk_weight: float = Field(0.0, ge=0, description="w in T + w * kappa_jerk^2 (s per rad^2/s^5).")
    pieces_per_segment: int = Field(2, ge=1, le=8, description="waypoints_ipopt: polynomial pieces between consecutive waypoints (free knots in between).")
    grid: int = Field(16, ge=4, le=200, description="waypoints_ipopt: grid points per piece inside IPOPT.")
    refine_slots: int = Field(6, ge=1, le=32, description="waypoints_ipopt: refinement points per segment.")
    max_refinements: int = Field(8, ge=0, le=50, description="waypoints_ipopt: refine-and-resolve rounds.")
    bounds: Literal["bernstein", "grid"] = Field(
        "bernstein", description="waypoints_ipopt: 'bernstein' bounds the Bernstein control points of every "
        "piece's derivatives on `subdivisions` sub-intervals (limits hold by construction, one IPOPT solve; "
        "falls back to fewer sub-intervals, then to 'grid'); 'grid' enforces the limits at grid points and "
        "refines where the exact check finds violations (many solves).")
    subdivisions: int = Field(1, ge=1, le=4, description="waypoints_ipopt, bounds 'bernstein': sub-intervals per "
                              "piece (more: tighter bounds, slightly shorter motions, more constraints; 2 costs "
                              "~2-3x the solve time for ~0.3 % of duration on the bench family).")
    accuracy: Literal["fast", "tight"] = Field(
        "fast", description="waypoints_ipopt, bounds 'bernstein', objective min_time: 'fast' stops IPOPT at a loose "
        "tolerance and takes the knot states for its durations from one LP with every control-point bound "
        "(limits still hold by construction; ~2x faster, durations within ~0.3 % of 'tight'); 'tight' solves "
        "to IPOPT's tolerance 1e-8. Both are certified exactly.")
    ipopt_max_iter: int = Field(1000, ge=1, le=10000, description="waypoints_ipopt, bounds 'bernstein': IPOPT "
                                "iteration cap per solve; a capped solve hands over to the next in the fallback chain.")
    refinement: Literal["thorough", "fast"] = Field(
        "thorough", description="waypoints_ipopt: 'fast' also tightens a violated limit by its measured excess from "
        "the first round on (about 2x fewer IPOPT solves, durations up to ~0.15 % longer; both certified); "
        "'thorough' only in the later rounds.")

    @field_validator("degree")
    @classmethod
    def _odd(cls, d):
        if d not in (5, 7):
            raise ValueError(f"{d}: use 5 (quintic, C2) or 7 (septic, C3)")
        return d

    @model_validator(mode="after")
    def _check(self):
        problems: list[tuple[tuple, str]] = []
        if (self.positions is None) == (self.from_poses is None):
            raise_problems([(("positions",), "give either positions or from_poses (exactly one)")])
        if self.from_poses is not None:
            fp = self.from_poses
            if fp.robot is not None and self.has_urdf:
                raise_problems([(("from_poses", "robot"), "the case names its robot: leave "
                                 "from_poses.robot out (the poses are the case robot's)")])
            if not self.has_urdf:
                if fp.frame is not None:
                    problems.append((("from_poses", "frame"), "a frame needs a URDF robot (robot:)"))
                if len(fp.q_seed) != 6:
                    problems.append((("from_poses", "q_seed"), f"{len(fp.q_seed)} values for 6 joints"))
                raise_problems(problems)
                return self
            n = len(fp.q_seed)
        else:
            if len(self.positions) < 2:
                raise_problems([(("positions",), "at least 2 waypoints")])
            widths = [len(r) if isinstance(r, list) else 1 for r in self.positions]
            n = max(widths)
            for i, w in enumerate(widths):
                if w != n:
                    problems.append((("positions", i), f"{w} values; other rows have {n}"))
        if self.joints is not None and len(self.joints) != n:
            problems.append((("joints",), f"{len(self.joints)} names for {n} joints"))
        for key in ("start_velocity", "start_acceleration", "end_velocity", "end_acceleration"):
            v = getattr(self, key)
            if isinstance(v, list) and len(v) != n:
                problems.append(((key,), f"{len(v)} values for {n} joints"))
        if self.limits.velocity is None and not self.has_urdf:  # (a URDF robot gives velocity)
            problems.append((("limits", "velocity"), "required for a minimum-time problem"))
        if self.limits.acceleration is None:
            problems.append((("limits", "acceleration"), "required for a minimum-time problem"))
        problems += [(("limits",) + p, m) for p, m in self.limits.joint_count_issues(n)]
        if self.has_urdf and not problems:
            what = "from_poses.q_seed has" if self.from_poses is not None else "the waypoints have"
            problems += [(("from_poses", "q_seed") if p == ("robot",) and self.from_poses else p, m)
                         for p, m in self.urdf_issues(n, what)]
            if not problems and self.from_poses is not None:
                try:
                    self.kinematics  # noqa: B018 (the frame exists)
                except ValueError as e:
                    problems.append((tuple(getattr(e, "field", "from_poses.frame").split(".")), str(e)))
        raise_problems(problems)
        return self

    @property
    def n_joints(self) -> int:
        if self.from_poses is not None:
            return len(self.from_poses.q_seed) if self.has_urdf else 6
        return max(len(r) if isinstance(r, list) else 1 for r in self.positions)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.robot_joint_names()

    @cached_property
    def kinematics(self):
        """Pinocchio kinematics of the URDF robot's ``from_poses.frame`` (None: no URDF robot)."""
        if not self.has_urdf:
            return None
        from ...robots.pinocchio_kinematics import PinocchioKinematics

        pos = self.robot_limits().position
        lo, hi = (None, None) if pos is None else (pos[:, 0], pos[:, 1])
        frame = None if self.from_poses is None else self.from_poses.frame
        return PinocchioKinematics(self.robot_dynamics, frame, lo, hi)

    def _spec_limits(self) -> tuple[Limits, None]:
        return self.limits.to_limits(self.n_joints, UNIT_SCALE[self.units]), None

    def sampled_checks(self, traj) -> list:
        """With a URDF robot: joint torque on samples against its efforts (else nothing)."""
        return self.robot_torque_check(traj, self.torque_check_resolution_s) if self.has_urdf else []

    def result_metrics(self, traj) -> dict:
        """``cartesian`` for poses of a URDF robot: the IK's residuals at the poses, and how far
        the frame strays from the straight segments between consecutive poses (sampled every
        ``torque_check_resolution_s``: between poses the motion is planned in joint space)."""
        if self.from_poses is None or not self.has_urdf or not hasattr(traj, "coeffs"):
            return {}
        from ...certification import sample_motion

        self.q()  # (the IK residuals are kept beside the waypoints)
        t, q, _, _, step = sample_motion(traj, self.torque_check_resolution_s)
        x = self.kinematics.positions(q)
        pts = np.array([p.xyz for p in self.from_poses.poses], float)
        a, d = pts[:-1], np.diff(pts, axis=0)  # segments a + u d, u in [0, 1]
        dd = np.maximum(np.einsum("sk,sk->s", d, d), 1e-300)
        u = np.clip(np.einsum("msk,sk->ms", x[:, None, :] - a[None], d) / dd, 0.0, 1.0)
        dist = np.linalg.norm(x[:, None, :] - (a[None] + u[..., None] * d[None]), axis=2).min(axis=1)
        k = int(np.argmax(dist))
        return {"cartesian": {"frame": self.kinematics.frame, **self.__dict__["_ik_residual"],
                              "deviation_from_segments_m": float(dist[k]),
                              "deviation_time_s": float(t[k]), "samples": int(t.size),
                              "resolution_s": step, "method": "sampled"}}

    def q(self) -> np.ndarray:
        """Joint waypoints (M+1, n) in SI units."""
        if self.from_poses is not None:
            cached = self.__dict__.get("_q_cache")
            if cached is None:
                cached, self.__dict__["_ik_residual"] = self.from_poses.joint_waypoints(self.kinematics)
                cached.setflags(write=False)
                self.__dict__["_q_cache"] = cached  # Why: IK once per (frozen) case
            return cached.copy()
        a = np.asarray(self.positions, float)
        return (a[:, None] if a.ndim == 1 else a) * UNIT_SCALE[self.units]

    def boundary(self, key: str) -> np.ndarray:
        v = getattr(self, key)
        return np.broadcast_to(np.asarray(0.0 if v is None else v, float) * UNIT_SCALE[self.units],
                               (self.n_joints,)).copy()

    def numeric_limits(self) -> Limits:
        return self.robot_limits()

    @property
    def at_rest(self) -> bool:
        keys = ("start_velocity", "start_acceleration", "end_velocity", "end_acceleration")
        return all(not np.any(self.boundary(k)) for k in keys)

    def waypoint_conditions(self, times: np.ndarray) -> list:
        q = self.q()
        cond = [(float(t), 0, q[i]) for i, t in enumerate(times)]
        cond += [(float(times[0]), 1, self.boundary("start_velocity")),
                 (float(times[-1]), 1, self.boundary("end_velocity"))]
        return cond

    def position_issue(self) -> str | None:
        """Reason the waypoints themselves violate the position limits, if they do."""
        lim = self.numeric_limits().position
        if lim is None:
            return None
        q = self.q()
        bad = np.argwhere((q < lim[:, 0]) | (q > lim[:, 1]))
        if bad.size:
            i, j = bad[0]
            return (f"waypoint {i} puts {self.joint_names[j]} at {q[i, j]:.6g}, outside its "
                    f"position limits [{lim[j, 0]:.6g}, {lim[j, 1]:.6g}]")
        return None
