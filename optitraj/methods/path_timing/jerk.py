"""Time-optimal path following under velocity, acceleration AND jerk limits (CasADi/IPOPT).

Formulation. Joint jerk along a path is ``q''' = p'(s) s''' + 3 p''(s) s' s'' + p'''(s) s'^3``:
non-convex in any choice of path states. We pose it as a direct NLP in TIME:

- every cubic piece ``k`` of the path (``s`` in ``[knot_k, knot_k+1]``) is traversed in ``m_k``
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
warm-started from the certified no-jerk law, which fixes the shape of the solution.

Solver: with collocated rows and no torque, a banded interior point by default
(:mod:`.jerk_ipm`: nothing built per size, Newton steps by a banded Cholesky); otherwise, and
when it fails, fatrop (:mod:`.jerk_fatrop`: the same NLP in stage order, Newton steps by a
Riccati recursion), IPOPT as the fallback when fatrop fails (and on request). fatrop meets the
node equations only to its tolerance, so its answer goes through :func:`exact_law` (the
nearest law with the same durations that meets them exactly: one sparse linear solve) before
the certificate sees it.

The certificate is independent of the formulation: after each solve the composed motion's
exact peaks are compared with the limits, any excess is backed off by its measured ratio and
the law corrected, at most ``resolves`` times: at rest at both ends (collocated rows, no
torque) by LP steps on the linearized NLP (:mod:`.jerk_lp`, ``resolve="lp"``), otherwise, or
when no LP step helps, by the NLP re-solved (warm); if an excess remains and the path is at
rest at both ends, the whole law is slowed down by the exact factor that certifies it; with a
moving end, a collocated law still not certified gets one solve with Bernstein rows.

Each round returns a :class:`.jerk_nlp.Round`; :func:`solve_jerk` folds them into its
``info`` record (:func:`.jerk_nlp.record`). The measurements behind the constants are in
docs/path_timing.md.
"""

from __future__ import annotations

import time

import numpy as np

from ...trajectory import Trajectory
from ...verify import Limits
from .cases import GeometricPath
from .exact import compose, stretch, stretch_factor
from .jerk_lp import lp_round
from .jerk_nlp import NlpState, Problem, _solver, nlp_round, record, solver_words
from .topp import backoff, const_accel_law

RESCUE_WALL_S = 10.0  # wall-time cap of the Bernstein rescue solve (IPOPT), s
BACKENDS = ("ipm", "fatrop", "ipopt")
RESOLVES = ("lp", "nlp")
CERTIFIED = 1 + 1e-9  # a worst ratio up to this is within the limits
# The banded IPM's stopping rule when LP steps follow it (jerk_ipm.solve_ipm's arguments): the
# gap, the violation and the objective's change to 1e-4 (the default 1e-5; the default stall
# rule). Why: the LP steps (exchange rows at the exact peaks) and the exact repair finish the law
# anyway; with 7 time pieces per path piece the IPM spent 0-36 % of its iterations (median ~20 %)
# going from 1e-4 to 1e-5, for laws within +-0.1 % (docs/path_timing.md, session 7). 1e-3 saved
# another 2-24 % of the time end to end but broke issue 28's round-off item: a 20-waypoint bench path's law moved
# by 0.54 % under a 1e-12 perturbation of the path (another local optimum), within 0.03 % at 1e-4.
# The violation alone to 1e-3 (session 9): the last iterations had the gap and the objective
# settled and waited for the rows' violation (max over rows, relative to the bound) to go from
# ~2e-4 to 1e-4 -- what the exact repair, the exchange rows and the slow-down fix anyway. On 30
# bench paths of seeds 17, 5 and 11 (10-100 waypoints): 10 % fewer IPM iterations, 0.971x the
# time end to end (median; 0.81-0.97x at 100 waypoints), laws within -6.2e-4 .. +4.6e-4
IPM_BEFORE_LP = {"gap_tol": 1e-4, "viol_tol": 1e-3, "obj_tol": 1e-4}


