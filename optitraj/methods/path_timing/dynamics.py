"""Joint torque along a fixed path: collocated constraint rows, and the sampled torque check.

Along ``q = p(s)`` the inverse dynamics is ``tau = a(s) s'' + b(s) s'^2 + c(s)`` with
``a = M p'``, ``b = M p'' + C(p, p') p'``, ``c = g(p)`` (TOPP-RA's ``JointTorqueConstraint``),
linear in ``(s'', s'^2)`` like the acceleration constraint. On a grid interval of the no-jerk
law (``u = s''`` constant, ``x = s'^2 = x_i + 2 u (s - s_i)``), at ``s = s_i + theta ds``:

    tau = (a(s) + 2 theta ds b(s)) u + b(s) x_i + c(s)

-- rows of TOPP-RA's canonical linear constraint, collocated at the same ``theta`` as the
kinematic limits, so torque holds exactly at those points.

Between them it is not guaranteed, and ``tau(t)`` is not a polynomial (sines and cosines of
``q``), so no exact certificate exists: :func:`torque_check` evaluates the inverse dynamics of
the EXACT composed motion ``q(t), q'(t), q''(t)`` at both ends of every time piece and at
most ``resolution`` seconds apart inside it (both one-sided values at a break where the
acceleration jumps), and reports the peak per joint as a sampled check.
"""

from __future__ import annotations

import numpy as np

from ...certification import sample_motion
from ...spec.robot import sampled_torque_check
from ...verify import SampledCheck
from .collocation import collocation_points, toppra_collocated


def collocated_torque_constraint(model, tmax: np.ndarray, thetas):
    """TOPP-RA canonical linear constraint ``|tau| <= tmax`` at each collocation point."""
    n, T = tmax.size, len(thetas)

    def params(path, gridpoints):
        A, B, C = [], [], []
        for _th, sig, s in collocation_points(gridpoints, thetas):
            a, b, c = model.path_coefficients(path(s), path(s, 1), path(s, 2))
            A.append(a + 2 * sig * b)
            B.append(b)
            C.append(c)
        m = n * T
        F = np.vstack([np.eye(m), -np.eye(m)])
        g = np.tile(tmax, 2 * T)
        return np.hstack(A), np.hstack(B), np.hstack(C), F, g, None, None

    return toppra_collocated(n, params)


def piece_torque_peaks(model, traj, resolution: float) -> np.ndarray:
    """Sampled max |tau| per piece and joint, shape (S, n) (the jerk law's back-off)."""
    _, q, qd, qdd, _, seg = sample_motion(traj, resolution, with_pieces=True)
    tau = np.abs(model.rne(q, qd, qdd))
    out = np.zeros((traj.durations.size, tau.shape[1]))
    np.maximum.at(out, seg, tau)
    return out


def torque_check(model, traj, limit: np.ndarray, resolution: float) -> SampledCheck:
    """Joint torque of ``traj`` by our inverse dynamics at samples (see module notes); the
    samples' peaks are kept on the trajectory (:func:`optitraj.spec.robot.sampled_torque_check`)."""
    return sampled_torque_check(model, traj, limit, resolution)


