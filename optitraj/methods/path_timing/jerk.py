"""Time-optimal path following under velocity, acceleration AND jerk limits (CasADi/IPOPT).

Formulation. Joint jerk along a path is ``q''' = p'(s) s''' + 3 p''(s) s' s'' + p'''(s) s'^3``:
non-convex in any choice of path states. We pose it as a direct NLP in TIME:

- every cubic piece ``k`` of the path (``s`` in ``[knot_k, knot_k+1]``) is traversed in ``m``
  time pieces; on each, ``s(t)`` is a cubic in local time (``s'''`` constant, free duration
  ``h``), integrated exactly from the node states ``(s, s', s'')``, which are continuous;
- the node between two path pieces is pinned at ``s = knot``, so every time piece lies inside
  one path piece and ``q(t) = p_k(s(t))`` is an exact polynomial (degree 9) -- no splitting;
- ``|q'''|`` is bounded at 5 collocation points of every piece (both ends included),
  ``|q'|, |q''|`` at the first 4 (the 5th is the next piece's first), ``s' >= 0`` at the 3
  interior ones (a bound at the nodes); ``s'`` at the ends is given and ``s'' = 0`` at both ends (the
  motion starts and ends with a continuous acceleration); objective: the sum of durations.

Why this and not sequential convex programming on a path grid (Lee et al. 2024) or
third-order TOPP: with the time law polynomial in t the composed motion stays an exact
piecewise polynomial, so the SAME exact certificate as everywhere else applies; an NLP in
``(h, s, s', s'', s''')`` expresses the jerk exactly (no linearization to iterate on) and is
warm-started from the certified no-jerk law, which fixes the shape of the solution; the
interior-point solvers converge in 20-250 iterations at these sizes (see docs/path_timing.md for measured times).

Solver: fatrop by default (:mod:`.jerk_fatrop`: the same NLP in stage order, Newton steps by a
Riccati recursion), IPOPT as the fallback when fatrop fails (and on request). fatrop meets the
node equations only to its tolerance, so its answer goes through :func:`exact_law` (the
nearest law with the same durations that meets them exactly: one sparse linear solve) before
the certificate sees it.

The certificate is independent of the formulation: after each solve the composed motion's
exact peaks are compared with the limits, any excess is backed off by its measured ratio and
the law corrected, at most ``resolves`` times: at rest at both ends (collocated rows, no
torque) by LP steps on the linearized NLP (:mod:`.jerk_lp`: about 1/3 of the jerk plan's time
was the NLP re-solve), otherwise, or when no LP step helps, by the NLP re-solved (warm); if an
excess remains and the path is at rest at both ends, the whole law is slowed down by the exact
factor that certifies it.
"""

from __future__ import annotations

import time

import numpy as np

from ...trajectory import Trajectory
from ...verify import Limits
from .cases import GeometricPath
from .dynamics import piece_torque_peaks
from .exact import compose, exact_law, law_to_trajectory, piece_peaks, stretch, stretch_factor
from .jerk_lp import lp_round
from .jerk_rows import TAU, TAU_SPEED, TAU_STATE, _rows_function, row_bounds, row_counts
from .topp import backoff, const_accel_law

PRINT = 0  # IPOPT print level (debugging)
EXTRA: dict = {}  # extra IPOPT/nlpsol options (experiments)
# Why these fatrop options (measured on the bench paths, docs/path_timing.md): with its default
# tolerance 1e-8 fatrop stalled at a dual infeasibility ~2e-8 and ran to max_iter on converged
# laws; 1e-4 is enough because exact_law, the exact peaks and the back-off/stretch follow. With
# the default mu_init (0.1) it first walked away from the warm start (and once did not return
# within minutes); 1e-2 halved the iterations, 1e-3 (measured on the 7-joint bench paths at
# 10/20/50 waypoints) took 12/35/37 % less solve time than 1e-2 with durations within -1.6 to
# +1.7 % (local optima; medians equal) and solved paper 001's door path without the IPOPT
# fallback (0.2 s instead of 2.5 s). With torque rows it is 1e-2 (FATROP_TORQUE): at 1e-3 the
# PUMA560 torque+jerk case kept a torque excess of 1.005 whatever the re-solves. Re-solves
# start almost at the answer: small mu and bound push keep them there (without them the
# re-solve landed in another local optimum whose excess between collocation points was no
# smaller).
FATROP_OPTS: dict = {"fatrop.max_iter": 600, "fatrop.tolerance": 1e-4, "fatrop.mu_init": 1e-3}
FATROP_TORQUE: dict = {"fatrop.mu_init": 1e-2}
FATROP_WARM: dict = {"fatrop.mu_init": 1e-5, "fatrop.bound_push": 1e-8, "fatrop.bound_frac": 1e-8}
BERNSTEIN_MARGIN = 1 - 1e-6  # Bernstein rows: limits times this (see _round)
RESCUE_WALL_S = 10.0  # wall-time cap of the Bernstein rescue solve (IPOPT), s
BACKEND = "fatrop"  # NLP solver of the jerk law (see .jerk_fatrop for why)
RESOLVE = "lp"  # the back-off re-solve: "lp" (.jerk_lp, where it applies) or "nlp"