def initial_guess(grid: np.ndarray, sd: np.ndarray, knots: np.ndarray, m):
    """Node times/states from the no-jerk law, with ``m`` (an int, or one per path piece) equal
    time pieces per path piece."""
    breaks, law = const_accel_law(grid, sd)
    # times at which s(t) passes each knot (the knots are grid points)
    tk = breaks[np.searchsorted(grid, knots).clip(0, grid.size - 1)]
    ms = np.broadcast_to(np.asarray(m), (knots.size - 1,))
    times = np.concatenate([np.linspace(a, b, mk + 1)[:-1] for a, b, mk in zip(tk[:-1], tk[1:], ms)]
                           + [[tk[-1]]])
    # the law's state at every node time (its piece by a search over the breaks)
    i = np.clip(np.searchsorted(breaks, times, side="right") - 1, 0, law.shape[0] - 1)
    tau, c = times - breaks[i], law[i]
    X = np.stack([c[:, 0] + c[:, 1] * tau + c[:, 2] * tau**2, c[:, 1] + 2 * c[:, 2] * tau, 2 * c[:, 2]], axis=1)
    X[0, 2] = X[-1, 2] = 0.0
    return np.diff(times), X


def solve_jerk(path: GeometricPath, lim: Limits, sd0: float, sd1: float, m,
               warm: tuple[np.ndarray, np.ndarray], resolves: int,
               names: tuple[str, ...] = (), torque=None,
               backend: str | None = None, rows: str = "collocation", options: dict | None = None,
               time_limit_s: float | None = None, resolve: str = "lp",
               fallback: bool = True) -> tuple[Trajectory | None, dict]:
    """The jerk-limited law; ``warm`` = (grid, sd) of the certified no-jerk law.

    Parameters
    ----------
    path : GeometricPath
    lim : Limits
        Velocity, acceleration and jerk limits, shape ``(n,)`` each.
    sd0, sd1 : float
        Path speed ``s'`` at the start and the end.
    m : int or array of int
        Time pieces per path piece (one number for all, or one per path piece).
    resolves : int
        Back-off re-solves at most.
    warm : (ndarray, ndarray)
        ``(grid, sd)`` of the certified no-jerk law (the initial guess).
    names : tuple of str
        Joint names of the trajectory.
    torque : (model, tmax, resolution_s), optional
        ``|tau| <= tmax`` at the collocation points, checked after each solve by the sampled
        torque check and backed off like the other limits (see :func:`_slow_down`).
    backend : {"ipm", "fatrop", "ipopt"}, optional
        The NLP solver (default ipm, :mod:`.jerk_ipm`, for collocated rows without torque or
        ``options``, at rest at both ends; fatrop otherwise); a failure is retried by the next of ipm, fatrop, IPOPT
        from the same point (``info["fallback"]``).
    rows : {"collocation", "bernstein"}
        Limits at collocation points, then back-off re-solves and the exact slow-down; or
        velocity, acceleration and jerk bounded on the Bernstein coefficients of each piece
        (by construction, one solve). A collocation result that is still not certified and
        cannot be slowed down (a moving end) gets one Bernstein solve from it
        (``info["bernstein_rescue"]``), kept only if it certifies.
    options : dict, optional
        The case's ``solver_options`` (:func:`backend_options`).
    time_limit_s : float, optional
        No new solve starts once it has passed (IPOPT also gets it as ``max_wall_time``; a
        fatrop solve cannot be interrupted); ``info["time_limit"]`` says what was skipped.
    resolve : {"lp", "nlp"}
        How a back-off re-solve is done where the exact slow-down finishes the job (rest to
        rest, collocated rows, no torque): LP steps on the linearized NLP (:mod:`.jerk_lp`,
        about a third of the NLP re-solve's time), or the NLP re-solved. Elsewhere: the NLP.
    fallback : bool
        False: no fallback after the first solver (the planner's first try on fine time
        pieces, :func:`.planner._jerk_law`, which falls back to coarser pieces itself).

    Returns
    -------
    trajectory : Trajectory or None
    info : dict
        Rounds, solver, iterations, statuses, back-off factors, ``s_law`` and timings.
    """
    t0 = time.perf_counter()
    backend = "ipm" if backend is None else backend
    if backend not in BACKENDS or resolve not in RESOLVES:
        raise ValueError(f"backend must be one of {BACKENDS} and resolve one of {RESOLVES}")
    if backend == "ipm" and not uses_ipm(rows, torque, options, sd0, sd1):
        # the banded IPM: collocated rows without torque, at rest (there its one solve is
        # followed by LP steps; with a moving end the warm re-solves and the Bernstein rescue
        # are fatrop's, and the IPM did not win there: docs/path_timing.md)
        backend = "fatrop"
    prob, xk = _problem(path, lim, sd0, sd1, m, warm, names, torque)
    user = {b: backend_options(b, options, time_limit_s, backend) for b in BACKENDS}
    lp = resolve == "lp" and rows == "collocation" and torque is None and sd0 == sd1 == 0
    # Bernstein rows need no re-solve for v, a, j; torque (collocated, sampled) still may
    n_rounds = resolves + 1 if rows == "collocation" or torque is not None else 1
    if backend == "ipm" and lp and n_rounds > 1:  # LP steps polish what the IPM leaves
        user["ipm"] = tuple(sorted(IPM_BEFORE_LP.items()))
    tb = time.perf_counter()
    try:
        _solver(prob.n, prob.P, D=prob.D, dyn=prob.dyn, backend=backend, rows=rows,
                user=user[backend])
    except RuntimeError as e:  # an option the solver rejects at construction
        return None, {"rounds": 0, "ipopt_iterations": 0, "nlp_solver": backend, "rows": rows,
                      "ipopt_status": solver_words(e), "compute_s": time.perf_counter() - t0,
                      "option_error": True}
    info: dict = {"pieces": prob.P, "rounds": 0, "ipopt_iterations": 0,
                  "build_s": time.perf_counter() - tb, "rows": rows}
    last_solver = "ipopt" if fallback else backend
    last, factors, info = _rounds(prob, rows, n_rounds, xk, NlpState(backend, user, last=last_solver), lp,
                                  (t0, time_limit_s), info)
    if last is None and rows == "bernstein" and "time_limit" not in info and (
            time_limit_s is None or time.perf_counter() - t0 < time_limit_s):
        # the Bernstein NLP failed: the collocated law, certified exactly like every law (the
        # Bernstein rows' guarantee is the certificate's anyway); said in the record
        left = None if time_limit_s is None else time_limit_s - (time.perf_counter() - t0)
        traj, cinfo = solve_jerk(path, lim, sd0, sd1, m, warm, resolves, names, torque, backend,
                                 "collocation", options, left, resolve)
        why = f"{info.get('nlp_solver', '')} {info.get('ipopt_status', '')}".strip()
        cinfo["bernstein_fallback"] = f"the NLP with Bernstein rows failed ({why}): collocated rows instead"
        cinfo["compute_s"] = time.perf_counter() - t0
        return traj, cinfo
    traj = last.traj if last is not None else None
    if traj is not None and info["worst_ratio"] > CERTIFIED and sd0 == 0 and sd1 == 0:
        traj, info = _slow_down(prob, traj, last.ratios, info)
    if (traj is not None and rows == "collocation" and info["worst_ratio"] > CERTIFIED
            and "time_stretch" not in info and "time_limit" not in info):
        traj, info = _rescue(prob, last.x, traj, factors, NlpState(backend, user, last=last_solver), info,
                             time_limit_s)
    info["compute_s"] = time.perf_counter() - t0
    info["backoff"] = {k: float(f.min()) for k, f in
                       zip(("velocity", "acceleration", "jerk", "torque"), factors)}
    return traj, info


