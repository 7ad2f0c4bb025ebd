"""The ``path_min_time`` case: follow a FIXED geometric path as fast as the limits allow.

The geometric path ``p(s)``, ``s`` in [0, 1], is a piecewise cubic in ``s`` (a scipy ``PPoly``):

- ``positions`` (waypoint rows): exactly what TOPP-RA's ``SplineInterpolator(ss, q)`` builds,
  i.e. ``scipy.interpolate.CubicSpline(ss, q)`` with its default ``not-a-knot`` end condition.
  ``SplineInterpolator`` takes the path parameter ``ss`` of each waypoint from its caller; we
  use the normalized accumulated chord length (``path_parameter: chord``, the convention of
  the waypoint baselines) or equal steps (``uniform``).
- ``bezier`` (4 control points, rows): one cubic Bezier ``B(s)``, e.g. a paper-004 position
  path; a single polynomial piece.
- ``bspline`` (``degree``, clamped ``knots``, ``control_points`` rows): a B-spline, e.g. paper
  001's door-type pick-and-place pose path; converted exactly to its polynomial pieces with
  scipy's ``PPoly.from_spline`` and its parameter mapped linearly onto [0, 1].

Only the time law ``s(t)`` is planned, so the motion ``q(t) = p(s(t))`` deviates from the path
by zero by construction (the planners report ``path_deviation: 0``).

Torque limits (``limits.torque``, N m per joint) need a dynamic model: the case names its
robot, ``robot: puma560`` (see :data:`ROBOTS`: our own recursive Newton-Euler,
:mod:`optitraj.robots.rne`), or a URDF robot, ``robot: {urdf: PATH}`` (relative to the
working directory) or ``robot: {model: panda}`` (example-robot-data, :mod:`optitraj.robots.urdf`)
with Pinocchio's RNEA (:mod:`optitraj.robots.pinocchio_dynamics`). For a URDF robot ``joints:``
names the actuated joints (default: the arm's), and its position, velocity and effort limits
apply unless ``limits`` gives them (:meth:`PathMinTimeCase.limit_sources` says which came from
where; the planners put it in the result's metrics). The torque along the path is
``tau = a(s) s'' + b(s) s'^2 + c(s)``. The certificate checks torque by sampled inverse dynamics on the
exact composed motion (:meth:`PathMinTimeCase.sampled_checks`), every
``torque_check_resolution_s`` seconds: sampled, not exact (``tau(t)`` is not a polynomial).
"""

from __future__ import annotations

from functools import cached_property
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from ...robots.puma560 import puma560_dynamics
from ...spec.common import (
    UNIT_SCALE,
    CaseBase,
    LimitsSpec,
    NumberOrList,
    PositiveOrList,
    StrictModel,
    raise_problems,
)
from ...spec.loader import register_case
from ...spec.robot import RobotSpec, UrdfRobotCase, torque_check_of, torque_function
from ...verify import Limits, SampledCheck
from .dynamics import PathTorqueFit
from .geometry import (  # noqa: F401  (re-exported: the names this module always had)
    GeometricPath,
    bezier_path,
    bspline_path,
    path_parameter,
    path_range,
    spline_path,
)

#: robots with a dynamic model a ``path_min_time`` case can name (``robot:``), and their joints
ROBOTS = {"puma560": (puma560_dynamics, 6)}



FINE_PIECES = 7  # time pieces per path piece where the banded IPM solves the law (time_pieces)

class PathLimitsSpec(LimitsSpec):
    """Kinematic limits plus joint torque (which needs the case's ``robot``)."""

    torque: PositiveOrList | None = Field(
        default=None, description="|joint torque| bound [N m], one value or one per joint (needs robot)")

    def joint_count_issues(self, n: int) -> list[tuple[tuple, str]]:
        out = super().joint_count_issues(n)
        if isinstance(self.torque, list) and len(self.torque) != n:
            out.append((("torque",), f"{len(self.torque)} values for {n} joints"))
        return out


class BSplinePathSpec(StrictModel):
    """A clamped B-spline path: ``len(knots) = len(control_points) + degree + 1``."""

    degree: int = Field(ge=1, le=7, description="Polynomial degree of the spline.")
    knots: list[float] = Field(description="Clamped knot vector (degree + 1 equal values at each end), non-decreasing.")
    control_points: list[list[float]] = Field(description="Control points (rows), one value per joint or coordinate.")

    def issues(self) -> list[tuple[tuple, str]]:
        k, t, c = self.degree, np.asarray(self.knots, float), self.control_points
        out: list[tuple[tuple, str]] = []
        n = len(c[0]) if c else 0
        out += [(("control_points", i), f"{len(r)} values; other rows have {n}")
                for i, r in enumerate(c) if len(r) != n]
        if len(c) < k + 1:
            out.append((("control_points",), f"{len(c)} control points; degree {k} needs at least {k + 1}"))
        if t.size != len(c) + k + 1:
            out.append((("knots",), f"{t.size} knots; {len(c)} control points of degree {k} need "
                        f"{len(c) + k + 1}"))
        elif np.any(np.diff(t) < 0) or t[-1] <= t[0]:
            out.append((("knots",), "must be non-decreasing with knots[-1] > knots[0]"))
        elif np.any(t[: k + 1] != t[0]) or np.any(t[-k - 1:] != t[-1]):
            out.append((("knots",), f"must be clamped: the first and the last {k + 1} knots equal"))
        return out


