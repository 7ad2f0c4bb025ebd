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


def _torque(dyn, c, th: float, h, s0, v0, a0, j, kn, w):
    """Joint torques at the fraction ``th`` of a piece: RNE on the symbols for a model that has
    a symbolic form (:class:`optitraj.robots.rne.DHDynamics`), else ``a s'' + b s'^2 + c`` from
    the model's fit along the path (:class:`.dynamics.PathTorqueFit`, e.g. Pinocchio's RNEA)."""
    from ...robots.rne import rne_symbolic

    t = th * h
    sg = s0 + v0 * t + a0 * t**2 / 2 + j * t**3 / 6 - kn
    sd, sdd = v0 + a0 * t + j * t**2 / 2, a0 + j * t
    if hasattr(dyn, "symbolic_torque"):
        return dyn.symbolic_torque(w * sg, kn, sdd, sd**2)
    p1, p2 = _path_derivative(c, sg, 1), _path_derivative(c, sg, 2)
    return rne_symbolic(dyn, _path_derivative(c, sg, 0), p1 * sd, p1 * sdd + p2 * sd**2)


def _shared_basis(c, sg, sd, sdd, j, w):
    """Joint velocity, acceleration and jerk at one point, as ``c_hat[:, 1:] @ basis`` per order.

    ``dq = sum_m c_m m sg^(m-1) sd``, ``ddq = sum_m c_m (m sg^(m-1) sdd + m(m-1) sg^(m-2) sd^2)``,
    ``dddq = sum_m c_m (m sg^(m-1) j + 3 m(m-1) sg^(m-2) sd sdd + m(m-1)(m-2) sg^(m-3) sd^3)``
    (``m = 1 .. D-1``, ``sg = s - knot``, ``sd, sdd, j`` the path speed, acceleration and jerk):
    every joint is the SAME few functions of the stage variables, weighted by its own path
    coefficients (parameters). Written in the piece's normalized variable ``w sg`` (``w = 1 /
    piece length``, ``c_hat_m = c_m / w^m``): algebraically the same rows.

    Why the shared basis: casadi differentiates the expanded NLP by sweeps over its expression
    graph; with the joint-specific part linear in parameters that graph is much smaller.
    Measured (7 joints, cubic path, one piece): Hessian of the Lagrangian 6228 -> 2557 SX
    instructions, Jacobian 3929 -> 2900; at 50 waypoints fatrop's Hessian time -40 %, Jacobian
    -26 %, with the same iterations and laws on the bench paths (docs/path_timing.md).
    Why the normalized variable: NOT a measured conditioning gain. Paper 001's door case is
    known to flip with round-off (docs/path_timing.md); of four algebraically equal forms of
    these rows, fatrop solved it with this one and the previous per-joint form, and failed with
    the shared basis in ``sg`` and with normalized coefficients computed outside (IPOPT then
    failed or gave a 2.4 % longer law in 10 s). The bench paths gave identical laws with all.
    """
    import casadi as ca

    D = c.shape[1]
    sg, sd, sdd, j = w * sg, w * sd, w * sdd, w * j
    pw = [ca.SX(1.0)] + [sg**k for k in range(1, D)]
    sd2 = sd * sd
    sd3 = sd2 * sd

    def p(k):  # sg^k, 0 for a negative power
        return pw[k] if k >= 0 else ca.SX(0.0)

    bv = [m * p(m - 1) * sd for m in range(1, D)]
    ba = [m * p(m - 1) * sdd + m * (m - 1) * p(m - 2) * sd2 for m in range(1, D)]
    bj = [m * p(m - 1) * j + 3 * m * (m - 1) * p(m - 2) * sd * sdd
          + m * (m - 1) * (m - 2) * p(m - 3) * sd3 for m in range(1, D)]
    C = ca.horzcat(*[c[:, m] / w**m for m in range(1, D)])
    return (ca.mtimes(C, ca.vertcat(*bv)), ca.mtimes(C, ca.vertcat(*ba)),
            ca.mtimes(C, ca.vertcat(*bj)))