_SOLVERS: dict = {}


def _solver(n: int, P: int, warm: bool = False, D: int = 4, dyn=None, backend: str = "ipopt",
            rows: str = "collocation", user: tuple = ()):
    """The NLP solver for ``n`` joints and ``P`` time pieces (path data are parameters).

    ``backend``: ``"fatrop"`` (:class:`.jerk_fatrop.StageSolver`, the default of
    :func:`solve_jerk`) or ``"ipopt"``; both take the same layout of variables and rows.
    Why cached by size: building and expanding the NLP costs about as much as a solve; a
    path of the same size (replanning, a benchmark family) reuses it. At most 16 are kept.
    ``user``: the case's own options for this backend, (name, value) pairs in CasADi's form
    (``fatrop.*``/``ipopt.*``), applied over ours.
    """
    import casadi as ca

    key = (n, P, TAU, TAU_STATE, TAU_SPEED, PRINT, tuple(sorted(EXTRA.items())), warm, D,
           tuple(sorted(FATROP_OPTS.items())), tuple(sorted(FATROP_WARM.items())),
           None if dyn is None else (dyn.name, dyn.armature.tobytes()), backend, rows,
           tuple(sorted(FATROP_TORQUE.items())), user)
    if key in _SOLVERS and not getattr(_SOLVERS[key], "broken", False):
        return _SOLVERS[key]
    _SOLVERS.pop(key, None)  # absent, or abandoned inside a solve that never returned
    if len(_SOLVERS) >= 16:
        _SOLVERS.pop(next(iter(_SOLVERS)))
    if backend == "fatrop":
        from .jerk_fatrop import StageSolver

        opts = {"expand": True, "print_time": False, "fatrop.print_level": PRINT,
                **FATROP_OPTS, **(FATROP_TORQUE if dyn is not None else {}),
                **(FATROP_WARM if warm else {}),
                **{k: v for k, v in EXTRA.items() if not k.startswith("ipopt.")}, **dict(user)}
        _SOLVERS[key] = StageSolver(_rows_function(n, D, dyn, rows), n, P, D, opts)
        return _SOLVERS[key]
    H = ca.MX.sym("h", P)
    S = ca.MX.sym("s", P + 1)
    V = ca.MX.sym("v", P + 1)
    A = ca.MX.sym("a", P + 1)
    J = ca.MX.sym("j", P)
    # path coefficients (n x DP, column-major), knots, 1 / piece lengths
    par = ca.MX.sym("p", D * n * P + 2 * P)
    cs = ca.reshape(par[: D * n * P], n, D * P)
    kn, w = par[D * n * P: D * n * P + P], par[D * n * P + P:]
    cols = _rows_function(n, D, dyn, rows).map(P)(H.T, S[:-1].T, V[:-1].T, A[:-1].T, J.T, kn.T, cs,
                                                  w.T)
    # exact integration of the cubic s(t) across each piece
    dyn = ca.vertcat(
        S[1:] - (S[:-1] + V[:-1] * H + A[:-1] * H**2 / 2 + J * H**3 / 6),
        V[1:] - (V[:-1] + A[:-1] * H + J * H**2 / 2),
        A[1:] - (A[:-1] + J * H))
    nlp = {"x": ca.vertcat(H, S, V, A, J), "p": par, "f": ca.sum1(H),
           "g": ca.vertcat(dyn, ca.vec(cols))}
    opts = {"ipopt.print_level": PRINT, "print_time": False, "ipopt.sb": "yes",
            "ipopt.max_iter": 600, "ipopt.tol": 1e-9, "ipopt.acceptable_tol": 1e-6,
            "ipopt.mu_strategy": "adaptive", "expand": True,
            **{k: v for k, v in EXTRA.items() if not k.startswith("fatrop.")}}
    if warm:  # a re-solve from the previous solution and its multipliers
        opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
                     "ipopt.warm_start_bound_push": 1e-9, "ipopt.warm_start_mult_bound_push": 1e-9,
                     "ipopt.mu_strategy": "monotone"})
    opts.update(dict(user))
    _SOLVERS[key] = ca.nlpsol("path_jerk", "ipopt", nlp, opts)
    return _SOLVERS[key]