@register_case
class PathMinTimeCase(UrdfRobotCase, CaseBase):
    """Follow a fixed geometric path (TOPP-RA's problem), optionally under a jerk limit."""

    kind: Literal["path_min_time"] = "path_min_time"
    units: Literal["rad", "deg", "m", "mm"] = "rad"
    joints: list[str] | None = None
    positions: list[NumberOrList] | None = Field(
        None, description="Waypoints (rows), one value per joint: a cubic spline through them (TOPP-RA's SplineInterpolator).")
    path_parameter: Literal["chord", "uniform"] = Field(
        "chord", description="Path position of each waypoint: normalized chord length or equal steps.")
    bezier: list[list[float]] | None = Field(
        None, description="Instead of positions: 4 control points (rows) of one cubic Bezier path.")
    bspline: BSplinePathSpec | None = Field(
        None, description="Instead of positions: a clamped B-spline path (degree, knots, control_points).")
    limits: PathLimitsSpec = Field(description="velocity and acceleration required; jerk, position, torque optional.")
    robot: Literal["puma560"] | RobotSpec | None = Field(
        None, description="Robot whose dynamic model gives the joint torques (needed by limits.torque): "
        "puma560, {urdf: PATH} or {model: NAME} (a URDF robot also gives joint names and limits).")
    torque_check_resolution_s: float = Field(
        1e-3, ge=1e-4, le=0.1, description="Time step of the certificate's sampled torque check [s].")
    start_path_velocity: float = Field(0.0, ge=0, description="ds/dt at s = 0 (1/s; s runs over [0, 1]).")
    end_path_velocity: float = Field(0.0, ge=0, description="ds/dt at s = 1 (1/s).")
    grid_per_segment: int = Field(50, ge=2, le=400, description="Path grid intervals per spline piece (no-jerk law; 50: durations within 1e-3 of TOPP-RA's, 40 gave up to 1.6e-3 longer).")
    pieces_per_segment: int | None = Field(
        None, ge=1, le=32, description="Time pieces per path piece (jerk-limited law); default 6 on a path of "
        "fewer than 8 pieces (with 3 a short path gave laws 2-12 % longer, the door path 48 %); on a longer one 7 "
        "where the banded IPM solves the law, else (torque rows, a moving end, Bernstein rows, solver_options) 3 "
        "with 6 on the first and last. If the IPM finds no law on the 7, the planner tries that coarser "
        "allocation with the fatrop/IPOPT fallback (said in solver_stats.jerk_allocation_fallback). More pieces "
        "give shorter laws for more solve time: on 7-joint bench paths of 10-40 waypoints the median law was "
        "0.9959-0.9988x COPP TOPP3's with 7 (27 paths, at 0.30-0.42x its time), 0.9993-1.0008x with 6, "
        "1.005-1.012x with 3 / 6 (docs/path_timing.md, session 7).")
    max_backoff: int = Field(4, ge=0, le=20, description="No-jerk law: re-solves with limits backed off by the measured excess.")
    jerk_resolves: int | None = Field(
        None, ge=0, le=10, description="Jerk-limited law: NLP re-solves with limits backed off by the measured "
        "excess; default 1 when the path is at rest at both ends (then an exact time stretch repairs any excess left), else 2.")
    jerk_nlp_solver: Literal["ipm", "fatrop", "ipopt"] = Field(
        "ipm", description="Jerk-limited law: NLP solver (ipm: a banded interior point, collocated rows without "
        "torque or solver_options, at rest at both ends, else fatrop; fatrop: stage-structured; each falls back to the next, then IPOPT).")
    jerk_constraints: Literal["collocation", "bernstein"] = Field(
        "collocation", description="Jerk-limited law: limits at collocation points, then exact back-off and slow-down "
        "(faster), or on the Bernstein coefficients of each time piece (by construction, one solve; "
        "conservative on short paths).")
    method: Literal["path_topp", "toppra_path_min_time"] | None = Field(
        None, description="Planner for this case (default path_topp).")
    baselines: list[Literal["toppra_path_min_time", "copp_path_min_time", "copp_path_jerk"]] = Field(
        [], description="Also run these baselines on the same path and report them in metrics.baselines.")

    @model_validator(mode="after")
    def _check(self):
        problems: list[tuple[tuple, str]] = []
        if sum(x is not None for x in (self.positions, self.bezier, self.bspline)) != 1:
            raise_problems([(("positions",), "give exactly one of positions, bezier, bspline")])
        if self.bspline is not None:
            problems += [(("bspline",) + p, m) for p, m in self.bspline.issues()]
            n = len(self.bspline.control_points[0]) if self.bspline.control_points else 0
        elif self.bezier is not None:
            rows = self.bezier
            if len(rows) != 4:
                problems.append((("bezier",), f"{len(rows)} control points; a cubic Bezier has 4"))
            n = len(rows[0]) if rows else 0
            problems += [(("bezier", i), f"{len(r)} values; other rows have {n}")
                         for i, r in enumerate(rows) if len(r) != n]
        else:
            if len(self.positions) < 2:
                raise_problems([(("positions",), "at least 2 waypoints")])
            widths = [len(r) if isinstance(r, list) else 1 for r in self.positions]
            n = max(widths)
            problems += [(("positions", i), f"{w} values; other rows have {n}")
                         for i, w in enumerate(widths) if w != n]
            if not problems:
                q = self.q()
                with np.errstate(all="ignore"):  # (positions near 1e308: the contract says so)
                    steps = np.linalg.norm(np.diff(q, axis=0), axis=1)
                problems += [(("positions", int(i) + 1), "repeats the previous waypoint (the path "
                              "parameter must increase)") for i in np.flatnonzero(steps <= 0)]
        if self.joints is not None and len(self.joints) != n:
            problems.append((("joints",), f"{len(self.joints)} names for {n} joints"))
        urdf_issues = self.urdf_issues(n, 'the path') if isinstance(self.robot, RobotSpec) else None
        for key in ("velocity", "acceleration"):
            if getattr(self.limits, key) is None and not (key == "velocity" and urdf_issues is not None):
                problems.append((("limits", key), "required for a minimum-time problem"))
        problems += [(("limits",) + p, m) for p, m in self.limits.joint_count_issues(n)]
        if self.limits.torque is not None and self.robot is None:
            problems.append((("limits", "torque"), "needs a dynamic model: name the robot "
                             "(robot: puma560)"))
        if urdf_issues:
            problems += urdf_issues
        elif isinstance(self.robot, str):
            if self.units not in ("rad", "deg"):
                problems.append((("units",), f"robot {self.robot} has revolute joints: "
                                 "units rad or deg"))
            if n != ROBOTS[self.robot][1]:
                problems.append((("robot",), f"{self.robot} has {ROBOTS[self.robot][1]} "
                                 f"joints, the path {n}"))
        raise_problems(problems)
        return self

    def _spec_limits(self) -> tuple[Limits, np.ndarray | None]:
        lim = self.limits.to_limits(self.n_joints, UNIT_SCALE[self.units])
        t = self.limits.torque
        return lim, None if t is None else np.broadcast_to(np.asarray(t, float), (self.n_joints,)).copy()

    @property
    def n_joints(self) -> int:
        if self.bspline is not None:
            return len(self.bspline.control_points[0])
        if self.bezier is not None:
            return len(self.bezier[0])
        return max(len(r) if isinstance(r, list) else 1 for r in self.positions)

    @property
    def joint_names(self) -> tuple[str, ...]:
        if self.joints:
            return tuple(self.joints)
        if self._urdf is not None:
            return self._urdf.joint_names
        if self.bezier is not None and self.n_joints == 3:
            return ("x", "y", "z")
        return tuple(f"q{i + 1}" for i in range(self.n_joints))

    def q(self) -> np.ndarray:
        """Waypoints (M+1, n) in SI units (or the Bezier / B-spline control points)."""
        if self.bspline is not None:
            return np.asarray(self.bspline.control_points, float) * UNIT_SCALE[self.units]
        a = np.asarray(self.positions if self.bezier is None else self.bezier, float)
        return (a[:, None] if a.ndim == 1 else a) * UNIT_SCALE[self.units]

    def ss(self) -> np.ndarray:
        """Path position of each waypoint (the spline knots)."""
        return path_parameter(self.q(), self.path_parameter)

    def time_pieces(self, fine: bool = False) -> np.ndarray:
        """Time pieces of the jerk-limited law on each path piece (an int array, one per piece):
        ``pieces_per_segment`` on every piece when given; else 6 on every piece of a path of
        fewer than 8 pieces; on a longer one :data:`FINE_PIECES` on every piece when ``fine``
        (the banded IPM solves the law, :func:`.jerk.uses_ipm`), else 3 with 6 on the first
        and last path pieces.

        Why: the jerk-limited law has cubic pieces in ``s(t)``; on a path of few pieces 3 per
        path piece are too few to follow the speed profile (24 random 7-joint paths of 3-10
        waypoints: 1.00-1.12x COPP's TOPP3 law with 3, 0.98-1.02x with 6). On longer paths 3
        cost 0.5-1.5 % of duration against COPP's law (issue 28's target: <= 1.00x), and 6
        left the medians at 0.9993-1.0008x; 7 gave 0.9959-0.9988x at 0.30-0.42x COPP's time
        end to end (27 bench paths of 10-40 waypoints, docs/path_timing.md, session 7). Where
        fatrop or IPOPT solves the law (torque rows, a moving end, Bernstein rows,
        ``solver_options``) each piece costs more, so long paths keep 3 -- except on their
        first and last path pieces, which get 6: there the law ramps up from rest and down to
        it under the jerk limit, and 3 pieces cannot follow the ramp. The planner falls back to
        the coarse allocation when the IPM finds no law on the fine one
        (:func:`.planner._jerk_law`).
        """
        K = self.path().knots.size - 1
        if self.pieces_per_segment is not None:
            return np.full(K, self.pieces_per_segment)
        if K < 8:
            return np.full(K, 6)
        if fine:
            return np.full(K, FINE_PIECES)
        m = np.full(K, 3)
        m[0] = m[-1] = 6
        return m

    def path(self) -> GeometricPath:
        """The geometric path p(s) on [0, 1] (SI units), built once per case.

        Why kept: the planner, the end conditions, the position check and the torque rows all
        read it (building the spline and its derivatives cost ~0.2 ms each time); the case is
        frozen, so the path cannot go stale.
        """
        return self._path

    @cached_property
    def _path(self) -> GeometricPath:
        if self.bspline is not None:
            return bspline_path(np.asarray(self.bspline.knots, float), self.q(), self.bspline.degree)
        if self.bezier is not None:
            return bezier_path(self.q())
        return spline_path(self.ss(), self.q())

    def numeric_limits(self) -> Limits:
        return self._numeric_limits

    @cached_property
    def _numeric_limits(self) -> Limits:  # (an immutable Limits of a frozen case)
        return self.robot_limits()

    def dynamics(self):
        """The robot's dynamic model, or None: :class:`optitraj.robots.rne.DHDynamics` for a
        bundled robot, a :class:`.dynamics.PathTorqueFit` of Pinocchio's for a URDF robot."""
        if isinstance(self.robot, str):  # (one model per case: its torque samples are kept)
            got = self.__dict__.get("_bundled_dynamics")
            if got is None:
                got = ROBOTS[self.robot][0]()
                self.__dict__["_bundled_dynamics"] = got
            return got
        return None if self._urdf is None else self._urdf_dynamics

    @cached_property
    def _urdf_dynamics(self) -> PathTorqueFit:
        return PathTorqueFit(self.robot_dynamics, self.path())

    def torque_limits(self) -> np.ndarray | None:
        """|tau| bound per joint [N m], shape (n,), or None (a URDF robot: its efforts unless
        the spec gives ``limits.torque``)."""
        if self._urdf is not None:
            return self.robot_torque_limits()
        t = self.limits.torque
        return None if t is None else np.broadcast_to(np.asarray(t, float), (self.n_joints,)).copy()

    def torque_of(self, traj):
        """Joint torque along ``traj`` as a function of time (None without torque limits)."""
        if self.torque_limits() is None or not hasattr(traj, "coeffs"):
            return None
        return torque_function(self.dynamics(), traj)

    def sampled_checks(self, traj) -> list[SampledCheck]:
        """The limits the exact check cannot see, checked on samples: joint torque (if limited)."""
        tl = self.torque_limits()
        if tl is None:
            return []
        return [torque_check_of(self.dynamics(), traj, tl, self.torque_check_resolution_s)]

    def end_conditions(self, traj) -> list:
        """Start/end positions and velocities the motion must take (path speed x tangent)."""
        p = self.path()
        out = []
        for t, s, sd in ((traj.t0, 0.0, self.start_path_velocity), (traj.tf, 1.0, self.end_path_velocity)):
            out += [(t, 0, p(s)), (t, 1, p(s, 1) * sd)]
        return out

    def path_issue(self) -> str | None:
        """Reason no time law can satisfy the position limits (the path leaves them), if any
        (the path's exact range per joint: :func:`.geometry.path_range`)."""
        lim = self.numeric_limits().position
        if lim is None:
            return None
        p = self.path()
        lo, hi = path_range(p)
        for j in range(p.dof):
            if lo[j] < lim[j, 0] or hi[j] > lim[j, 1]:
                return (f"the path puts {self.joint_names[j]} in [{lo[j]:.6g}, {hi[j]:.6g}], "
                        f"outside its position limits [{lim[j, 0]:.6g}, {lim[j, 1]:.6g}]; "
                        "re-timing cannot fix that")
        return None