def _piece_function(n: int, D: int = 4, dyn=None, taus: tuple | None = None):
    """CasADi map-able function: one piece's joint v/a/j at the collocation points, and s'.

    ``D``: number of coefficients of a path piece (degree + 1; 4 for the cubic splines).
    ``dyn``: a dynamic model (:class:`optitraj.robots.rne.DHDynamics`, or a
    :class:`.dynamics.PathTorqueFit`); then the joint torques at the collocation points follow
    (:func:`_torque`).
    Inputs ``(h, s0, v0, a0, j, kn, c, w)``: the piece's duration and start state, the first
    knot of its path piece, that piece's coefficients ``c`` (n, D) ascending in ``s - kn``, and
    ``w = 1 / the path piece's length``. ``taus``: the collocation points (fractions of the
    piece, both ends included; default :data:`TAU`).
    """
    import casadi as ca

    h, s0, v0, a0, j, kn, w = (ca.SX.sym(x) for x in ("h", "s0", "v0", "a0", "j", "kn", "w"))
    c = ca.SX.sym("c", n, D)  # ascending coefficients of p_k in (s - knot); w = 1 / its length

    taus = TAU if taus is None else taus
    state, speed = taus[:-1], taus[1:-1]  # as TAU_STATE, TAU_SPEED
    vel, acc, jrk, sdv, trq = [], [], [], [], []
    for th in taus:
        t = th * h
        sg = s0 - kn + v0 * t + a0 * t**2 / 2 + j * t**3 / 6
        sd = v0 + a0 * t + j * t**2 / 2
        sdd = a0 + j * t
        qd, qdd, qddd = _shared_basis(c, sg, sd, sdd, j, w)
        jrk.append(qddd)
        if th in state:
            vel.append(qd)
            acc.append(qdd)
            if dyn is not None:
                trq.append(_torque(dyn, c, th, h, s0, v0, a0, j, kn, w))
        if th in speed:
            sdv.append(sd)
    out = ca.vertcat(*vel, *acc, *jrk, *sdv, *trq)
    return ca.Function("piece", [h, s0, v0, a0, j, kn, c, w], [out])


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

    h, s0, v0, a0, j, kn, w = (ca.SX.sym(x) for x in ("h", "s0", "v0", "a0", "j", "kn", "w"))
    c = ca.SX.sym("c", n, D)  # w (1 / piece length): the same signature as _piece_function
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
    trq = [] if dyn is None else [_torque(dyn, c, th, h, s0, v0, a0, j, kn, w)
                             for th in TAU_STATE]
    out = ca.vertcat(*groups[0], *groups[1], *groups[2], v0 + a0 * h / 2, *trq)
    return ca.Function("piece_bernstein", [h, s0, v0, a0, j, kn, c, w], [out])


def row_bounds(b: list, counts: tuple) -> tuple:
    """Bounds ``(lo, hi)`` (P, rows per piece) of one piece's rows in :func:`_piece_function`'s
    order: ``b`` the (P, n) bounds of velocity, acceleration, jerk (and torque), ``counts`` the
    :func:`row_counts`; the path-speed rows are ``s' >= 0``."""
    nv, na, nj, nsp, ntq = counts
    P = b[0].shape[0]
    kin = np.hstack([np.tile(b[q], (1, cnt)) for q, cnt in enumerate((nv, na, nj))])
    tq = [np.tile(b[3], (1, ntq))] if len(b) > 3 else []
    hi = np.hstack([kin, np.full((P, nsp), np.inf)] + tq)
    lo = np.hstack([-kin, np.zeros((P, nsp))] + [-x for x in tq])
    return lo, hi


def row_counts(D: int, torque: bool, rows: str, taus: tuple | None = None) -> tuple[int, int, int, int, int]:
    """Rows per time piece and joint (velocity, acceleration, jerk), then the s' rows and the
    torque rows per joint, of the ``rows`` formulation (``"collocation"`` or ``"bernstein"``)."""
    taus = TAU if taus is None else taus
    nt = len(taus) - 1 if torque else 0
    if rows == "collocation":
        return len(taus) - 1, len(taus) - 1, len(taus), len(taus) - 2, nt
    dq = 3 * (D - 1)  # degree of q(t) on a piece
    return dq - 1, dq - 2, dq - 2, 1, nt


def _rows_function(n: int, D: int, dyn, rows: str):
    return (_bernstein_piece_function if rows == "bernstein" else _piece_function)(n, D, dyn)
