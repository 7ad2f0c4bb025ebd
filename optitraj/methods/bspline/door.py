"""Numerics of paper 001's door-type pick-and-place with B-spline motion laws.

Pieces used by :mod:`optitraj.methods.bspline.planner` and :mod:`.cases` (planner, case model):

- :func:`door_key_poses`: the five key poses ``p0, p1, p3, p5, p6`` (fig. 3, Tables 3-4).
- :class:`~optitraj.robots.rss_parallel.JointJet` (re-exported): joint jets and torques.
- :func:`deformation_indices`: ``kappa_1`` (eq. 23), ``kappa_2`` (eq. 29, our reading) and the
  diagonal-dominance margin (eq. 22/30) of ``(C_N)^-1``, numeric or CasADi.
- :func:`allocation_program`: the CasADi/IPOPT problem over the time allocation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...backends import BoundedCache, from_cache
from ...curves.bspline import basis_derivatives, clamped_knots, collocation_rows, n_end_conditions
from ...robots.rss_parallel import JointJet, joint_jet  # noqa: F401  (re-exported)

DEG = 180.0 / np.pi
ABS_EPS = 1e-6  # smooth |x| = sqrt(x^2 + eps^2) in kappa_1 (bias <= eps per entry)


def door_key_poses(b_a: float, h_a: float, blend: float, z0: float,
                   rotations_deg: np.ndarray) -> np.ndarray:
    """Key poses ``(x, y, z, alpha, beta, gamma)`` of ``p0, p1, p3, p5, p6``, shape (5, 6).

    ``p0 = (-b_a/2, 0, z0)``, ``p6 = (b_a/2, 0, z0)``; ``p3 = (0, 0, z0 + h_a)`` is the centre of
    the horizontal section; ``p1``/``p5`` are where the corner blends start on the rising and
    end on the descending section, ``blend`` below the top: ``(-+b_a/2, 0, z0 + h_a - blend)``.
    Angles in rad from ``rotations_deg`` (3, 5): rows alpha, beta, gamma (Table 4).
    """
    x = [-b_a / 2, -b_a / 2, 0.0, b_a / 2, b_a / 2]
    z = [z0, z0 + h_a - blend, z0 + h_a, z0 + h_a - blend, z0]
    P = np.zeros((5, 6))
    P[:, 0], P[:, 2] = x, z
    P[:, 3:] = np.deg2rad(np.asarray(rotations_deg, float)).T
    return P


def deformation_indices(M, smooth_abs=None):
    """``kappa_1`` (eq. 23), ``kappa_2`` and the diagonal-dominance margin of ``M = (C_N)^-1``.

    ``kappa_1 = sum_{i != j} |M_ij| / sum_i |M_ii|``. ``kappa_2 = ||M - diag(M)||_F / ||M||_F``:
    our reading of eq. (29), whose printed form ``(||M||_F - ||A||_F) / ...`` grows with diagonal
    dominance and would reward coupling when minimized (see docs/reproduction/001.md). The
    margin is ``min_i (|M_ii| - sum_{j != i} |M_ij|)`` (> 0: eq. 22/30 holds).
    Works on numpy arrays and on CasADi matrices (then ``smooth_abs`` replaces ``abs``).
    """
    if smooth_abs is None:
        A = np.abs(np.asarray(M, float))
        diag = np.diag(A)
        off = A.sum() - diag.sum()
        Mf = np.asarray(M, float)
        fro = np.linalg.norm(Mf)
        off_fro = np.sqrt(max(fro**2 - np.sum(np.diag(Mf) ** 2), 0.0))
        margin = float(np.min(diag - (A.sum(axis=1) - diag)))
        return float(off / diag.sum()), float(off_fro / fro), margin
    import casadi as ca

    A = smooth_abs(M)
    n = M.shape[0]
    diag = ca.vertcat(*[A[i, i] for i in range(n)])
    off = ca.sum1(ca.sum2(A)) - ca.sum1(diag)
    d2 = ca.sum1(ca.vertcat(*[M[i, i] ** 2 for i in range(n)]))
    fro2 = ca.sumsqr(M)
    return off / ca.sum1(diag), ca.sqrt((fro2 - d2) / fro2), None


@dataclass(frozen=True)
class AllocationResult:
    durations: np.ndarray     # (4,) segment durations
    success: bool
    return_status: str
    iterations: int
    objective: float


def gauss_legendre(n: int):
    x, w = np.polynomial.legendre.leggauss(n)
    return (x + 1) / 2, w / 2


def symbolic_pose_derivatives(h, P: np.ndarray, k: int, xi: np.ndarray):
    """Pose and 3 time derivatives at Gauss nodes of each span, for symbolic durations ``h``.

    Returns (list over spans of list over nodes of 4 CasADi 6-vectors, C_N (SX), T).
    """
    import casadi as ca

    T = ca.sum1(h)
    cum = [0.0]
    for s in range(4):
        cum.append(cum[-1] + h[s])
    params = [0.0] + [cum[i] / T for i in range(1, 4)] + [1.0]
    rows = collocation_rows(params, k)
    C = ca.vertcat(*[ca.horzcat(*r) for r in rows])
    ne = n_end_conditions(k)
    rhs = ca.DM(np.vstack([P, np.zeros((2 * ne, 6))]))
    D = ca.solve(C, rhs)
    U = clamped_knots(params, k)
    out = []
    for s in range(4):
        span = k + s
        nodes = []
        for x in xi:
            u = params[s] + x * (params[s + 1] - params[s])
            ders = basis_derivatives(U, k, span, u, 3)
            vals = []
            for r in range(4):
                v = 0
                for j in range(k + 1):
                    v = v + ders[r][j] * D[span - k + j, :]
                vals.append(v.T / T**r)
            nodes.append(vals)
        out.append(nodes)
    return out, C, T


ANGLE_NODES = 16  # pose-angle bounds at this many points per span (cheap: no IK)
_PROGRAMS: dict = BoundedCache(8)  # (per path and limits: bounded, see BoundedCache)


def _build_program(P: np.ndarray, k: int, jet: JointJet, allocation: str, T_total: float,
                   limits: dict, n_gauss: int, h_min: float, ipopt_options: dict):
    """The NLP for one (path, degree, allocation, limits), objective weights as parameters.

    ``f = sqrt(w_j kappa_jerk^2 + (xi (w_1 kappa_1 + w_2 kappa_2))^2) / ref`` with parameters
    ``(w_j, xi, w_1, w_2, ref)`` covers eq. (18), kappa_1, kappa_2 and eq. (31), so one compiled
    problem serves every objective and the whole xi sweep (Why: building the SX derivatives
    costs ~2 s, a solve ~0.3 s).
    """
    import casadi as ca

    if allocation == "symmetric":
        z = ca.SX.sym("T1")
        h = ca.vertcat(z, T_total / 2 - z, T_total / 2 - z, z)
        lbz, ubz = [h_min], [T_total / 2 - h_min]
    else:
        z = ca.SX.sym("h", 4)
        h = z
        lbz, ubz = [h_min] * 4, [T_total] * 4
    xi, w = gauss_legendre(n_gauss)
    xa = np.linspace(0.0, 1.0, ANGLE_NODES)
    spans, C, T = symbolic_pose_derivatives(h, P, k, np.concatenate([xi, xa]))
    g, lbg, ubg = [], [], []
    J2 = 0
    for s, nodes in enumerate(spans):
        for q, vals in enumerate(nodes):
            g.append(vals[0][3:6])
            lbg += [-limits["angle"]] * 3
            ubg += [limits["angle"]] * 3
            if q >= n_gauss:
                continue
            th, v, a, j, tau, reach = jet.f(*vals)
            J2 = J2 + w[q] * h[s] * ca.sumsqr(j * DEG) / 6.0
            for expr, lim in ((v, limits["velocity"]), (a, limits["acceleration"]),
                              (tau, limits["torque"])):
                g.append(expr)
                lbg += [-lim] * 6
                ubg += [lim] * 6
            g.append(th)
            lbg += [limits["position"][0]] * 6
            ubg += [limits["position"][1]] * 6
            g.append(reach)
            lbg += [0.0] * 6
            ubg += [limits["reach"]] * 6
    if allocation == "free":
        g.append(ca.sum1(h) - T_total)
        lbg.append(0.0)
        ubg.append(0.0)
    k1, k2, _ = deformation_indices(ca.inv(C), smooth_abs=lambda X: ca.sqrt(X**2 + ABS_EPS**2))
    par = ca.SX.sym("p", 5)
    f = ca.sqrt(par[0] * J2 + (par[1] * (par[2] * k1 + par[3] * k2)) ** 2) / par[4]
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-8,
            "ipopt.max_iter": 300, "ipopt.sb": "yes"}
    opts.update(ipopt_options)
    solver = ca.nlpsol("alloc", "ipopt", {"x": z, "f": f, "g": ca.vertcat(*g), "p": par}, opts)
    hfun = ca.Function("h", [z], [h])
    return solver, hfun, lbz, ubz, lbg, ubg


def allocation_program(P: np.ndarray, k: int, jet: JointJet, *, objective: str,
                       allocation: str, T_total: float, h0: np.ndarray, limits: dict,
                       xi_def: float = 1e5, kappa_branch: int = 1, n_gauss: int = 5,
                       h_min: float = 0.01, kappa_jerk_ref: float = 1.0,
                       ipopt_options: dict | None = None) -> AllocationResult:
    """Minimize an index of paper 001 over the segment durations with IPOPT.

    Parameters
    ----------
    P : (5, 6) key poses; k : degree; jet : :class:`JointJet`
    objective : ``min_jerk`` (eq. 18), ``min_deformation`` (kappa_1 or kappa_2 by
        ``kappa_branch``; kappa_def = min of the two is found by solving both) or
        ``comprehensive`` (eq. 31 with ``xi_def``, same branch rule).
    allocation : ``symmetric`` ((T1, T2, T2, T1), 2 (T1 + T2) = T_total, the paper) or ``free``
        (four durations summing to T_total).
    limits : dict with ``velocity``, ``acceleration``, ``torque`` (SI), ``position`` (lo, hi rad),
        ``angle`` (rad bound on |alpha|, |beta|, |gamma|), ``reach`` (max (G/R)^2).
        Joint quantities are imposed at ``n_gauss`` Gauss nodes per knot span, pose angles at
        ``ANGLE_NODES`` uniform points per span (the caller certifies the result densely).
    kappa_jerk_ref : scale of the objective (value at the start) for IPOPT.
    """
    opts = {"ipopt.hessian_approximation": "limited-memory", "ipopt.tol": 1e-7}
    opts.update(ipopt_options or {})
    key = (id(jet), P.tobytes(), k, allocation, float(T_total),
           tuple(sorted((a, b if np.isscalar(b) else tuple(b)) for a, b in limits.items())),
           n_gauss, h_min, tuple(sorted(opts.items())))
    (solver, hfun, lbz, ubz, lbg, ubg), _ = from_cache(
        _PROGRAMS, key, lambda: _build_program(P, k, jet, allocation, T_total, limits, n_gauss,
                                               h_min, opts))
    wb = (1.0, 0.0) if kappa_branch == 1 else (0.0, 1.0)
    if objective == "min_jerk":
        p = [1.0, 0.0, 0.0, 0.0, kappa_jerk_ref]
    elif objective == "min_deformation":
        p = [0.0, 1.0, *wb, 1.0]
    elif objective == "comprehensive":
        p = [1.0, xi_def, *wb, kappa_jerk_ref]
    else:
        raise ValueError(f"unknown objective {objective!r}")
    z0 = np.array([h0[0]]) if allocation == "symmetric" else np.asarray(h0, float)
    sol = solver(x0=z0, lbx=lbz, ubx=ubz, lbg=lbg, ubg=ubg, p=p)
    st = solver.stats()
    hz = np.array(hfun(sol["x"])).ravel()
    return AllocationResult(hz, bool(st["success"]), str(st["return_status"]),
                            int(st.get("iter_count", -1)), float(sol["f"]))
