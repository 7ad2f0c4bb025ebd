"""Case model of paper 004's replanning (``bezier_replan``): waypoints with their linear and
angular velocities, Cartesian and angular limits, the k choice and the time law."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from ...curves import quaternion as qt
from ...spec.common import CaseBase, PositiveFloat, StrictModel, raise_problems
from ...spec.loader import register_case

Vec3 = tuple[float, float, float]


class BezierWaypoint(StrictModel):
    """A pose with its linear and angular velocity (paper Tables 2 and 3)."""

    name: str = ""
    xyz: Vec3 = Field(description="Position in m.")
    rpy: Vec3 | None = Field(None, description="Roll, pitch, yaw in rad, R = Rz(y) Ry(p) Rx(r).")
    quaternion: tuple[float, float, float, float] | None = Field(
        None, description="Orientation [w, x, y, z] instead of rpy (normalized if not unit).")
    velocity: Vec3 = Field((0.0, 0.0, 0.0), description="Linear velocity in m/s.")
    omega: Vec3 = Field((0.0, 0.0, 0.0), description="Angular velocity (world frame) in rad/s.")

    @model_validator(mode="after")
    def _one_orientation(self):
        if (self.rpy is None) == (self.quaternion is None):
            raise_problems([(("rpy",), "give exactly one of rpy or quaternion")])
        if self.quaternion is not None and np.linalg.norm(self.quaternion) < 1e-9:
            raise_problems([(("quaternion",), "must be non-zero")])
        return self

    def quat(self) -> np.ndarray:
        return (qt.from_rpy(self.rpy) if self.rpy is not None
                else np.asarray(self.quaternion, float))


class AngularSpec(StrictModel):
    max_speed: PositiveFloat = Field(1.0, description="Angular speed limit in rad/s.")
    max_deceleration: PositiveFloat = Field(2.0, description="For the deceleration angles of eq. (8), rad/s^2.")
    max_acceleration: PositiveFloat = Field(2.0, description="Tangential angular acceleration limit of the orientation time law, rad/s^2.")
    max_jerk: PositiveFloat = Field(10.0, description="For the deceleration angles of eq. (8), rad/s^3.")
    alpha: PositiveFloat = Field(1.0, description="alpha of eq. (8).")


class CartesianLimits(StrictModel):
    velocity: PositiveFloat | Vec3 = Field(description="Per-axis |v| bound in m/s.")
    acceleration: PositiveFloat | Vec3 = Field(description="Per-axis |a| bound in m/s^2.")
    jerk: PositiveFloat | Vec3 | None = Field(None, description="Per-axis |j| bound in m/s^3 (time_law: jerk).")


@register_case
class BezierReplanCase(CaseBase):
    """Cartesian replanning through poses with velocities (paper 004 §3, §5.1); the geometry minimizes bending (closed form or QP); the time law follows the limits, it is not time-optimal."""

    kind: Literal["bezier_replan"] = "bezier_replan"
    method: str | None = Field(None, description="Planner (default bezier_closed_form).")
    waypoints: list[BezierWaypoint] = Field(min_length=2)
    k_min: PositiveFloat = Field(0.1, description="Lower bound on k in s (eq. 5).")
    handles: Literal["single", "two"] = Field("single", description="One k (paper) or kA, kB.")
    k_max: PositiveFloat | None = Field(None, description="Optional upper bound on k (QP only).")
    k_floor: Literal["fixed", "limits"] = Field(
        "fixed", description="'fixed': k >= k_min (eq. 5, the paper); 'limits': also raise the "
        "floor per segment to the smallest k whose end curvature the acceleration limit allows "
        "at the boundary speeds (extension).")
    inner_orientation: Literal["deceleration", "k"] = Field(
        "deceleration", description="eq. (8) (deceleration angles) or eq. (6) (same k).")
    angular: AngularSpec = AngularSpec()
    limits: CartesianLimits
    time_law: Literal["auto", "closed_form", "toppra", "jerk"] = Field(
        "auto", description="'jerk': closed-form jerk-limited law (min_bending_bezier_jerk); "
        "angular.max_acceleration/max_jerk then bound |dw/dt| and |d2w/dt2|.")

    @model_validator(mode="after")
    def _check(self):
        problems = []
        vmax = np.broadcast_to(np.asarray(self.limits.velocity, float), (3,))
        for i, w in enumerate(self.waypoints):
            if np.any(np.abs(w.velocity) > vmax * (1 + 1e-12)):
                problems.append((("waypoints", i, "velocity"), f"exceeds the velocity limit {vmax.tolist()}"))
            if np.linalg.norm(w.omega) > self.angular.max_speed * (1 + 1e-12):
                problems.append((("waypoints", i, "omega"), "exceeds angular.max_speed"))
        for i in range(1, len(self.waypoints)):
            a, b = self.waypoints[i - 1], self.waypoints[i]
            same_q = qt.angle_between(qt.normalize(a.quat()), qt.normalize(b.quat())) < 1e-12
            still = not any(np.any(np.asarray(x)) for x in (a.velocity, b.velocity, a.omega, b.omega))
            if np.allclose(a.xyz, b.xyz, atol=1e-12) and same_q and still:
                problems.append((("waypoints", i), f"zero-length segment: same pose as waypoints[{i - 1}] "
                                 "with zero velocities (nothing to plan; remove one)"))
        if self.k_max is not None and self.k_max < self.k_min:
            problems.append((("k_max",), "must be >= k_min"))
        if self.time_law == "jerk":
            if self.limits.jerk is None:
                problems.append((("limits", "jerk"), "required with time_law: jerk"))
            for key, bad, why in (("k_floor", self.k_floor != "fixed", "the jerk law raises k itself"),
                                  ("inner_orientation", self.inner_orientation != "deceleration",
                                   "the jerk law uses eq. (8)"),
                                  ("handles", self.handles != "single", "the jerk law uses one k")):
                if bad:
                    problems.append(((key,), f"not available with time_law: jerk ({why})"))
        raise_problems(problems)
        return self

    def vmax(self) -> np.ndarray:
        return np.broadcast_to(np.asarray(self.limits.velocity, float), (3,)).copy()

    def amax(self) -> np.ndarray:
        return np.broadcast_to(np.asarray(self.limits.acceleration, float), (3,)).copy()

    def jmax(self) -> np.ndarray | None:
        j = self.limits.jerk
        return None if j is None else np.broadcast_to(np.asarray(j, float), (3,)).copy()


# --------------------------------------------------------------- active compliance (paper 004 §6)
Vec3 = tuple[float, float, float]


class WallSpec(StrictModel):
    axis: Literal["x", "y", "z"]
    position: float = Field(description="Wall surface coordinate along axis, m.")
    side: Literal["above", "below"] = Field("above", description="Inside is coordinate > position (above).")
    stiffness: PositiveFloat = Field(1000.0, description="N/m (foam).")
    damping: float = Field(5.0, ge=0, description="N s/m.")


class PushSpec(StrictModel):
    axis: Literal["x", "y", "z"]
    force: float = Field(description="Operator force along axis, N (signed).")
    t_on: float = Field(ge=0)
    t_off: float = Field(gt=0)
    ramp: PositiveFloat = 0.1


class AdmittanceSpec(StrictModel):
    f_min: PositiveFloat | Vec3 = Field(2.5, description="Threshold F_min,i in N.")
    k_hi: PositiveFloat = Field(150.0, description="K_p at the threshold, N/m.")
    k_lo: PositiveFloat = Field(50.0, description="K_p at f_sat and above, N/m.")
    f_sat: PositiveFloat = Field(20.0, description="Force where K_p reaches k_lo, N.")
    tau_b: PositiveFloat = Field(0.1, description="K_b / K_p in s.")
    v_max: PositiveFloat = Field(0.3, description="Reference catch-up speed limit, m/s.")
    a_max: PositiveFloat = Field(1.5, description="Reference acceleration limit, m/s^2.")


class PlantSpec(StrictModel):
    mass: PositiveFloat = 2.0
    k_c: PositiveFloat = Field(3000.0, description="Position-controller stiffness, N/m.")
    d_c: PositiveFloat = Field(150.0, description="Position-controller damping, N s/m.")
    dt: PositiveFloat = Field(1e-3, description="Control period, s.")
    substeps: int = Field(10, ge=1, le=100)
    noise: float = Field(0.3, ge=0, description="Std of the force-estimate noise, N.")
    seed: int = 0


@register_case
class ComplianceCase(CaseBase):
    """Line following with active compliance against an obstacle or an operator's push."""

    kind: Literal["compliance_sim"] = "compliance_sim"
    line_from: Vec3
    line_to: Vec3
    t_start: float = Field(0.5, ge=0)
    move_time: PositiveFloat = Field(3.0, description="Duration of the planned line, s.")
    duration: PositiveFloat = Field(6.0, description="Simulated time, s.")
    wall: WallSpec | None = None
    push: PushSpec | None = None
    admittance: AdmittanceSpec = AdmittanceSpec()
    plant: PlantSpec = PlantSpec()
    velocity_limit: PositiveFloat = Field(1.0, description="Per-axis |v| the arm must respect, m/s.")

    @model_validator(mode="after")
    def _check(self):
        problems = []
        if self.wall is None and self.push is None:
            problems.append((("wall",), "give a wall (obstacle) or a push (operator)"))
        if self.push is not None and self.push.t_off <= self.push.t_on:
            problems.append((("push", "t_off"), "must be after t_on"))
        if self.plant.dt * 10 > self.duration:
            problems.append((("plant", "dt"), "must be much smaller than duration"))
        raise_problems(problems)
        return self
