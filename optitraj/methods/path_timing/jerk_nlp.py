"""One round of the jerk-limited NLP (:mod:`.jerk`): the solver, one solve, the exact repair.

A round solves the NLP with the limits times per-piece factors (fatrop, IPOPT from the same
point when fatrop fails), repairs the node equations exactly (:func:`.exact.exact_law`) and
measures the composed motion's exact peaks. It returns a :class:`Round` (what it found and
what it cost) and the :class:`NlpState` the next round starts from; :func:`record` folds a
round into :func:`.jerk.solve_jerk`'s ``info`` record (a new dict: nothing is mutated).

Variable layout (shared with :mod:`.jerk_lp`): ``x = [h (P), s (P+1), s' (P+1), s'' (P+1),
s''' (P)]`` for ``P`` time pieces.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from .dynamics import piece_torque_peaks
from .exact import exact_law, law_to_trajectory, piece_peaks
from .jerk_rows import TAU, TAU_SPEED, TAU_STATE, _rows_function, row_bounds, row_counts

# Why these fatrop options: 1e-4 is tolerance enough (exact_law, the exact peaks and the
# back-off/stretch follow; at 1e-8 it stalled on converged laws); mu_init 1e-3 keeps it near the
# warm start, 1e-2 with torque rows (certifies the PUMA560 torque case); re-solves start at
# the answer, so a small mu and bound push keep them there (measurements: docs/path_timing.md).
FATROP_OPTS: dict = {"fatrop.max_iter": 600, "fatrop.tolerance": 1e-4, "fatrop.mu_init": 1e-3}
FATROP_TORQUE: dict = {"fatrop.mu_init": 1e-2}
FATROP_WARM: dict = {"fatrop.mu_init": 1e-5, "fatrop.bound_push": 1e-8, "fatrop.bound_frac": 1e-8}
BERNSTEIN_MARGIN = 1 - 1e-6  # Bernstein rows: limits times this (see _bounds)

_SOLVERS: dict = {}
NEXT = {"ipm": "fatrop", "fatrop": "ipopt"}  # the fallback chain of a failed round
PATH_SOLVERS = 4  # at most this many solvers bound to one path's torque fit (see _solver)


def _solver(n: int, P: int, warm: bool = False, D: int = 4, dyn=None, backend: str = "ipopt",
            rows: str = "collocation", user: tuple = ()):
    """The NLP solver for ``n`` joints and ``P`` time pieces (path data are parameters).

    ``backend``: ``"fatrop"`` (:class:`.jerk_fatrop.StageSolver`) or ``"ipopt"``; both take
    the same layout of variables and rows. Why cached by size: building and expanding the NLP
    costs about as much as a solve; a path of the same size (replanning, a benchmark family)
    reuses it. At most 16 are kept. ``user``: the case's own options for this backend,
    (name, value) pairs in CasADi's form (``fatrop.*``/``ipopt.*``), applied over ours.
    """
    if backend == "ipm":  # nothing to build per size (jerk_ipm: compiled rows, banded Cholesky)
        from .jerk_ipm import IpmSolver

        return IpmSolver(n, P, D, dict(user))  # (user: solve_ipm's keyword arguments)
    key = (n, P, TAU, TAU_STATE, TAU_SPEED, warm, D, tuple(sorted(FATROP_OPTS.items())),
           tuple(sorted(FATROP_WARM.items())),
           None if dyn is None else (dyn.name, dyn.armature.tobytes()), backend, rows,
           tuple(sorted(FATROP_TORQUE.items())), user)
    if key in _SOLVERS and not getattr(_SOLVERS[key], "broken", False):
        return _SOLVERS[key]
    _SOLVERS.pop(key, None)  # absent, or abandoned inside a solve that never returned
    if len(_SOLVERS) >= 16:
        _SOLVERS.pop(next(iter(_SOLVERS)))
    # Why fewer of one path's: a torque fit is bound to its path (PathTorqueFit, ':path:' in
    # its name) and its solvers hold ~100 MB each (measured, UR5, 30 pieces); 16 of them
    # took a long-lived worker past 3 GB (CasADi's "Gradient generation failed")
    if dyn is not None and ":path:" in dyn.name:
        own = [k for k in _SOLVERS if k[9] is not None and ":path:" in k[9][0]]
        for k in own[:max(len(own) - PATH_SOLVERS + 1, 0)]:
            _SOLVERS.pop(k)
    if backend == "fatrop":
        from .jerk_fatrop import StageSolver

        opts = {"expand": True, "print_time": False, "fatrop.print_level": 0,
                **FATROP_OPTS, **(FATROP_TORQUE if dyn is not None else {}),
                **(FATROP_WARM if warm else {}), **dict(user)}
        _SOLVERS[key] = StageSolver(_rows_function(n, D, dyn, rows), n, P, D, opts)
    else:
        _SOLVERS[key] = _ipopt_solver(n, P, D, dyn, rows, warm, user)
    return _SOLVERS[key]


def _ipopt_solver(n: int, P: int, D: int, dyn, rows: str, warm: bool, user: tuple):
    """The NLP of the module docstring for IPOPT (``casadi.nlpsol``)."""
    import casadi as ca

    H, J = ca.MX.sym("h", P), ca.MX.sym("j", P)
    S, V, A = ca.MX.sym("s", P + 1), ca.MX.sym("v", P + 1), ca.MX.sym("a", P + 1)
    # path coefficients (n x DP, column-major), knots, 1 / piece lengths
    par = ca.MX.sym("p", D * n * P + 2 * P)
    cs = ca.reshape(par[: D * n * P], n, D * P)
    kn, w = par[D * n * P: D * n * P + P], par[D * n * P + P:]
    cols = _rows_function(n, D, dyn, rows).map(P)(H.T, S[:-1].T, V[:-1].T, A[:-1].T, J.T, kn.T,
                                                  cs, w.T)
    # exact integration of the cubic s(t) across each piece
    nodes = ca.vertcat(
        S[1:] - (S[:-1] + V[:-1] * H + A[:-1] * H**2 / 2 + J * H**3 / 6),
        V[1:] - (V[:-1] + A[:-1] * H + J * H**2 / 2),
        A[1:] - (A[:-1] + J * H))
    nlp = {"x": ca.vertcat(H, S, V, A, J), "p": par, "f": ca.sum1(H),
           "g": ca.vertcat(nodes, ca.vec(cols))}
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.max_iter": 600, "ipopt.tol": 1e-9, "ipopt.acceptable_tol": 1e-6,
            "ipopt.mu_strategy": "adaptive", "expand": True}
    if warm:  # a re-solve from the previous solution and its multipliers
        opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
                     "ipopt.warm_start_bound_push": 1e-9, "ipopt.warm_start_mult_bound_push": 1e-9,
                     "ipopt.mu_strategy": "monotone"})
    opts.update(dict(user))
    return ca.nlpsol("path_jerk", "ipopt", nlp, opts)


class Problem:
    """The data of one jerk-law problem that every round shares (read only).

    ``n`` joints, ``P`` time pieces, path pieces of ``D`` coefficients; ``par`` the NLP's
    parameters; ``lbx``/``ubx`` the variable bounds; ``lims`` the limits (v, a, j[, torque]),
    shape ``(n,)`` each; ``torque`` ``(model, tmax, resolution_s)`` or None; ``seg`` the path
    piece of every time piece.
    """

    def __init__(self, n, P, D, dyn, par, lbx, ubx, lims, torque, path, seg, names) -> None:
        self.n, self.P, self.D, self.dyn, self.par = n, P, D, dyn, par
        self.lbx, self.ubx, self.lims, self.torque = lbx, ubx, lims, torque
        self.path, self.seg, self.names = path, seg, names


@dataclass(frozen=True)
class NlpState:
    """What the next NLP round starts from: the backend (IPOPT after a fallback), IPOPT's
    multipliers of the last round, the case's options per backend."""

    backend: str
    user: dict
    mult: tuple | None = None
    last: str = "ipopt"  # the last solver of the fallback chain (the planner's first try: "ipm")


