"""The array side of ``solve_many``: the batched plan, the exact certificate, ``solve_arrays``.

:func:`solve_arrays` takes what Ruckig's ``InputParameter`` holds -- boundary states and
limits of P point-to-point problems as arrays -- and returns one :class:`ManyResult`: every
problem the compiled search proves minimal planned in one pass
(:func:`optitraj.methods.min_time.fastpath.proven.search_many`, the coefficients from the
same pass) and certified in one compiled pass of the exact certificate
(:mod:`optitraj.certify_kernel`: the extrema of position..jerk over each motion's continuous
interval, the ratios to the limits, the boundary states). A problem the batched search cannot
prove is solved through ``ot.solve`` on the equivalent ``min_time_p2p`` case, so every row is
what ``ot.solve(case, "min_time_fast")`` would return.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from ..status import Status

QUANTITIES = ("position", "velocity", "acceleration", "jerk")
RTOL = ATOL = 1e-9  # as optitraj.verify.verify: limit tolerance, condition tolerance


@dataclass(frozen=True)
class ManyResult:
    """Array form of :func:`solve_many` for P cases of n joints and degree D (K = D + 1).

    Attributes
    ----------
    names : tuple of str, (P,)
    status : tuple of Status, (P,)
    duration_s : array (P,) -- motion time; NaN where there is no trajectory
    certified : array (P,) bool -- every limit holds within 1e-9 (relative) and every boundary
        state within 1e-9, from the exact extrema (as ``SolveResult.certified``)
    worst_ratio : array (P,) -- max over joints and limited quantities of peak / limit
        (position: distance from the range centre / half range), as ``Verification.worst_ratio``
    ratios : array (4, P, n) -- per quantity (position, velocity, acceleration, jerk); NaN
        where the case has no such limit. n is the largest number of joints: the joint axis
        of a case with fewer joints is padded with NaN (also in ``peaks`` and ``coeffs``)
    peaks : array (4, P, n) -- exact max |x^(k)| per joint
    condition_error : array (P,) -- largest relative error of the boundary states
    coeffs : array (P, n, K) -- ascending powers of the local time t in [0, duration_s]
        (K: the largest degree + 1, zero-padded); NaN for cases without a single-piece
        trajectory
    messages : tuple of str, (P,)
    results : dict int -> SolveResult -- the cases solved one by one (see the module notes);
        their rows above are filled from these results
    """

    names: tuple[str, ...]
    status: tuple[Status, ...]
    duration_s: np.ndarray
    certified: np.ndarray
    worst_ratio: np.ndarray
    ratios: np.ndarray
    peaks: np.ndarray
    condition_error: np.ndarray
    coeffs: np.ndarray
    messages: tuple[str, ...]
    results: dict = field(default_factory=dict, repr=False)


# ----------------------------------------------------------------------------- extrema
def piece_extrema(coeffs: np.ndarray, durations: np.ndarray):
    """Exact extrema of orders 0..3 of every piece: ``(vmin, tmin, vmax, tmax)``, (4, S, n).

    ``coeffs`` (S, n, K): ascending powers of each piece's local time; ``durations`` (S,).
    The certificate's own kernel (:mod:`optitraj.extrema_kernel`), spread over numba's threads
    for large batches. Why numba's threads and not a thread pool: the pool's start (~7 ms)
    cost more than the kernel on 1,000 problems; the result does not depend on the split.
    """
    from ..extrema_kernel import COMPILED
    from ..extrema_kernel import piece_extrema as kernel

    return kernel(coeffs, durations, 3, parallel=COMPILED and coeffs.shape[0] >= 512)


# ----------------------------------------------------------------------------- certificate
def certify_arrays(coeffs, T, s0, s1, jl, parallel: bool | None = None):
    """Exact certificate of P single-piece polynomials against their limits and boundary states.

    Parameters
    ----------
    coeffs : array (P, n, K) -- ascending powers of local time on [0, T]
    T : array (P,)
    s0, s1 : arrays (P, n, m+1) -- boundary states the polynomial must meet at 0 and T
    jl : JointLimits with arrays (P, n) (NaN position / inf rate: none)
    parallel : bool, optional
        Spread the compiled certificate over numba's threads (default: 512 problems or more).

    Returns
    -------
    dict of arrays: ``ratios`` (4, P, n), ``peaks`` (4, P, n), ``worst_ratio`` (P,),
    ``condition_error`` (P,), ``certified`` (P,), and the extrema ``(vmin, tmin, vmax, tmax)``.
    """
    from ..certify_kernel import certify_single_pieces

    got = certify_single_pieces(coeffs, T, s0, s1, jl, parallel)
    return got if got is not None else certify_arrays_numpy(coeffs, T, s0, s1, jl)


def certify_arrays_numpy(coeffs, T, s0, s1, jl):
    """:func:`certify_arrays` in numpy: the reference of the compiled kernel
    (:mod:`optitraj.certify_kernel`), used where numba is missing."""
    ext = piece_extrema(coeffs, T)
    vmin, _, vmax, _ = ext
    peaks = np.maximum(np.abs(vmin), np.abs(vmax))
    with np.errstate(divide="ignore", invalid="ignore"):
        c, half = 0.5 * (jl.lo + jl.hi), 0.5 * (jl.hi - jl.lo)
        pos = np.maximum((vmax[0] - c) / half, (c - vmin[0]) / half)
        rates = [np.where(np.isfinite(L), peaks[k] / L, np.nan)
                 for k, L in ((1, jl.vmax), (2, jl.amax), (3, jl.jmax))]
    ratios = np.stack([pos] + rates)
    worst = np.max(np.nan_to_num(ratios, nan=-np.inf), axis=(0, 2))
    worst = np.where(np.isfinite(worst), worst, 0.0)  # (no limit at all: 0, as verify)
    cond = _condition_error(coeffs, T, s0, s1)
    ok = ~np.any(ratios > 1.0 + RTOL, axis=(0, 2)) & (cond <= ATOL)
    return {"ratios": ratios, "peaks": peaks, "worst_ratio": worst, "condition_error": cond,
            "certified": ok, "extrema": ext}


def _condition_error(coeffs, T, s0, s1):
    """max relative error of derivatives 0..m at t = 0 and t = T, per problem (P,)."""
    P, n, K = coeffs.shape
    err = np.zeros(P)
    c = coeffs
    for k in range(s0.shape[2]):
        if k:
            c = c[..., 1:] * np.arange(1, c.shape[-1])
        at0 = c[..., 0]
        at1 = np.zeros((P, n))
        for i in range(c.shape[-1] - 1, -1, -1):  # Horner at T
            at1 = at1 * T[:, None] + c[..., i]
        for got, want in ((at0, s0[..., k]), (at1, s1[..., k])):
            err = np.maximum(err, np.max(np.abs(got - want) / np.maximum(1.0, np.abs(want)), axis=1))
    return err


# ----------------------------------------------------------------------------- plan
def plan_arrays(s0, s1, jl, no_overshoot, degree: int = 5, parallel: bool | None = None):
    """Batched search and coefficients of P one-group problems (arrays as :func:`certify_arrays`).

    ``no_overshoot``: bool, (P,) per problem or (P, n) per joint. Returns
    (ProvenSearch, coeffs (P, n, K)); coefficients are NaN where no time was found.
    """
    from ..curves.polynomial import normalized_coefficients
    from ..methods.min_time.fastpath.jit import AVAILABLE
    from ..methods.min_time.fastpath.proven import search_many

    no = np.asarray(no_overshoot, bool)
    no = no[:, None] if no.ndim == 1 else no
    if AVAILABLE:  # the coefficients from the same compiled pass
        return search_many(s0, s1, jl, no, degree, parallel=parallel, coefficients=True)
    r = search_many(s0, s1, jl, no, degree, parallel=parallel)
    P, n, w = s0.shape
    K = degree + 1
    ok = np.isfinite(r.T) & (r.T > 0)
    Tj = np.repeat(np.where(ok, r.T, 1.0), n)
    b = normalized_coefficients(s0.reshape(P * n, w), s1.reshape(P * n, w), Tj, degree)
    coeffs = (b / Tj[:, None] ** np.arange(K)[None, :]).reshape(P, n, K)
    coeffs[~ok] = np.nan
    return r, coeffs


# ----------------------------------------------------------------------------- rows
def plan_certify(s0, s1, jl, no_overshoot, degree: int = 5, parallel: bool | None = None,
                 independent: bool = False):
    """Plan P one-group problems and certify the proven ones (compiled: in one pass).

    Returns ``(rows, left)``: ``rows`` a dict of the proven problems' positions (``index``),
    times ``T``, coefficients and the certificate's arrays (:func:`certify_arrays`); ``left``
    the positions the search could not prove minimal (for ``ot.solve``). ``independent``: as
    :func:`solve_arrays`.
    """
    full = _plan_certify_full(s0, s1, jl, no_overshoot, degree, parallel, independent)
    if full is not None:
        good = np.nonzero(full["good"])[0]
        rows = {"index": good, "T": full["T"][good], "coeffs": full["coeffs"][good],
                "ratios": full["ratios"][:, good], "peaks": full["peaks"][:, good],
                **{k: full[k][good] for k in ("worst_ratio", "condition_error", "certified")}}
        return rows, _left(list(range(full["T"].size)), good)
    r, coeffs = plan_arrays(s0, s1, jl, no_overshoot, degree, parallel)
    good = np.nonzero(r.proven & (r.margin >= 1e-13))[0]
    if good.size < r.T.size:
        take = lambda a: a[good]  # noqa: E731
        sub = (coeffs[good], r.T[good], s0[good], s1[good],
               type(jl)(*(take(np.broadcast_to(getattr(jl, k), r.T.shape + s0.shape[1:2]))
                          for k in ("lo", "hi", "vmax", "amax", "jmax"))))
    else:
        sub = (coeffs, r.T, s0, s1, jl)
    cert = certify_arrays(*sub, parallel=parallel)
    rows = {"index": good, "T": sub[1], "coeffs": sub[0], **cert}
    return rows, _left(list(range(r.T.size)), good)


def _plan_certify_full(s0, s1, jl, no_overshoot, degree, parallel, independent):
    """The compiled one-pass search and certificate of every row
    (:func:`optitraj.methods.min_time.fastpath.jit_batch.solve_certify_many`), or None
    without numba."""
    from ..extrema_kernel import COMPILED
    from ..methods.min_time.fastpath.jit import AVAILABLE

    if not (AVAILABLE and COMPILED):
        return None
    from ..methods.min_time.fastpath.jit_batch import solve_certify_many

    no = np.asarray(no_overshoot, bool)
    no = no[:, None] if no.ndim == 1 else no
    return solve_certify_many(s0, s1, jl, no, degree, parallel, fused=not independent)


def _left(idx: list[int], good: np.ndarray) -> list[int]:
    """The entries of ``idx`` whose position is not in ``good`` (left for ``solve_case``)."""
    keep = np.ones(len(idx), bool)
    keep[good] = False
    return [i for i, k in zip(idx, keep) if k]


def empty_rows(P: int, n: int, K: int) -> dict:
    """The arrays of a :class:`ManyResult` of P problems (n joints, K coefficients), unfilled."""
    nan = lambda *s: np.full(s, np.nan)  # noqa: E731
    return {"duration_s": nan(P), "certified": np.zeros(P, bool), "worst_ratio": nan(P),
            "ratios": nan(4, P, n), "peaks": nan(4, P, n), "condition_error": nan(P),
            "coeffs": nan(P, n, K), "status": [Status.OPTIMAL] * P, "messages": [""] * P}


def fill_rows(a: dict, rows: dict) -> None:
    """The rows of :func:`plan_certify` into the arrays of :func:`empty_rows`."""
    g = rows["index"]
    a["duration_s"][g], a["certified"][g], a["worst_ratio"][g] = rows["T"], rows["certified"], rows["worst_ratio"]
    a["condition_error"][g] = rows["condition_error"]
    n, K = rows["coeffs"].shape[1:]
    a["ratios"][:, g, :n], a["peaks"][:, g, :n] = rows["ratios"], rows["peaks"]
    a["coeffs"][g, :n] = 0.0
    a["coeffs"][g, :n, :K] = rows["coeffs"]


def fill_from_result(a: dict, i: int, res) -> None:
    """Row i of the array form from a SolveResult of a case solved one by one."""
    a["status"][i], a["messages"][i] = res.status, res.message
    a["certified"][i] = res.certified
    v, tr = res.verification, res.trajectory
    if tr is None or v is None:
        return
    a["duration_s"][i] = tr.duration
    a["worst_ratio"][i], a["condition_error"][i] = v.worst_ratio, v.condition_error
    n = tr.n_joints  # (the joint axis is padded with NaN for cases with fewer joints)
    for k, q in enumerate(QUANTITIES):
        a["peaks"][k, i, :n] = v.peaks[q]
        if q in v.ratios:
            a["ratios"][k, i, :n] = v.ratios[q]
    if tr.n_segments == 1:
        a["coeffs"][i, :n] = 0.0
        a["coeffs"][i, :n, : tr.coeffs.shape[2]] = tr.coeffs[0]


def many_result(names, a: dict, results: dict) -> ManyResult:
    return ManyResult(tuple(names), tuple(a["status"]), a["duration_s"], a["certified"],
                      a["worst_ratio"], a["ratios"], a["peaks"], a["condition_error"], a["coeffs"],
                      tuple(a["messages"]), results)


# ----------------------------------------------------------------------------- arrays in
def solve_arrays(start, end, *, velocity=None, acceleration=None, jerk=None, position=None,
                 degree: int = 5, no_overshoot=False, parallel: bool | None = None,
                 independent: bool = False) -> ManyResult:
    """Minimum-time point-to-point motions of P problems given as arrays, certified exactly.

    The inputs are what Ruckig's ``InputParameter`` holds, for many problems at once; the
    answer is what ``ot.solve`` gives on each problem's ``min_time_p2p`` case with
    ``method: min_time_fast`` (one synchronized polynomial of ``degree`` per problem, paper
    000), as one :class:`ManyResult`.

    Parameters
    ----------
    start, end : array_like, shape (P, n, m+1), or (n, m+1) for one problem
        Boundary states ``[x, x', x'']`` per joint in SI units (rad, rad/s, rad/s^2);
        ``m = (degree - 1) / 2`` (3 columns for quintics, 4 for septics).
    velocity, acceleration, jerk : array_like, optional
        ``|bound|`` per joint: a scalar, shape (n,) or (P, n); None = no bound. At least one.
    position : pair (lower, upper) of array_like, optional
        Position range, each a scalar, (n,) or (P, n).
    degree : int
        Odd polynomial degree >= 3.
    no_overshoot : bool or array_like (P,)
        Require ``sign(xf - x0) x' >= 0`` over the motion (per problem).
    parallel : bool, optional
        Spread the batched passes over numba's threads (default: for 256 problems or more).
    independent : bool
        The search accepts each time on its own exact margin and the certificate then checks
        it (two independent exact extrema computations per problem). Default False: the
        search's one exact evaluation is the certificate itself
        (:mod:`optitraj.methods.min_time.fastpath.jit_batch`); the same certificate, the same
        minimum (within 1e-13 relative), ~1 us less per problem.

    Returns
    -------
    ManyResult -- ``names`` are ``problem_0 .. problem_{P-1}``; ``results`` holds the
    problems the batched search could not prove minimal, solved through ``ot.solve``.

    Raises
    ------
    ValueError
        Naming the argument: a shape that does not fit, a value that is not finite, a bound
        that is not > 0, no rate bound, a position range with lower >= upper.
    """
    from ..curves.polynomial import _check_degree
    from ..methods.min_time.fastpath import JointLimits

    try:
        m = _check_degree(degree)
    except ValueError as e:
        raise ValueError(f"solve_arrays: degree: {e}") from None
    s0, s1 = _states("start", start, m), _states("end", end, m)
    if s1.shape != s0.shape:
        raise ValueError(f"solve_arrays: end has shape {s1.shape}, start {s0.shape}")
    P, n = s0.shape[:2]
    rates = [_bound(k, v, P, n) for k, v in (("velocity", velocity), ("acceleration", acceleration), ("jerk", jerk))]
    if velocity is None and acceleration is None and jerk is None:
        raise ValueError("solve_arrays: give at least one of velocity, acceleration, jerk")
    lo, hi = _position(position, P, n)
    no = _flags(no_overshoot, P)
    jl = JointLimits(lo, hi, *rates)
    full = _plan_certify_full(s0, s1, jl, no, degree, parallel, independent) if P else None
    if full is not None:  # (the compiled pass fills every row: NaN where it proves nothing)
        a = {"duration_s": full["T"], **{k: full[k] for k in ("certified", "worst_ratio", "ratios", "peaks",
                                                               "condition_error", "coeffs")},
             "status": [Status.OPTIMAL] * P, "messages": [""] * P}
        left = np.nonzero(~full["good"])[0].tolist()
    else:
        a = empty_rows(P, n, degree + 1)
        left = []
        if P:
            rows, left = plan_certify(s0, s1, jl, no, degree, parallel)
            fill_rows(a, rows)
    results = {}
    if P:
        for i in left:
            results[i] = _solve_row(s0[i], s1[i], jl, i, no[i], degree)
            fill_from_result(a, i, results[i])
    return many_result(_names(P), a, results)


@functools.lru_cache(maxsize=8)
def _names(P: int) -> tuple[str, ...]:
    """``problem_0 .. problem_{P-1}`` (a tuple: shared safely; Why cached: formatting them was
    ~0.07 us of a ~3 us problem)."""
    return tuple(f"problem_{i}" for i in range(P))


def _states(name, x, m):
    x = np.asarray(x, float) if not isinstance(x, np.ndarray) else x.astype(float, copy=False)
    if x.ndim == 2:
        x = x[None]
    if x.ndim != 3 or x.shape[2] != m + 1 or x.shape[1] == 0:
        raise ValueError(f"solve_arrays: {name} has shape {x.shape}; expected (P, n, {m + 1}) "
                         f"(x, x', x'' per joint) or (n, {m + 1}) for one problem")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"solve_arrays: {name} has values that are not finite")
    return np.ascontiguousarray(x)


def _per_joint(name, v, P, n, positive: bool):
    """``v`` (a scalar, (n,) or (P, n)) as a (P, n) array; ValueError naming ``name``."""
    try:
        b = np.broadcast_to(np.asarray(v, float), (P, n)).copy()
    except ValueError:
        raise ValueError(f"solve_arrays: {name} has shape {np.shape(v)}; expected a scalar, "
                         f"({n},) or ({P}, {n})") from None
    if not np.all(np.isfinite(b) & ((b > 0) if positive else True)):
        raise ValueError(f"solve_arrays: {name} must be finite" + (" and > 0" if positive else ""))
    return b


def _bound(name, v, P, n):
    return np.full((P, n), np.inf) if v is None else _per_joint(name, v, P, n, True)


def _position(pos, P, n):
    nan = np.full((P, n), np.nan)
    if pos is None:
        return nan, nan.copy()
    if len(pos) != 2:
        raise ValueError("solve_arrays: position must be a pair (lower, upper)")
    lo, hi = (_per_joint(f"position {k}", v, P, n, False) for k, v in zip(("lower", "upper"), pos))
    if not np.all(lo < hi):
        raise ValueError("solve_arrays: position lower bound must be < upper bound")
    return lo, hi


def _flags(no, P):
    a = np.asarray(no, bool)
    if a.ndim > 1 or (a.ndim == 1 and a.shape[0] != P):
        raise ValueError(f"solve_arrays: no_overshoot has shape {a.shape}; expected a bool or ({P},)")
    return np.broadcast_to(a, (P,)).copy()


def _solve_row(s0, s1, jl, i, no, degree):
    """Problem i through ``ot.solve`` on its ``min_time_p2p`` case (the unproven rows)."""
    from ..solving import solve_case
    from ..spec.loader import parse_spec

    lim = {k: getattr(jl, a)[i].tolist() for k, a in (("velocity", "vmax"), ("acceleration", "amax"),
                                                      ("jerk", "jmax")) if np.all(np.isfinite(getattr(jl, a)[i]))}
    if np.all(np.isfinite(jl.lo[i])):
        lim["position"] = np.c_[jl.lo[i], jl.hi[i]].tolist()
    case = {"name": f"problem_{i}", "kind": "min_time_p2p", "method": "min_time_fast",
            "start": s0.tolist(), "end": s1.tolist(), "limits": lim, "degree": degree,
            "no_overshoot": bool(no)}
    return solve_case(parse_spec({"name": "solve_arrays", "cases": [case]}).cases[0], "min_time_fast")
