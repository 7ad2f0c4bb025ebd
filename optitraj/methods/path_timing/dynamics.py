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


def sample_motion(traj, resolution: float, with_pieces: bool = False):
    """Times and ``q, q', q''`` (each (M, n)) at both ends of every piece and <= resolution apart.

    Returns
    -------
    t (M,), q, qd, qdd (M, n), actual largest step [s] (and the piece of each sample (M,))
    """
    h = np.asarray(traj.durations, float)
    m = np.maximum(np.ceil(h / resolution - 1e-9).astype(int), 1)
    seg = np.repeat(np.arange(h.size), m + 1)
    frac = np.concatenate([np.linspace(0.0, 1.0, k + 1) for k in m])
    tau = frac * h[seg]
    c = np.asarray(traj.coeffs, float)[seg]  # (M, n, K) ascending in local time
    K = c.shape[-1]
    pw = tau[:, None] ** np.arange(K)  # (M, K)
    k = np.arange(K)
    q = np.einsum("mnk,mk->mn", c, pw)
    qd = np.einsum("mnk,mk->mn", c[..., 1:] * k[1:], pw[:, :-1])
    qdd = np.einsum("mnk,mk->mn", c[..., 2:] * (k[2:] * (k[2:] - 1)), pw[:, :-2])
    t = np.asarray(traj.breaks, float)[seg] + tau
    if with_pieces:
        return t, q, qd, qdd, float(np.max(h / m)), seg
    return t, q, qd, qdd, float(np.max(h / m))


def piece_torque_peaks(model, traj, resolution: float) -> np.ndarray:
    """Sampled max |tau| per piece and joint, shape (S, n) (the jerk law's back-off)."""
    _, q, qd, qdd, _, seg = sample_motion(traj, resolution, with_pieces=True)
    tau = np.abs(model.rne(q, qd, qdd))
    out = np.zeros((traj.durations.size, tau.shape[1]))
    np.maximum.at(out, seg, tau)
    return out


def torque_check(model, traj, limit: np.ndarray, resolution: float) -> SampledCheck:
    """Joint torque of ``traj`` by our inverse dynamics at samples (see module notes)."""
    t, q, qd, qdd, step = sample_motion(traj, resolution)
    tau = np.abs(model.rne(q, qd, qdd))
    i = np.argmax(tau, axis=0)
    peak = tau[i, np.arange(tau.shape[1])]
    return SampledCheck("torque", "N m", step, int(t.size), peak, t[i], np.asarray(limit, float),
                        peak / limit)