@dataclass(frozen=True)
class Round:
    """One round's answer and its cost; ``x is None`` when it failed.

    ``ratios``: per limit, peak / limit per piece and joint, shape ``(P, n)``; ``s_law``:
    ``(breaks, coefficients)`` of ``s(t)``. The other fields are what ``info`` records (None:
    not recorded by this round).
    """

    x: np.ndarray | None = None
    traj: object = None
    ratios: list | None = None
    s_law: tuple | None = None
    solve_s: float | None = None
    iterations: int | None = None
    status: str | None = None
    solver: str | None = None
    repair: float | None = None
    fallback: tuple[str, ...] = ()
    lp_steps: int = 0
    option_error: bool = False

    @property
    def ok(self) -> bool:
        return self.x is not None

    @property
    def worst_ratio(self) -> float:
        return float(max(r.max() for r in self.ratios))


def record(info: dict, r: Round) -> dict:
    """``info`` with round ``r`` folded in (a new dict; lists are extended, not shared)."""
    out = dict(info)
    if r.option_error:
        out.update(option_error=True, ipopt_status=r.status, nlp_solver=r.solver)
        return out
    if r.fallback:
        out["fallback"] = [*info.get("fallback", []), *r.fallback]
    if r.lp_steps:
        out["lp_steps"] = info.get("lp_steps", 0) + r.lp_steps
    if r.solve_s is not None:
        out["solve_s"] = [*info.get("solve_s", []), r.solve_s]
    if r.iterations is not None:
        out["ipopt_iterations"] = info.get("ipopt_iterations", 0) + r.iterations
    if r.status is not None:
        out["ipopt_status"] = r.status
    if r.solver is not None:
        out["nlp_solver"] = r.solver
    if r.repair is not None:
        out["repair"] = max(info.get("repair", 0.0), r.repair)
    if r.ok:
        out.update(s_law=r.s_law, worst_ratio=r.worst_ratio)
        out["round_ratios"] = [*info.get("round_ratios", []), [float(x.max()) for x in r.ratios]]
    return out


