"""HiGHS's dual simplex for the LP steps of :mod:`.jerk_lp`, called directly, started from the
previous step's basis.

:func:`highs_lp` sets the model and options up exactly as scipy's ``linprog(method="highs-ds",
options={"presolve": False, "simplex_dual_edge_weight_strategy": "devex"})`` does (the same
``x`` to the bit for a cold start, tests/test_path_jerk_speed.py) through scipy's own HiGHS module, without linprog's checks and
its wrapper's Python work (~1.3 ms of a ~5.7 ms LP at 10 waypoints, ~2.5 of ~21 ms at 40;
docs/path_timing.md, issue 28, session 5). The module is scipy's private one: any error
(another scipy) makes the caller use linprog itself.

Why a warm start (:class:`Basis`): the LPs of one round differ little -- the same columns, the
rows near their bounds at a new linearization point, a few more exchange rows, a smaller trust
region -- yet each cold dual simplex took ~800 iterations at 40 waypoints with 6 time pieces
per path piece (~38 ms, 3/4 of the round). Each row carries a key (:func:`row_keys`); the next
LP starts from the last optimal basis, mapped by key: a column keeps its status, a row seen
before keeps its own and its slack's, a new row starts with its logical basic and its slack at
zero. The count of basic variables can then be off, so the basis is marked ALIEN and HiGHS
completes it (its crash repairs the rank) before the simplex starts. The optimum is the same
LP's optimum; where the LP has several, the vertex can differ from a cold start's (measured on
the bench paths: laws equal to 6 digits; docs/path_timing.md, session 6).
"""

from __future__ import annotations

import numpy as np

# The dual simplex's pricing: devex (1), not HiGHS's default choice (-1, steepest edge here).
# Measured on the first three seed-17 bench paths of 10 / 20 / 40 waypoints (6 time pieces per
# path piece, session 7): the same laws to 7 digits, 3-10 % less time end to end at 20-40
# waypoints (e.g. 40 wp 217.9 -> 210.9, 217.4 -> 203.5, 175.0 -> 166.7 ms); Dantzig's (0) about the
# same. A crash start of each round's first LP (rows within 1e-3 / 1e-4 of their bound
# nonbasic) halved its iterations but not its time, and HiGHS refused it on 1 of 4 paths.
EDGE_WEIGHT = 1
EXCHANGE_KEY = 10**12  # exchange rows' keys start here (collocated rows: +-(index + 1))


def row_keys(keep_up: np.ndarray, keep_dn: np.ndarray, pts=None) -> np.ndarray:
    """A key per inequality row of an LP step, in its row order: ``i + 1`` for the collocated
    row ``i`` (piece-major index) near its upper bound, ``-(i + 1)`` near its lower one, and
    above :data:`EXCHANGE_KEY` one per exchange point (piece, fraction to 1e-4, joint, order)."""
    keys = [keep_up.astype(np.int64) + 1, -(keep_dn.astype(np.int64) + 1)]
    if pts is not None and pts[0].size:
        k, th, i, q = (np.asarray(x) for x in pts[:4])
        keys.append(EXCHANGE_KEY + ((k.astype(np.int64) * 10001 + np.round(th * 1e4).astype(np.int64))
                                    * 64 + i.astype(np.int64)) * 4 + q.astype(np.int64))
    return np.concatenate(keys)


class Basis:
    """The last optimal basis of one round's LPs (HiGHS's status codes as small ints) and the
    keys of its inequality rows (empty until the first LP has been solved)."""

    def __init__(self) -> None:
        self.keys: np.ndarray | None = None
        self.cols = np.zeros(0, np.int8)
        self.rows = np.zeros(0, np.int8)
        self.iterations = 0  # simplex iterations of the round's LPs so far

    def start(self, h, keys: np.ndarray, n_struct: int):
        """The basis to start an LP with inequality rows ``keys`` from, or None (no LP yet). A
        key seen more than once in the last LP maps to its last row (as a dict would)."""
        if self.keys is None or self.cols.size < n_struct:
            return None
        old = self.keys.size
        order = np.argsort(self.keys, kind="stable")
        sk = self.keys[order]
        pos = np.searchsorted(sk, keys, side="right") - 1
        found = (pos >= 0) & (sk[np.maximum(pos, 0)] == keys)
        at = order[np.maximum(pos, 0)]
        rows = np.where(found, self.rows[at], int(h.HighsBasisStatus.kBasic))
        slacks = np.where(found, self.cols[n_struct + at], int(h.HighsBasisStatus.kLower))
        enum = [h.HighsBasisStatus(v) for v in range(5)]
        b = h.HighsBasis()
        b.col_status = [enum[v] for v in np.concatenate([self.cols[:n_struct], slacks]).tolist()]
        # (then the node equations' rows, the same every LP)
        b.row_status = [enum[v] for v in np.concatenate([rows, self.rows[old:]]).tolist()]
        b.alien, b.valid = True, True
        return b

    def keep(self, solver, keys: np.ndarray, model: tuple, sol) -> None:
        """The optimal basis of ``solver`` (its ``model`` as passed, ``sol`` its solution).

        The statuses are not read from ``getBasis()`` (a list of enum objects: ~0.4 us each
        to convert, ~4 ms per LP at 100 waypoints) but rebuilt from the basic variables and
        the solution, as HiGHS reports them: basic; a nonbasic at its lower or upper bound (the
        nearer); free and nonbasic at zero; a fixed one at lower unless its dual is negative
        (a row's: positive; HiGHS's row duals have the other sign). Measured equal to
        ``getBasis()`` on every LP of the nine seed-17 bench paths of 10 / 40 / 100 waypoints
        (tests/test_path_jerk_speed.py checks it on a bench path)."""
        _, idx = solver.getBasicVariables()
        self.keys = keys
        self.cols = _statuses(np.asarray(sol.col_value), model[7], model[8], np.asarray(sol.col_dual), 1.0)
        self.rows = _statuses(np.asarray(sol.row_value), model[9], model[10], np.asarray(sol.row_dual), -1.0)
        idx = np.asarray(idx)
        self.cols[idx[idx >= 0]] = BASIC
        self.rows[-idx[idx < 0] - 1] = BASIC
        self.iterations += int(solver.getInfo().simplex_iteration_count)


