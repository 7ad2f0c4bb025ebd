"""The rows of the banded interior point (:mod:`.jerk_ipm`): values, derivatives, Newton matrix.

The NLP of :mod:`.jerk` with collocated rows and no torque. At the fraction ``theta`` of a time
piece (``t = theta h``) the path state ``y = (sigma, s', s'', j)`` (``sigma = s - knot``) is a
polynomial of the piece's 5 variables ``(s, s', s'', h, j)`` at its first node (Jacobian
``Jy``; second derivatives in :func:`_d2y`), and the joint rows are ``q' = p' s'``,
``q'' = p' s'' + p'' s'^2``, ``q''' = p' j + 3 p'' s' s'' + p''' s'^3`` with ``p^(k)`` at
``sigma``, each divided by its bound. So every second-order term of the Newton matrix is
``Jy^T (the rows' y-Hessians + G^T diag(lambda / s) G) Jy`` plus the y-gradient times the
second derivatives of ``y``: 4 x 4 blocks per point, 8 x 8 per piece (with the node equations
``x_{k+1} - F(x_k, h_k, j_k)``), summed into a band of width 7 in the stage order
``(s_0, s'_0, s''_0, h_0, j_0, s_1, ...)``. The compiled kernels (:mod:`.jerk_ipm_kernel`)
compute the same quantities as the numpy expressions here (the reference, and the path
without numba); the tests compare them and check the derivatives by finite differences.
"""

from __future__ import annotations

from math import factorial

import numpy as np

from . import jerk_ipm_kernel as kernel
from .jerk_ipm_kernel import COMPILED, assemble
from .jerk_rows import TAU

TH = np.asarray(TAU, float)  # (5,) the collocation fractions; the last is the piece's end
NPT = TH.size
NLOC, BW = 8, 7  # variables of one piece in the stage order; bandwidth
DELTA = 1e-9  # dual regularization of the node equations
MASK = np.ones((1, NPT, 1, 3))
MASK[0, NPT - 1, 0, :2] = 0.0  # v, a rows at the piece's end are the next piece's first
MASK_S = np.zeros((1, NPT))
MASK_S[0, 1:NPT - 1] = 1.0  # s' >= 0 rows at the interior points
MV, MS = np.ascontiguousarray(MASK[0, :, 0, :]), np.ascontiguousarray(MASK_S[0])



def stage_index(P: int) -> np.ndarray:
    """Stage-order position -> index in :mod:`.jerk`'s layout ``[h, s, s', s'', s''']``."""
    k = np.arange(P)
    ix = np.empty(5 * P + 3, dtype=int)
    ix[5 * k], ix[5 * k + 1], ix[5 * k + 2] = P + k, 2 * P + 1 + k, 3 * P + 2 + k
    ix[5 * k + 3], ix[5 * k + 4] = k, 4 * P + 3 + k
    ix[5 * P:] = [2 * P, 3 * P + 1, 4 * P + 2]
    return ix


