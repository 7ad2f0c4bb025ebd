"""The benchmark suite file (benchmarks/suite.yaml) and the generated problem families.

A family generator turns (size, seed) into raw case data of some kind; every planner that
accepts the case then runs on it. Families whose case kind is not available are reported as
N/A rather than silently dropped.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field

from ..spec.common import StrictModel


class FamilySpec(StrictModel):
    """A generated family: ``generator`` with sizes, problems per size and a fixed seed."""

    name: str
    generator: Literal["point_to_point", "waypoints", "bezier_replan", "path"]
    sizes: list[int] = Field(min_length=1, description="joints (point_to_point) or waypoints (waypoints) or 1 (bezier)")
    joints: int = Field(7, ge=1, le=12, description="joints for the waypoints and path families")
    jerk: bool = Field(False, description="path family: add the generated jerk limit")
    per_size: int = Field(3, ge=1, le=1000)
    seed: int = 0
    repeats: int | None = Field(None, ge=1, le=50, description="timed repeats for this family (default: the suite's)")
    methods: list[str] | None = Field(None, description="planners to run (default: every planner that accepts the case)")


class SpecEntry(StrictModel):
    spec: str
    cases: list[str] | None = None
    methods: list[str] | None = None


class QuickSpec(StrictModel):
    specs: list[str] = Field(default_factory=list, description="spec paths kept in --quick")
    families: dict[str, dict[str, Any]] = Field(default_factory=dict, description="per-family overrides")


class Suite(StrictModel):
    name: str
    repeats: int = Field(3, ge=1, le=50, description="timed repeats per method (median reported)")
    specs: list[SpecEntry] = Field(default_factory=list)
    families: list[FamilySpec] = Field(default_factory=list)
    quick: QuickSpec = Field(default_factory=QuickSpec)

    def quick_version(self) -> "Suite":
        fams = []
        for f in self.families:
            over = self.quick.families.get(f.name)
            if over is not None:
                fams.append(f.model_copy(update=over))
        specs = [s for s in self.specs if s.spec in self.quick.specs]
        return self.model_copy(update={"families": fams, "specs": specs, "repeats": 1})


def load_suite(path: str | Path) -> Suite:
    from ..spec.loader import load_model

    return load_model(path, Suite)


# ---------------------------------------------------------------------------- generators
def gen_waypoints(n_waypoints: int, rng: np.random.Generator, joints: int = 7) -> dict:
    """Random joint path: a smooth-ish random walk inside +-2 rad, limits per joint."""
    steps = rng.uniform(-0.8, 0.8, (n_waypoints - 1, joints))
    q = np.clip(np.cumsum(np.vstack([rng.uniform(-0.5, 0.5, joints), steps]), axis=0), -2.0, 2.0)
    # make consecutive waypoints distinct
    q[1:] += 1e-3 * (np.abs(np.diff(q, axis=0)).sum(axis=1, keepdims=True) < 1e-6)
    vmax = rng.uniform(0.8, 2.0, joints)
    return {"kind": "waypoints_min_time", "positions": np.round(q, 4).tolist(),
            "limits": {"velocity": np.round(vmax, 3).tolist(),
                       "acceleration": np.round(2.5 * vmax, 3).tolist(),
                       "jerk": np.round(15 * vmax, 3).tolist(),
                       "position": [-2.6, 2.6]}}


def gen_bezier(rng: np.random.Generator) -> dict:
    """A random replanning target near the paper-004 workspace: start pose and velocity to a
    new pose and velocity (kind bezier_replan, k_floor from the limits so a time law exists)."""
    base = np.array([0.35, 0.0, 0.28])

    def wp(name, moving):
        v = rng.uniform(-0.2, 0.2, 3) if moving else np.zeros(3)
        w = rng.uniform(-0.2, 0.2, 3) if moving else np.zeros(3)
        return {"name": name, "xyz": (base + rng.uniform(-0.15, 0.15, 3)).round(4).tolist(),
                "rpy": rng.uniform(-0.6, 0.6, 3).round(4).tolist(),
                "velocity": v.round(4).tolist(), "omega": w.round(4).tolist()}

    return {"kind": "bezier_replan", "k_min": 0.35, "k_floor": "limits",
            "limits": {"velocity": 1.0, "acceleration": 2.0},
            "angular": {"max_speed": 1.0, "max_acceleration": 2.0, "max_deceleration": 2.0,
                        "max_jerk": 10.0, "alpha": 5.0},
            "waypoints": [wp("start", True), wp("target", bool(rng.integers(0, 2)))]}


def gen_point_to_point(n_joints: int, rng: np.random.Generator) -> dict | None:
    """Random boundary states for a point-to-point minimum-time case (kind min_time_p2p)."""
    from ..spec.loader import CASE_MODELS, _ensure_registered

    _ensure_registered()
    if "min_time_p2p" not in CASE_MODELS:
        return None
    x0 = rng.uniform(-1, 1, n_joints)
    xf = x0 + rng.choice([-1, 1], n_joints) * rng.uniform(0.3, 1.5, n_joints)
    vmax = rng.uniform(0.8, 2.0, n_joints)
    v0 = np.sign(xf - x0) * rng.uniform(0.0, 0.4, n_joints) * vmax  # moving toward the target
    # no jerk limit: TOPP-RA cannot take one, and the Ruckig baseline then uses the optimized
    # polynomial's own peak jerk (equal peak jerk, a fair smoothness-vs-time comparison)
    return {"kind": "min_time_p2p",
            "start": np.c_[x0, v0, np.zeros(n_joints)].round(4).tolist(),
            "end": np.c_[xf, np.zeros(n_joints), np.zeros(n_joints)].round(4).tolist(),
            "limits": {"velocity": vmax.round(3).tolist(), "acceleration": (2.5 * vmax).round(3).tolist()}}


def gen_path(n_waypoints: int, rng: np.random.Generator, joints: int = 7, jerk: bool = False) -> dict:
    """A path_min_time case on the waypoints of :func:`gen_waypoints` (same random draw)."""
    raw = gen_waypoints(n_waypoints, rng, joints)
    lim = {k: raw["limits"][k] for k in ("velocity", "acceleration", "position")}
    if jerk:
        lim["jerk"] = raw["limits"]["jerk"]
    return {"kind": "path_min_time", "positions": raw["positions"], "limits": lim}


GENERATORS: dict[str, Callable[..., dict | None]] = {
    "path": lambda size, rng, fam: gen_path(size, rng, fam.joints, fam.jerk),
    "waypoints": lambda size, rng, fam: gen_waypoints(size, rng, fam.joints),
    "point_to_point": lambda size, rng, fam: gen_point_to_point(size, rng),
    "bezier_replan": lambda size, rng, fam: gen_bezier(rng),
}


def family_cases(fam: FamilySpec) -> list[tuple[int, dict]] | None:
    """(size, raw case) pairs for a family, or None when its case kind is unavailable."""
    rng = np.random.default_rng(fam.seed)
    out = []
    for size in fam.sizes:
        for i in range(fam.per_size):
            case = GENERATORS[fam.generator](size, rng, fam)
            if case is None:
                return None
            case["name"] = f"{fam.name}_{size}_{i}"
            out.append((size, case))
    return out


def perturbed_path(case, seed: int, eps: float = 1e-12):
    """A ``path_min_time`` case on the path ``p(s)`` with every coefficient multiplied by
    ``1 +- eps`` (random signs): the round-off test of the jerk law (issue 28, item 4)."""
    from scipy.interpolate import PPoly

    from ..methods.path_timing.geometry import GeometricPath

    p = case.path()
    rng = np.random.default_rng(seed)
    out = case.model_copy()
    out.__dict__["_path"] = GeometricPath(PPoly(p.cspl.c * (1 + eps * rng.choice([-1.0, 1.0], p.cspl.c.shape)),
                                                p.cspl.x))
    return out
