"""Compiled element-wise passes of the banded interior point's iteration (:mod:`.jerk_ipm`).

Why: at 40 waypoints (123 time pieces) one iteration cost ~1.7 ms, of which ~0.75 ms were some
80 numpy expressions over the row arrays (P x 5 points x n joints x 3 orders: ~13,000 entries
each; ~10 us apiece). Here each group of those expressions is ONE pass over flat arrays, with
the same formulas: the element-wise results are the same to the bit, and the sums (the
complementarity gap and the barrier's slope, which only decide stopping and the line search)
are sequential instead of numpy's pairwise ones. Measured: the same laws on the bench paths and
the bundled cases (docs/path_timing.md, issue 28, session 5). The products of the row
gradients (:func:`.jerk_ipm_rows.grad_rows`, ``_jdz``) stay numpy's: compiled loops sum them in
another order, and the interior point amplifies that round-off into laws up to 0.3 % apart.
The numpy expressions in :mod:`.jerk_ipm` stay the reference and the path without numba.
"""

from __future__ import annotations

import numpy as np

from ...extrema_kernel import _njit


@_njit
def row_state(sp, dp, sm, dm, sS, ds, lp, lm, lS, mk, mkS, mu):  # pragma: no cover - compiled
    """The start of an iteration in one pass (flat arrays): ``rp = sp - dp``, ``rm = sm - dm``,
    ``rS = sS - ds``, the largest masked ``|r|``, the rows' complementarity ``sum mk (lp sp + lm
    sm) + sum mkS lS sS``, the row weights of :func:`weights` and :func:`centrality` at ``mu``:
    ``rp, rm, rS, viol, gap, u, um, w, centrality``. The masks select (adding 0.0 where they are
    0): no branch in the loops."""
    n, m = sp.shape[0], sS.shape[0]
    rp, rm, rS = np.empty(n), np.empty(n), np.empty(m)
    u, um, w = np.empty(n), np.empty(n), np.empty(n)
    viol, gap, comp = 0.0, 0.0, 0.0
    for i in range(n):  # element by element, no reduction: numba vectorizes it (the divisions)
        rp[i], rm[i] = sp[i] - dp[i], sm[i] - dm[i]
        u[i] = lp[i] - lm[i]
        um[i] = u[i] * mk[i]
        w[i] = (lp[i] / sp[i] + lm[i] / sm[i]) * mk[i]
    for i in range(n):  # the reductions, in the same order (one loop: 0.21 -> 0.17 ms at 100 wp)
        on = mk[i] != 0.0
        viol = max(viol, max(abs(rp[i]), abs(rm[i])) if on else 0.0)
        gap += lp[i] * sp[i] + lm[i] * sm[i] if on else 0.0
        comp = max(comp, max(abs(lp[i] * sp[i] - mu), abs(lm[i] * sm[i] - mu)) if on else 0.0)
    for i in range(m):
        c = sS[i] - ds[i]
        rS[i] = c
        on = mkS[i] != 0.0
        viol = max(viol, abs(c) if on else 0.0)
        gap += lS[i] * sS[i] if on else 0.0
    return rp, rm, rS, viol, gap, u, um, w, comp


@_njit
def residuals(sp, dp, sm, dm, sS, ds, lp, lm, lS, mk, mkS):  # pragma: no cover - compiled
    """``rp, rm, rS, viol, gap`` of :func:`row_state`."""
    rp, rm, rS, viol, gap, _u, _um, _w, _c = row_state(sp, dp, sm, dm, sS, ds, lp, lm, lS, mk, mkS, 0.0)
    return rp, rm, rS, viol, gap


@_njit
def centrality(lp, sp, lm, sm, mk, mu):  # pragma: no cover - compiled
    """``max(mk |lp sp - mu|, mk |lm sm - mu|)`` (flat arrays)."""
    out = 0.0
    for i in range(sp.shape[0]):
        out = max(out, max(abs(lp[i] * sp[i] - mu), abs(lm[i] * sm[i] - mu)) if mk[i] != 0.0 else 0.0)
    return out


@_njit
def weights(lp, lm, sp, sm, mk):  # pragma: no cover - compiled
    """``u = lp - lm``, ``mk u`` and ``w = mk (lp / sp + lm / sm)`` (flat arrays)."""
    n = sp.shape[0]
    u, um, w = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        u[i] = lp[i] - lm[i]
        um[i] = u[i] * mk[i]
        w[i] = (lp[i] / sp[i] + lm[i] / sm[i]) * mk[i]
    return u, um, w


@_njit
def newton_weights(t, lp, rp, sp, lm, rm, sm, lS, rS, sS, mk, mkS):  # pragma: no cover - compiled
    """The right-hand side's row weights: ``mk (vp - vm)`` and ``mkS vS``,
    ``v = (t + lambda r) / s`` (flat arrays)."""
    n, m = sp.shape[0], sS.shape[0]
    uv, vs = np.empty(n), np.empty(m)
    for i in range(n):
        uv[i] = ((t + lp[i] * rp[i]) / sp[i] - (t + lm[i] * rm[i]) / sm[i]) * mk[i]
    for i in range(m):
        vs[i] = (t + lS[i] * rS[i]) / sS[i] * mkS[i]
    return uv, vs


@_njit
def barrier_slope(dsp, sp, dsm, sm, dsS, sS, mk, mkS):  # pragma: no cover - compiled
    """``sum mk (dsp / sp + dsm / sm) + sum mkS dsS / sS`` (flat arrays)."""
    out = 0.0
    for i in range(sp.shape[0]):
        out += dsp[i] / sp[i] + dsm[i] / sm[i] if mk[i] != 0.0 else 0.0
    for i in range(sS.shape[0]):
        out += dsS[i] / sS[i] if mkS[i] != 0.0 else 0.0
    return out


@_njit
def moved(s, ds, a):  # pragma: no cover - compiled
    """``s + a ds`` (flat arrays)."""
    out = np.empty(s.shape[0])
    for i in range(s.shape[0]):
        out[i] = s[i] + a * ds[i]
    return out


@_njit
def multiplier(lam, dlam, s, a, t, kappa):  # pragma: no cover - compiled
    """``clip(lam + a dlam, t / (kappa s), kappa t / s)`` (flat arrays, as ``np.clip``)."""
    out = np.empty(s.shape[0])
    for i in range(s.shape[0]):
        x = lam[i] + a * dlam[i]
        lo, hi = t / (kappa * s[i]), kappa * t / s[i]
        out[i] = min(max(x, lo), hi)
    return out


__all__ = ["barrier_slope", "centrality", "moved", "multiplier", "newton_weights", "residuals", "row_state",
           "weights"]
