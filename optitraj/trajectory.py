"""Trajectories: an exact piecewise polynomial, and a sampled variant behind the same interface.

Representation only; fitting lives in :mod:`optitraj.curves` (scipy's ``BSpline`` vs
``make_interp_spline`` split). Operations such as :meth:`Trajectory.derivative` and
:meth:`Trajectory.shifted` return new objects; instances are immutable.
"""

from __future__ import annotations

import csv
import io
import json
import math
import operator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import TrajectoryInputError

ORDER_NAMES = ("position", "velocity", "acceleration", "jerk")
CSV_PREFIXES = ("q", "qd", "qdd", "qddd")


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


def _finite_increasing(b: np.ndarray) -> bool:
    """1-D ``b`` finite and strictly increasing. Why not ``np.diff``: ~2 us of a ~10 us
    construction; for finite values ``b[i+1] - b[i] <= 0`` exactly when ``b[i+1] <= b[i]``
    (two distinct doubles never differ by a rounded 0); a few are faster as Python floats."""
    if b.size <= 16:
        x = b.tolist()
        return all(map(math.isfinite, x)) and all(map(operator.lt, x, x[1:]))
    return bool(np.isfinite(b).all() and (b[1:] > b[:-1]).all())


def _finite(c: np.ndarray) -> bool:
    """All of ``c`` finite (a few values: faster as Python floats, the same test)."""
    return all(map(math.isfinite, c.ravel().tolist())) if c.size <= 64 else bool(np.isfinite(c).all())


def _default_names(n: int) -> tuple[str, ...]:
    return tuple(f"q{i + 1}" for i in range(n))


def _derivative_coeffs(coeffs: np.ndarray, m: int) -> np.ndarray:
    """Coefficients (ascending powers, last axis) of the m-th derivative, same length."""
    c = np.array(coeffs, dtype=float)
    K = c.shape[-1]
    for _ in range(m):
        powers = np.arange(1, K, dtype=float)
        d = np.zeros_like(c)
        d[..., : K - 1] = c[..., 1:] * powers
        c = d
    return c