def measure(prob: Problem, x: np.ndarray):
    """The motion of law ``x``, its ``s(t)`` and its exact peak ratios per limit."""
    traj, s_law = law_to_trajectory(x, prob.P, prob.path, prob.seg, prob.names)
    pk = piece_peaks(traj, 3)
    if prob.torque is not None:
        pk.append(piece_torque_peaks(prob.torque[0], traj, prob.torque[2]))
    return traj, s_law, [pk[q] / prob.lims[q][None, :] for q in range(len(pk))]


def _bounds(prob: Problem, rows: str, factors: list) -> dict:
    """The NLP's bounds for limits times ``factors``: ``lbx, ubx, lbg, ubg``."""
    # Why the margin on Bernstein rows: they hold by construction, but fatrop meets them to
    # its tolerance and the exact repair moves the law by ~1e-6: without it a law can exceed
    # a limit by ~1e-9, which the certificate rightly rejects
    margin = BERNSTEIN_MARGIN if rows == "bernstein" else 1.0
    b = [prob.lims[q][None, :] * factors[q] * (margin if q < 3 else 1.0)
         for q in range(len(factors))]  # (P, n)
    lo, hi = row_bounds(b, row_counts(prob.D, prob.torque is not None, rows))
    zero = np.zeros(3 * prob.P)
    return dict(p=prob.par, lbx=prob.lbx, ubx=prob.ubx, lbg=np.concatenate([zero, lo.ravel()]),
                ubg=np.concatenate([zero, hi.ravel()]))