class PathTorqueFit:
    """A dynamic model bound to one path: ``a(s), b(s), c(s)`` as Chebyshev series per path piece.

    The no-jerk planner and every check call the model itself (``rne``, ``path_coefficients``
    are the model's, exact). The jerk-limited NLP states torque at its collocation points as
    an expression of its decision variables; with a model that has no symbolic form (Pinocchio's
    pip wheel has no CasADi bindings) that expression is ``tau = A(u) s'' + B(u) s'^2 + C(u)``
    with ``A, B, C`` the Chebyshev interpolants of ``a, b, c`` on each path piece (``u`` in [0, 1]
    across it), of the lowest degree in :data:`DEGREES` whose error at the midpoints between
    nodes is <= ``tol`` times the largest ``|a|``, ``|b|``, ``|c|`` on the path (``fit_error``
    is the measured one). The torque of the result is then checked on samples by the exact model,
    and backed off like the other limits, so the fit only has to be close, not exact.

    Parameters
    ----------
    model : DHDynamics or PinocchioDynamics
    path : GeometricPath
    tol : float
    """

    DEGREES = (8, 12, 16, 24)

    def __init__(self, model, path, tol: float = 1e-7) -> None:
        import hashlib

        self.model, self.knots = model, np.asarray(path.knots, float)
        for deg in self.DEGREES:
            coef, err = self._fit(path, deg)
            if err <= tol:
                break
        self.coef, self.fit_error, self.degree = coef, err, deg  # coef (K, deg+1, 3n)
        digest = hashlib.sha1(coef.tobytes() + self.knots.tobytes()).hexdigest()[:16]
        self.name = f"{model.name}:path:{digest}"

    def _fit(self, path, deg: int) -> tuple[np.ndarray, float]:
        """Chebyshev coefficients (K, deg+1, 3n) and the relative error at in-between points."""
        from numpy.polynomial import chebyshev as ch

        K = self.knots.size - 1
        x = np.cos((2 * np.arange(deg + 1) + 1) * np.pi / (2 * deg + 2))  # nodes in [-1, 1]
        xm = np.cos(np.arange(1, 2 * deg + 2) * np.pi / (2 * deg + 2))  # between them
        vals = [self._abc(path, (xx + 1) / 2) for xx in (x, xm)]  # (K, m, 3n)
        coef = np.stack([ch.chebfit(x, vals[0][k], deg) for k in range(K)])
        fit = np.stack([ch.chebval(xm, coef[k]).T for k in range(K)])
        scale = max(float(np.abs(vals[1]).max()), 1e-300)
        return coef, float(np.abs(fit - vals[1]).max() / scale)

    def _abc(self, path, u: np.ndarray) -> np.ndarray:
        """``[a, b, c]`` (K, len(u), 3n) at the fractions ``u`` of every path piece."""
        L = np.diff(self.knots)
        s = (self.knots[:-1, None] + u[None, :] * L[:, None]).ravel()
        a, b, c = self.model.path_coefficients(path(s), path(s, 1), path(s, 2))
        return np.concatenate([a, b, c], axis=1).reshape(L.size, u.size, -1)

    def symbolic_torque(self, u, kn, sdd, sd2):
        """``tau`` (n, 1) CasADi: at the fraction ``u`` of the path piece starting at knot ``kn``
        (a parameter: its piece's coefficients are picked by an exact match of the knot)."""
        import casadi as ca

        K, D, m = self.coef.shape
        n = m // 3
        sel = ca.vertcat(*[ca.if_else(ca.fabs(kn - k) <= 1e-12, 1, 0) for k in self.knots[:-1]])
        C = ca.reshape(ca.mtimes(ca.DM(self.coef.reshape(K, D * m).T), sel), m, D)  # (3n, D)
        x = 2 * u - 1
        T = [ca.SX(1.0), x]
        while len(T) < D:
            T.append(2 * x * T[-1] - T[-2])
        v = ca.mtimes(C, ca.vertcat(*T[:D]))  # (3n, 1): a, b, c
        return v[:n] * sdd + v[n:2 * n] * sd2 + v[2 * n:]

    @property
    def n(self) -> int:
        return self.model.n

    @property
    def armature(self) -> np.ndarray:
        return np.asarray(self.model.armature, float)

    def rne(self, q, qd, qdd, gravity=None) -> np.ndarray:
        """The model's own inverse dynamics (exact: the checks and TOPP-RA's rows use this)."""
        return self.model.rne(q, qd, qdd, gravity)

    def path_coefficients(self, p, ps, pss):
        """The model's own ``a, b, c`` at stations (exact)."""
        return self.model.path_coefficients(p, ps, pss)