def initial_guess(grid: np.ndarray, sd: np.ndarray, knots: np.ndarray, m: int):
    """Node times/states from the no-jerk law, with ``m`` equal time pieces per path piece."""
    breaks, law = const_accel_law(grid, sd)

    def state(t):
        i = int(np.clip(np.searchsorted(breaks, t, side="right") - 1, 0, law.shape[0] - 1))
        tau = t - breaks[i]
        c = law[i]
        return c[0] + c[1] * tau + c[2] * tau**2, c[1] + 2 * c[2] * tau, 2 * c[2]

    # times at which s(t) passes each knot (the knots are grid points)
    tk = breaks[np.searchsorted(grid, knots).clip(0, grid.size - 1)]
    times = np.concatenate([np.linspace(a, b, m + 1)[:-1] for a, b in zip(tk[:-1], tk[1:])] + [[tk[-1]]])
    X = np.array([state(t) for t in times])
    X[0, 2] = X[-1, 2] = 0.0
    return np.diff(times), X


def solve_jerk(path: GeometricPath, lim: Limits, sd0: float, sd1: float, m: int,
               warm: tuple[np.ndarray, np.ndarray], resolves: int,
               names: tuple[str, ...] = (), torque=None,
               backend: str | None = None, rows: str = "collocation", options: dict | None = None,
               time_limit_s: float | None = None) -> tuple[Trajectory | None, dict]:
    """The jerk-limited law; ``warm`` = (grid, sd) of the certified no-jerk law.

    ``torque``: optional ``(model, tmax, resolution_s)``: |tau| <= tmax at the collocation
    points (RNE on the NLP's symbols), checked after each solve by the sampled torque check
    per piece and joint and backed off like the other limits. The final uniform slow-down is
    kept only if the slowed law still passes the torque check (gravity does not scale).
    ``backend``: ``"fatrop"`` or ``"ipopt"`` (default :data:`BACKEND`); a fatrop failure is
    retried with IPOPT from the same point (``info["fallback"]``).
    ``rows``: ``"collocation"`` (limits at collocation points, then back-off re-solves and the
    exact slow-down) or ``"bernstein"`` (velocity, acceleration and jerk bounded on the
    Bernstein coefficients of each piece: by construction, one solve). A collocation result
    that is still not certified and cannot be slowed down (a moving end) gets one Bernstein
    solve from it (``info["bernstein_rescue"]``), kept only if it certifies.
    ``options``: the case's ``solver_options`` (:func:`backend_options`); ``time_limit_s``: no
    new solve starts once it has passed (IPOPT also gets it as ``max_wall_time``; a fatrop solve
    cannot be interrupted), ``info["time_limit"]`` says what was skipped.
    """

    t0 = time.perf_counter()
    knots, C = path.knots, path.ascending()  # C (K, n, D)
    K, n, D = C.shape
    P = K * m
    seg = np.repeat(np.arange(K), m)
    h0, X0 = initial_guess(warm[0], warm[1], knots, m)

    tb = time.perf_counter()
    dyn = None if torque is None else torque[0]
    backend = BACKEND if backend is None else backend
    user = {b: backend_options(b, options, time_limit_s, backend) for b in ("fatrop", "ipopt")}
    try:
        _solver(n, P, D=D, dyn=dyn, backend=backend, rows=rows, user=user[backend])
    except RuntimeError as e:  # an option the solver rejects at construction
        return None, {"rounds": 0, "ipopt_iterations": 0, "nlp_solver": backend, "rows": rows,
                      "ipopt_status": _solver_words(e), "compute_s": time.perf_counter() - t0,
                      "option_error": True}
    info_build = time.perf_counter() - tb
    cs = np.transpose(C[seg], (1, 0, 2)).reshape(n, D * P)  # block k: piece k
    par = np.concatenate([cs.ravel(order="F"), knots[seg], 1.0 / np.diff(knots)[seg]])

    # variable bounds: knots pinned, boundary speeds, zero path acceleration at the ends
    inf = np.inf
    lbx = np.concatenate([np.full(P, 1e-6), np.full(P + 1, 0.0), np.zeros(P + 1),
                          np.full(P + 1, -inf), np.full(P, -inf)])
    ubx = np.concatenate([np.full(P, inf), np.full(P + 1, 1.0), np.full(P + 1, inf),
                          np.full(P + 1, inf), np.full(P, inf)])
    s_idx = P + np.arange(0, P + 1, m)
    lbx[s_idx] = ubx[s_idx] = knots
    v_idx, a_idx = 2 * P + 1, 3 * P + 2
    lbx[v_idx] = ubx[v_idx] = sd0
    lbx[v_idx + P] = ubx[v_idx + P] = sd1
    lbx[a_idx] = ubx[a_idx] = 0.0
    lbx[a_idx + P] = ubx[a_idx + P] = 0.0
    j0 = np.diff(X0[:, 2]) / h0
    xk = np.concatenate([h0, X0[:, 0], X0[:, 1], X0[:, 2], j0])

    # per piece and joint factor on each limit (v, a, j): a violation is backed off where it is
    nq = 3 if torque is None else 4
    factors = [np.ones((P, n)) for _ in range(nq)]
    info: dict = {"pieces": P, "rounds": 0, "ipopt_iterations": 0, "build_s": info_build,
                  "rows": rows}
    lims = (lim.velocity, lim.acceleration, lim.jerk) + (() if torque is None else (torque[1],))
    ctx = _Ctx(n, P, D, dyn, par, lbx, ubx, lims, torque, path, seg, names)
    traj, ratios = None, None
    state = {"backend": backend, "mult": None, "user": user}
    # the re-solve as LP steps where the exact slow-down finishes the job (see .jerk_lp)
    lp_resolve = RESOLVE == "lp" and rows == "collocation" and torque is None and sd0 == sd1 == 0
    # Bernstein rows need no re-solve for v, a, j; torque (collocated, sampled) still may
    for rnd in range(resolves + 1 if rows == "collocation" or torque is not None else 1):
        if rnd and time_limit_s is not None and time.perf_counter() - t0 > time_limit_s:
            info["time_limit"] = (f"time limit of {time_limit_s:g} s reached after {rnd} solve(s): "
                                  "re-solves skipped")
            break
        info["rounds"] = rnd + 1
        res = lp_round(ctx, xk, traj, ratios, factors, info) if rnd and lp_resolve else None
        info.setdefault("round_solvers", []).append("lp" if res is not None else "nlp")
        if res is None:  # the first solve, or no LP step was kept: the NLP
            res = _round(ctx, rows, rnd, xk, factors, state, info)
        if res is None:
            break
        xk, traj, ratios = res
        if info["worst_ratio"] <= 1 + 1e-9:
            break
        factors = [f * backoff(r) for f, r in zip(factors, ratios)]
    if traj is not None and info["worst_ratio"] > 1 + 1e-9 and sd0 == 0 and sd1 == 0:
        # Why: with the path at rest at both ends, slowing the whole law down by lam scales
        # v, a, j by 1/lam, 1/lam^2, 1/lam^3 -- exactly, so the measured ratios give the
        # smallest lam that certifies, at a known duration cost (no further IPOPT solve).
        lam = stretch_factor(ratios) * (1 + 1e-9)
        breaks, law = stretch(*info["s_law"], lam)
        st = compose(path.ascending(), path.knots, seg, law, breaks, names)
        tr = 0.0 if torque is None else float((piece_torque_peaks(torque[0], st, torque[2])
                                               / torque[1][None, :]).max())
        if tr <= 1 + 1e-9:
            traj = st
            info.update(s_law=(breaks, law), time_stretch=float(lam))
        else:  # a torque excess the slow-down does not remove: reported, not hidden
            info["stretch_refused"] = f"torque ratio {tr:.6g} after the slow-down"
    if (traj is not None and rows == "collocation" and info["worst_ratio"] > 1 + 1e-9
            and "time_stretch" not in info and "time_limit" not in info):
        # Why: with a moving end the slow-down would change the end speeds, and the back-off
        # re-solves can leave an excess between collocation points (measured on paper 004's
        # Bezier replanning: 4 of 20 plans). Bernstein rows hold by construction; the solve
        # starts from the collocation law, limits as given (factors reset; torque keeps its
        # back-off). The start violates the new rows by up to ~20 %: on one such plan fatrop's
        # restoration phase never returned (the deadline catches that), so its IPOPT fallback
        # is capped at RESCUE_WALL_S. Why fatrop first: IPOPT alone landed in far worse local
        # optima (3.24 s against 1.30 s for the paper's own law on one plan).
        saved = (traj, dict(info))
        rf = [np.ones((P, n)) for _ in range(3)] + factors[3:]
        cap = RESCUE_WALL_S if time_limit_s is None else min(RESCUE_WALL_S, time_limit_s)
        capped = tuple(sorted({**dict(user["ipopt"]), "ipopt.max_wall_time": cap}.items()))
        rstate = {"backend": backend, "mult": None, "user": {**user, "ipopt": capped}}
        res = _round(ctx, "bernstein", 0, xk, rf, rstate, info)
        if res is not None and info["worst_ratio"] <= 1 + 1e-9:
            traj = res[1]
            info["bernstein_rescue"] = "certified"
        else:
            worst = info.get("worst_ratio")
            traj, info = saved
            info["bernstein_rescue"] = ("failed" if res is None else
                                        f"not certified either (worst ratio {worst:.6g})")
    info["compute_s"] = time.perf_counter() - t0
    info["backoff"] = {k: float(f.min()) for k, f in zip(("velocity", "acceleration", "jerk", "torque"), factors)}
    return traj, info