def uses_ipm(rows: str, torque, options, sd0: float, sd1: float) -> bool:
    """Whether the banded IPM (:mod:`.jerk_ipm`) can solve the law: collocated rows, no torque
    rows, no ``solver_options``, at rest at both ends (elsewhere the default backend is fatrop)."""
    return rows == "collocation" and torque is None and not options and sd0 == 0 and sd1 == 0


def _problem(path: GeometricPath, lim: Limits, sd0: float, sd1: float, m,
             warm: tuple, names, torque) -> tuple[Problem, np.ndarray]:
    """The :class:`.jerk_nlp.Problem` of a path and the initial guess ``x`` (layout there):
    the knots pinned, the boundary speeds, zero path acceleration at the ends."""
    knots, C = path.knots, path.ascending()  # C (K, n, D)
    K, n, D = C.shape
    ms = np.broadcast_to(np.asarray(m), (K,))
    P = int(ms.sum())
    seg = np.repeat(np.arange(K), ms)
    h0, X0 = initial_guess(warm[0], warm[1], knots, m)
    cs = np.transpose(C[seg], (1, 0, 2)).reshape(n, D * P)  # block k: piece k
    par = np.concatenate([cs.ravel(order="F"), knots[seg], 1.0 / np.diff(knots)[seg]])
    inf = np.inf
    lbx = np.concatenate([np.full(P, 1e-6), np.full(P + 1, 0.0), np.zeros(P + 1),
                          np.full(P + 1, -inf), np.full(P, -inf)])
    ubx = np.concatenate([np.full(P, inf), np.full(P + 1, 1.0), np.full(P + 1, inf),
                          np.full(P + 1, inf), np.full(P, inf)])
    s_idx = P + np.concatenate([[0], np.cumsum(ms)])
    lbx[s_idx] = ubx[s_idx] = knots
    v_idx, a_idx = 2 * P + 1, 3 * P + 2
    lbx[v_idx] = ubx[v_idx] = sd0
    lbx[v_idx + P] = ubx[v_idx + P] = sd1
    lbx[a_idx] = ubx[a_idx] = 0.0
    lbx[a_idx + P] = ubx[a_idx + P] = 0.0
    xk = np.concatenate([h0, X0[:, 0], X0[:, 1], X0[:, 2], np.diff(X0[:, 2]) / h0])
    lims = (lim.velocity, lim.acceleration, lim.jerk) + (() if torque is None else (torque[1],))
    dyn = None if torque is None else torque[0]
    return Problem(n, P, D, dyn, par, lbx, ubx, lims, torque, path, seg, names), xk


