"""The rows of the jerk-limited path-timing NLP: one time piece's limits, two formulations.

``collocation`` (default): the joint velocity, acceleration and jerk at collocation points
of the piece; the limits can be exceeded between them, so :mod:`.jerk` measures the exact
peaks, backs the limits off and re-solves, and finally slows the law down exactly.
``bernstein``: the Bernstein coefficients of the same derivatives, whose convex hull contains
the derivative on the whole piece: the limits hold by construction, at the price of more rows
(155 instead of 94 for 7 joints and a cubic path) and some conservatism (docs/path_timing.md).
"""

from __future__ import annotations

import numpy as np

# collocation points (fractions of a piece). Why 5 points and 3 pieces per path piece: on one
# 10-waypoint 7-joint path, (pieces, points) = (3, 5) gave a certified 7.44 s in 3.6 s of solve,
# (2, 5) 7.85 s in 5.1 s, (2, 7) 7.57 s in 4.6 s, (4, 5) 7.44 s in 19 s (IPOPT needed 43 to
# 452 iterations: its iteration count, not the problem size, sets the time)
TAU = tuple(np.linspace(0.0, 1.0, 5))
# Why fewer rows than points: v, a (and torque) at a piece's end are those at the next piece's
# start (s, s', s'' are continuous), and s' >= 0 at both ends is a variable bound: duplicated
# rows are degenerate for an interior-point method and cost evaluations. The last node's v, a
# are data (end speed given, s'' = 0), checked by the certificate like everything else.
TAU_STATE = TAU[:-1]  # points of the v, a, torque rows; the jerk rows use every point
TAU_SPEED = TAU[1:-1]  # points of the s' >= 0 rows


def _path_derivative(c, sg, order: int):
    """``d^order p_k / ds^order`` at ``sg = s - knot`` (``c``: (n, D) ascending coefficients)."""
    D = c.shape[1]
    out = 0 * c[:, 0]  # (n, 1), also when order >= D
    for m in range(order, D):
        fac = float(np.prod(np.arange(m - order + 1, m + 1)))
        out = out + fac * c[:, m] * sg ** (m - order)
    return out


def _torque(dyn, c, th: float, h, s0, v0, a0, j, kn):
    """Joint torques (RNE on the symbols) at the fraction ``th`` of a piece."""
    from ...robots.rne import rne_symbolic

    t = th * h
    sg = s0 + v0 * t + a0 * t**2 / 2 + j * t**3 / 6 - kn
    sd, sdd = v0 + a0 * t + j * t**2 / 2, a0 + j * t
    p1, p2 = _path_derivative(c, sg, 1), _path_derivative(c, sg, 2)
    return rne_symbolic(dyn, _path_derivative(c, sg, 0), p1 * sd, p1 * sdd + p2 * sd**2)


def _piece_function(n: int, D: int = 4, dyn=None):
    """CasADi map-able function: one piece's joint v/a/j at the collocation points, and s'.

    ``D``: number of coefficients of a path piece (degree + 1; 4 for the cubic splines).
    ``dyn``: a dynamic model (:class:`optitraj.robots.rne.DHDynamics`); then the joint torques
    at the collocation points follow (RNE on the symbols).
    """
    import casadi as ca

    h, s0, v0, a0, j, kn = (ca.SX.sym(x) for x in ("h", "s0", "v0", "a0", "j", "kn"))
    c = ca.SX.sym("c", n, D)  # ascending coefficients of p_k in (s - knot)

    def dp(sg, order):
        return _path_derivative(c, sg, order)

    vel, acc, jrk, sdv, trq = [], [], [], [], []
    for th in TAU:
        t = th * h
        s = s0 + v0 * t + a0 * t**2 / 2 + j * t**3 / 6
        sd = v0 + a0 * t + j * t**2 / 2
        sdd = a0 + j * t
        sg = s - kn
        p1, p2, p3 = dp(sg, 1), dp(sg, 2), dp(sg, 3)
        qd, qdd = p1 * sd, p1 * sdd + p2 * sd**2
        jrk.append(p1 * j + 3 * p2 * sd * sdd + p3 * sd**3)
        if th in TAU_STATE:
            vel.append(qd)
            acc.append(qdd)
            if dyn is not None:
                trq.append(_torque(dyn, c, th, h, s0, v0, a0, j, kn))
        if th in TAU_SPEED:
            sdv.append(sd)
    out = ca.vertcat(*vel, *acc, *jrk, *sdv, *trq)
    return ca.Function("piece", [h, s0, v0, a0, j, kn, c], [out])