class _Ctx:
    """The data of one jerk-law problem that every round shares."""

    def __init__(self, n, P, D, dyn, par, lbx, ubx, lims, torque, path, seg, names) -> None:
        self.n, self.P, self.D, self.dyn, self.par = n, P, D, dyn, par
        self.lbx, self.ubx, self.lims, self.torque = lbx, ubx, lims, torque
        self.path, self.seg, self.names = path, seg, names


def _round(ctx: _Ctx, rows: str, rnd: int, xk: np.ndarray, factors: list, state: dict, info: dict):
    """One NLP solve with the limits times ``factors``, the exact repair and the exact peaks.

    Returns ``(x, trajectory, ratios)`` (ratios: per piece and joint, peak / limit) and
    updates ``info`` (iterations, status, worst ratio, ...), or None when the NLP failed.
    ``state`` carries the backend (switched to IPOPT by a fallback) and IPOPT's multipliers.
    """
    n, P, D, dyn, lbx, ubx = ctx.n, ctx.P, ctx.D, ctx.dyn, ctx.lbx, ctx.ubx
    nq = len(factors)
    # Why the margin on Bernstein rows: they hold by construction, but fatrop meets them to
    # its tolerance and the exact repair moves the law by ~1e-6: without it a law can exceed
    # a limit by ~1e-9 (measured), which the certificate rightly rejects
    margin = BERNSTEIN_MARGIN if rows == "bernstein" else 1.0
    b = [ctx.lims[q][None, :] * factors[q] * (margin if q < 3 else 1.0) for q in range(nq)]  # (P, n)
    lo, hi = row_bounds(b, row_counts(D, ctx.torque is not None, rows))
    args = dict(x0=xk, p=ctx.par, lbx=lbx, ubx=ubx, lbg=np.concatenate([np.zeros(3 * P), lo.ravel()]),
                ubg=np.concatenate([np.zeros(3 * P), hi.ravel()]))
    ts = time.perf_counter()
    backend = state["backend"]
    sol, st = _run(backend, rnd, state["mult"], n, P, D, dyn, args, rows, state["user"][backend])
    if st.get("option_error"):  # the case's solver_options: reported, no fallback
        info.update(option_error=True, ipopt_status=st["return_status"], nlp_solver=backend)
        return None
    if backend == "fatrop" and not st.get("success", False):
        # Why a fallback: fatrop's line search gives up on some paths where IPOPT's
        # restoration phase recovers; the answer is certified the same way either way
        info.setdefault("fallback", []).append(f"round {info['rounds']}: fatrop {st.get('return_status')}")
        backend = state["backend"] = "ipopt"
        sol, st = _run(backend, 0, None, n, P, D, dyn, args, rows, state["user"][backend])
    state["mult"] = (sol["lam_x"], sol["lam_g"])
    info.setdefault("solve_s", []).append(time.perf_counter() - ts)
    info["ipopt_iterations"] += int(st.get("iter_count", 0))
    info["ipopt_status"] = st.get("return_status", "")
    info["nlp_solver"] = backend
    if not _solved(st):
        return None
    xk = np.asarray(sol["x"]).ravel()
    # Why: fatrop meets the node equations and pinned states to its tolerance only (~1e-6),
    # IPOPT to ~1e-9 (1e-6 at an acceptable level); the nearest exactly continuous law for the
    # same durations is one sparse linear solve, and the exact peaks below see the repaired
    # law. When it is impossible, fatrop's round is solved again by IPOPT, whose own law is used
    try:
        xk, dz = exact_law(xk, P, lbx, ubx)
        info["repair"] = max(info.get("repair", 0.0), float(np.abs(dz).max()))
    except ValueError as e:
        if backend == "fatrop":
            info.setdefault("fallback", []).append(f"round {info['rounds']}: {e}")
            backend = state["backend"] = info["nlp_solver"] = "ipopt"
            sol, st = _run(backend, 0, None, n, P, D, dyn, args, rows, state["user"][backend])
            if not _solved(st):
                return None
            xk = np.asarray(sol["x"]).ravel()
    traj, s_law = law_to_trajectory(xk, P, ctx.path, ctx.seg, ctx.names)
    info["s_law"] = s_law
    pk = piece_peaks(traj, 3)
    if ctx.torque is not None:
        pk.append(piece_torque_peaks(ctx.torque[0], traj, ctx.torque[2]))
    ratios = [pk[q] / ctx.lims[q][None, :] for q in range(nq)]  # (P, n)
    info["worst_ratio"] = float(max(r.max() for r in ratios))
    info.setdefault("round_ratios", []).append([float(r.max()) for r in ratios])
    return xk, traj, ratios


