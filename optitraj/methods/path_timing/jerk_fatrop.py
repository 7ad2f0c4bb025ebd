"""The jerk-limited path-timing NLP in stage order, for fatrop (a structure-exploiting IPM).

The NLP of :mod:`.jerk` is an optimal-control problem in disguise: node states ``(s, s', s'')``,
per-piece "controls" ``(h, s''')``, the exact cubic integration as the dynamics between two
nodes, and the collocated limits as constraints of one stage each. fatrop (shipped inside the
casadi wheel, ``nlpsol("fatrop")``) is an interior-point method like IPOPT (same filter line
search and barrier update), but it solves its Newton systems by a Riccati recursion over the
stages instead of a general sparse factorization (MUMPS).

Why: profiling showed IPOPT spends ~80 % of the jerk solve inside MUMPS (10-27 ms per
iteration on 27 to 147 pieces with ~110 inequality rows each); fatrop's per-iteration cost is
linear in the stages and measured 5-10x lower on the same NLP (docs/path_timing.md).

:class:`StageSolver` takes and returns the SAME variable/constraint layout as the IPOPT
solver of :mod:`.jerk` (``x = [h, s, s', s'', s''']``, ``g = [dynamics, collocated rows]``),
so the calling code, the certificate and the back-off are shared; only the order inside the
solver differs (a fixed permutation).
"""

from __future__ import annotations

import numpy as np

from . import guard

SCALE_ROWS = True  # divide every collocated row by its bound (see StageSolver.__call__)
# Deadline of a fatrop solve (see .guard): fixed part, s, plus s per stage and iteration. Why: a
# legitimate solve takes at most max_iter iterations of ~70 us per stage (measured, 2-core
# machine); 2e-4 s per stage and iteration leaves a ~3x margin for a loaded machine, plus 2 s
# for small problems.
DEADLINE = (2.0, 2e-4)


class StageSolver:
    """fatrop on the stage-ordered NLP; called like a casadi nlpsol in :mod:`.jerk`'s layout.

    Parameters
    ----------
    piece : casadi Function
        ``(h, s0, v0, a0, j, knot, coeffs, 1 / piece length) -> collocated rows`` of one piece (:func:`.jerk_rows._piece_function`).
    n, P, D : int
        Joints, time pieces, path coefficients per piece.
    opts : dict
        nlpsol options (``fatrop.*`` among them).
    """

    def __init__(self, piece, n: int, P: int, D: int, opts: dict) -> None:
        import casadi as ca

        self.P = P
        nrow = piece.size1_out(0)
        npar = D * n * P + 2 * P
        par = ca.MX.sym("p", npar + nrow * P)  # path data, then one scale per collocated row
        cs = ca.reshape(par[: D * n * P], n, D * P)
        kn, wd = par[D * n * P: D * n * P + P], par[D * n * P + P: npar]
        scale = ca.reshape(par[npar:], nrow, P)
        X = [ca.MX.sym(f"x{k}", 3) for k in range(P + 1)]  # (s, s', s'') at node k
        U = [ca.MX.sym(f"u{k}", 2) for k in range(P)]  # (h, s''') on piece k
        w, g, eq = [], [], []
        for k in range(P):
            s, v, a = X[k][0], X[k][1], X[k][2]
            h, j = U[k][0], U[k][1]
            w += [X[k], U[k]]
            # Why the gap-closing rows first and in the form x_{k+1} - F(x_k, u_k): fatrop's
            # automatic structure detection reads the stages from exactly this pattern
            g.append(X[k + 1] - ca.vertcat(s + v * h + a * h**2 / 2 + j * h**3 / 6,
                                           v + a * h + j * h**2 / 2, a + j * h))
            g.append(piece(h, s, v, a, j, kn[k], cs[:, D * k: D * (k + 1)], wd[k]) / scale[:, k])
            eq += [True] * 3 + [False] * nrow
        w.append(X[P])
        nlp = {"x": ca.vertcat(*w), "p": par, "f": sum(u[0] for u in U), "g": ca.vertcat(*g)}
        self._solver = ca.nlpsol("path_jerk_fatrop", "fatrop", nlp,
                                 {"structure_detection": "auto", "equality": eq, **opts})
        self._iter_stages = P * float(opts.get("fatrop.max_iter", 1000))
        self._stats: dict = {}
        self.broken = False
        # permutations: stage order position -> index in the jerk.py layout
        k = np.arange(P)
        ix = np.empty(5 * P + 3, dtype=int)
        ix[5 * k], ix[5 * k + 1], ix[5 * k + 2] = P + k, 2 * P + 1 + k, 3 * P + 2 + k
        ix[5 * k + 3], ix[5 * k + 4] = k, 4 * P + 3 + k
        ix[5 * P:] = [2 * P, 3 * P + 1, 4 * P + 2]
        self._ix = ix
        st = 3 + nrow
        ig = np.empty(st * P, dtype=int)
        for r in range(3):
            ig[st * k + r] = r * P + k
        ig[(st * k)[:, None] + 3 + np.arange(nrow)] = 3 * P + nrow * k[:, None] + np.arange(nrow)
        self._ig = ig

    def __call__(self, x0, p, lbx, ubx, lbg, ubg, **_ignored) -> dict:
        """Solve; arrays in :mod:`.jerk`'s layout; multipliers (warm start) are not used."""
        ix, ig = self._ix, self._ig
        lo, hi = np.asarray(lbg, float), np.asarray(ubg, float)
        # Why scaled rows: fatrop has no automatic NLP scaling (IPOPT's gradient-based one);
        # rows divided by their own bound are O(1) for velocity, acceleration, jerk and torque
        # alike (a fixed scale per row, passed as a parameter: the built NLP is reused)
        big = np.fmax(np.where(np.isfinite(lo), np.abs(lo), 0.0), np.where(np.isfinite(hi), np.abs(hi), 0.0))
        sc = np.where((big > 0) & SCALE_ROWS, big, 1.0)
        sc[: 3 * self.P] = 1.0
        args = dict(x0=np.asarray(x0, float)[ix], p=np.concatenate([np.ravel(p), sc[3 * self.P:]]),
                    lbx=np.asarray(lbx, float)[ix], ubx=np.asarray(ubx, float)[ix],
                    lbg=(lo / sc)[ig], ubg=(hi / sc)[ig])

        def solve():
            sol = self._solver(**args)
            return np.asarray(sol["x"]).ravel(), dict(self._solver.stats())

        x = np.asarray(x0, float).copy()
        try:
            xs, self._stats = guard.call_with_timeout(solve, self.timeout_s)
        except guard.NoAnswer as e:  # reported as a failure: the caller falls back to IPOPT
            self.broken = True  # its thread may still be inside this solver: never reuse it
            self._stats = {"success": False, "return_status": f"fatrop: {e}", "iter_count": 0}
            return {"x": x, "lam_x": None, "lam_g": None}
        x[ix] = xs
        return {"x": x, "lam_x": None, "lam_g": None}

    @property
    def timeout_s(self) -> float:
        """The deadline of one solve (:data:`DEADLINE`, read at each solve)."""
        return DEADLINE[0] + DEADLINE[1] * self._iter_stages

    def stats(self) -> dict:
        """The last solve's stats, with ``success`` and ``return_status`` as IPOPT names them."""
        st = dict(self._stats)
        st["return_status"] = "Solve_Succeeded" if st.get("success") else str(st.get("return_status"))
        return st
