"""Case model of paper 001's door path (``door_bspline``): the path, the limits, the
time allocation and the index to optimize."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from ...spec.common import CaseBase, StrictModel, raise_problems
from ...spec.loader import register_case

# the paper's Table 4: pose angles (deg) of the five key points
TABLE4 = [[-20.0, 5.0, -10.0, -20.0, 10.0], [25.0, -10.0, -20.0, -15.0, 5.0],
          [-5.0, -25.0, 10.0, -10.0, 20.0]]

class DoorPath(StrictModel):
    """Door-type path (fig. 3, Table 3) and platform rotations at the key points (Table 4)."""

    b_a: float = Field(0.7, gt=0, description="Horizontal distance in m (Table 3).")
    h_a: float = Field(0.025, gt=0, description="Vertical height in m (Table 3).")
    blend: float = Field(0.01, ge=0, description="p1/p5 lie this far below the top (m).")
    z0: float = Field(-1.0, description="z of the bottom of the path in the base frame (m).")
    rotations_deg: list[list[float]] = Field(
        default_factory=lambda: [list(r) for r in TABLE4],
        description="3 rows (alpha, beta, gamma) x 5 key points, degrees (Table 4).")

    @model_validator(mode="after")
    def _check(self):
        problems = []
        if self.blend >= self.h_a:
            problems.append((("blend",), f"must be below h_a = {self.h_a}"))
        r = self.rotations_deg
        if len(r) != 3 or any(len(row) != 5 for row in r):
            problems.append((("rotations_deg",), "must be 3 rows of 5 angles"))
        raise_problems(problems)
        return self


class DoorLimits(StrictModel):
    """Constraints of eq. (19) in SI units (joint angles and pose angles in degrees)."""

    position_deg: tuple[float, float] = (-80.0, 110.0)
    velocity: float = Field(31.4, gt=0, description="v_max / eta_gear in rad/s.")
    acceleration: float = Field(2000.0, gt=0, description="rad/s^2")
    torque: float = Field(400.0, gt=0, description="N m")
    angle_deg: float = Field(40.0, gt=0, description="|alpha|, |beta|, |gamma| bound.")
    reach: float = Field(0.9, gt=0, lt=1, description="max (G/R)^2 of eq. (2): distance to "
                         "the workspace boundary.")


@register_case
class DoorCase(CaseBase):
    """Door pick-and-place of the 6-RSS robot with a degree-k B-spline (paper 001); the time allocation minimizes the jerk, deformation or combined index (IPOPT, local optimum), not the duration."""

    kind: Literal["door_bspline"] = "door_bspline"
    method: str | None = Field(None, description="Planner (default bspline_jerk_deformation).")
    degree: Literal[3, 5, 7] = 5
    space: Literal["operating", "joint"] = "operating"
    objective: Literal["none", "min_jerk", "min_deformation", "comprehensive"] = "none"
    allocation: Literal["symmetric", "free"] = "symmetric"
    T_total: float = Field(0.25, gt=0)
    T1: float = Field(0.06, gt=0, description="Fixed (objective none), or initial T1 in s and "
                      "the no-opt reference of the *_change_pct metrics.")
    T2: float = Field(0.065, gt=0, description="Fixed, or initial T2 and reference (s).")
    xi_def: float | list[float] = Field(1e5, description="Weight of kappa_def (eq. 31); a "
                                        "list solves the sweep of Table 8.")
    xi_report: float | None = Field(None, description="With a sweep: the xi whose solution "
                                    "is returned (default the last).")
    path: DoorPath = Field(default_factory=DoorPath)
    limits: DoorLimits = Field(default_factory=DoorLimits)
    samples: int = Field(1001, ge=101, le=50001, description="Joint samples (resolution "
                         "T_total/(samples-1)).")
    n_gauss: int = Field(5, ge=2, le=20, description="Gauss nodes per knot span in the NLP.")

    @model_validator(mode="after")
    def _check(self):
        problems = []
        if abs(2 * (self.T1 + self.T2) - self.T_total) > 1e-9:
            problems.append((("T2",), f"2 (T1 + T2) = {2 * (self.T1 + self.T2):.6g} must equal "
                             f"T_total = {self.T_total}"))
        if isinstance(self.xi_def, list) and self.objective != "comprehensive":
            problems.append((("xi_def",), "a list (sweep) needs objective: comprehensive"))
        xis = self.xi_def if isinstance(self.xi_def, list) else [self.xi_def]
        if any(x < 0 for x in xis):
            problems.append((("xi_def",), "weights must be >= 0"))
        if self.xi_report is not None and not any(np.isclose(self.xi_report, x) for x in xis):
            problems.append((("xi_report",), f"{self.xi_report} is not one of xi_def"))
        if self.space == "joint" and self.objective != "none":
            problems.append((("objective",), "the joint-space variant is not optimized"))
        raise_problems(problems)
        return self
