"""The Pinocchio adapter: inverse dynamics (RNEA) of any URDF robot, batched, and along a path.

One adapter for the tool (docs/architecture.md): every planner, baseline and check that needs
joint torques of a URDF robot calls :class:`PinocchioDynamics`, which has the interface of
:class:`optitraj.robots.rne.DHDynamics` (``rne``, ``gravity_torque``, ``mass_matrix``,
``path_coefficients``, ``n``, ``name``, ``armature``, ``gravity``), so the path planners take
either model.

Along a path ``q = p(s)`` the torque is ``tau = a(s) s'' + b(s) s'^2 + c(s)`` with
``a = M(p) p'``, ``b = M(p) p'' + C(p, p') p'``, ``c = g(p)`` (TOPP-RA's
``JointTorqueConstraint``): three RNEA calls per station, ``c = rnea(p, 0, 0)``,
``a = rnea(p, 0, p') - c``, ``b = rnea(p, p', p'') - c`` (the Coriolis term is quadratic in the
velocity, so ``rnea(p, p', 0) - c = C(p, p') p'`` exactly).

Model: what Pinocchio's RNEA includes -- rigid links, ``model.armature`` (reflected rotor
inertia, zero unless set: a URDF does not carry it), gravity ``model.gravity``; NO friction or
damping (a URDF's ``<dynamics damping friction>`` is ignored, as in our own RNE: viscous
friction is not of the form above).

Why a compiled kernel (:mod:`optitraj.robots.rnea_kernel`) and not a loop over ``pin.rnea``:
the pip wheel of Pinocchio has no batched RNEA and no CasADi bindings, and a Python loop
costs ~2-4 us a sample (the call and its conversions); the kernel, the same algorithm in
Pinocchio's conventions, ~0.4 us on the Panda. Pinocchio's loop stays as the fallback (no
numba, or a joint the kernel does not take) and as the kernel's test oracle.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..extrema_kernel import COMPILED
from .rnea_kernel import chain_of, rnea

FloatArray = NDArray[np.float64]
EXTRA = "the robots extra: pip install 'optitraj[robots]' (Pinocchio's pin and example-robot-data)"


class RobotModelError(ValueError):
    """A robot that cannot be loaded as asked; ``field`` names the spec field to blame."""

    def __init__(self, message: str, field: str = "robot") -> None:
        super().__init__(message)
        self.field = field


def pinocchio_missing() -> str | None:
    """Why a URDF robot cannot be used here (Pinocchio is not installed), or None."""
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        return f"a URDF robot needs {EXTRA}"
    return None


def _import_pinocchio():
    try:
        import pinocchio
    except ImportError:
        raise RobotModelError(f"a URDF robot needs {EXTRA}") from None
    return pinocchio


class PinocchioDynamics:
    """Inverse dynamics of a Pinocchio model whose joints are all 1-dof.

    Parameters
    ----------
    model : pinocchio.Model
        Revolute (bounded or continuous) and prismatic joints only; ``model.nv = n``.
    name : str
        Identifies the robot (the jerk planner caches its NLP by it).
    recipe : tuple, optional
        ``(urdf_path, joint_names, source)`` to rebuild the model when pickled (process pools).

    Notes
    -----
    A continuous joint has two configuration entries in Pinocchio (cos, sin); ``q`` here is
    always one angle per joint and is converted.
    """

    def __init__(self, model, name: str, recipe: tuple | None = None) -> None:
        pin = _import_pinocchio()
        if model.nv != model.njoints - 1:
            raise ValueError("only 1-dof joints (revolute, continuous, prismatic) are supported")
        self.model, self.name, self._recipe = model, name, recipe
        self._data = model.createData()
        self._rnea = pin.rnea
        self._unbounded = [i for i in range(1, model.njoints) if model.joints[i].nq == 2]
        self._idx_q = np.array([model.joints[i].idx_q for i in range(1, model.njoints)])
        self._chain = None  # the compiled RNEA's arrays (read when first needed)

    @classmethod
    def from_urdf(cls, path: str | Path, joints: tuple[str, ...], source: str = "") -> "PinocchioDynamics":
        """The URDF's model with only ``joints`` free (the others locked at neutral)."""
        pin = _import_pinocchio()
        full = pin.buildModelFromUrdf(str(path))
        lock = [full.getJointId(nm) for nm in full.names[1:] if nm not in joints]
        q0 = pin.neutral(full)
        lo, hi = full.lowerPositionLimit, full.upperPositionLimit
        ok = np.isfinite(lo) & np.isfinite(hi) & (lo <= hi)
        q0[ok] = np.clip(q0[ok], lo[ok], hi[ok])  # a locked joint rests inside its range
        model = pin.buildReducedModel(full, lock, q0) if lock else full
        return cls(model, f"pinocchio:{source or path}:{','.join(joints)}",
                   (str(path), tuple(joints), source))

    def __reduce__(self):
        if self._recipe is None:
            raise TypeError("a PinocchioDynamics built from a bare model cannot be pickled")
        return (PinocchioDynamics.from_urdf, self._recipe)

    @property
    def n(self) -> int:
        return int(self.model.nv)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.model.names[1:])

    @property
    def armature(self) -> FloatArray:
        """Reflected rotor inertia per joint [kg m^2] (added to ``tau_i`` as ``armature_i qdd_i``)."""
        return np.array(self.model.armature, float)

    @property
    def gravity(self) -> FloatArray:
        return np.array(self.model.gravity.linear, float)

    def _config(self, q: FloatArray) -> FloatArray:
        """Pinocchio configurations (N, nq) of one angle or length per joint (N, n)."""
        if not self._unbounded:
            return q
        out = np.zeros((q.shape[0], self.model.nq))
        for k, i in enumerate(range(1, self.model.njoints)):
            iq = self._idx_q[k]
            if self.model.joints[i].nq == 2:
                out[:, iq], out[:, iq + 1] = np.cos(q[:, k]), np.sin(q[:, k])
            else:
                out[:, iq] = q[:, k]
        return out

    def rne(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
            gravity: ArrayLike | None = None) -> FloatArray:
        """Joint torques ``tau = M(q) qdd + C(q, qd) qd + g(q)`` by Pinocchio's RNEA.

        Parameters
        ----------
        q, qd, qdd : array_like, shape (n,) or (N, n)
            Joint positions [rad or m], velocities, accelerations.
        gravity : array_like, shape (3,), optional
            Overrides the model's gravity (zeros: no gravity term).

        Returns
        -------
        ndarray, shape (n,) or (N, n)  [N m or N]
        """
        q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
        single = q.ndim == 1
        q, qd, qdd = (np.atleast_2d(x) for x in (q, qd, qdd))
        if q.shape[1] != self.n or qd.shape != q.shape or qdd.shape != q.shape:
            raise ValueError(f"q, qd, qdd must all have shape (N, {self.n}); got "
                             f"{q.shape}, {qd.shape}, {qdd.shape}")
        chain = self._compiled_chain()
        if chain is not None:  # the same algorithm compiled, all samples in one call
            g = self.gravity if gravity is None else np.asarray(gravity, float)
            tau = rnea(chain, g, q, qd, qdd)
            return tau[0] if single else tau
        saved = None
        if gravity is not None:
            saved = self.model.gravity.copy()
            self.model.gravity = type(saved)(np.asarray(gravity, float), np.zeros(3))
        try:
            qc = np.ascontiguousarray(self._config(q))
            qd, qdd = np.ascontiguousarray(qd), np.ascontiguousarray(qdd)
            m, d, f = self.model, self._data, self._rnea
            tau = np.array([f(m, d, qc[k], qd[k], qdd[k]) for k in range(q.shape[0])])
        finally:
            if saved is not None:
                self.model.gravity = saved
        return tau[0] if single else tau.reshape(q.shape)

    def _compiled_chain(self):
        """:func:`optitraj.robots.rnea_kernel.chain_of` of the model, kept; None without numba
        or for a joint the kernel does not take (Pinocchio's loop then). Read again when the
        model's armature changed (it is part of the chain)."""
        if not COMPILED:
            return None
        arm = np.array(self.model.armature, float)
        if self._chain is None or not np.array_equal(self._chain[1], arm):
            self._chain = (chain_of(self.model), arm)
        return self._chain[0]

    def gravity_torque(self, q: ArrayLike) -> FloatArray:
        """``g(q)``, the torque that holds the robot still, shape (n,) or (N, n)."""
        z = np.zeros_like(np.asarray(q, float))
        return self.rne(q, z, z)

    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """``M(q)`` (armature included), shape (n, n), column by column from unit accelerations."""
        qs = np.broadcast_to(np.asarray(q, float), (self.n, self.n))
        z = np.zeros((self.n, self.n))
        return self.rne(qs, z, np.eye(self.n), gravity=np.zeros(3)).T

    def path_coefficients(self, p: FloatArray, ps: FloatArray, pss: FloatArray):
        """``a, b, c`` (each (N, n)) of ``tau = a(s) s'' + b(s) s'^2 + c(s)`` at N stations.

        Parameters
        ----------
        p, ps, pss : arrays, shape (N, n)
            The path's position ``p(s)``, tangent ``p'(s)`` and curvature ``p''(s)``.
        """
        p = np.atleast_2d(np.asarray(p, float))
        z = np.zeros_like(p)
        c = self.rne(p, z, z)
        a = self.rne(p, z, ps) - c
        b = self.rne(p, ps, pss) - c
        return a, b, c