def _horner(coeffs: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Evaluate polynomials; coeffs (..., K), tau broadcastable to coeffs[..., 0]."""
    out = np.zeros(np.broadcast_shapes(coeffs.shape[:-1], np.shape(tau)))
    for k in range(coeffs.shape[-1] - 1, -1, -1):
        out = out * tau + coeffs[..., k]
    return out


@dataclass(frozen=True)
class Trajectory:
    """Exact piecewise-polynomial trajectory of ``n`` joints.

    Parameters
    ----------
    breaks : array, shape (S+1,)
        Strictly increasing segment boundaries in seconds.
    coeffs : array, shape (S, n, K+1)
        Per segment and joint, coefficients in ASCENDING powers of the local time
        ``tau = t - breaks[s]`` (seconds). Segments of lower degree are zero-padded.
    joint_names : tuple of str, optional
        Names of the ``n`` joints (default ``q1..qn``).

    Notes
    -----
    Evaluation outside ``[breaks[0], breaks[-1]]`` extrapolates the first/last segment, as scipy's
    ``PPoly`` does; :meth:`sample` with ``clip=True`` (default) holds the end values instead.
    """

    breaks: np.ndarray
    coeffs: np.ndarray
    joint_names: tuple[str, ...] = ()
    exact: bool = field(default=True, init=False)

    def __post_init__(self) -> None:
        b = np.asarray(self.breaks, dtype=float)
        c = np.asarray(self.coeffs, dtype=float)
        if b.ndim != 1 or b.size < 2:
            raise ValueError("breaks must be a 1-D array with at least 2 entries")
        if not _finite_increasing(b):
            raise ValueError("breaks must be finite and strictly increasing")
        if c.ndim != 3 or c.shape[0] != b.size - 1 or c.shape[2] < 1:
            raise ValueError(
                f"coeffs must have shape (S={b.size - 1}, n, K+1); got {c.shape}"
            )
        if not _finite(c):
            raise ValueError("coeffs must be finite")
        names = tuple(self.joint_names) or _default_names(c.shape[1])
        if len(names) != c.shape[1]:
            raise ValueError(f"{len(names)} joint names for {c.shape[1]} joints")
        object.__setattr__(self, "breaks", _readonly(b))
        object.__setattr__(self, "coeffs", _readonly(c))
        object.__setattr__(self, "joint_names", names)

    # ------------------------------------------------------------------ basic properties
    @property
    def n_joints(self) -> int:
        return int(self.coeffs.shape[1])

    @property
    def n_segments(self) -> int:
        return int(self.coeffs.shape[0])

    @property
    def t0(self) -> float:
        return float(self.breaks[0])

    @property
    def tf(self) -> float:
        return float(self.breaks[-1])

    @property
    def duration(self) -> float:
        return self.tf - self.t0

    @property
    def durations(self) -> np.ndarray:
        """Segment durations, shape (S,)."""
        return np.diff(self.breaks)

    @property
    def segment_degrees(self) -> np.ndarray:
        """Effective polynomial degree of each segment (max over joints), shape (S,)."""
        nz = np.abs(self.coeffs) > 0
        deg = np.where(nz.any(axis=2), self.coeffs.shape[2] - 1 - np.argmax(nz[..., ::-1], axis=2), 0)
        return deg.max(axis=1)

    # ------------------------------------------------------------------ evaluation
    def segment_index(self, t: np.ndarray) -> np.ndarray:
        """Index of the segment containing each time (right-continuous, last one closed)."""
        idx = np.searchsorted(self.breaks, np.asarray(t, dtype=float), side="right") - 1
        return np.clip(idx, 0, self.n_segments - 1)

    def sample(self, t: Any, order: int = 0, clip: bool = True) -> np.ndarray:
        """Evaluate the ``order``-th time derivative.

        Parameters
        ----------
        t : float or array, shape (N,)
            Times in seconds.
        order : int
            0 position, 1 velocity, 2 acceleration, 3 jerk (any order >= 0 works).
        clip : bool
            Hold the end values outside the time range (derivatives become 0 there).

        Returns
        -------
        array, shape (N, n) (or (n,) for a scalar ``t``).
        """
        if order < 0:
            raise ValueError("order must be >= 0")
        scalar = np.ndim(t) == 0
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        outside = (tt < self.t0) | (tt > self.tf)
        tc = np.clip(tt, self.t0, self.tf) if clip else tt
        seg = self.segment_index(tc)
        c = _derivative_coeffs(self.coeffs, order)[seg]  # (N, n, K+1)
        tau = (tc - self.breaks[seg])[:, None]
        out = _horner(c, tau)
        if clip and order > 0:
            out[outside] = 0.0
        return out[0] if scalar else out

    def states(self, t: Any, max_order: int = 3) -> dict[str, np.ndarray]:
        """Position..jerk at ``t`` as a dict of arrays (N, n)."""
        return {ORDER_NAMES[k]: self.sample(t, k) for k in range(max_order + 1)}

    def __call__(self, t: Any, order: int = 0) -> np.ndarray:
        return self.sample(t, order)

    # ------------------------------------------------------------------ operations
    def derivative(self, m: int = 1) -> "Trajectory":
        """The m-th derivative as a new Trajectory (same breaks)."""
        return Trajectory(self.breaks, _derivative_coeffs(self.coeffs, m), self.joint_names)

    def shifted(self, t0: float) -> "Trajectory":
        """The same motion starting at time ``t0`` (coefficients are in local time)."""
        return Trajectory(self.breaks - self.breaks[0] + float(t0), self.coeffs, self.joint_names)

    def time_grid(self, dt: float | None = None, n: int | None = None) -> np.ndarray:
        """Uniform grid over the duration that also contains every breakpoint."""
        if n is None:
            dt = dt or self.duration / 1000.0
            n = max(2, int(math.ceil(self.duration / dt)) + 1)
        grid = np.linspace(self.t0, self.tf, n)
        return np.unique(np.concatenate([grid, self.breaks]))

    # ------------------------------------------------------------------ interop
    def to_ppoly(self):
        """scipy ``PPoly`` with ``c`` of shape (K+1, S, n) in descending powers."""
        from scipy.interpolate import PPoly

        return PPoly(np.transpose(self.coeffs[..., ::-1], (2, 0, 1)).copy(), self.breaks.copy())

    @classmethod
    def from_ppoly(cls, pp, joint_names: tuple[str, ...] = ()) -> "Trajectory":
        """Exact conversion from a scipy ``PPoly``/``CubicSpline`` (``c`` shape (K+1, S[, n]))."""
        c = np.asarray(pp.c, dtype=float)
        if c.ndim == 2:
            c = c[:, :, None]
        if c.ndim != 3:
            raise TrajectoryInputError("PPoly coefficients must have shape (K+1, S) or (K+1, S, n)")
        x = np.asarray(pp.x, dtype=float)
        # Why: scipy allows zero-length intervals (repeated breakpoints); drop them.
        keep = np.diff(x) > 0
        coeffs = np.transpose(c, (1, 2, 0))[..., ::-1][keep]
        breaks = np.concatenate([x[:-1][keep], x[-1:]])
        return cls(breaks, coeffs, joint_names)

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": "piecewise_polynomial",
            "basis": "ascending powers of local time t - breaks[s]",
            "joint_names": list(self.joint_names),
            "breaks": self.breaks.tolist(),
            "coeffs": self.coeffs.tolist(),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Trajectory":
        return cls(np.asarray(d["breaks"]), np.asarray(d["coeffs"]), tuple(d.get("joint_names", ())))

    def to_json(self, path: str | Path | None = None) -> str:
        text = json.dumps(self.to_dict())
        if path is not None:
            Path(path).write_text(text)
        return text

    def to_csv(self, path: str | Path | None = None, dt: float | None = None,
               units: tuple[str, ...] | None = None) -> str:
        """CSV with columns ``t, q_i.., qd_i.., qdd_i.., qddd_i..`` on a uniform grid.

        ``units``: the SI unit of each joint's position (``rad``, ``m``); the header then names
        every column's unit, e.g. ``q_theta[rad]``, ``qd_theta[rad/s]``, ``t[s]``.
        """
        return _write_csv(self, self.time_grid(dt), path, units)


@dataclass(frozen=True)
class SampledTrajectory:
    """Trajectory known only at sample times (baselines, simulations, robot logs).

    Parameters
    ----------
    t : array, shape (N,)
        Strictly increasing sample times.
    position : array, shape (N, n)
    velocity, acceleration, jerk : array, shape (N, n), optional
        Missing derivatives are estimated by second-order finite differences of the next
        lower one (``numpy.gradient``) and flagged in :attr:`estimated`.
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray | None = None
    acceleration: np.ndarray | None = None
    jerk: np.ndarray | None = None
    joint_names: tuple[str, ...] = ()
    estimated: tuple[str, ...] = field(default=(), init=False)
    exact: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t)):
            raise ValueError("t must be a finite, strictly increasing 1-D array of >= 2 samples")
        arrays = [self.position, self.velocity, self.acceleration, self.jerk]
        pos = np.asarray(self.position, dtype=float)
        if pos.ndim == 1:
            pos = pos[:, None]
        if pos.shape[0] != t.size:
            raise ValueError(f"position has {pos.shape[0]} rows for {t.size} times")
        out = [pos]
        estimated = []
        for k in range(1, 4):
            a = arrays[k]
            if a is None:
                # (an overflow is found below, as a non-finite estimate, not printed)
                with np.errstate(all="ignore"):
                    a = np.gradient(out[-1], t, axis=0, edge_order=2 if t.size > 2 else 1)
                estimated.append(ORDER_NAMES[k])
            a = np.asarray(a, dtype=float)
            if a.ndim == 1:
                a = a[:, None]
            if a.shape != pos.shape:
                raise ValueError(f"{ORDER_NAMES[k]} has shape {a.shape}, expected {pos.shape}")
            out.append(a)
        for name, a in zip(ORDER_NAMES, out):
            if not np.all(np.isfinite(a)):
                how = " (estimated by finite differences)" if name in estimated else ""
                raise ValueError(f"{name}{how} contains NaN or inf")
        names = tuple(self.joint_names) or _default_names(pos.shape[1])
        if len(names) != pos.shape[1]:
            raise ValueError(f"{len(names)} joint names for {pos.shape[1]} joints")
        object.__setattr__(self, "t", _readonly(t))
        for name, a in zip(ORDER_NAMES, out):
            object.__setattr__(self, name, _readonly(a))
        object.__setattr__(self, "joint_names", names)
        object.__setattr__(self, "estimated", tuple(estimated))

    @property
    def n_joints(self) -> int:
        return int(self.position.shape[1])

    @property
    def t0(self) -> float:
        return float(self.t[0])

    @property
    def tf(self) -> float:
        return float(self.t[-1])

    @property
    def duration(self) -> float:
        return self.tf - self.t0

    @property
    def resolution(self) -> float:
        """Largest sample spacing in seconds: the resolution of any check made on it."""
        return float(np.max(np.diff(self.t)))

    def _array(self, order: int) -> np.ndarray:
        if not 0 <= order <= 3:
            raise ValueError("a SampledTrajectory has orders 0..3")
        return getattr(self, ORDER_NAMES[order])

    def sample(self, t: Any, order: int = 0, clip: bool = True) -> np.ndarray:
        """Linear interpolation between samples (held at the ends)."""
        scalar = np.ndim(t) == 0
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        a = self._array(order)
        out = np.stack([np.interp(tt, self.t, a[:, j]) for j in range(self.n_joints)], axis=1)
        if clip and order > 0:
            out[(tt < self.t0) | (tt > self.tf)] = 0.0
        return out[0] if scalar else out

    def states(self, t: Any, max_order: int = 3) -> dict[str, np.ndarray]:
        return {ORDER_NAMES[k]: self.sample(t, k) for k in range(max_order + 1)}

    def __call__(self, t: Any, order: int = 0) -> np.ndarray:
        return self.sample(t, order)

    def shifted(self, t0: float) -> "SampledTrajectory":
        return SampledTrajectory(
            self.t - self.t[0] + float(t0), self.position, self.velocity, self.acceleration,
            self.jerk, self.joint_names,
        )

    def time_grid(self, dt: float | None = None, n: int | None = None) -> np.ndarray:
        if dt is None and n is None:
            return self.t.copy()
        if n is None:
            n = max(2, int(math.ceil(self.duration / dt)) + 1)
        return np.linspace(self.t0, self.tf, n)

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": "sampled",
            "joint_names": list(self.joint_names),
            "estimated": list(self.estimated),
            "t": self.t.tolist(),
            **{name: getattr(self, name).tolist() for name in ORDER_NAMES},
        }

    def to_csv(self, path: str | Path | None = None, dt: float | None = None,
               units: tuple[str, ...] | None = None) -> str:
        """As :meth:`Trajectory.to_csv`."""
        return _write_csv(self, self.time_grid(dt), path, units)