def _rounds(prob: Problem, rows: str, n_rounds: int, xk: np.ndarray, state: NlpState,
            lp: bool, clock: tuple, info: dict):
    """The first solve and the back-off re-solves: ``(last good round or None, factors,
    info)``. ``factors``: per limit, the back-off per piece and joint, shape ``(P, n)``;
    ``clock``: ``(start, time_limit_s or None)``; ``lp``: re-solve by LP steps first."""
    factors = [np.ones((prob.P, prob.n)) for _ in prob.lims]
    last = None
    for rnd in range(n_rounds):
        if rnd and clock[1] is not None and time.perf_counter() - clock[0] > clock[1]:
            info = {**info, "time_limit": f"time limit of {clock[1]:g} s reached after {rnd} "
                    "solve(s): re-solves skipped"}
            break
        info = {**info, "rounds": rnd + 1}
        res = lp_round(prob, last.x, last.traj, last.ratios, factors) if rnd and lp else None
        if res is not None:
            info = record(info, res)
        used = "lp" if res is not None and res.ok else "nlp"
        info = {**info, "round_solvers": [*info.get("round_solvers", []), used]}
        if used == "nlp":  # the first solve, or no LP step was kept: the NLP
            res, state = nlp_round(prob, rows, rnd, xk if last is None else last.x, factors,
                                   state, rnd + 1)
            info = record(info, res)
        if not res.ok:
            break
        last = res
        if res.worst_ratio <= CERTIFIED:
            break
        factors = [f * backoff(r) for f, r in zip(factors, res.ratios)]
    return last, factors, info


def _slow_down(prob: Problem, traj: Trajectory, ratios: list, info: dict):
    """The whole law slowed down by the exact factor that certifies it: ``(trajectory,
    info)``; refused (the law kept, ``stretch_refused`` said) if torque still exceeds.

    Why: with the path at rest at both ends, slowing the whole law down by lam scales v, a, j
    by 1/lam, 1/lam^2, 1/lam^3 -- exactly, so the measured ratios give the smallest lam that
    certifies, at a known duration cost (no further solve). Torque does not scale as a whole:
    ``tau = tau_dyn + g(q)``, and only the velocity/acceleration part ``tau_dyn`` scales by
    1/lam^2 (the models have no friction). So the torque is checked on the stretched law's
    samples, and where it still exceeds, lam grows by the factor those samples ask,
    ``max(tau_dyn / (limit - g))`` on the binding side (:func:`_torque_lam`), at most
    ``TORQUE_STRETCHES`` times (the samples move with the stretch: each pass checks anew); it is
    refused where gravity alone reaches the limit.
    """
    lam = stretch_factor(ratios) * (1 + 1e-9)
    tq = prob.torque
    for _ in range(TORQUE_STRETCHES + 1):
        breaks, law = stretch(*info["s_law"], lam)
        st = compose(prob.path.ascending(), prob.path.knots, prob.seg, law, breaks, prob.names)
        tr, more = (0.0, None) if tq is None else _torque_lam(tq, st)
        if tr <= CERTIFIED:
            return st, {**info, "s_law": (breaks, law), "time_stretch": float(lam)}
        if more is None:
            break
        lam *= more * (1 + 1e-6)
    return traj, {**info, "stretch_refused": f"torque ratio {tr:.6g} after the slow-down"}