class Rows:
    """The rows at one point ``z`` (stage order) and, with ``derivs``, what the Newton step needs.

    ``dp, dm`` the slacks of ``1 - q/b >= 0`` and ``1 + q/b >= 0`` (P, points, n, v/a/j),
    ``ds`` of ``s' >= 0`` (P, points), ``e`` the node equations (P, 3); ``Jy`` (P, points, 4, 5)
    and ``G`` the rows' y-gradients (P, points, n, 3, 4)."""

    def __init__(self, pb: JerkData, z: np.ndarray, derivs: bool = True, compiled: bool = COMPILED) -> None:
        P = pb.P
        Z = z[:5 * P].reshape(P, 5)
        S, V, A, H, J = (Z[:, i][:, None] for i in range(5))
        Xn = np.vstack([Z[1:, :3], z[5 * P:][None]]) if P > 1 else z[5 * P:][None]
        self.compiled = compiled
        if compiled:
            (self.dp, self.dm, self.ds, self.e, self.Jy, self.G, self.Pkc,
             self.st) = kernel.rows(np.ascontiguousarray(Z), Xn, pb.kn, pb.c, pb.B, TH, MV, MS)
            self.J = Z[:, 4].copy()
            self.G2 = self.G.reshape(P, NPT, -1, 4)
            return
        t = TH[None, :] * H
        sig = (S - pb.kn[:, None]) + V * t + A * t**2 / 2 + J * t**3 / 6
        sd = V + A * t + J * t**2 / 2
        sdd = A + J * t
        self.e = Xn - np.stack([sig[:, -1] + pb.kn, sd[:, -1], sdd[:, -1]], axis=1)
        pw = sig[..., None] ** np.arange(pb.D)  # (P, points, D)
        Pk = [pw[..., :pb.D - k] @ pb.cf[k] if k < pb.D else np.zeros((P, NPT, pb.n))
              for k in range(6)]  # p^(k)(sigma): (P, points, n)
        self.Pk = Pk
        s1, s2, J3 = sd[..., None], sdd[..., None], J[..., None]
        P1, P2, P3 = Pk[1], Pk[2], Pk[3]
        phi = np.stack([P1 * s1, P1 * s2 + P2 * s1**2, P1 * J3 + 3 * P2 * s1 * s2 + P3 * s1**3], axis=-1)
        q = phi / pb.B
        self.dp, self.dm = 1.0 - q, 1.0 + q
        self.ds = np.where(MASK_S > 0, sd, 1.0)
        self._at = (t, sig, sd, sdd, J)
        if derivs:
            self.derivatives(pb)

    def derivatives(self, pb: JerkData) -> Rows:
        if self.compiled:
            return self
        t, sig, sd, sdd, J = self._at
        P = t.shape[0]
        th = np.broadcast_to(TH[None, :], t.shape)
        Jy = np.zeros((P, NPT, 4, 5))
        Jy[:, :, 0] = np.stack([np.ones_like(t), t, t**2 / 2, th * sd, t**3 / 6], axis=-1)
        Jy[:, :, 1, 1], Jy[:, :, 1, 2], Jy[:, :, 1, 3], Jy[:, :, 1, 4] = 1.0, t, th * sdd, t**2 / 2
        Jy[:, :, 2, 2], Jy[:, :, 2, 3], Jy[:, :, 2, 4] = 1.0, th * J, t
        Jy[:, :, 3, 4] = 1.0
        self.Jy = Jy
        _, P1, P2, P3, P4, _ = self.Pk
        s1, s2, J3 = sd[..., None], sdd[..., None], J[..., None]
        G = np.zeros(P1.shape + (3, 4))
        G[..., 0, 0], G[..., 0, 1] = P2 * s1, P1
        G[..., 1, 0], G[..., 1, 1], G[..., 1, 2] = P2 * s2 + P3 * s1**2, 2 * P2 * s1, P1
        G[..., 2, 0] = P2 * J3 + 3 * P3 * s1 * s2 + P4 * s1**3
        G[..., 2, 1], G[..., 2, 2], G[..., 2, 3] = 3 * P2 * s2 + 3 * P3 * s1**2, 3 * P2 * s1, P1
        self.G = G * (MASK / pb.B)[..., None]  # the gradients of q = phi / b
        self.G2 = self.G.reshape(P, NPT, -1, 4)  # joints and rows flattened
        return self

    def y_hessian(self, pb: JerkData, u: np.ndarray) -> np.ndarray:
        """sum over joints and rows of ``u * d2 q / dy2`` (P, points, 4, 4); ``u`` (P, pts, n, 3)."""
        t, sig, sd, sdd, J = self._at
        _, P1, P2, P3, P4, P5 = self.Pk
        s1, s2, J3 = sd[..., None], sdd[..., None], J[..., None]
        u = u * MASK / pb.B
        uv, ua, uj = u[..., 0], u[..., 1], u[..., 2]
        Hy = np.zeros(t.shape + (4, 4))
        Hy[..., 0, 0] = (uv * P3 * s1 + ua * (P3 * s2 + P4 * s1**2)
                         + uj * (P3 * J3 + 3 * P4 * s1 * s2 + P5 * s1**3)).sum(-1)
        Hy[..., 0, 1] = (uv * P2 + ua * 2 * P3 * s1 + uj * (3 * P3 * s2 + 3 * P4 * s1**2)).sum(-1)
        Hy[..., 0, 2] = (ua * P2 + uj * 3 * P3 * s1).sum(-1)
        Hy[..., 0, 3] = (uj * P2).sum(-1)
        Hy[..., 1, 1] = (ua * 2 * P2 + uj * 6 * P3 * s1).sum(-1)
        Hy[..., 1, 2] = (uj * 3 * P2).sum(-1)
        iu = np.triu_indices(4, 1)
        Hy[..., iu[1], iu[0]] = Hy[..., iu[0], iu[1]]
        return Hy


