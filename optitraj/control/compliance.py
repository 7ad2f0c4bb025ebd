"""Active compliance on top of trajectory following (paper 004 §4), simulated on a point mass.

Control law (per Cartesian axis i, at the control rate ``1/dt``):

* force estimate: eq. (9)-(10) give ``F_ext = J^-T tau_ext`` from the motor currents and the
  dynamic model; for the point-mass end effector ``J = I``, and the estimate is modelled as the
  true external force plus white noise of standard deviation ``noise`` (the model error).
* threshold: ``|F_i| <= F_min,i`` -> no compliance input (the admittance relaxes ``X_e,i`` to
  0); above it the input is the excess ``F_i - sign(F_i) F_min,i`` minus ``F_d,i``.
  Why the excess and not F itself: X_e stays continuous when the force crosses the threshold.
* admittance (eq. 11-12): ``K_p X_e + K_b dX_e/dt = F_in`` with a stiffness falling as the
  force grows (fig. 6): ``K_p(|F|) = K_hi - (K_hi - K_lo) min(1, (|F| - F_min)/(F_sat - F_min))``
  and ``K_b = tau_b K_p``; integrated exactly over one period (first-order hold).
* reference follower and eq. (14): ``X_r`` follows the plan ``X_p(t)`` with its velocity and
  acceleration limited by ``v_max``/``a_max`` (so it catches up after an interruption), and in
  an axis where ``|F_i| > F_min,i`` and the plan moves against the force the reference is
  held (``dX_r,i = 0 < dX_e,i``): the arm yields in that axis only.
* plant: point mass ``m`` under a PD position controller on ``X_c = X_r + X_e``
  (``F_c = K_c (X_c - X) + D_c (dX_c - dX)``) plus the external force, integrated with
  semi-implicit Euler at ``substeps`` per control period.

Environment: a spring-damper wall (obstacle; force only while penetrating) and an operator
push (a force with smooth on/off ramps).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .sim import SimulationError


@dataclass(frozen=True)
class AdmittanceParams:
    """Per-axis compliance settings (arrays of shape (3,) or scalars broadcast to 3)."""

    f_min: float | np.ndarray = 2.5
    k_hi: float = 400.0
    k_lo: float = 100.0
    f_sat: float = 20.0
    tau_b: float = 0.05
    f_d: float | np.ndarray = 0.0
    v_max: float = 0.3
    a_max: float = 1.5

    def stiffness(self, f_abs: np.ndarray) -> np.ndarray:
        """K_p (N/m) for |F| (N), shape like ``f_abs`` (fig. 6: decreasing with |F|)."""
        fmin = np.broadcast_to(self.f_min, np.shape(f_abs))
        frac = np.clip((f_abs - fmin) / np.maximum(self.f_sat - fmin, 1e-9), 0.0, 1.0)
        return self.k_hi - (self.k_hi - self.k_lo) * frac


@dataclass(frozen=True)
class PlantParams:
    mass: float = 2.0
    k_c: float = 3000.0
    d_c: float = 150.0
    dt: float = 1e-3
    substeps: int = 10
    noise: float = 0.3
    seed: int = 0


@dataclass(frozen=True)
class Wall:
    """Spring-damper wall ``sign * (x[axis] - position) > 0`` is inside."""

    axis: int
    position: float
    stiffness: float = 1000.0
    damping: float = 5.0
    sign: float = 1.0

    def force(self, x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        f = np.zeros(3)
        d = self.sign * (x[self.axis] - self.position)
        if d > 0:
            fn = self.stiffness * d + self.damping * self.sign * v[self.axis]
            f[self.axis] = -self.sign * max(fn, 0.0)
        return f


@dataclass(frozen=True)
class Push:
    """Operator force along ``axis``: ``magnitude`` N between ``t_on`` and ``t_off``, ramps ``ramp`` s."""

    axis: int
    magnitude: float
    t_on: float
    t_off: float
    ramp: float = 0.1

    def force_at(self, t: float) -> float:
        up = np.clip((t - self.t_on) / self.ramp, 0.0, 1.0)
        down = np.clip((self.t_off - t) / self.ramp, 0.0, 1.0)
        return self.magnitude * float(min(up, down))

    def force(self, x, v, t) -> np.ndarray:
        f = np.zeros(3)
        f[self.axis] = self.force_at(t)
        return f


@dataclass(frozen=True)
class ComplianceLog:
    """Simulation record; arrays of shape (N,) or (N, 3)."""

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    plan: np.ndarray
    ref: np.ndarray
    x_e: np.ndarray
    f_true: np.ndarray
    f_meas: np.ndarray
    held: np.ndarray
    params: dict = field(default_factory=dict)

    def rejoin_time(self, after: float, tol: float = 2e-3) -> float | None:
        """First time >= ``after`` from which |X - X_plan| stays below ``tol`` (m)."""
        err = np.linalg.norm(self.x - self.plan, axis=1)
        bad = np.nonzero((err >= tol) & (self.t >= after))[0]
        if bad.size == 0:
            return float(after)
        i = bad[-1] + 1
        return float(self.t[i]) if i < self.t.size else None

    def eq14_holds(self, f_min: np.ndarray) -> bool:
        """Whenever |F_i| > F_min,i the reference never moves against the force (eq. 14)."""
        dref = np.diff(self.ref, axis=0)  # the step taken at sample i used f_meas[i]
        f = self.f_meas[:-1]
        over = np.abs(f) > np.broadcast_to(f_min, f.shape)
        return bool(np.all(dref[over] * np.sign(f[over]) >= -1e-15))


#: plant steps (samples x substeps) of one simulation; the bundled cases need 8e4 (~1 s)
MAX_STEPS = 500_000


def simulate(plan: Callable[[float], tuple[np.ndarray, np.ndarray]], duration: float,
             env: list, adm: AdmittanceParams = AdmittanceParams(),
             plant: PlantParams = PlantParams()) -> ComplianceLog:
    """Run the compliance loop for ``duration`` s.

    Parameters
    ----------
    plan : callable ``t -> (position (3,), velocity (3,))``
        The planned Cartesian trajectory X_p.
    env : list of objects with ``force(x, v, t) -> (3,)``
    """
    rng = np.random.default_rng(plant.seed)
    dt, h = plant.dt, plant.dt / plant.substeps
    n = int(round(duration / dt)) + 1
    if n * plant.substeps > MAX_STEPS:
        raise SimulationError(
            f"the compliance simulation of {duration:.6g} s at a control period of {dt:.6g} s "
            f"with {plant.substeps} substeps needs {n * plant.substeps} plant steps, more than "
            f"its bound of {MAX_STEPS}: shorten duration or raise plant.dt", bound=True)
    fmin = np.broadcast_to(np.asarray(adm.f_min, float), (3,))
    fd = np.broadcast_to(np.asarray(adm.f_d, float), (3,))
    p0, v0 = plan(0.0)
    x, v = p0.copy(), v0.copy()
    xr, vr = p0.copy(), v0.copy()
    xe = np.zeros(3)
    rec = {k: np.zeros((n, 3)) for k in ("x", "v", "a", "plan", "ref", "x_e", "f_true", "f_meas")}
    held = np.zeros((n, 3), bool)
    ts = np.arange(n) * dt
    acc = np.zeros(3)
    for i, t in enumerate(ts):
        f_true = sum((e.force(x, v, t) for e in env), np.zeros(3))
        f_meas = f_true + plant.noise * rng.standard_normal(3)
        xp, vp = plan(t)
        rec["x"][i], rec["v"][i], rec["a"][i] = x, v, acc
        rec["plan"][i], rec["ref"][i], rec["x_e"][i] = xp, xr, xe
        rec["f_true"][i], rec["f_meas"][i] = f_true, f_meas
        # --- admittance (eq. 11-12) with threshold; exact first-order step over dt
        over = np.abs(f_meas) > fmin
        f_in = np.where(over, f_meas - np.sign(f_meas) * fmin - fd, 0.0)
        kp = adm.stiffness(np.abs(f_meas))
        xe_ss = f_in / kp
        decay = np.exp(-dt / adm.tau_b)
        xe_new = xe_ss + (xe - xe_ss) * decay
        dxe = (xe_new - xe) / dt
        xe = xe_new
        # --- reference follower with eq. (14): hold an axis whose plan pushes into the force
        err = xp - xr
        hold = over & (np.sign(err + vp * dt) * np.sign(f_meas) < 0)
        v_des = np.clip(vp + err / max(4 * dt, 0.02), -adm.v_max, adm.v_max)
        v_des = np.where(hold, 0.0, v_des)
        vr = vr + np.clip(v_des - vr, -adm.a_max * dt, adm.a_max * dt)
        vr = np.where(hold, 0.0, vr)
        xr = xr + vr * dt
        held[i] = hold
        # --- plant: PD on X_c = X_r + X_e, semi-implicit Euler substeps
        xc, vc = xr + xe, vr + dxe
        for _ in range(plant.substeps):
            f_env = sum((e.force(x, v, t) for e in env), np.zeros(3))
            acc = (plant.k_c * (xc - x) + plant.d_c * (vc - v) + f_env) / plant.mass
            v = v + h * acc
            x = x + h * v
    return ComplianceLog(ts, rec["x"], rec["v"], rec["a"], rec["plan"], rec["ref"], rec["x_e"],
                         rec["f_true"], rec["f_meas"], held,
                         {"dt": dt, "substeps": plant.substeps, "f_min": fmin.tolist()})


def line_plan(p_from, p_to, t_start: float, t_move: float):
    """Straight line with a rest-to-rest quintic time law (plan X_p for the experiments)."""
    a, b = np.asarray(p_from, float), np.asarray(p_to, float)

    def plan(t):
        u = np.clip((t - t_start) / t_move, 0.0, 1.0)
        s = 10 * u**3 - 15 * u**4 + 6 * u**5
        sd = (30 * u**2 - 60 * u**3 + 30 * u**4) / t_move if 0 < u < 1 else 0.0
        return a + s * (b - a), sd * (b - a)

    return plan