TORQUE_STRETCHES = 3  # extra slow-downs for torque (each on the samples of the previous one)


def _torque_lam(tq: tuple, traj: Trajectory) -> tuple[float, float | None]:
    """``(sampled torque ratio, the slow-down factor >= 1 its samples ask, or None when
    gravity alone reaches a limit)``: ``tq`` = (model, limits (n,), resolution)."""
    from ...certification import sample_motion

    model, lim, res = tq
    _, q, qd, qdd, _ = sample_motion(traj, res)
    tau = model.rne(q, qd, qdd)
    ratio = float((np.abs(tau) / lim[None, :]).max())
    if ratio <= CERTIFIED:
        return ratio, 1.0
    g = model.rne(q, np.zeros_like(qd), np.zeros_like(qdd))
    if np.any(np.abs(g) >= lim[None, :]):  # no slow-down brings the torque below gravity's
        return ratio, None
    dyn = tau - g
    room = np.where(dyn > 0, lim[None, :] - g, lim[None, :] + g)  # to the side dyn points at
    return ratio, float(np.sqrt(max(1.0, float((np.abs(dyn) / room).max()))))


def _rescue(prob: Problem, x: np.ndarray, traj: Trajectory, factors: list, state: NlpState,
            info: dict, time_limit_s: float | None):
    """One solve with Bernstein rows from the collocated law ``x``: ``(trajectory, info)``,
    the rescue's if it certifies, else the collocated law with its record unchanged (and
    ``bernstein_rescue`` saying why).

    Why: with a moving end the slow-down would change the end speeds, and the back-off
    re-solves can leave an excess between collocation points. Bernstein rows hold by
    construction; the solve starts from the collocation law, limits as given (v, a, j factors
    reset; torque keeps its back-off). Its IPOPT fallback is capped at :data:`RESCUE_WALL_S`
    (the start violates the new rows and a restoration phase may not return).
    """
    rf = [np.ones((prob.P, prob.n)) for _ in range(3)] + factors[3:]
    cap = RESCUE_WALL_S if time_limit_s is None else min(RESCUE_WALL_S, time_limit_s)
    capped = tuple(sorted({**dict(state.user["ipopt"]), "ipopt.max_wall_time": cap}.items()))
    res, _ = nlp_round(prob, "bernstein", 0, x, rf, NlpState(state.backend.replace("ipm", "fatrop"),
                                                              {**state.user, "ipopt": capped}),
                       info["rounds"])
    if res.ok and res.worst_ratio <= CERTIFIED:
        return res.traj, {**record(info, res), "bernstein_rescue": "certified"}
    why = "failed" if not res.ok else f"not certified either (worst ratio {res.worst_ratio:.6g})"
    return traj, {**info, "bernstein_rescue": why}


def backend_options(backend: str, options: dict | None, time_limit_s: float | None,
                    chosen: str) -> tuple:
    """The case's ``solver_options`` for ``backend`` in CasADi's form, as sorted pairs.

    A plain name is an option of the ``chosen`` backend (``max_iter`` -> ``fatrop.max_iter``
    when fatrop is chosen); ``fatrop.x`` / ``ipopt.x`` go to that backend only (e.g.
    ``ipopt.max_iter`` for the IPOPT fallback); CasADi's own options (``expand``, ...) go to
    both. ``time_limit_s`` becomes IPOPT's ``max_wall_time`` (fatrop has no such option).
    A solver's print level is one of its options (``print_level: 5``).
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