def _d2y(rw: Rows, g: np.ndarray) -> np.ndarray:
    """sum over points of ``g_y * d2 y / dz2`` (P, 5, 5): ``g`` (P, points, 4)."""
    t, sig, sd, sdd, J = rw._at
    th = TH[None, :]
    H = np.zeros((t.shape[0], 5, 5))
    g0, g1, g2 = g[..., 0], g[..., 1], g[..., 2]
    H[:, 1, 3] = (g0 * th).sum(1)
    H[:, 2, 3] = (g0 * th * t + g1 * th).sum(1)
    H[:, 3, 3] = (g0 * th**2 * sdd + g1 * th**2 * J).sum(1)
    H[:, 3, 4] = (g0 * th * t**2 / 2 + g1 * th * t + g2 * th).sum(1)
    H[:, 3, 1], H[:, 3, 2], H[:, 4, 3] = H[:, 1, 3], H[:, 2, 3], H[:, 3, 4]
    return H


class JerkData:
    """One solve's data: path pieces, row bounds, the banded structure (all numpy, per call)."""

    def __init__(self, n: int, P: int, D: int, p: np.ndarray, lbg: np.ndarray, ubg: np.ndarray) -> None:
        self.n, self.P, self.D = n, P, D
        cs = np.asarray(p, float)[: D * n * P].reshape((n, D * P), order="F")
        self.c = np.ascontiguousarray(cs.reshape(n, P, D).transpose(1, 0, 2))  # (P, n, D)
        c = self.c.transpose(0, 2, 1)  # (P, D, n)
        self.kn = np.asarray(p, float)[D * n * P: D * n * P + P]
        m = np.arange(D)
        self.cf = [c[:, k:, :] * np.array([factorial(i) / factorial(i - k) for i in m[k:]])[None, :, None]
                   for k in range(D)]  # coefficients of p^(k) in sigma, (P, D - k, n)
        nrow = 13 * n + 3
        lo = np.asarray(lbg, float)[3 * P:].reshape(P, nrow)
        hi = np.asarray(ubg, float)[3 * P:].reshape(P, nrow)
        kin = hi[:, :13 * n]
        if (not np.all(np.isfinite(kin)) or np.any(kin <= 0) or not np.allclose(lo[:, :13 * n], -kin)
                or np.any(lo[:, 13 * n:] != 0) or np.any(np.isfinite(hi[:, 13 * n:]))):
            raise ValueError("rows not of the collocated form")
        B = np.full((P, NPT, n, 3), 1e30)
        B[:, :NPT - 1, :, 0] = kin[:, :4 * n].reshape(P, 4, n)
        B[:, :NPT - 1, :, 1] = kin[:, 4 * n:8 * n].reshape(P, 4, n)
        B[:, :, :, 2] = kin[:, 8 * n:].reshape(P, NPT, n)
        self.B = B
        N = 5 * P + 3
        self.N = N
        bb, aa = np.tril_indices(NLOC)
        self.bb, self.aa = bb, aa
        self.flat = ((bb - aa)[None, :] * N + 5 * np.arange(P)[:, None] + aa[None, :]).ravel()
        self.isH = np.zeros(N, bool)
        self.isH[5 * np.arange(P) + 3] = True


def _ygrad(rw: Rows, u: np.ndarray) -> np.ndarray:
    """sum over joints and rows of ``u * dq / dy`` (P, points, 4)."""
    return (u.reshape(rw.G2.shape[:-1])[..., None, :] @ rw.G2)[..., 0, :]


def _scatter(pb: JerkData, loc: np.ndarray) -> np.ndarray:
    """Local vectors (P, 8) summed into the stage-order vector."""
    out = np.zeros(pb.N)
    if loc.shape[1] == NLOC:  # each entry gets at most two terms: the same sums as np.add.at
        P = pb.P
        out[:5 * P] += loc[:, :5].ravel()
        out[(5 * np.arange(1, P + 1)[:, None] + np.arange(3)[None, :]).ravel()] += loc[:, 5:].ravel()
        return out
    idx = 5 * np.arange(pb.P)[:, None] + np.arange(loc.shape[1])[None, :]
    np.add.at(out, idx.ravel(), loc.ravel())
    return out