def nlp_round(prob: Problem, rows: str, rnd: int, xk: np.ndarray, factors: list,
              state: NlpState, label: int) -> tuple[Round, NlpState]:
    """One NLP solve with the limits times ``factors`` (per piece and joint), the exact repair
    and the exact peaks. ``rnd``: 0 for a cold solve; ``label``: the round number in the
    fallback notes. Returns the round and the state the next round starts from."""
    args = {"x0": xk, **_bounds(prob, rows, factors)}
    ts = time.perf_counter()
    backend, fallback = state.backend, []
    sol, st = _run(prob, backend, rnd, state.mult, args, rows, state.user[backend])
    if st.get("option_error"):  # the case's solver_options: reported, no fallback
        return Round(status=st["return_status"], solver=backend, option_error=True), state
    while backend in NEXT and backend != state.last and not st.get("success", False):
        # Why a fallback: fatrop's line search gives up on some paths where IPOPT's
        # restoration phase recovers; the answer is certified the same way either way
        fallback.append(f"round {label}: {backend} {st.get('return_status')}")
        backend, warm = NEXT[backend], rnd if backend == "ipm" else 0
        sol, st = _run(prob, backend, warm, None, args, rows, state.user[backend])
    state = replace(state, backend=backend, mult=(sol["lam_x"], sol["lam_g"]))
    cost = dict(solve_s=time.perf_counter() - ts, iterations=int(st.get("iter_count", 0)),
                status=st.get("return_status", ""), solver=backend, fallback=tuple(fallback))
    if not _solved(st):
        return Round(**cost), state
    x, repair, more, state = _repaired(prob, np.asarray(sol["x"]).ravel(), args, rows, state, label)
    cost.update(fallback=tuple(fallback) + more, solver=state.backend)
    if x is None:
        return Round(repair=repair, **cost), state
    traj, s_law, ratios = measure(prob, x)
    return Round(x, traj, ratios, s_law, repair=repair, **cost), state


def _repaired(prob: Problem, x: np.ndarray, args: dict, rows: str, state: NlpState, label: int):
    """``(x, repair, fallback notes, state)``: the nearest exactly continuous law for the
    same durations (one sparse linear solve: fatrop meets the node equations only to ~1e-6,
    IPOPT to ~1e-9). When that is impossible, fatrop's round is solved again by IPOPT, whose
    own law is used (``x`` None if that fails too)."""
    try:
        x, dz = exact_law(x, prob.P, prob.lbx, prob.ubx)
        return x, float(np.abs(dz).max()), (), state
    except ValueError as e:
        if state.backend not in NEXT or state.backend == state.last:
            return x, None, (), state
        state = replace(state, backend=NEXT[state.backend])
        sol, st = _run(prob, state.backend, 0, None, args, rows, state.user[state.backend])
        note = (f"round {label}: {e}",)
        return (np.asarray(sol["x"]).ravel() if _solved(st) else None), None, note, state


def _run(prob: Problem, backend: str, rnd: int, mult, args: dict, rows: str = "collocation",
         user: tuple = ()):
    """One NLP solve: (solution dict, stats). IPOPT re-solves start from the multipliers
    (of the same rows only: a Bernstein rescue after collocation rounds has other rows).
    An option the solver rejects (the case's ``solver_options``) gives ``option_error``."""
    n, P, D, dyn = prob.n, prob.P, prob.D, prob.dyn
    try:
        if backend == "ipopt" and rnd > 0 and mult is not None and mult[0] is not None \
                and mult[1].shape[0] == args["lbg"].size:
            solver = _solver(n, P, warm=True, D=D, dyn=dyn, rows=rows, user=user)
            sol = solver(**args, lam_x0=mult[0], lam_g0=mult[1])
        else:
            solver = _solver(n, P, warm=backend == "fatrop" and rnd > 0, D=D, dyn=dyn,
                             backend=backend, rows=rows, user=user)
            sol = solver(**args)
    except RuntimeError as e:
        if not user:
            raise
        return {}, {"success": False, "return_status": solver_words(e), "option_error": True}
    return sol, solver.stats()


def _solved(st: dict) -> bool:
    return bool(st.get("success", False)) or st.get("return_status") == "Solved_To_Acceptable_Level"


def solver_words(e: Exception) -> str:
    """The solver's own words from a CasADi error (its last line names the option)."""
    lines = [x.strip() for x in str(e).splitlines() if x.strip()]
    return lines[-1].split(": ", 1)[-1] if lines else type(e).__name__
