"""Case model of paper 000 §5's mixing control (``mixing_control``)."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from ...control.mixing import VARIANTS
from ...spec.common import LimitsSpec, PositiveFloat, raise_problems
from ...spec.loader import register_case
from ..min_time import P2PFields

SCENARIOS = ("nominal", "initial_error", "mismatch")
Variant = Literal["pv", "pa", "pva"]


@register_case
class MixingControlCase(P2PFields):
    """Mixing-control tracking of one manipulator's minimum-time motion (paper 000 §5)."""

    kind: Literal["mixing_control"] = "mixing_control"
    robot: Literal["power_cable_arm"] = Field(
        "power_cable_arm", description="Plant model: optitraj.robots.power_cable (theta1, d1, d2).")
    limits: LimitsSpec = Field(description="Position range and |v|, |a| bounds (case units); the "
                               "reference is planned within them and the TRACKED motion checked.")
    reference_planner: Literal["min_time_ipopt", "min_time_fast"] = Field(
        "min_time_ipopt", description="Planner of the synchronized minimum-time reference.")
    reference_limit_scale: float = Field(
        1.0, gt=0, le=1, description="Plan the reference with the rate limits x this factor "
        "(a margin for tracking errors); the tracked motion is checked against the full limits.")
    variants: list[Variant] = Field(list(VARIANTS), min_length=1,
                                    description="Mixing variants to simulate (pv, pa, pva).")
    bandwidth: PositiveFloat = Field(10.0, description="w in rad/s: every variant's exact-model "
                                     "error dynamics get a triple pole at -w (control/mixing.py).")
    pva_x: float = Field(2.0, gt=1, lt=3, description="w * Tf of the PVA variant: Kp = x w^2, "
                         "Kv = x (3 - x) w, Ka = (x - 1)^3 (x = 1 is PV, x = 3 is PA).")
    initial_error: list[float] = Field(description="q*(0) - q(0) per joint (case units) in the "
                                       "initial_error scenario.")
    initial_velocity_error: list[float] | None = Field(
        None, description="qd*(0) - qd(0) per joint (case units / s); default 0.")
    payload_factor: float = Field(1.2, ge=0, le=10, description="True payload / modelled "
                                  "payload in the mismatch scenario (1.2 = +20 %).")
    settle_s: float = Field(1.0, ge=0, le=60, description="Simulated time after the motion.")
    sample_dt_s: PositiveFloat = Field(0.005, le=0.1, description="Output spacing of the "
                                       "simulation = resolution of the tracked-limit check (s).")
    transient_s: float | None = Field(
        None, ge=0, description="Start of the post-transient check window (s after t0); "
        "default 10 / bandwidth (the error modes decay as exp(-w t)).")
    require_within_limits: bool = Field(False, description="Make the case infeasible when a "
                                        "tracked motion leaves its limits.")

    @model_validator(mode="after")
    def _consistent(self):
        p = self._p2p_problems()
        n = len(self.start)
        if n != 3:
            p.append((("start",), f"{n} joints; the power-cable arm has 3 (theta1, d1, d2)"))
        if len(set(self.variants)) != len(self.variants):
            p.append((("variants",), "each variant at most once"))
        if self.limits.velocity is None and self.limits.acceleration is None:
            p.append((("limits",), "a velocity or acceleration limit is needed (the minimum "
                      "time is 0 without one)"))
        for key in ("initial_error", "initial_velocity_error"):
            v = getattr(self, key)
            if v is None:
                continue
            if len(v) != n:
                p.append(((key,), f"{len(v)} values for {n} joints"))
            for i, x in enumerate(v):
                if not np.isfinite(x):
                    p.append(((key, i), "must be finite"))
        u = self.units if isinstance(self.units, list) else [self.units] * n
        if n == 3 and len(u) == 3:
            if u[0] not in ("rad", "deg"):
                p.append((("units", 0), f"theta1 is a rotary joint: rad or deg, not {u[0]}"))
            for j in (1, 2):
                if u[j] not in ("m", "mm"):
                    p.append((("units", j), f"joint {j} is prismatic: m or mm, not {u[j]}"))
        raise_problems(p)
        return self
