"""The case models of the interpolation family (paper 002): timed joint waypoints
(``waypoints``) and straight-line Cartesian motion through numeric IK (``cartesian``). The
planners (:mod:`.joint`, :mod:`.cartesian`) read their cases from here (the old import paths
still work)."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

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
from ...spec.pose import PoseSpec

ROBOTS = {"puma560"}


@register_case
class CartesianCase(CaseBase):
    """Straight-line Cartesian motion with a polynomial time law, mapped through numeric IK."""

    kind: Literal["cartesian"] = "cartesian"
    robot: Literal["puma560"] = "puma560"
    joint_limits: Literal["corke", "paper"] = Field(
        "corke", description="PUMA560 joint ranges: 'corke' (the real robot's) or 'paper' "
        "(Table 1 as printed; joints 2 and 3 swapped there, see docs/reproduction.md).")
    start: PoseSpec
    end: PoseSpec
    duration: float = Field(gt=0, description="Motion time in s.")
    degree: int = Field(5, description="Odd degree of the time law s(t) (5 quintic, 7 septic).")
    samples: int = Field(1001, ge=11, le=200001, description="IK grid points (resolution = duration/(samples-1)).")
    q_seed: list[float] | None = Field(None, description="Joint configuration (rad) that selects the IK branch at the start.")
    limits: LimitsSpec | None = Field(None, description="Joint limits in rad; position defaults to the robot's ranges.")

    @field_validator("degree")
    @classmethod
    def _odd(cls, d):
        if d < 1 or d % 2 == 0 or d > 15:
            raise ValueError(f"{d} is not an odd degree between 1 and 15")
        return d

    @field_validator("q_seed")
    @classmethod
    def _six(cls, q):
        if q is not None and len(q) != 6:
            raise ValueError(f"{len(q)} values for 6 joints")
        return q

    @model_validator(mode="after")
    def _check(self):
        problems = []
        if self.limits is not None:
            problems += [(("limits",) + p, m) for p, m in self.limits.joint_count_issues(6)]
        raise_problems(problems)
        return self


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
