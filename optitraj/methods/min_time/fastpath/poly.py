"""Polynomial data of the fast path: state tensors, coefficients, exact extrema, limits, scales."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ....curves.polynomial import _check_degree, _normalized_inverse


# ------------------------------------------------------------------------- polynomial data
def state_tensor(start, end, degree: int = 5) -> np.ndarray:
    """Coefficients ``Y[..., i, k]`` of ``u^i T^k`` in ``y(u; T)``.

    Parameters
    ----------
    start, end : array, shape (..., r)
        Boundary derivatives ``[x, v, a, ...]`` per joint; orders beyond ``m`` are ignored,
        missing ones are zero.

    Returns
    -------
    array, shape (..., degree+1, m+1)
    """
    m = _check_degree(degree)
    inv = _normalized_inverse(degree)
    s0, s1 = (_pad(np.asarray(s, float), m) for s in (start, end))
    return inv[:, : m + 1] * s0[..., None, :] + inv[:, m + 1:] * s1[..., None, :]


def reverse_tensor(start, end, degree: int = 5) -> np.ndarray:
    """:func:`state_tensor` of ``z(w) = y(1 - w)``: the same motion run backwards in u.

    Its low-order coefficients are the END boundary data exactly (``T^k (-1)^k xf^(k) / k!``),
    so near ``u = 1`` it evaluates ``y`` with the relative accuracy the forward tensor has near
    ``u = 0`` (no cancellation of large coefficients). Shape as :func:`state_tensor`.
    """
    m = _check_degree(degree)
    flip = (-1.0) ** np.arange(m + 1)
    s0, s1 = (_pad(np.asarray(s, float), m) * flip for s in (start, end))
    return state_tensor(s1, s0, degree)


def _pad(s: np.ndarray, m: int) -> np.ndarray:
    out = np.zeros(s.shape[:-1] + (m + 1,))
    r = min(m + 1, s.shape[-1])
    out[..., :r] = s[..., :r]
    return out


def coeffs_at(Y: np.ndarray, T) -> np.ndarray:
    """``y(u; T)`` coefficients in ``u``: Y (..., D+1, m+1), T broadcast to Y[..., 0, 0]."""
    T = np.asarray(T, float)
    powers = T[..., None] ** np.arange(Y.shape[-1])
    return np.einsum("...ik,...k->...i", Y, np.broadcast_to(powers, Y.shape[:-2] + powers.shape[-1:]))


def deriv(c: np.ndarray, r: int = 1) -> np.ndarray:
    """r-th derivative along the last axis (ascending powers); length shrinks by r."""
    for _ in range(r):
        c = c[..., 1:] * np.arange(1, c.shape[-1])
    return c


def horner(c: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Evaluate c (N, K) at u (N, M) -> (N, M)."""
    out = np.zeros(u.shape)
    for k in range(c.shape[-1] - 1, -1, -1):
        out = out * u + c[:, k: k + 1]
    return out


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits broadcast to the problem batch; NaN position / inf rate = none.

    Attributes
    ----------
    lo, hi, vmax, amax, jmax : array, shape (...,)
    """

    lo: np.ndarray
    hi: np.ndarray
    vmax: np.ndarray
    amax: np.ndarray
    jmax: np.ndarray

    @classmethod
    def from_limits(cls, limits, shape) -> "JointLimits":
        """From :class:`optitraj.verify.Limits` (n joints) broadcast to ``shape`` (..., n)."""
        def rate(v):
            return np.broadcast_to(np.inf if v is None else np.asarray(v, float), shape).copy()
        pos = limits.position
        lo = np.nan if pos is None else np.asarray(pos, float)[..., 0]
        hi = np.nan if pos is None else np.asarray(pos, float)[..., 1]
        return cls(np.broadcast_to(lo, shape).copy(), np.broadcast_to(hi, shape).copy(),
                   rate(limits.velocity), rate(limits.acceleration), rate(limits.jerk))

    def reshape(self, shape) -> "JointLimits":
        return JointLimits(*(getattr(self, k).reshape(shape) for k in ("lo", "hi", "vmax", "amax", "jmax")))


# ------------------------------------------------------------------------- exact extrema
def unit_extrema(c: np.ndarray):
    """Exact min and max over u in [0, 1] of many polynomials, with their locations.

    Parameters
    ----------
    c : array, shape (N, K) ascending coefficients

    Returns
    -------
    vmin, umin, vmax, umax : arrays, shape (N,)

    Why keep real parts of complex roots (clipped to [0, 1]): evaluating at an extra point of the
    interval can never push the max above the true max, and no true critical point is dropped
    because round-off gave it a small imaginary part.
    """
    N, K = c.shape
    d = deriv(c, 1)
    cand = [np.zeros((N, 1)), np.ones((N, 1))]
    deg = K - 2
    if deg >= 1:
        scale = np.maximum(np.max(np.abs(d), axis=1), 1e-300)
        lead = d[:, -1]
        lead = np.where(np.abs(lead) < 1e-14 * scale, 1e-14 * scale, lead)
        if deg == 1:
            r = (-d[:, 0] / lead)[:, None]
        elif deg == 2:
            r = _quad_real(lead, d[:, 1], d[:, 0])
        elif deg == 3:
            # Why closed form: batched LAPACK eigvals on 3x3 companions was the largest cost
            # of the fast path; near-quadratic cubics (tiny lead) also get the quadratic's roots
            with np.errstate(all="ignore"):
                r = _cubic_real(lead, d[:, 2], d[:, 1], d[:, 0])
                small = np.abs(d[:, 3]) < 1e-6 * scale
                if small.any():  # its 3rd root is huge (outside [0, 1]); the other two ~ quadratic's
                    q = _quad_real(d[:, 2], d[:, 1], d[:, 0])
                    r = np.where(small[:, None], np.concatenate([q, np.full((N, 1), 0.5)], 1), r)
        else:
            comp = np.zeros((N, deg, deg))
            comp[:, 0, :] = -(d[:, :deg] / lead[:, None])[:, ::-1]
            comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
            r = np.linalg.eigvals(comp).real
        r = np.clip(np.nan_to_num(r, nan=0.5, posinf=1.0, neginf=0.0), 0.0, 1.0)
        dd = deriv(d, 1)
        # Why: Newton polish recovers accuracy lost to a tiny leading coeff; the closed forms
        # (degree <= 3) are accurate enough that one step (which squares the error) suffices
        for _ in range(1 if deg <= 3 else 2):
            f, fp = horner(d, r), horner(dd, r) if dd.shape[1] else np.zeros_like(r)
            ok = np.abs(fp) > 1e-300
            r = np.clip(r - np.where(ok, f / np.where(ok, fp, 1.0), 0.0), 0.0, 1.0)
        cand.append(r)
    u = np.concatenate(cand, axis=1)
    vals = horner(c, u)
    rows = np.arange(N)
    imin, imax = np.argmin(vals, axis=1), np.argmax(vals, axis=1)
    return vals[rows, imin], u[rows, imin], vals[rows, imax], u[rows, imax]


def _quad_real(a, b, c) -> np.ndarray:
    """Real parts of the roots of a u^2 + b u + c (N,) -> (N, 2), cancellation-free form."""
    with np.errstate(all="ignore"):
        disc = b * b - 4 * a * c
        sq = np.sqrt(np.maximum(disc, 0.0))
        q = -0.5 * (b + np.where(b >= 0, sq, -sq))
        re = np.where(disc >= 0, 0.0, -b / (2 * a))  # complex pair: real part
        r1 = np.where(disc >= 0, q / a, re)
        r2 = np.where(disc >= 0, c / q, re)
    return np.stack([r1, r2], axis=1)


def _cubic_real(a, b, c, d) -> np.ndarray:
    """Real roots (and real parts of complex ones) of a u^3 + b u^2 + c u + d, (N,) -> (N, 3).

    Depressed cubic t^3 + p t + q: trigonometric form for three real roots, the stable
    Cardano form (no cancellation) for one; accuracy is restored by the caller's Newton polish.
    """
    B, C, D = b / a, c / a, d / a
    p = C - B * B / 3.0
    q = (2.0 * B * B / 27.0 - C / 3.0) * B + D
    disc = 0.25 * q * q + p * p * p / 27.0
    sq = np.sqrt(np.maximum(disc, 0.0))
    A = -np.sign(q) * np.cbrt(0.5 * np.abs(q) + sq)
    t1 = A + np.where(A != 0, -p / (3.0 * np.where(A != 0, A, 1.0)), 0.0)
    pn = np.where(p < 0, p, -1.0)
    m = 2.0 * np.sqrt(-pn / 3.0)
    phi = np.arccos(np.clip(1.5 * q / pn * np.sqrt(-3.0 / pn), -1.0, 1.0)) / 3.0
    three = np.stack([m * np.cos(phi - 2.0 * np.pi * k / 3.0) for k in range(3)], axis=1)
    one = np.stack([t1, -0.5 * t1, -0.5 * t1], axis=1)
    return np.where((disc > 0)[:, None], one, three) - (B / 3.0)[:, None]


def _grid_extrema(c: np.ndarray, G: int = 17):
    """Min/max on a uniform u grid (under-estimates |peaks|: only used to pre-screen)."""
    u = np.linspace(0.0, 1.0, G)
    vals = np.ascontiguousarray(c) @ (u[None, :] ** np.arange(c.shape[1])[:, None])
    return vals.min(axis=1), None, vals.max(axis=1), None


def lower_bound(start, end, lim: JointLimits) -> np.ndarray:
    """Necessary lower bound on T per joint (mean-value theorem), shape (...,)."""
    s0, s1 = np.asarray(start, float), np.asarray(end, float)
    g = lambda a, k: a[..., k] if a.shape[-1] > k else np.zeros(a.shape[:-1])  # noqa: E731
    with np.errstate(divide="ignore", invalid="ignore"):
        b = [np.abs(g(s1, 0) - g(s0, 0)) / lim.vmax, np.abs(g(s1, 1) - g(s0, 1)) / lim.amax,
             np.abs(g(s1, 2) - g(s0, 2)) / lim.jmax]
    return np.nan_to_num(np.max(b, axis=0), nan=0.0)


def char_scales(start, end, lim: JointLimits) -> np.ndarray:
    """Every characteristic time scale per joint, shape (..., 7); NaN where undefined.

    ``|D|/v_max, sqrt(|D|/a_max), cbrt(|D|/j_max), v/a_max, |D|/v, sqrt(|D|/a), v/a`` with
    ``v, a`` the largest boundary |velocity|, |acceleration|. They can differ by many orders
    of magnitude (e.g. a tiny boundary acceleration makes ``v/a`` huge), and the boundaries of
    the feasible window can sit near any of them.
    """
    s0, s1 = np.asarray(start, float), np.asarray(end, float)
    D = np.abs(s1[..., 0] - s0[..., 0])
    v = np.maximum(np.abs(s0[..., 1]) if s0.shape[-1] > 1 else 0, np.abs(s1[..., 1]) if s1.shape[-1] > 1 else 0)
    a = np.maximum(np.abs(s0[..., 2]) if s0.shape[-1] > 2 else 0, np.abs(s1[..., 2]) if s1.shape[-1] > 2 else 0)
    # Why: denormal boundary values (1e-300) would give absurd scales; they are zeros here
    tiny = 1e-12 * np.maximum(1.0, D)
    v, a = np.where(v > tiny, v, 0.0), np.where(a > tiny, a, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        c = np.stack(np.broadcast_arrays(
            D / lim.vmax, np.sqrt(D / lim.amax), np.cbrt(D / lim.jmax), v / lim.amax,
            np.where(v > 0, D / v, 0), np.where(a > 0, np.sqrt(D / a), 0), np.where(a > 0, v / a, 0)), -1)
    return np.where(np.isfinite(c) & (c > 0), c, np.nan)


def char_time(start, end, lim: JointLimits) -> np.ndarray:
    """The largest characteristic time scale per joint (:func:`char_scales`), 1 if none."""
    c = char_scales(start, end, lim)
    with np.errstate(invalid="ignore"):
        c = np.nan_to_num(np.nanmax(np.where(np.isnan(c), -1.0, c), axis=-1), nan=0.0)
    return np.where(c > 0, c, 1.0)


def _sub(lim: JointLimits, idx) -> JointLimits:
    return JointLimits(*(getattr(lim, k)[idx] for k in ("lo", "hi", "vmax", "amax", "jmax")))


def _rep(lim: JointLimits, P) -> JointLimits:
    return JointLimits(*(np.repeat(getattr(lim, k), P or 1, 0) for k in ("lo", "hi", "vmax", "amax", "jmax")))


@dataclass(frozen=True)
class MinTimeBatch:
    """Result of :func:`min_time_batch` (arrays of shape (P,)).

    ``T`` is NaN where no feasible time was found in the scanned range; ``worst`` names the
    binding constraint (index into :data:`NAMES`) and ``joint`` the binding joint at ``T``.
    """

    T: np.ndarray
    found: np.ndarray
    worst: np.ndarray
    joint: np.ndarray
    margin: np.ndarray
    iterations: int
    lower: np.ndarray