def _run(backend: str, rnd: int, mult, n: int, P: int, D: int, dyn, args: dict,
         rows: str = "collocation", user: tuple = ()):
    """One NLP solve: (solution dict, stats). IPOPT re-solves start from the multipliers
    (of the same rows only: a Bernstein rescue after collocation rounds has other rows).
    An option the solver rejects (the case's ``solver_options``) gives ``option_error``."""
    try:
        if backend == "ipopt" and rnd > 0 and mult is not None and mult[0] is not None \
                and mult[1].shape[0] == args["lbg"].size:
            solver = _solver(n, P, warm=True, D=D, dyn=dyn, rows=rows, user=user)
            sol = solver(**args, lam_x0=mult[0], lam_g0=mult[1])
        elif backend == "fatrop" and rnd > 0:
            solver = _solver(n, P, warm=True, D=D, dyn=dyn, backend=backend, rows=rows, user=user)
            sol = solver(**args)
        else:
            solver = _solver(n, P, D=D, dyn=dyn, backend=backend, rows=rows, user=user)
            sol = solver(**args)
    except RuntimeError as e:
        if not user:
            raise
        return {}, {"success": False, "return_status": _solver_words(e), "option_error": True}
    return sol, solver.stats()


def _solved(st: dict) -> bool:
    return bool(st.get("success", False)) or st.get("return_status") == "Solved_To_Acceptable_Level"


