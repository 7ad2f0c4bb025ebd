"""Field models shared by several case kinds (limits, units, boundary states)."""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PlainValidator,
    ValidationInfo,
    WithJsonSchema,
    model_validator,
)

from ..verify import Limits
from .reading import short

#: Validation-context key: skip the checks of nested models that only concern their own values
#: (e.g. a position bound's order), so that a case's cross-field checks still run and report.
RELAXED = "optitraj_relaxed_nested_checks"

PositiveFloat = Annotated[float, Field(gt=0)]


def _number(x, positive: bool) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ValueError(f"must be a number, got {short(x)}")
    try:
        f = float(x)
    except OverflowError:
        raise ValueError("number too large (beyond the float range, about 1.8e308)") from None
    if not math.isfinite(f):
        raise ValueError("must be a finite number (no NaN/inf)")
    if positive and not x > 0:
        raise ValueError(f"must be > 0, got {x}")
    return float(x)


def _scalar_or_list(positive: bool):
    def check(v):
        # Why: a plain ``float | list[float]`` union makes pydantic report one error per
        # branch ("must be a number" AND "must be a list"); this gives one clear message.
        if isinstance(v, (list, tuple)):
            if not v:
                raise ValueError("must not be an empty list")
            out = []
            for i, x in enumerate(v):
                try:
                    out.append(_number(x, positive))
                except ValueError as exc:
                    raise FieldProblems([((i,), str(exc))]) from None
            return out
        return _number(v, positive)
    return check


_NUM_OR_LIST_SCHEMA = {"anyOf": [{"type": "number"}, {"type": "array", "items": {"type": "number"}}]}
PositiveOrList = Annotated[float | list[float], PlainValidator(_scalar_or_list(True)),
                           WithJsonSchema({**_NUM_OR_LIST_SCHEMA, "description": "> 0; one value, or one per joint"})]
NumberOrList = Annotated[float | list[float], PlainValidator(_scalar_or_list(False)),
                         WithJsonSchema({**_NUM_OR_LIST_SCHEMA, "description": "one value (1 joint) or one per joint"})]
def _is_pair(v) -> bool:
    return isinstance(v, (list, tuple)) and len(v) == 2 and not any(isinstance(x, (list, tuple, dict)) for x in v)


def _position_bounds(v):
    # Why: as a plain ``list[tuple] | tuple`` union, pydantic reports each branch's errors (a
    # flat list of 3 numbers gave 4 messages, a string "required field is missing").
    if _is_pair(v):
        out = []
        for i, x in enumerate(v):
            try:
                out.append(_number(x, False))
            except ValueError as exc:
                raise FieldProblems([((i,), str(exc))]) from None
        return tuple(out)
    if not isinstance(v, (list, tuple)) or not v:
        raise ValueError(f"must be [lower, upper] or one [lower, upper] per joint, got {short(v)}")
    if not any(isinstance(x, (list, tuple)) for x in v):
        raise ValueError(f"must be [lower, upper] or one [lower, upper] per joint; got a flat "
                         f"list of {len(v)} values")
    rows, problems = [], []
    for i, row in enumerate(v):
        if not _is_pair(row):
            problems.append(((i,), f"must be [lower, upper], got {short(row)}"))
            continue
        try:
            rows.append(_position_bounds(row))
        except FieldProblems as exc:
            problems += [((i,) + p, m) for p, m in exc.problems]
    raise_problems(problems)
    return rows


_PAIR_SCHEMA = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
PositionBounds = Annotated[list[tuple[float, float]] | tuple[float, float], PlainValidator(_position_bounds),
                           WithJsonSchema({"anyOf": [_PAIR_SCHEMA, {"type": "array", "items": _PAIR_SCHEMA}],
                                           "description": "[lower, upper] or one [lower, upper] per joint"})]
Name = Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]+$", min_length=1, max_length=80)]

UNIT_SCALE = {"rad": 1.0, "deg": math.pi / 180.0, "m": 1.0, "mm": 1e-3}
Unit = Literal["rad", "deg", "m", "mm"]