LOWER, BASIC, UPPER, ZERO = 0, 1, 2, 3  # HiGHS's HighsBasisStatus codes


def _statuses(v: np.ndarray, lo: np.ndarray, up: np.ndarray, dual: np.ndarray, sign: float) -> np.ndarray:
    """Nonbasic statuses of values ``v`` within ``[lo, up]`` (HiGHS's infinity for +-inf):
    :meth:`Basis.keep`'s rule, before the basic ones are set."""
    from scipy.optimize._highspy import _core as h

    inf = h.kHighsInf
    out = np.where(np.abs(v - lo) <= np.abs(v - up), LOWER, UPPER).astype(np.int8)
    out[(lo <= -inf) & (up < inf)] = UPPER
    out[(up >= inf) & (lo > -inf)] = LOWER
    out[(lo <= -inf) & (up >= inf)] = ZERO
    fixed = lo == up
    out[fixed] = np.where(sign * dual[fixed] < 0, UPPER, LOWER)
    return out


def highs_lp(c, A_ub, b_ub, A_eq, b_eq, bounds, basis: Basis | None = None, keys=None,
             n_struct: int = 0):
    """``x`` of ``min c x`` s.t. ``A_ub x <= b_ub``, ``A_eq x = b_eq``, ``bounds`` (n, 2), or None
    when HiGHS finds no optimum (module docstring). With ``basis`` (and the inequality rows'
    ``keys``; the first ``n_struct`` columns are the same in every LP of the round), the solve
    starts from the basis of the round's last LP, and its own optimal basis is kept there."""
    import scipy.sparse as sps
    from scipy.optimize._highspy import _core as h

    def finite(v):  # HiGHS's infinity for +-inf, as linprog does
        v = np.array(v, dtype=float)
        big = np.isinf(v)
        v[big] = np.sign(v[big]) * h.kHighsInf
        return v

    # as linprog: coo copies of both blocks, stacked, one column-wise matrix
    A = sps.csc_array(sps.vstack((sps.coo_array(A_ub, dtype=float, copy=True),
                                  sps.coo_array(A_eq, dtype=float, copy=True))))
    m, n = A.shape
    model = (n, m, A.nnz, int(h.MatrixFormat.kColwise), int(h.ObjSense.kMinimize), 0.0,
             np.ascontiguousarray(c, float), finite(bounds[:, 0]), finite(bounds[:, 1]),
             finite(np.concatenate([np.full(np.size(b_ub), -np.inf), b_eq])), finite(np.concatenate([b_ub, b_eq])),
             A.indptr[:-1].astype(np.int32), A.indices.astype(np.int32), A.data.astype(float), np.zeros(n, np.int32))
    opts = h.HighsOptions()
    opts.presolve, opts.log_to_console, opts.output_flag = "off", False, False
    opts.highs_debug_level = h.HighsDebugLevel.kHighsDebugLevelNone
    opts.simplex_strategy = h.simplex_constants.SimplexStrategy.kSimplexStrategyDual
    opts.simplex_dual_edge_weight_strategy = EDGE_WEIGHT
    solver = h._Highs()
    # (the model as arrays: HiGHS copies them in C++; the HighsLp fields took a Python-level
    # conversion per element, ~2 ms per LP at 40 waypoints)
    for step in (lambda: solver.passOptions(opts), lambda: solver.passModel(*model)):
        if step() == h.HighsStatus.kError:
            return None
    start = None if basis is None else basis.start(h, keys, n_struct)
    if start is not None and solver.setBasis(start) == h.HighsStatus.kError:
        solver.clearSolver()  # (a basis HiGHS refuses: the cold start)
    if solver.run() == h.HighsStatus.kError or solver.getModelStatus() != h.HighsModelStatus.kOptimal:
        return None
    sol = solver.getSolution()
    if basis is not None:
        basis.keep(solver, keys, model, sol)
    return np.array(sol.col_value)