def _solver_words(e: Exception) -> str:
    """The solver's own words from a CasADi error (its last line names the option)."""
    lines = [x.strip() for x in str(e).splitlines() if x.strip()]
    return lines[-1].split(": ", 1)[-1] if lines else type(e).__name__


def backend_options(backend: str, options: dict | None, time_limit_s: float | None,
                    chosen: str) -> tuple:
    """The case's ``solver_options`` for ``backend`` in CasADi's form, as sorted pairs.

    A plain name is an option of the ``chosen`` backend (``max_iter`` -> ``fatrop.max_iter``
    when fatrop is chosen);
    ``fatrop.x`` / ``ipopt.x`` go to that backend only (e.g. ``ipopt.max_iter`` for the IPOPT
    fallback); CasADi's own options (``expand``, ...) go to both. ``time_limit_s`` becomes
    IPOPT's ``max_wall_time`` (fatrop has no such option).
    """
    from ...backends import CASADI_OPTIONS

    out: dict = {}
    for k, v in (options or {}).items():
        if k in CASADI_OPTIONS or k.startswith(backend + "."):
            out[k] = v
        elif "." not in k and backend == chosen:
            out[f"{backend}.{k}"] = v
    if time_limit_s is not None and backend == "ipopt":
        out["ipopt.max_wall_time"] = float(time_limit_s)
    return tuple(sorted(out.items()))
