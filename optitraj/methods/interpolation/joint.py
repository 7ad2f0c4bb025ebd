"""Joint-space polynomial interpolation through timed waypoints (paper 002 §4-6).

Each segment is the unique odd-degree boundary polynomial matching the waypoint values
prescribed at its two ends (position, and velocity/acceleration/jerk as far as the degree
carries them; zero when not given). Cubic, quintic, septic and mixed profiles (5-7-5, 5-3-5, ...)
are the same construction with a degree per segment; see :mod:`optitraj.curves.piecewise` for
the continuity rule. The timing is fixed by the spec, so this is interpolation, not
optimization: the result is ``feasible`` when it satisfies the declared limits and
``infeasible`` (with the time stretch that would fix it) when it does not.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from ...curves.piecewise import continuity_orders, waypoint_polynomial
from ...planners import Planner, PlanOutput, planner
from ...spec.common import (
    UNIT_SCALE,
    CaseBase,
    FieldProblems,
    LimitsSpec,
    NumberOrList,
    Unit,
    raise_problems,
)
from ...spec.loader import register_case
from ...status import Status


def _as_matrix(v, n_rows: int | None = None) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    return a[:, None] if a.ndim == 1 else a


@register_case
class WaypointsCase(CaseBase):
    """Timed waypoints interpolated by polynomials of a chosen degree per segment."""

    kind: Literal["waypoints"] = "waypoints"
    units: Unit = Field("rad", description="Unit of positions (and per-second derivatives) and limits.")
    joints: list[str] | None = Field(None, description="Joint names (default q1..qn).")
    times: list[float] = Field(min_length=2, description="Waypoint times in s, strictly increasing.")
    positions: list[NumberOrList] = Field(description="One row per waypoint: a number (1 joint) or one value per joint.")
    velocities: list[NumberOrList] | None = Field(None, description="Prescribed waypoint velocities (default 0).")
    accelerations: list[NumberOrList] | None = Field(None, description="Prescribed waypoint accelerations (default 0).")
    jerks: list[NumberOrList] | None = Field(None, description="Prescribed waypoint jerks (default 0).")
    degrees: int | list[int] = Field(5, description="Odd degree of every segment, or one per segment (e.g. [5, 7, 5]).")
    limits: LimitsSpec | None = None

    @field_validator("times")
    @classmethod
    def _increasing(cls, v):
        t = np.asarray(v, float)
        if np.any(np.diff(t) <= 0):
            i = int(np.argmax(np.diff(t) <= 0)) + 1
            raise FieldProblems([((i,), f"must be greater than the previous time {t[i - 1]}")])
        return v

    @field_validator("degrees")
    @classmethod
    def _odd(cls, v):
        for i, d in enumerate([v] if isinstance(v, int) else v):
            if d < 1 or d % 2 == 0 or d > 15:
                raise FieldProblems([(() if isinstance(v, int) else (i,),
                                      f"{d} is not an odd degree between 1 and 15")])
        return v

    @model_validator(mode="after")
    def _consistent(self):
        problems: list[tuple[tuple, str]] = []
        M = len(self.times) - 1
        widths = [len(r) if isinstance(r, list) else 1 for r in self.positions]
        n = max(widths) if widths else 1
        if len(self.positions) != len(self.times):
            problems.append((("positions",), f"{len(self.positions)} rows for "
                             f"{len(self.times)} times (one row per waypoint)"))
        for i, w in enumerate(widths):
            if w != n:
                problems.append((("positions", i), f"{w} values; other rows have {n}"))
        if self.joints is not None and len(self.joints) != n:
            problems.append((("joints",), f"{len(self.joints)} names for {n} joints"))
        for key in ("velocities", "accelerations", "jerks"):
            v = getattr(self, key)
            if v is None:
                continue
            w = {len(r) if isinstance(r, list) else 1 for r in v}
            if len(v) != len(self.times) or w != {n}:
                problems.append(((key,), f"must have {len(self.times)} rows of {n} values "
                                 "(one per waypoint, like positions)"))
        degs = [self.degrees] * M if isinstance(self.degrees, int) else list(self.degrees)
        if len(degs) != M:
            problems.append((("degrees",), f"{len(degs)} degrees for {M} segments"))
        if self.limits is not None:
            problems += [(("limits",) + p, m) for p, m in self.limits.joint_count_issues(n)]
        raise_problems(problems)
        return self

    # -- numeric views (SI units) ---------------------------------------------------------
    @property
    def scale(self) -> float:
        return UNIT_SCALE[self.units]

    @property
    def n_joints(self) -> int:
        return _as_matrix(self.positions).shape[1]

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.joints) if self.joints else tuple(f"q{i + 1}" for i in range(self.n_joints))

    @property
    def segment_degrees(self) -> list[int]:
        M = len(self.times) - 1
        return [self.degrees] * M if isinstance(self.degrees, int) else list(self.degrees)

    def array(self, key: str) -> np.ndarray | None:
        v = getattr(self, key)
        return None if v is None else _as_matrix(v) * self.scale

    def numeric_limits(self):
        from ...verify import Limits

        return self.limits.to_limits(self.n_joints, self.scale) if self.limits else Limits()


@planner("polynomial_interpolation", default_for=("waypoints",))
class PolynomialInterpolation(Planner):
    kinds = ("waypoints",)
    description = "Closed-form odd-degree boundary polynomials per segment (paper 002)."

    def plan(self, case: WaypointsCase) -> PlanOutput:
        t = np.asarray(case.times, float)
        q = case.array("positions")
        derivs = {k: case.array(k) for k in ("velocities", "accelerations", "jerks")}
        degs = case.segment_degrees
        traj = waypoint_polynomial(t, q, degs, derivs["velocities"], derivs["accelerations"],
                                   derivs["jerks"], case.joint_names)
        conditions = [(float(ti), 0, q[i]) for i, ti in enumerate(t)]
        # each end carries the prescribed derivatives its adjacent segment can hold
        for i, ti in enumerate(t):
            m_left = (degs[i - 1] - 1) // 2 if i > 0 else 0
            m_right = (degs[i] - 1) // 2 if i < len(degs) else 0
            for order, key in enumerate(("velocities", "accelerations", "jerks"), start=1):
                vals = derivs[key] if derivs[key] is not None else np.zeros_like(q)
                if i < len(degs) and order <= m_right:
                    conditions.append((float(ti), order, vals[i]))
                elif i == len(degs) and order <= m_left:
                    # the last waypoint: sample() at the end time evaluates the last segment
                    conditions.append((float(ti), order, vals[i]))
        return PlanOutput(
            status=Status.FEASIBLE,
            trajectory=traj,
            limits=case.numeric_limits(),
            solver="closed-form",
            conditions=conditions,
            continuity_order=continuity_orders(degs) if len(degs) > 1 else None,
            fixed_timing=True,
            artifacts={"unit": "m" if case.units in ("m", "mm") else "rad"},
            metrics={"degrees": "-".join(str(d) for d in degs),
                     "continuity_orders": continuity_orders(degs)},
        )