AnyTrajectory = Trajectory | SampledTrajectory


def concatenate(trajs: list[Trajectory]) -> Trajectory:
    """Join exact trajectories end to start (each one is shifted to start where the last ends).

    Coefficient arrays are zero-padded to the highest degree; joint names come from the first.
    """
    if not trajs:
        raise ValueError("nothing to concatenate")
    K = max(t.coeffs.shape[2] for t in trajs)
    n = trajs[0].n_joints
    breaks, coeffs, t0 = [trajs[0].t0], [], trajs[0].t0
    for tr in trajs:
        if tr.n_joints != n:
            raise ValueError("all trajectories must have the same number of joints")
        c = np.zeros((tr.n_segments, n, K))
        c[:, :, : tr.coeffs.shape[2]] = tr.coeffs
        coeffs.append(c)
        breaks.extend((tr.breaks[1:] - tr.t0 + t0).tolist())
        t0 = breaks[-1]
    return Trajectory(np.array(breaks), np.concatenate(coeffs), trajs[0].joint_names)


def csv_header(joint_names: tuple[str, ...], units: tuple[str, ...] | None = None) -> list[str]:
    """Column names ``t[s], q_<name>[<unit>].., qd_<name>[<unit>/s].., qdd_.., qddd_..``.

    Without ``units`` the columns carry no unit (``t, q_<name>, ...``).
    """
    from .units import unit

    if not units:
        return ["t"] + [f"{p}_{name}" for p in CSV_PREFIXES for name in joint_names]
    return ["t[s]"] + [f"{p}_{name}[{unit(u, k)}]" for k, p in enumerate(CSV_PREFIXES)
                       for name, u in zip(joint_names, units)]


def _write_csv(traj: AnyTrajectory, t: np.ndarray, path: str | Path | None,
               units: tuple[str, ...] | None = None) -> str:
    cols = [t[:, None]] + [traj.sample(t, k) for k in range(4)]
    data = np.hstack(cols)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(csv_header(traj.joint_names, units))
    for row in data:
        w.writerow([repr(float(x)) for x in row])
    text = buf.getvalue()
    if path is not None:
        Path(path).write_text(text)
    return text
