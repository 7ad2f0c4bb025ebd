"""Closed-loop simulation of a joint-space tracking controller on a rigid-body plant.

``simulate(plant, controller, reference)`` integrates ``M(q) qdd + c + g + f = tau`` with
scipy ``solve_ivp``, the torque coming from ``controller`` either

* continuously (``zoh_rate=None``): the torque is re-evaluated at every solver stage, the
  idealised case paper 003 assumes, with the controller's internal states (PID integral)
  integrated with the plant; or
* through a zero-order hold at ``zoh_rate`` Hz: at each sample ``t_k`` the controller reads
  ``q(t_k), qd(t_k)`` and the reference at ``t_k``, its torque is held until ``t_{k+1}``,
  and its internal states advance by forward Euler ``z += h dz/dt`` (a digital controller).

The result is a frozen :class:`SimulationResult` whose :meth:`~SimulationResult.actual`
is a :class:`~optitraj.trajectory.SampledTrajectory`, so the tracked motion can be checked
against kinematic limits with :func:`optitraj.verify.verify` like any other trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from ..trajectory import SampledTrajectory, Trajectory
from .controllers import Controller, RefState
from .models import RigidBodyModel, forward_dynamics

#: bounds of one simulation: zero-order-hold samples, right-hand-side evaluations
#: (continuous mode). Why: a valid spec may ask for a motion of up to 1e6 s (the numeric
#: contract), whose simulation at 1 kHz would run for days; the bundled tracking cases need
#: 3.5e3 samples and 8e3 evaluations (~1 s), the bounds ~10 s.
MAX_SAMPLES = 20_000
MAX_RHS_EVALUATIONS = 100_000


class SimulationError(RuntimeError):
    """The closed-loop simulation could not be completed; the message is for the user.

    Attributes
    ----------
    bound : bool
        True when the simulation would exceed its step bound (:data:`MAX_SAMPLES`,
        :data:`MAX_RHS_EVALUATIONS`), False when the integrator failed.
    """

    def __init__(self, message: str, bound: bool = False):
        super().__init__(message)
        self.bound = bound


class _Reference:
    """Fast evaluation of q*, qd*, qdd* (held constant outside the reference's time range)."""

    def __init__(self, reference):
        self.ref = reference
        if isinstance(reference, Trajectory):
            self._d = [reference, reference.derivative(1), reference.derivative(2)]
        else:
            self._d = None

    def __call__(self, t: float) -> RefState:
        if self._d is None:
            return RefState(*(self.ref.sample(t, k) for k in range(3)))
        if t < self.ref.t0 or t > self.ref.tf:
            z = np.zeros(self.ref.n_joints)
            return RefState(self.ref.sample(t, 0), z, z)
        return RefState(*(d.sample(t, 0) for d in self._d))

    def many(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return tuple(self.ref.sample(t, k) for k in range(3))  # type: ignore[return-value]


@dataclass(frozen=True)
class SimulationResult:
    """Sampled closed-loop response.

    Attributes
    ----------
    t : array, shape (N,)
    q, qd, qdd : arrays, shape (N, n)
        Actual joint motion (``qdd`` from the plant's DDM at the applied torque).
    torque : array, shape (N, n)
        Torque applied to the plant (the held value in zero-order-hold mode).
    q_ref, qd_ref, qdd_ref : arrays, shape (N, n)
        Reference at the same times.
    reference : Trajectory or SampledTrajectory
    controller : dict
        ``controller.describe()`` (gains).
    zoh_rate : float or None
        Sampling rate in Hz, None for the continuous controller.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    torque: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    reference: Any = field(repr=False)
    controller: dict = field(default_factory=dict)
    zoh_rate: float | None = None
    nfev: int = 0
    joint_names: tuple[str, ...] = ()

    @property
    def error(self) -> np.ndarray:
        """Position tracking error ``e = q* - q``, shape (N, n)."""
        return self.q_ref - self.q

    @property
    def velocity_error(self) -> np.ndarray:
        return self.qd_ref - self.qd

    @property
    def max_abs_error(self) -> np.ndarray:
        """max_t |e_j(t)| per joint (rad), shape (n,)."""
        return np.max(np.abs(self.error), axis=0)

    @property
    def max_abs_velocity_error(self) -> np.ndarray:
        return np.max(np.abs(self.velocity_error), axis=0)

    @property
    def max_abs_torque(self) -> np.ndarray:
        return np.max(np.abs(self.torque), axis=0)

    @property
    def final_error(self) -> np.ndarray:
        return self.error[-1].copy()

    def actual(self) -> SampledTrajectory:
        """The tracked motion (positions, velocities, DDM accelerations) as a trajectory."""
        return SampledTrajectory(self.t, self.q, self.qd, self.qdd, joint_names=self.joint_names)

    def summary(self) -> dict[str, Any]:
        """JSON-able numbers (SI units) for reports."""
        return {"max_abs_error_rad": self.max_abs_error.tolist(),
                "max_abs_velocity_error_rad_s": self.max_abs_velocity_error.tolist(),
                "final_error_rad": self.final_error.tolist(),
                "max_abs_torque_Nm": self.max_abs_torque.tolist(),
                "zoh_rate_hz": self.zoh_rate, "rhs_evaluations": self.nfev,
                **{f"gains_{k}" if k not in ("controller", "law") else k: v
                   for k, v in self.controller.items()}}


def simulate(plant: RigidBodyModel, controller: Controller, reference, t_span=None, q0=None,
             qd0=None, *, zoh_rate: float | None = None, settle: float = 0.0,
             dt_out: float | None = None, oversample: int = 2, rtol: float = 1e-10,
             atol: float = 1e-12, method: str = "DOP853",
             max_evaluations: int | None = None) -> SimulationResult:
    """Simulate ``controller`` driving ``plant`` along ``reference``.

    Parameters
    ----------
    plant : RigidBodyModel
        The TRUE dynamics (may differ from a model-based controller's own model).
    controller : Controller
    reference : Trajectory or SampledTrajectory
        Desired joint motion; position is held and derivatives are zero after its end.
    t_span : (t0, t1), optional
        Default ``(reference.t0, reference.tf + settle)``.
    q0, qd0 : array, shape (n,), optional
        Initial state (default: the reference's initial position, zero velocity).
    zoh_rate : float, optional
        Zero-order-hold sampling rate in Hz; None for the continuous controller.
    settle : float
        Extra simulated time after the reference ends (only when ``t_span`` is None).
    dt_out : float, optional
        Output spacing in the continuous mode (default ``duration / 4000``).
    oversample : int
        Zero-order-hold mode: output points per sampling interval (1 = samples only).
    rtol, atol : float
        ``solve_ivp`` tolerances.
    method : str
        ``solve_ivp`` method.
    max_evaluations : int, optional
        Bound on the right-hand-side evaluations of the continuous mode (default
        :data:`MAX_RHS_EVALUATIONS`; a caller running several simulations of one case passes
        what is left of it).

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationError
        The simulation needs more than :data:`MAX_SAMPLES` samples or
        :data:`MAX_RHS_EVALUATIONS` evaluations, or the integrator failed (a plant too stiff).
    """
    ref = _Reference(reference)
    n = int(plant.n)
    if reference.n_joints != n:
        raise ValueError(f"reference has {reference.n_joints} joints, plant has {n}")
    t0, t1 = ((reference.t0, reference.tf + float(settle)) if t_span is None
              else (float(t_span[0]), float(t_span[1])))
    if not t1 > t0:
        raise ValueError("t_span must be increasing")
    q0 = reference.sample(t0, 0) if q0 is None else np.asarray(q0, float)
    qd0 = np.zeros(n) if qd0 is None else np.asarray(qd0, float)
    nz = int(controller.n_internal)
    y0 = np.concatenate([q0, qd0, controller.initial_internal()])
    if zoh_rate is None:
        bound = MAX_RHS_EVALUATIONS if max_evaluations is None else int(max_evaluations)
        t, y, nfev = _continuous(plant, controller, ref, reference, t0, t1, y0, n, nz,
                                 dt_out, rtol, atol, method, bound)
        tau = np.array([controller.torque(ti, yi[:n], yi[n:2 * n], ref(ti), yi[2 * n:])
                        for ti, yi in zip(t, y)])
    else:
        if not zoh_rate > 0:
            raise ValueError("zoh_rate must be > 0 Hz")
        t, y, tau, nfev = _sampled(plant, controller, ref, t0, t1, y0, n, nz, 1.0 / zoh_rate,
                                   max(1, int(oversample)), rtol, atol, method)
    q, qd = y[:, :n], y[:, n:2 * n]
    qdd = np.array([forward_dynamics(plant, a, b, c) for a, b, c in zip(q, qd, tau)])
    qr, qdr, qddr = ref.many(t)
    return SimulationResult(t, q, qd, qdd, tau, qr, qdr, qddr, reference,
                            controller.describe(), zoh_rate, nfev,
                            tuple(getattr(reference, "joint_names", ())))


def _rhs(plant, controller, ref, n, t1=None, bound=None):
    calls = [0]

    def f(t, y):
        calls[0] += 1
        if bound is not None and calls[0] > bound:
            raise SimulationError(
                f"the closed-loop simulation reached its bound of {bound} "
                f"integrator steps at t = {t:.6g} s of {t1:.6g} s: the motion is too long or "
                "the controller too stiff to simulate; shorten the motion (higher limits) or "
                "lower the bandwidth", bound=True)
        q, qd, z = y[:n], y[n:2 * n], y[2 * n:]
        r = ref(t)
        tau = controller.torque(t, q, qd, r, z)
        return np.concatenate([qd, forward_dynamics(plant, q, qd, tau),
                               controller.internal_rate(t, q, qd, r, z)])
    return f


def _continuous(plant, controller, ref, reference, t0, t1, y0, n, nz, dt_out, rtol, atol,
                method, bound):
    # Why piecewise: the reference's higher derivatives jump at its breakpoints; restarting
    # the integrator there keeps the adaptive error control honest.
    cuts = [t0, t1]
    if isinstance(reference, Trajectory):
        cuts += [b for b in reference.breaks if t0 < b < t1]
    cuts = np.unique(cuts)
    dt_out = dt_out or (t1 - t0) / 4000.0
    f = _rhs(plant, controller, ref, n, t1, bound)
    ts, ys, nfev, y = [], [], 0, y0
    for a, b in zip(cuts[:-1], cuts[1:]):
        k = max(2, int(np.ceil((b - a) / dt_out)) + 1)
        grid = np.linspace(a, b, k)
        sol = solve_ivp(f, (a, b), y, method=method, t_eval=grid, rtol=rtol, atol=atol)
        if not sol.success:
            raise _failed(a, b, sol.message)
        nfev += sol.nfev
        keep = slice(0 if not ts else 1, None)
        ts.append(sol.t[keep])
        ys.append(sol.y.T[keep])
        y = sol.y[:, -1]
    return np.concatenate(ts), np.vstack(ys), nfev


def _failed(a: float, b: float, why: str) -> SimulationError:
    return SimulationError(f"the closed-loop simulation failed between t = {a:.6g} s and "
                           f"{b:.6g} s ({why.rstrip('.')}): the plant or the controller is too "
                           "stiff to integrate; check plant_mismatch and the bandwidth")


def _sampled(plant, controller, ref, t0, t1, y0, n, nz, h, oversample, rtol, atol, method):
    steps = int(np.ceil((t1 - t0) / h - 1e-9))
    if steps > MAX_SAMPLES:
        raise SimulationError(
            f"the closed-loop simulation of {t1 - t0:.6g} s at {1 / h:.6g} Hz needs {steps} "
            f"controller samples, more than its bound of {MAX_SAMPLES}: shorten the motion "
            "(higher limits) or lower zoh_rate_hz", bound=True)
    ts, ys, taus, nfev = [], [], [], 0
    y = y0[:2 * n].copy()
    z = y0[2 * n:].copy()
    # Why a bound on evaluations too: a hold too long for the controller (1 Hz at a bandwidth
    # of 20 rad/s) makes an unstable loop whose integration crawls (seen in the fuzz: a hang);
    # the bundled 1 kHz cases need ~20 evaluations per sample
    bound, calls = MAX_RHS_EVALUATIONS + 20 * steps, [0]

    for k in range(steps):
        a = t0 + k * h
        b = min(t0 + (k + 1) * h, t1)
        q, qd = y[:n], y[n:]
        r = ref(a)
        tau = np.asarray(controller.torque(a, q, qd, r, z), float)
        zrate = controller.internal_rate(a, q, qd, r, z)

        def f(t, x, tau=tau):
            calls[0] += 1
            if calls[0] > bound:
                raise SimulationError(
                    f"the closed-loop simulation reached its bound of {bound} integrator steps "
                    f"at t = {t:.6g} s of {t1:.6g} s: the loop sampled at {1 / h:.6g} Hz is "
                    "unstable or too stiff to simulate; raise zoh_rate_hz or lower the "
                    "bandwidth", bound=True)
            return np.concatenate([x[n:], forward_dynamics(plant, x[:n], x[n:], tau)])

        grid = np.linspace(a, b, oversample + 1)
        sol = solve_ivp(f, (a, b), y, method=method, t_eval=grid, rtol=rtol, atol=atol)
        if not sol.success:
            raise _failed(a, b, sol.message)
        nfev += sol.nfev
        keep = slice(0, -1) if k < steps - 1 else slice(None)
        ts.append(sol.t[keep])
        ys.append(np.hstack([sol.y.T[keep], np.tile(z, (len(sol.t[keep]), 1))]))
        taus.append(np.tile(tau, (len(sol.t[keep]), 1)))
        y = sol.y[:, -1]
        z = z + (b - a) * zrate
    return np.concatenate(ts), np.vstack(ys), np.vstack(taus), nfev