def _gather(pb: JerkData, z: np.ndarray) -> np.ndarray:
    return z[5 * np.arange(pb.P)[:, None] + np.arange(NLOC)[None, :]]  # (P, 8)


def grad_rows(pb: JerkData, rw: Rows, u: np.ndarray, lS: np.ndarray, yE: np.ndarray) -> np.ndarray:
    """Gradient of ``sum u q - sum lS s' + yE . e`` in the stage order (u per row of q = phi/b)."""
    g = _ygrad(rw, u)
    g[:, :, 1] -= lS * MASK_S
    loc = np.zeros((pb.P, NLOC))
    loc[:, :5] = (g[:, :, None, :] @ rw.Jy)[:, :, 0, :].sum(1) - (yE[:, None, :] @ rw.Jy[:, -1, :3])[:, 0, :]
    loc[:, 5:] = yE
    return _scatter(pb, loc)


def _jdz(pb: JerkData, rw: Rows, dz: np.ndarray):
    """First-order change of q (P, pts, n, 3), of s' at the points and of e along dz."""
    loc = _gather(pb, np.append(dz, 0.0))  # (dz has N entries; 5P+8 > N for the last piece)
    dy = (rw.Jy @ loc[:, None, :5, None])[..., 0]
    dq = (rw.G2 @ dy[..., None]).reshape(rw.G.shape[:-1])
    de = loc[:, 5:] - dy[:, -1, :3]
    return dq, dy[:, :, 1] * MASK_S, de


def _condensed(pb: JerkData, rw: Rows, lp, lm, lS, yE, sp, sm, sS, dsum, fixed, delta_c=DELTA,
               keep=None, compiled: bool = COMPILED, uw=None) -> np.ndarray:
    """Banded lower storage of ``H + J^T diag(lambda / s) J + J_e^T J_e / delta + diag(dsum)``
    (the compiled :func:`.jerk_ipm_kernel.assemble`, or these numpy expressions). ``uw``:
    ``(lp - lm, (lp / sp + lm / sm) * MASK)`` when the caller has them."""
    # the Lagrangian's coefficient of q = phi / b, and the rows' weights
    u, w = (lp - lm, (lp / sp + lm / sm) * MASK) if uw is None else uw
    if compiled and rw.compiled:
        M, d2 = kernel.lagrangian_blocks(rw.Pkc, rw.st, rw.J, pb.B, rw.G, u, w, lS / sS, lS, yE, TH, MV, MS)
        return assemble(rw.Jy, M, d2, np.ascontiguousarray(-rw.Jy[:, -1, :3]), dsum,
                        kernel.keep_mask(fixed) if keep is None else keep, fixed, 1.0 / delta_c)
    Hy = rw.y_hessian(pb, u)
    Hy[:, :, 1, 1] += (lS / sS) * MASK_S
    g = _ygrad(rw, u)
    g[:, :, 1] -= lS * MASK_S
    g[:, -1, :3] -= yE
    d2 = _d2y(rw, g)
    Gw = rw.G2 * w.reshape(rw.G2.shape[:-1])[..., None]
    M = np.swapaxes(Gw, -1, -2) @ rw.G2 + Hy  # sum w g g^T over joints and rows
    H5 = (np.swapaxes(rw.Jy, -1, -2) @ M @ rw.Jy).sum(1) + d2
    Je = np.zeros((pb.P, 3, NLOC))
    Je[:, :, :5] = -rw.Jy[:, -1, :3]
    Je[:, :, 5:] = np.eye(3)
    K = np.einsum("pcz,pcw->pzw", Je, Je) / delta_c
    K[:, :5, :5] += H5
    ab = np.bincount(pb.flat, K[:, pb.bb, pb.aa].ravel(), minlength=NLOC * pb.N)[:NLOC * pb.N]
    ab = ab.reshape(NLOC, pb.N)
    ab[0] += dsum
    # pinned variables: their rows and columns out, a unit diagonal (their step is 0)
    cols = np.arange(pb.N)
    for d in range(NLOC):
        r = cols + d
        bad = fixed | np.where(r < pb.N, fixed[np.minimum(r, pb.N - 1)], True)
        ab[d, bad] = 0.0
    ab[0, fixed] = 1.0
    return ab

