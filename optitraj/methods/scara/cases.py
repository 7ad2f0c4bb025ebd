"""The case models of the SCARA family (paper 003): synchronized rest-to-rest moves,
multipoint moves with and without stops, and the simulated tracking of the synchronized move.
Every planner of the family reads its case from here (the old import paths, ``sync``, ``nostop``
and ``tracking``, still work)."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from ...robots.scara import Scara, ScaraParams
from ...spec.common import UNIT_SCALE, CaseBase, LimitsSpec, PositiveFloat, raise_problems
from ...spec.loader import register_case
from ...verify import Limits

AngleUnit = Literal["rad", "deg"]


class _AngleCase(CaseBase):
    """Shared fields: angle units, joint names, v/a(/j) limits."""

    units: AngleUnit = Field("rad", description="Unit of positions and limits (deg/s, deg/s^2 "
                             "with deg). Results are reported in rad.")
    joints: list[str] | None = Field(None, description="Joint names (default q1..qn).")
    limits: LimitsSpec = Field(description="velocity and acceleration bounds per joint "
                               "(required); jerk optional; position optional.")
    def _common_problems(self, n: int) -> list[tuple[tuple, str]]:
        problems: list[tuple[tuple, str]] = []
        if self.joints is not None and len(self.joints) != n:
            problems.append((("joints",), f"{len(self.joints)} names for {n} joints"))
        for key in ("velocity", "acceleration"):
            if getattr(self.limits, key) is None:
                problems.append((("limits", key), "required: minimum time needs a bound"))
        problems += [(("limits",) + p, m) for p, m in self.limits.joint_count_issues(n)]
        degree = getattr(self, "degree", 5)
        if degree < 3 or degree % 2 == 0 or degree > 15:
            problems.append((("degree",), f"{degree} is not an odd degree in 3..15"))
        return problems

    def _point_problems(self, repeats_move: bool) -> list[tuple[tuple, str]]:
        """The shared problems plus those of ``points`` (rows of one length; with
        ``repeats_move``, no point equal to the previous one: each row is a move)."""
        n = len(self.points[0])
        problems = self._common_problems(n)
        for i, row in enumerate(self.points):
            if len(row) != n:
                problems.append((("points", i), f"{len(row)} values; the first row has {n}"))
            elif repeats_move and i > 0 and list(row) == list(self.points[i - 1]):
                problems.append((("points", i), "equals the previous point: nothing to move"))
        return problems

    @property
    def scale(self) -> float:
        return UNIT_SCALE[self.units]

    def names(self, n: int) -> tuple[str, ...]:
        return tuple(self.joints) if self.joints else tuple(f"q{i + 1}" for i in range(n))

    def numeric_limits(self, n: int) -> Limits:
        return self.limits.to_limits(n, self.scale)


@register_case
class SyncMinTimeCase(_AngleCase):
    """Minimum-time synchronized rest-to-rest quintic move (paper 003 §1.1-1.2); optimal among synchronized rest-to-rest quintics (closed form), not time-optimal in general."""

    kind: Literal["sync_min_time"] = "sync_min_time"
    degree: int = Field(5, description="Odd degree of the rest-to-rest law (paper: 5).")
    q_start: list[float] = Field(min_length=1, description="Start position per joint.")
    q_end: list[float] = Field(min_length=1, description="End position per joint.")

    @model_validator(mode="after")
    def _consistent(self):
        n = len(self.q_start)
        problems = self._common_problems(n)
        if len(self.q_end) != n:
            problems.append((("q_end",), f"{len(self.q_end)} values; q_start has {n}"))
        elif np.allclose(self.q_start, self.q_end, rtol=0, atol=0):
            problems.append((("q_end",), "equals q_start: there is nothing to move"))
        raise_problems(problems)
        return self

    @property
    def n_joints(self) -> int:
        return len(self.q_start)

    def positions(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.q_start) * self.scale, np.asarray(self.q_end) * self.scale


@register_case
class MultipointStopCase(_AngleCase):
    """Rest-to-rest moves through several points, stopping at each (paper 003 §1.4 case 1)."""

    kind: Literal["multipoint_stop"] = "multipoint_stop"
    degree: int = Field(5, description="Odd degree of the rest-to-rest law (paper: 5).")
    points: list[list[float]] = Field(min_length=2, description="Joint positions to visit, "
                                      "one row per point (q1, q2, ...).")

    @model_validator(mode="after")
    def _consistent(self):
        raise_problems(self._point_problems(repeats_move=True))
        return self

    @property
    def n_joints(self) -> int:
        return len(self.points[0])

    def point_array(self) -> np.ndarray:
        return np.asarray(self.points, float) * self.scale


@register_case
class MultipointNoStopCase(_AngleCase):
    """Three points, no stop at the middle one: degree-6 polynomial, T and t1 minimized (IPOPT, local optimum)."""

    kind: Literal["multipoint_no_stop"] = "multipoint_no_stop"
    points: list[list[float]] = Field(min_length=3, max_length=3, description="q1, q2, q3: "
                                      "start, pass-through and end positions per joint.")
    grid_points: int = Field(41, ge=5, le=2000, description="Initial constraint grid size.")
    max_refinements: int = Field(10, ge=0, le=50, description="Grid refinements (adding the "
                                 "exact peak locations) before the final time stretch.")

    @model_validator(mode="after")
    def _consistent(self):
        problems = self._point_problems(repeats_move=False)
        if not problems and self.points[0] == self.points[2]:
            problems.append((("points", 2), "equals points[0]: rest-to-rest needs a move"))
        raise_problems(problems)
        return self

    @property
    def n_joints(self) -> int:
        return len(self.points[0])


_PARAMS = tuple(ScaraParams.__dataclass_fields__)


@register_case
class TrackingCase(SyncMinTimeCase):
    """Simulated tracking of the minimum-time rest-to-rest move by a joint controller."""

    kind: Literal["tracking"] = "tracking"
    robot: Literal["scara"] = Field("scara", description="Plant model (optitraj.robots.scara).")
    controller: Literal["pid", "computed_torque"] = Field(description="Control law.")
    bandwidth: PositiveFloat = Field(20.0, description="BW in rad/s; omega = BW / 2.")
    xi: PositiveFloat = Field(1.0, description="Computed-torque damping ratio.")
    pid_rule: Literal["report", "triple_pole"] = Field(
        "report", description="PID gain rule: report Kp = 6 a w^2, triple_pole Kp = 3 a w^2.")
    zoh_rate_hz: PositiveFloat | None = Field(
        None, description="Sampled controller with zero-order hold at this rate (Hz); "
        "omit for the continuous controller.")
    plant_mismatch: dict[str, float] | None = Field(
        None, description="Factors applied to the TRUE plant's parameters (payload in kg is "
        f"set, not scaled); the controller keeps the nominal model. Keys: {list(_PARAMS)}.")
    settle_s: float = Field(0.5, ge=0, le=60, description="Simulated time after the motion.")
    error_limit_rad: PositiveFloat | None = Field(
        0.01, description="Required max |q* - q| per joint in rad (always rad).")

    @model_validator(mode="after")
    def _tracking(self):
        problems = []
        if len(self.q_start) != 2:
            problems.append((("q_start",), f"{len(self.q_start)} joints; the SCARA has 2"))
        for k, v in (self.plant_mismatch or {}).items():
            if k not in _PARAMS:
                problems.append((("plant_mismatch", k), f"unknown SCARA parameter; known: "
                                 f"{list(_PARAMS)}"))
            elif not (np.isfinite(v) and v >= 0):
                problems.append((("plant_mismatch", k), "must be a finite factor >= 0"))
        if self.controller == "pid":
            a = Scara().max_diagonal_inertia()
            kv = 3.0 * a * self.bandwidth / 2.0 - Scara().viscous
            if np.any(kv <= 0):
                problems.append((("bandwidth",), f"too low for the PID rule: Kv = 3 a w - Fv "
                                 f"= {np.round(kv, 6).tolist()} must be > 0"))
        raise_problems(problems)
        return self
