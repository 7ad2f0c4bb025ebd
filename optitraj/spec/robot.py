"""A URDF robot in a spec: ``robot: {urdf: PATH}`` or ``robot: {model: NAME}``, for any case kind.

Three case kinds take one (``path_min_time``, ``waypoints_min_time``, ``min_time_p2p``); they
share what a robot brings through :class:`UrdfRobotCase` (a mixin of methods, no fields: each
kind declares its own ``robot`` field):

- the joints (``joints:`` chooses them, default the arm's: :func:`optitraj.robots.urdf.default_joints`)
  and their names;
- the position and velocity limits of the URDF, and its efforts as torque limits, wherever the
  spec's ``limits`` leaves them out (:meth:`UrdfRobotCase.limit_sources` says which value came
  from where; the result carries it in ``metrics``);
- joint torque checked on samples of the result (Pinocchio's RNEA,
  :meth:`UrdfRobotCase.robot_torque_check`) against those torque limits. ``path_min_time`` plans
  with the torque rows; the other kinds do not plan torque, so their certificate's sampled
  torque check says whether the motion is within the robot's efforts.

Units: a revolute joint's values are in ``rad`` or ``deg``, a prismatic joint's in ``m`` or
``mm`` (the URDF's own units are rad and m).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from pydantic import Field, model_validator

from ..robots.pinocchio_dynamics import pinocchio_missing
from ..robots.urdf import RobotModelError, load_named, load_urdf, merged_limits
from ..verify import Limits, SampledCheck
from .common import StrictModel, raise_problems

__all__ = ["RobotSpec", "UrdfRobotCase", "motion_samples", "sampled_torque_check", "torque_check_of",
           "torque_function"]

#: user units that fit a joint whose SI unit is the key
UNITS_OF = {"rad": ("rad", "deg"), "m": ("m", "mm")}


class RobotSpec(StrictModel):
    """A URDF robot: a file (``urdf``) or an example-robot-data model (``model``), not both."""

    urdf: str | None = Field(None, description="Path of a URDF file (relative to the working directory).")
    model: str | None = Field(None, description="A robot of example-robot-data: panda, ur3, ur5, ur10, xarm7, ...")

    @model_validator(mode="after")
    def _one(self):
        if (self.urdf is None) == (self.model is None):
            raise_problems([((), "give exactly one of urdf, model")])
        return self

    def load(self, joints):
        """The robot with the chosen joints (:class:`optitraj.robots.urdf.UrdfRobot`)."""
        return load_named(self.model, joints) if self.model else load_urdf(self.urdf, joints)


class UrdfRobotCase:
    """What a URDF robot brings to a case (mixed into the case models; see the module notes).

    A case using it has ``robot``, ``joints`` and ``n_joints``, and implements
    :meth:`_spec_limits` (its own limits in SI, before the robot's are merged in).
    """

    def _spec_limits(self) -> tuple[Limits, np.ndarray | None]:
        """The spec's limits (SI) and its torque limits (n,) or None: the case's own."""
        raise NotImplementedError

    def _user_units(self) -> tuple[str, ...]:
        """The unit each joint's values are written in."""
        u = getattr(self, "units", "rad")
        return tuple(u) if isinstance(u, (list, tuple)) else (u,) * self.n_joints

    @property
    def has_urdf(self) -> bool:
        """Whether the case names a URDF robot (``robot`` may mean something else in a kind)."""
        return isinstance(getattr(self, "robot", None), RobotSpec)

    @cached_property
    def _urdf(self):
        """The URDF robot (or None): loaded once per case (the case is frozen)."""
        return self.robot.load(self.joints) if isinstance(self.robot, RobotSpec) else None

    def urdf_issues(self, n: int, what: str = "the motion") -> list[tuple[tuple, str]]:
        """Problems of the URDF robot against the case's ``n`` joints (empty: it loads and fits)."""
        missing = pinocchio_missing()
        if missing:
            return [(("robot",), missing)]
        try:
            robot = self._urdf
        except RobotModelError as e:
            return [(tuple(e.field.split(".")), str(e))]
        if robot.n != n:
            return [(("robot",), f"{robot.n} chosen joints ({', '.join(robot.joint_names)}), "
                     f"{what} {n}")]
        user = self._user_units()
        for j, si in enumerate(robot.units):
            if j < len(user) and user[j] not in UNITS_OF[si]:
                return [(("units",), f"joint {robot.joint_names[j]} is "
                         f"{'prismatic' if si == 'm' else 'revolute'}: units "
                         f"{' or '.join(UNITS_OF[si])}, not {user[j]}")]
        if self.limits is not None and self.limits.joint_count_issues(n):
            return []  # reported by the limits' own check
        try:
            self._merged  # noqa: B018 (loads and caches the merged limits)
        except RobotModelError as e:
            return [(tuple(e.field.split(".")), str(e))]
        return []

    @cached_property
    def _merged(self) -> tuple[dict, dict]:
        lim, torque = self._spec_limits()
        spec = {"position": lim.position, "velocity": lim.velocity, "torque": torque}
        return merged_limits(self._urdf, spec)

    def robot_limits(self) -> Limits:
        """The case's limits with the URDF's position and velocity limits merged in (SI)."""
        lim, _ = self._spec_limits()
        if self._urdf is None:
            return lim
        vals = self._merged[0]
        return Limits(vals["position"], vals["velocity"], lim.acceleration, lim.jerk)

    def robot_torque_limits(self) -> np.ndarray | None:
        """|tau| bound per joint [N m] of a URDF robot: the spec's ``limits.torque``, else the
        URDF's efforts (None: no robot, or the URDF lacks an effort)."""
        return None if self._urdf is None else self._merged[0]["torque"]

    def limit_sources(self) -> dict | None:
        """Where each limit came from (``spec``, ``urdf``, ``none``) for a URDF robot, else None."""
        if self._urdf is None:
            return None
        src = dict(self._merged[1])
        lim, _ = self._spec_limits()
        for key in ("acceleration", "jerk"):
            src[key] = "spec" if getattr(lim, key) is not None else "none"
        return {"robot": self._urdf.source, "joints": list(self._urdf.joint_names),
                "locked_joints": list(self._urdf.locked), "limit_sources": src}

    @cached_property
    def robot_dynamics(self):
        """Pinocchio's inverse dynamics of the chosen joints (None without a URDF robot)."""
        return None if self._urdf is None else self._urdf.dynamics()

    def torque_of(self, traj):
        """Joint torque along ``traj`` as a function of time (None: no URDF robot)."""
        if not self.has_urdf or not hasattr(traj, "coeffs"):
            return None
        return torque_function(self.robot_dynamics, traj)

    def robot_torque_check(self, traj, resolution: float) -> list[SampledCheck]:
        """Joint torque of ``traj`` on samples <= ``resolution`` apart against the torque limits
        (empty without a URDF robot or torque limits)."""
        tl = self.robot_torque_limits()
        return [] if tl is None else [torque_check_of(self.robot_dynamics, traj, tl, resolution)]

    def robot_joint_names(self) -> tuple[str, ...]:
        """``joints:``, else the URDF robot's chosen joints, else ``q1..qn``."""
        if self.joints:
            return tuple(self.joints)
        if self.has_urdf:
            return self._urdf.joint_names
        return tuple(f"q{i + 1}" for i in range(self.n_joints))


def torque_check_of(model, traj, limit, resolution: float) -> SampledCheck:
    """The sampled torque check of any motion: an exact one by :func:`sampled_torque_check`
    (samples <= ``resolution`` apart, kept on it), a sampled one (COPP's TOPP3 law) at its own
    samples and resolution."""
    from ..certification import torque_check_samples

    if hasattr(traj, "coeffs"):
        return sampled_torque_check(model, traj, limit, resolution)
    return torque_check_samples(model, *motion_samples(traj, resolution), limit)


def torque_function(model, traj):
    """``t (M,) -> tau (M, n)``: joint torque of the exact motion ``traj`` by ``model.rne``
    (for plots; the certificate's check is :func:`optitraj.certification.torque_check_samples`)."""
    def tau(t):
        t = np.asarray(t, float)
        return model.rne(traj.sample(t, 0), traj.sample(t, 1), traj.sample(t, 2))
    return tau


def sampled_torque_check(model, traj, limit, resolution: float) -> SampledCheck:
    """Peak ``|tau|`` of the exact motion ``traj`` on samples <= ``resolution`` apart, against
    ``limit`` (n,): :func:`optitraj.certification.torque_check_samples` on
    :func:`optitraj.certification.sample_motion`'s samples.

    Why kept on the trajectory (per model and resolution): a planner that checks torque on its
    final motion (path_topp's back-off) and the certificate ask for the same samples of the
    same immutable trajectory; the inverse dynamics (~1 us a sample and joint set, a Python
    loop over Pinocchio calls) then runs once. The peaks do not depend on the limit.
    """
    from ..certification import sample_motion, torque_check_samples

    cache = traj.__dict__.get("_torque_peaks")
    if cache is None:
        cache = {}
        object.__setattr__(traj, "_torque_peaks", cache)
    key = (id(model), float(resolution))
    hit = cache.get(key)
    if hit is None or hit[0] is not model:  # (the model is kept: its id cannot be reused)
        t, q, qd, qdd, step = sample_motion(traj, resolution)
        chk = torque_check_samples(model, t, q, qd, qdd, step, np.ones(traj.n_joints))
        hit = (model, chk)
        cache[key] = hit
    chk = hit[1]
    lim = np.asarray(limit, float)
    return SampledCheck(chk.quantity, chk.unit, chk.resolution, chk.samples, chk.peak.copy(),
                        chk.peak_time.copy(), lim, chk.peak / lim)


def motion_samples(traj, resolution: float):
    """``t, q, q', q'', step`` of a motion: an exact one sampled <= ``resolution`` apart, a
    sampled one (e.g. COPP's TOPP3 law) at its own samples and resolution."""
    from ..certification import sample_motion

    if hasattr(traj, "coeffs"):
        return sample_motion(traj, resolution)
    return traj.t, traj.position, traj.velocity, traj.acceleration, traj.resolution
