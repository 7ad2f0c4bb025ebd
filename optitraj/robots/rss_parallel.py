"""6-RSS parallel robot of paper 001 (fig. 1-2): kinematics (eq. 1-6) and dynamics (eq. 7).

Chain ``i`` (``i = 1..6``): a motor on the static platform at ``A_i = a [cos phi_i, sin phi_i, 0]``
turns a master arm of length ``l1`` in the vertical plane through ``A_i`` and the z axis, so the
elbow is ``B_i = A_i + l1 u_i`` with ``u_i = [cos phi_i cos th_i, sin phi_i cos th_i, -sin th_i]``
(``th_i = 0`` horizontal and outward, positive downward). A slave arm of length ``l2`` joins
``B_i`` to ``C_i = r + T b_i`` on the moving platform, ``b_i = b [cos psi_i, sin psi_i, 0]``,
``T = R_x(alpha) R_y(beta) R_z(gamma)``. Loop equation (1): ``|C_i - B_i| = l2``.

Inverse kinematics (eq. 2): with ``d_i = C_i - A_i``, ``E_i = 2 l1 d_z``, ``F_i = -2 l1 d.e_i``
(``e_i = [cos phi_i, sin phi_i, 0]``), ``G_i = |d_i|^2 + l1^2 - l2^2`` the loop equation is
``E_i sin th + F_i cos th + G_i = 0``; its two roots are
``th = atan2(E, F) + sigma acos(-G / sqrt(E^2 + F^2))`` with ``sigma = +-1``. This is eq. (2)
(``2 atan((-E -+ sqrt(E^2+F^2-G^2)) / (G - F))``) written without the division by ``G - F``.
The working branch is ``sigma = +1`` (see :data:`WORKING_BRANCH`): master arms point outward
and down (``th`` in about -45..75 deg over the workspace below), elbows outside the base circle
as in fig. 1; it is exactly the root printed in eq. (2) (the ``-`` sign, tested). The other
root folds the arms inward-up and is near-singular (cond up to ~5e6 in the box below).

Default geometry (our choice, the paper gives no numbers): ``a = 0.35``, ``b = 0.20``,
``l1 = 0.35``, ``l2 = 1.10`` m, motors in pairs at ``120 k +- 5`` deg, platform joints at
``120 k +- 55`` deg. Over the box x in [-0.4, 0.4], y in [-0.05, 0.05], z in [-1.02, -0.94] m
with all three Euler angles in [-30, 30] deg every pose is reachable (reach margin >= 0.25) and
``cond(J diag(b, b, b, 1, 1, 1))`` stays below about 6.2.

Every kinematic function is written in plain arithmetic on components (a 3-vector is a tuple of
three scalars or arrays), with the elementary functions taken from numpy or CasADi depending on
the argument type, so the same code gives numeric values (vectorized over samples) and CasADi
expressions for the optimization.

Dynamics by virtual work (eq. 7), ignoring friction: platform + load (mass ``m'``, principal
inertia ``diag(Ix, Iy, Iz)`` in the platform frame), master arm + gear (``I_A = I_arm +
n_gear^2 I_gearbox`` about the motor axis, arm mass ``m_arm`` at ``r_arm`` from the axis) and
slender uniform slave arms of mass ``m_rod`` (no inertia about their own axis). For such a rod,
the virtual work of inertia and weight is exactly that of the end forces
``f_B = m (B''/3 + C''/6 + g z/2)`` and ``f_C = m (B''/6 + C''/3 + g z/2)``, so
``tau = J^-T (Q_platform + sum_i J_Ci^T f_Ci) + I_A th'' + dV_arm/dth + l1 (dB_i/dth_i) . f_Bi``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .vec3 import (
    _is_casadi,
    _Ops,
    add,
    cross,
    dot,
    euler_rate_matrix,
    matvec,
    ops_for,
    rotation,
    rotation_partials,
    scale,
    sub,
)

G0 = 9.81
WORKING_BRANCH = 1


# ---------------------------------------------------------------------------- robot model
@dataclass(frozen=True)
class RSSParallel:
    """Geometry and mass parameters of a 6-RSS parallel robot (SI units, angles in rad).

    Attributes
    ----------
    a, b, l1, l2 : float
        Static platform radius, moving platform radius, master and slave arm lengths (m).
    phi : array, shape (6,)
        Angular positions of the motors on the static platform (``phi_i``).
    psi : array, shape (6,)
        Angular positions of the spherical joints on the moving platform (``varphi_i``).
    m_platform, m_load, inertia_platform : float, float, (3,)
        Moving platform + load mass (kg) and principal inertia about its centre (kg m^2).
    I_arm, I_gearbox, n_gear : float
        Master-arm inertia about the motor axis, gearbox inertia (motor side) and reduction
        ratio: ``I_A = I_arm + n_gear^2 I_gearbox``.
    m_arm, r_arm : float
        Master-arm mass and distance of its centre of mass from the motor axis.
    m_rod : float
        Slave-arm mass (uniform slender rod).
    branch : int
        IK root ``sigma`` (``+1`` working mode, see module docstring).
    """

    a: float = 0.35
    b: float = 0.20
    l1: float = 0.35
    l2: float = 1.10
    phi: tuple = field(default_factory=lambda: tuple(np.deg2rad(
        [-5.0, 5.0, 115.0, 125.0, 235.0, 245.0])))
    psi: tuple = field(default_factory=lambda: tuple(np.deg2rad(
        [-55.0, 55.0, 65.0, 175.0, 185.0, 295.0])))
    m_platform: float = 1.5
    m_load: float = 0.5
    inertia_platform: tuple = (0.010, 0.010, 0.020)
    I_arm: float = 0.03
    I_gearbox: float = 2.0e-4
    n_gear: float = 10.0
    m_arm: float = 1.0
    r_arm: float = 0.15
    m_rod: float = 0.4
    branch: int = WORKING_BRANCH
    g: float = G0

    @property
    def I_A(self) -> float:
        return self.I_arm + self.n_gear**2 * self.I_gearbox

    @property
    def m_moving(self) -> float:
        return self.m_platform + self.m_load

    def describe(self) -> dict:
        """The geometry and mass parameters as plain numbers (angles in degrees)."""
        return {"a_m": self.a, "b_m": self.b, "l1_m": self.l1, "l2_m": self.l2,
                "phi_deg": np.rad2deg(self.phi).round(6).tolist(),
                "psi_deg": np.rad2deg(self.psi).round(6).tolist(),
                "m_platform_kg": self.m_platform, "m_load_kg": self.m_load,
                "inertia_platform_kgm2": list(self.inertia_platform),
                "I_A_kgm2": self.I_A, "n_gear": self.n_gear, "m_arm_kg": self.m_arm,
                "r_arm_m": self.r_arm, "m_rod_kg": self.m_rod, "ik_branch": self.branch}

    # ---------------------------------------------------------------- geometry of chain i
    def base_point(self, i: int):
        return (self.a * math.cos(self.phi[i]), self.a * math.sin(self.phi[i]), 0.0)

    def platform_vector(self, i: int):
        return (self.b * math.cos(self.psi[i]), self.b * math.sin(self.psi[i]), 0.0)

    def platform_point(self, pose, i: int, o: _Ops | None = None):
        """``C_i = r + T b_i`` for a pose ``(x, y, z, alpha, beta, gamma)``."""
        o = o or ops_for(*pose)
        T = rotation(pose[3], pose[4], pose[5], o)
        return add(pose[:3], matvec(T, self.platform_vector(i)))

    def arm_direction(self, theta_i, i: int, o: _Ops | None = None):
        """``u_i`` (unit vector A_i -> B_i) and ``du_i/dtheta_i = v_i x u_i``."""
        o = o or ops_for(theta_i)
        c, s = o.cos(theta_i), o.sin(theta_i)
        cp, sp = math.cos(self.phi[i]), math.sin(self.phi[i])
        return (cp * c, sp * c, -s), (-cp * s, -sp * s, -c)

    def elbow(self, theta_i, i: int, o: _Ops | None = None):
        u, _ = self.arm_direction(theta_i, i, o)
        return add(self.base_point(i), scale(self.l1, u))

    # ---------------------------------------------------------------- inverse kinematics
    def ik_coefficients(self, pose, i: int, o: _Ops | None = None):
        """``(E_i, F_i, G_i)`` of eq. (2) at a pose."""
        o = o or ops_for(*pose)
        d = sub(self.platform_point(pose, i, o), self.base_point(i))
        e = (math.cos(self.phi[i]), math.sin(self.phi[i]), 0.0)
        E = 2.0 * self.l1 * d[2]
        F = -2.0 * self.l1 * dot(d, e)
        G = dot(d, d) + self.l1**2 - self.l2**2
        return E, F, G

    def ik(self, pose, branch: int | None = None, clip: float | None = None):
        """Joint angles (eq. 2) for a pose ``(x, y, z, alpha, beta, gamma)``.

        Parameters
        ----------
        pose : sequence of 6 floats/arrays (shape (N,)) or CasADi scalars
        branch : int, optional
            ``+1`` or ``-1`` (default :attr:`branch`).
        clip : float, optional
            Clip the argument of ``acos`` to ``[-clip, clip]`` (``clip < 1``). Why: IPOPT's
            trial steps may leave the workspace, where ``acos`` and its derivatives are NaN
            (CasADi warns ``NaN detected``); clipped, they stay finite and the reach
            constraint ``(G/R)^2 <= reach < 1`` rejects such points. Reachable poses inside
            the clip give the same angles.

        Returns
        -------
        list of 6 joint angles (same type as the pose components). Unreachable poses give
        NaN (numpy, no ``clip``); use :meth:`reach_margin` to test reachability.
        """
        o = ops_for(*pose)
        s = self.branch if branch is None else branch
        out = []
        for i in range(6):
            E, F, G = self.ik_coefficients(pose, i, o)
            c = -G / o.sqrt(E * E + F * F)
            if clip is not None:
                c = _clip(c, clip)
            out.append(o.atan2(E, F) + s * o.acos(c))
        return out

    def reach_margin(self, pose) -> np.ndarray:
        """``1 - |G_i| / sqrt(E_i^2 + F_i^2)`` per chain, shape (6, ...): > 0 reachable."""
        o = ops_for(*pose)
        rows = []
        for i in range(6):
            E, F, G = self.ik_coefficients(pose, i, o)
            rows.append(1.0 - np.abs(G) / np.sqrt(E * E + F * F))
        return np.array(rows)

    def loop_residual(self, pose, theta) -> np.ndarray:
        """``|C_i - B_i| - l2`` per chain (eq. 1), shape (6, ...)."""
        o = ops_for(*pose)
        res = []
        for i in range(6):
            w = sub(self.platform_point(pose, i, o), self.elbow(theta[i], i, o))
            res.append(np.sqrt(dot(w, w)) - self.l2)
        return np.array(res)

    # ---------------------------------------------------------------- velocity (eq. 3-4)
    def jacobian_rows(self, pose, theta, o: _Ops | None = None):
        """Rows of ``J = J_q^-1 J_x`` (eq. 4): ``dth_i/d(x, y, z, alpha, beta, gamma)``.

        Returns a list of 6 lists of 6 entries (floats/arrays/CasADi expressions).
        """
        o = o or ops_for(*pose, *theta)
        T_parts = rotation_partials(pose[3], pose[4], pose[5], o)
        rows = []
        for i in range(6):
            bi = self.platform_vector(i)
            C = self.platform_point(pose, i, o)
            u, du = self.arm_direction(theta[i], i, o)
            w = sub(C, add(self.base_point(i), scale(self.l1, u)))  # l2 * w_i
            jq = self.l1 * dot(w, du)                                # l2 * (J_q)_ii
            cols = [w[0] / jq, w[1] / jq, w[2] / jq]
            for dT in T_parts:
                cols.append(dot(w, matvec(dT, bi)) / jq)
            rows.append(cols)
        return rows

    def jacobian_batch(self, poses: np.ndarray, theta: np.ndarray | None = None) -> np.ndarray:
        """Numeric Jacobians for many poses: (N, 6) poses [and (N, 6) angles] -> (N, 6, 6)."""
        X = np.asarray(poses, float)
        th = np.array(self.ik(tuple(X.T))).T if theta is None else np.asarray(theta, float)
        rows = self.jacobian_rows(tuple(X.T), tuple(th.T))
        flat = np.array(np.broadcast_arrays(*[c for r in rows for c in r]), dtype=float)
        return flat.reshape(6, 6, -1).transpose(2, 0, 1)

    def jacobian(self, pose) -> np.ndarray:
        """Numeric Jacobian ``J`` (6, 6) at one pose (working branch)."""
        th = self.ik(pose)
        return np.array(self.jacobian_rows(pose, th), dtype=float)

    # ---------------------------------------------------------------- dynamics (eq. 7)
    def torques(self, pose, dpose, ddpose, theta, dtheta, ddtheta, solve=None):
        """Joint torques (eq. 7) by virtual work, numeric or CasADi.

        Parameters
        ----------
        pose, dpose, ddpose : 6 components each (pose and its first two time derivatives)
        theta, dtheta, ddtheta : 6 components each (joint angles and derivatives, consistent
            with the pose through the loop equation)
        solve : callable(J_rows, rhs) -> 6 values, optional
            Solver of ``J^T tau_x = rhs``; default numpy (vectorized) or CasADi by type.

        Returns
        -------
        list of 6 torques (N m).
        """
        o = ops_for(*pose, *dpose, *ddpose)
        alpha, beta, gamma = pose[3], pose[4], pose[5]
        e_d, e_dd = dpose[3:6], ddpose[3:6]
        T = rotation(alpha, beta, gamma, o)
        E = euler_rate_matrix(alpha, beta, o)
        # dE/dt for omega' = E e'' + E' e'
        ca_, sa, cb, sb = o.cos(alpha), o.sin(alpha), o.cos(beta), o.sin(beta)
        ad, bd = e_d[0], e_d[1]
        Ed = ((0 * ad, 0 * ad, cb * bd),
              (0 * ad, -sa * ad, -ca_ * cb * ad + sa * sb * bd),
              (0 * ad, ca_ * ad, -sa * cb * ad - ca_ * sb * bd))
        omega = matvec(E, e_d)
        omega_d = add(matvec(E, e_dd), matvec(Ed, e_d))
        # platform wrench (force, moment) required, then mapped to Euler coordinates
        Ip = self.inertia_platform
        m = self.m_moving
        F = (m * ddpose[0], m * ddpose[1], m * (ddpose[2] + self.g))
        Tt = tuple(tuple(T[c][r] for c in range(3)) for r in range(3))

        def Iw(v):  # T diag(Ip) T^T v
            bv = matvec(Tt, v)
            return matvec(T, (Ip[0] * bv[0], Ip[1] * bv[1], Ip[2] * bv[2]))

        M = add(Iw(omega_d), cross(omega, Iw(omega)))
        Et = tuple(tuple(E[c][r] for c in range(3)) for r in range(3))
        Q = list(F) + list(matvec(Et, M))
        T_parts = rotation_partials(alpha, beta, gamma, o)
        tau_direct = []
        for i in range(6):
            bi = self.platform_vector(i)
            Tb = matvec(T, bi)
            C_dd = add(ddpose[:3], cross(omega_d, Tb), cross(omega, cross(omega, Tb)))
            u, du = self.arm_direction(theta[i], i, o)
            # B = A + l1 u(th): B' = l1 du th', B'' = l1 (du th'' - u th'^2)
            B_dd = sub(scale(self.l1 * ddtheta[i], du), scale(self.l1 * dtheta[i] ** 2, u))
            mr = self.m_rod
            fB = add(scale(mr / 3.0, B_dd), scale(mr / 6.0, C_dd), (0.0, 0.0, mr * self.g / 2.0))
            fC = add(scale(mr / 6.0, B_dd), scale(mr / 3.0, C_dd), (0.0, 0.0, mr * self.g / 2.0))
            # J_Ci^T fC: translation part fC, rotation part (dT/de_k b_i) . fC
            Q[0] += fC[0]
            Q[1] += fC[1]
            Q[2] += fC[2]
            for k, dT in enumerate(T_parts):
                Q[3 + k] += dot(matvec(dT, bi), fC)
            # arm: I_A th'' + dV/dth (V = m_arm g z_arm, z_arm = -r_arm sin th) + slave end B
            tau_direct.append(self.I_A * ddtheta[i]
                              - self.m_arm * self.g * self.r_arm * o.cos(theta[i])
                              + self.l1 * dot(du, fB))
        J = self.jacobian_rows(pose, theta, o)
        tau_x = (solve or _default_solve)(J, Q)
        return [tau_x[i] + tau_direct[i] for i in range(6)]

    # ---------------------------------------------------------------- energy (for tests)
    def energy(self, pose, dpose, theta, dtheta):
        """Kinetic and potential energy ``(KE, PE)`` (numeric), consistent with :meth:`torques`."""
        o = ops_for(*pose)
        T = rotation(pose[3], pose[4], pose[5], o)
        E = euler_rate_matrix(pose[3], pose[4], o)
        omega = matvec(E, dpose[3:6])
        Tt = tuple(tuple(T[c][r] for c in range(3)) for r in range(3))
        wb = matvec(Tt, omega)
        Ip = self.inertia_platform
        m = self.m_moving
        KE = 0.5 * m * dot(dpose[:3], dpose[:3]) + 0.5 * (Ip[0] * wb[0] ** 2 + Ip[1] * wb[1] ** 2
                                                          + Ip[2] * wb[2] ** 2)
        PE = m * self.g * pose[2]
        for i in range(6):
            Tb = matvec(T, self.platform_vector(i))
            C_d = add(dpose[:3], cross(omega, Tb))
            C = add(pose[:3], Tb)
            u, du = self.arm_direction(theta[i], i, o)
            B = add(self.base_point(i), scale(self.l1, u))
            B_d = scale(self.l1 * dtheta[i], du)
            KE = KE + 0.5 * self.I_A * dtheta[i] ** 2 + self.m_rod / 6.0 * (
                dot(B_d, B_d) + dot(B_d, C_d) + dot(C_d, C_d))
            PE = PE + self.m_arm * self.g * self.r_arm * u[2] \
                + self.m_rod * self.g * (B[2] + C[2]) / 2.0
        return KE, PE


def _default_solve(J_rows, rhs):
    """Solve ``J^T x = rhs`` for numeric rows (vectorized over samples) or CasADi rows."""
    if _is_casadi(J_rows, rhs):
        import casadi as ca

        J = ca.vertcat(*[ca.horzcat(*r) for r in J_rows])
        x = ca.solve(J.T, ca.vertcat(*rhs))
        return [x[i] for i in range(6)]
    J = np.array(np.broadcast_arrays(*[c for r in J_rows for c in r]), dtype=float)
    R = np.array(np.broadcast_arrays(*rhs), dtype=float)
    J = J.reshape(6, 6, -1).transpose(2, 1, 0)  # (N, 6, 6) = J^T per sample
    R = R.reshape(6, -1).T[..., None]
    x = np.linalg.solve(J, R)[..., 0].T
    shape = np.shape(rhs[0])
    return [x[i].reshape(shape) for i in range(6)]


#: bound on the acos argument in the symbolic joint jet; the reach limit (G/R)^2 <= reach
#: (< 1, default 0.9) keeps every accepted pose far inside it
ACOS_CLIP = 1.0 - 1e-9


class JointJet:
    """Joint angle, velocity, acceleration, jerk (eq. 2-6) and torque (eq. 7) of a pose motion.

    ``(x, x', x'', x''') -> (th, th', th'', th''', tau, (G/R)^2)`` as ONE CasADi function: the
    IK is composed with the cubic Taylor polynomial of the pose
    ``th(x0 + x1 s + x2 s^2/2 + x3 s^3/6)`` and differentiated three times in ``s`` at 0 by
    CasADi's AD. This evaluates eq. (5)-(6) (``J x'' + F``, ``J x''' + K``) exactly without
    writing out ``F`` and ``K``. Numeric via ``__call__``; CasADi symbols via ``.f``.
    """

    def __init__(self, robot: "RSSParallel"):
        import casadi as ca

        s = ca.SX.sym("s")
        X = [ca.SX.sym(f"x{r}", 6) for r in range(4)]
        xs = X[0] + X[1] * s + X[2] * s**2 / 2 + X[3] * s**3 / 6
        th = ca.vertcat(*robot.ik([xs[i] for i in range(6)], clip=ACOS_CLIP))
        d1 = ca.jacobian(th, s)
        d2 = ca.jacobian(d1, s)
        d3 = ca.jacobian(d2, s)
        outs = [ca.substitute(e, s, 0) for e in (th, d1, d2, d3)]
        col = [[outs[r][i] for i in range(6)] for r in range(3)]
        tau = robot.torques([X[0][i] for i in range(6)], [X[1][i] for i in range(6)],
                            [X[2][i] for i in range(6)], *col)
        E, F, G = zip(*(robot.ik_coefficients([X[0][i] for i in range(6)], i) for i in range(6)))
        reach = ca.vertcat(*[G[i] ** 2 / (E[i] ** 2 + F[i] ** 2) for i in range(6)])
        self.f = ca.Function("joint_jet", X, outs + [ca.vertcat(*tau), reach])
        self.robot = robot

    def __call__(self, x0, x1, x2, x3):
        """Numeric: pose derivatives (N, 6) each -> dict of arrays (N, 6)."""
        out = self.f(*(np.asarray(a, float).T for a in (x0, x1, x2, x3)))
        names = ("theta", "velocity", "acceleration", "jerk", "torque", "reach")
        return {n: np.array(o).T for n, o in zip(names, out)}


_JETS: dict = {}


def _clip(c, bound: float):
    """``c`` clipped to ``[-bound, bound]`` (numpy or CasADi)."""
    if _is_casadi(c):
        import casadi as ca

        return ca.fmin(ca.fmax(c, -bound), bound)
    return np.clip(c, -bound, bound)


def joint_jet(robot: "RSSParallel") -> "JointJet":
    """Cached :class:`JointJet` per robot (so that compiled NLPs are reused across cases)."""
    if robot not in _JETS:
        _JETS[robot] = JointJet(robot)
    return _JETS[robot]
