"""Position-velocity(-acceleration) mixing control of paper 000 §5 as :class:`OuterLoop` laws.

All three variants use the computed-torque feedforward of eq. (23)::

    tau = M̂(q) v + Ĉ(q, qd) qd + Ĝ(q)            (ComputedTorque, friction_compensation=False)

and differ only in the feedback loops that form the acceleration command ``v`` (our reading
of fig. 3-5, whose block diagrams are not in the text extraction; see
docs/reproduction/000_mixing.md). Errors are ``e = q* - q`` (paper: ``x - x*`` with the
signs of eq. 23 flipped, the same law)::

    PV  (fig. 3):  v = qdd* + Kv e' + Kp e                       (eq. 23 exactly)
    PA  (fig. 4):  v = qdd* + Ka â_e + Kp e
    PVA (fig. 5):  v = qdd* + Ka â_e + Kv e' + Kp e              (upper/middle/lower loops)

``â_e`` is the MEASURED acceleration error. Why a filter: the acceleration is not a state,
an ideal accelerometer closes an algebraic loop, and with it the exact-model error dynamics
become ``(1 + Ka) e'' + Kv e' + Kp e = 0``, i.e. PA (``Kv = 0``) is undamped (only marginally
stable). A realisable measurement is the "dirty derivative" of the velocity error with time
constant ``Tf``: ``zeta' = (e' - zeta) / Tf``, ``â_e = (e' - zeta) / Tf`` (one internal
state per joint). The exact-model error dynamics are then, per joint,

    Tf s^3 + (1 + Ka + Kv Tf) s^2 + (Kv + Kp Tf) s + Kp = 0

and the filter's lag supplies the damping of PA. Gain rule (:func:`mixing_gains`): all
variants get the same triple pole at ``-w`` (PV: double pole, the filter is unused); with
``x = w Tf``::

    Kp = x w^2,  Kv = x (3 - x) w,  Ka = (x - 1)^3,  Tf = x / w,   1 <= x <= 3

``x = 1`` is PV (``Kp = w^2, Kv = 2w, Ka = 0``), ``x = 3`` is PA (``Kp = 3w^2, Kv = 0,
Ka = 8``), ``1 < x < 3`` is PVA. Under a model error the quasi-static tracking error is
``~ (model error in acceleration units) / Kp``, so at equal poles the acceleration loop buys
stiffness: ratio 1 : 1/x : 1/3 for PV : PVA : PA.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .controllers import ComputedTorque, OuterLoop, RefState, _vec

VARIANTS = ("pv", "pa", "pva")


@dataclass(frozen=True)
class MixingLaw(OuterLoop):
    """``v = qdd* + Ka â_e + Kv e' + Kp e`` with a filtered acceleration error (see module).

    Parameters
    ----------
    kp, kv, ka : array, shape (n,)
        Position, velocity and acceleration gains (``ka = 0``: no acceleration loop and no
        internal state).
    tf : float
        Acceleration-measurement filter time constant in s (used when any ``ka > 0``).
    edot0 : array, shape (n,), optional
        Velocity error at the start; the filter starts there so that ``â_e(0) = 0``.
    name : str
    """

    kp: np.ndarray
    kv: np.ndarray
    ka: np.ndarray
    tf: float = 0.0
    edot0: np.ndarray | None = None
    name: str = "pva"

    def __post_init__(self) -> None:
        n = np.size(self.kp)
        for k in ("kp", "kv", "ka"):
            object.__setattr__(self, k, _vec(getattr(self, k), n, k))
        if np.any(self.kp <= 0) or np.any(self.kv < 0) or np.any(self.ka < 0):
            raise ValueError("gains must satisfy Kp > 0, Kv >= 0, Ka >= 0")
        if self.uses_acceleration and not (np.isfinite(self.tf) and self.tf > 0):
            raise ValueError("an acceleration loop needs a filter time constant tf > 0")
        if np.all(self.kv == 0) and not self.uses_acceleration:
            raise ValueError("Kv = Ka = 0 leaves the loop undamped")
        if self.edot0 is not None:
            object.__setattr__(self, "edot0", _vec(self.edot0, n, "edot0"))

    @property
    def uses_acceleration(self) -> bool:
        return bool(np.any(self.ka > 0))

    @property
    def n_internal(self) -> int:  # type: ignore[override]
        return int(self.kp.size) if self.uses_acceleration else 0

    def initial_internal(self) -> np.ndarray:
        if not self.uses_acceleration:
            return np.zeros(0)
        return np.zeros(self.kp.size) if self.edot0 is None else np.array(self.edot0)

    def acceleration_error(self, qd, ref: RefState, z) -> np.ndarray:
        """Filtered acceleration error ``â_e = (e' - zeta) / Tf``, shape (n,)."""
        return (ref.qd - qd - z) / self.tf

    def acceleration(self, t, q, qd, ref: RefState, z) -> np.ndarray:
        v = ref.qdd + self.kv * (ref.qd - qd) + self.kp * (ref.q - q)
        if self.uses_acceleration:
            v = v + self.ka * self.acceleration_error(qd, ref, z)
        return v

    def internal_rate(self, t, q, qd, ref: RefState, z) -> np.ndarray:
        if not self.uses_acceleration:
            return np.zeros(0)
        return self.acceleration_error(qd, ref, z)

    def characteristic_polynomials(self) -> np.ndarray:
        """Exact-model error dynamics per joint, shape (n, 4), descending powers of s.

        ``Tf s^3 + (1 + Ka + Kv Tf) s^2 + (Kv + Kp Tf) s + Kp``; without an acceleration loop
        ``s^2 + Kv s + Kp`` padded with a leading zero.
        """
        if not self.uses_acceleration:
            return np.column_stack([np.zeros_like(self.kp), np.ones_like(self.kp), self.kv,
                                    self.kp])
        tf = self.tf
        return np.column_stack([np.full_like(self.kp, tf), 1.0 + self.ka + self.kv * tf,
                                self.kv + self.kp * tf, self.kp])

    def poles(self) -> list[np.ndarray]:
        """Closed-loop poles per joint (exact model), list of arrays."""
        return [np.roots(np.trim_zeros(c, "f")) for c in self.characteristic_polynomials()]

    def describe(self) -> dict:
        d = {"law": self.name, "Kp": self.kp.tolist(), "Kv": self.kv.tolist(),
             "Ka": self.ka.tolist()}
        if self.uses_acceleration:
            d["Tf_s"] = float(self.tf)
        return d


def mixing_gains(variant: str, bandwidth: float, x: float = 2.0, n: int = 1) -> dict:
    """Gains of a variant placing the exact-model error poles at ``-w`` (``w = bandwidth``).

    Parameters
    ----------
    variant : {"pv", "pa", "pva"}
    bandwidth : float
        ``w`` in rad/s.
    x : float
        ``w Tf`` of the PVA variant, ``1 < x < 3`` (ignored by PV, PA: x = 1, 3).
    n : int
        Number of joints (same gains on every joint).

    Returns
    -------
    dict with ``kp, kv, ka`` (arrays, shape (n,)) and ``tf`` (s).
    """
    w = float(bandwidth)
    if not (np.isfinite(w) and w > 0):
        raise ValueError("bandwidth must be > 0")
    if variant not in VARIANTS:
        raise ValueError(f"variant must be one of {VARIANTS}, not {variant!r}")
    if variant == "pva" and not 1.0 < x < 3.0:
        raise ValueError(f"PVA needs 1 < x = w Tf < 3 (x = 1 is PV, x = 3 is PA), got {x}")
    x = {"pv": 1.0, "pa": 3.0}.get(variant, float(x))
    full = lambda v: np.full(n, float(v))  # noqa: E731
    return {"kp": full(x * w ** 2), "kv": full(x * (3.0 - x) * w),
            "ka": full((x - 1.0) ** 3), "tf": (x / w) if variant != "pv" else 0.0}


def mixing_law(variant: str, bandwidth: float, x: float = 2.0, n: int = 1,
               edot0=None) -> MixingLaw:
    """The :class:`MixingLaw` of ``variant`` with the gain rule of :func:`mixing_gains`."""
    g = mixing_gains(variant, bandwidth, x, n)
    if variant == "pa":
        g["kv"] = np.zeros(n)  # exactly 0 (x (3 - x) w at x = 3)
    return MixingLaw(g["kp"], g["kv"], g["ka"], g["tf"], edot0, name=variant)


@dataclass(frozen=True)
class MixingControl(ComputedTorque):
    """Eq. (23) feedforward ``M̂ v + Ĉ qd + Ĝ`` around a :class:`MixingLaw`.

    Differs from :class:`ComputedTorque` only in starting the law's filter state from the
    law (``edot0``) and in leaving friction out by default, as eq. (23) does.
    """

    friction_compensation: bool = False
    name: str = "mixing_control"

    def initial_internal(self) -> np.ndarray:
        init = getattr(self.law, "initial_internal", None)
        return np.zeros(self.n_internal) if init is None else np.asarray(init(), float)