def dh_to_pinocchio(dh, name: str = "dh_robot") -> PinocchioDynamics:
    """A standard-DH chain (:class:`optitraj.robots.rne.DHDynamics`) as a Pinocchio model.

    Joint ``i`` turns about ``z_{i-1}`` (a revolute-Z joint placed at frame ``i-1``); link ``i``'s
    frame is ``Rz(offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` after the joint's rotation, and the next
    joint sits there. Link inertias (given about the centre of mass in frame ``i``) are moved into
    the joint frame; the reflected motor inertia becomes ``model.armature``.
    Why: the agreement test of our RNE with Pinocchio on the SAME robot (tests/test_pinocchio.py).
    """
    pin = _import_pinocchio()
    model = pin.Model()
    model.gravity = pin.Motion(np.asarray(dh.gravity, float), np.zeros(3))
    parent, place = 0, pin.SE3.Identity()
    for i in range(dh.n):
        jid = model.addJoint(parent, pin.JointModelRZ(), place, f"joint{i + 1}")
        link = (pin.SE3(pin.utils.rotate("z", float(dh.offset[i])), np.zeros(3))
                * pin.SE3(np.eye(3), np.array([0.0, 0.0, dh.d[i]]))
                * pin.SE3(np.eye(3), np.array([dh.a[i], 0.0, 0.0]))
                * pin.SE3(pin.utils.rotate("x", float(dh.alpha[i])), np.zeros(3)))
        inertia = pin.Inertia(float(dh.mass[i]), np.asarray(dh.com[i], float),
                              np.asarray(dh.inertia[i], float))
        model.appendBodyToJoint(jid, link.act(inertia), pin.SE3.Identity())
        parent, place = jid, link
    model.armature = np.asarray(dh.armature, float).copy()
    return PinocchioDynamics(model, name)