class FieldProblems(ValueError):
    """Raised by a model validator to report several problems, each at its own field path.

    The spec loader expands it into one issue per entry, so cross-field checks (lengths that
    must match, orderings) name the exact field instead of the whole case.
    """

    def __init__(self, problems: list[tuple[tuple, str]]):
        self.problems = [(tuple(p), m) for p, m in problems]
        super().__init__("; ".join(f"{'.'.join(map(str, p))}: {m}" for p, m in self.problems))


def raise_problems(problems: list[tuple[tuple, str]]) -> None:
    if problems:
        raise FieldProblems(problems)


class StrictModel(BaseModel):
    """Base of every spec model: unknown keys are errors, instances are immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class CaseBase(StrictModel):
    """Fields every case has."""

    name: Name = Field(description="Case name: letters, digits, '_', '-', '.'; used in file names.")
    description: str = ""
    paper: dict[str, float] | None = Field(
        None, description="Numbers printed in the paper for this case, keyed by metric name. "
        "Reported beside ours; never used in any computation.")
    solver_options: dict[str, str | int | float] = Field(
        default_factory=dict, description="Options for the case's iterative solver, over "
        "optitraj's defaults (IPOPT option names, e.g. max_iter: 200, mu_strategy: adaptive). "
        "Planners without such a solver say so in the result's message.")
    time_limit_s: PositiveFloat | None = Field(
        None, description="Wall-clock limit of the case's iterative solver (IPOPT max_wall_time "
        "per solve; no new solve starts once it has passed); status time_limit when hit.")
    known_limitation: str | None = Field(
        None, description="Why this case is expected NOT to be certified: a documented limit of its "
        "method (e.g. a jerk limit across the C1 joins of paper 004's curves). The result still says "
        "NOT certified, with the certificate's reason; optitraj solve counts the case as expected "
        "(exit 0) while it is not certified, and as a failure (exit 1) if it ever is.")


class LimitsSpec(StrictModel):
    """Per-joint limits. A scalar applies to every joint; a list gives one value per joint.

    Units follow the case's ``units`` field (e.g. deg, deg/s, deg/s^2, deg/s^3 when
    ``units: deg``); results are always reported in SI (rad, m, s).
    """

    position: PositionBounds | None = Field(
        default=None, description="[lower, upper] or one [lower, upper] per joint")
    velocity: PositiveOrList | None = Field(default=None, description="|velocity| bound")
    acceleration: PositiveOrList | None = Field(default=None, description="|acceleration| bound")
    jerk: PositiveOrList | None = Field(default=None, description="|jerk| bound")

    @model_validator(mode="after")
    def _ordered(self, info: ValidationInfo):
        if info.context and info.context.get(RELAXED):
            return self
        pos = self.position
        if pos is not None:
            pairs = [pos] if isinstance(pos, tuple) else pos
            for i, (lo, hi) in enumerate(pairs):
                if not lo < hi:
                    path = ("position",) if isinstance(pos, tuple) else ("position", i)
                    raise FieldProblems([(path, "lower bound must be < upper bound")])
        return self

    def joint_count_issues(self, n: int) -> list[tuple[tuple, str]]:
        """(field path, message) for per-joint lists whose length is not ``n``."""
        out = []
        for key in ("position", "velocity", "acceleration", "jerk"):
            v = getattr(self, key)
            if isinstance(v, list) and len(v) != n:
                out.append(((key,), f"{len(v)} values for {n} joints"))
        return out

    def to_limits(self, n: int, scale: float = 1.0) -> Limits:
        """Numeric :class:`~optitraj.verify.Limits` for ``n`` joints in SI units."""
        def arr(v):  # (Limits copies it: a broadcast view is enough here)
            if v is None:
                return None
            a = np.asarray(v, float)
            return np.broadcast_to(a if scale == 1.0 else a * scale, (n,))

        pos = None
        if self.position is not None:
            pos = np.broadcast_to(np.asarray(self.position, float) * scale, (n, 2)).copy()
        rates = (self.velocity, self.acceleration, self.jerk)
        if scale == 1.0 and all(v is None or type(v) is float or (type(v) is list and len(v) == n)
                                for v in rates):
            # Why the values as they are: Limits makes each one array of them (the same
            # floats); the views below (asarray, broadcast_to) were ~6 us of a ~0.1 ms solve
            return Limits(pos, *(v if v is None or type(v) is list else [v] * n for v in rates))
        return Limits(pos, arr(self.velocity), arr(self.acceleration), arr(self.jerk))