def _bernstein_piece_function(n: int, D: int = 4, dyn=None):
    """One piece's rows as Bernstein coefficients: the limits hold by construction.

    ``q(t) = p_k(sigma(t))`` with ``sigma(t) = s0 - knot + v0 t + a0 t^2/2 + j t^3/6`` is a
    polynomial of degree ``3 (D - 1)`` in local time; each of its derivatives lies in the convex
    hull of its Bernstein coefficients on ``[0, h]``, so bounding the coefficients of the joint
    velocity, acceleration and jerk bounds them at EVERY instant of the piece. Velocity and
    acceleration drop their last coefficient (the next piece's first: the law and its first two
    derivatives are continuous); the path speed stays >= 0 on the piece through the middle
    Bernstein coefficient of ``s'(t)`` (degree 2) and the node bounds. Torque stays collocated at
    ``TAU_STATE`` (it is certified by sampling anyway). Row order: coefficient-major,
    joint-minor, as in :func:`_piece_function`.
    """
    from math import comb

    import casadi as ca

    h, s0, v0, a0, j, kn = (ca.SX.sym(x) for x in ("h", "s0", "v0", "a0", "j", "kn"))
    c = ca.SX.sym("c", n, D)
    sig = [s0 - kn, v0, a0 / 2, j / 6]  # sigma(t), ascending powers of t
    pw: list = [ca.SX(1)]  # sigma^m, ascending
    q = [c[:, 0]]  # q(t), ascending
    for m in range(1, D):
        nxt = [ca.SX(0)] * (len(pw) + 3)
        for a_, x in enumerate(pw):
            for b_, y in enumerate(sig):
                nxt[a_ + b_] = nxt[a_ + b_] + x * y
        pw = nxt
        q += [ca.SX.zeros(n, 1) for _ in range(len(pw) - len(q))]
        for k, x in enumerate(pw):
            q[k] = q[k] + c[:, m] * x
    groups, cur = [], q
    for order in (1, 2, 3):
        cur = [cur[k] * k for k in range(1, len(cur))]  # d/dt, ascending in t
        d = len(cur) - 1
        # monomials a_k t^k on [0, h] -> Bernstein: b_i = sum_{k<=i} C(i,k)/C(d,k) h^k a_k (the
        # map of curves.bernstein.bernstein_matrix, written on the symbols term by term)
        bern = [sum(comb(i, k) / comb(d, k) * h**k * cur[k] for k in range(i + 1)) for i in range(d + 1)]
        groups.append(bern[:-1] if order < 3 else bern)
    trq = [] if dyn is None else [_torque(dyn, c, th, h, s0, v0, a0, j, kn) for th in TAU_STATE]
    out = ca.vertcat(*groups[0], *groups[1], *groups[2], v0 + a0 * h / 2, *trq)
    return ca.Function("piece_bernstein", [h, s0, v0, a0, j, kn, c], [out])


def row_counts(D: int, torque: bool, rows: str) -> tuple[int, int, int, int, int]:
    """Rows per time piece and joint (velocity, acceleration, jerk), then the s' rows and the
    torque rows per joint, of the ``rows`` formulation (``"collocation"`` or ``"bernstein"``)."""
    nt = len(TAU_STATE) if torque else 0
    if rows == "collocation":
        return len(TAU_STATE), len(TAU_STATE), len(TAU), len(TAU_SPEED), nt
    dq = 3 * (D - 1)  # degree of q(t) on a piece
    return dq - 1, dq - 2, dq - 2, 1, nt


def _rows_function(n: int, D: int, dyn, rows: str):
    return (_bernstein_piece_function if rows == "bernstein" else _piece_function)(n, D, dyn)
