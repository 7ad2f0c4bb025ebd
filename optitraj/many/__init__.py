"""Many independent point-to-point minimum-time cases in one vectorized pass: ``solve_many``.

``solve_many(cases)`` plans every ``min_time_p2p`` case that the compiled search can PROVE
minimal without the exact tm windows (one synchronized group, no window asked for: see
:func:`optitraj.methods.min_time.cases.window_skip_reason`) in one call of the batched
kernel (:func:`optitraj.methods.min_time.fastpath.proven.search_many`), and certifies all the
resulting polynomials with ONE call of the exact extrema kernel over every problem's pieces
(:func:`piece_extrema`). Every other case (several groups, windows needed, baselines, a search
that is not proven, bad input) is solved one by one by :func:`optitraj.solving.solve_case`,
so each result is exactly what ``ot.solve(case, "min_time_fast")`` returns.

Why the certificate is independent of the planner: it reads only the final polynomials'
coefficients (exact extrema of positions..jerk over each piece's continuous interval: ends and
real roots of the next derivative) and the case's limits and boundary states, never the
search's own margin.

Two output forms:

- a list of :class:`~optitraj.solving.SolveResult` (default), each verified by
  :func:`optitraj.verify.verify` from the extrema of the batched pass;
- ``as_arrays=True``: one :class:`ManyResult` of arrays (durations, certified flags, worst
  ratios, peaks, coefficients), the same exact certificate without per-case objects.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .extrema import keep_extrema
from .status import Status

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
    from .extrema_kernel import COMPILED
    from .extrema_kernel import piece_extrema as kernel

    return kernel(coeffs, durations, 3, parallel=COMPILED and coeffs.shape[0] >= 512)


# ----------------------------------------------------------------------------- certificate
def certify_arrays(coeffs, T, s0, s1, jl):
    """Exact certificate of P single-piece polynomials against their limits and boundary states.

    Parameters
    ----------
    coeffs : array (P, n, K) -- ascending powers of local time on [0, T]
    T : array (P,)
    s0, s1 : arrays (P, n, m+1) -- boundary states the polynomial must meet at 0 and T
    jl : JointLimits with arrays (P, n) (NaN position / inf rate: none)

    Returns
    -------
    dict of arrays: ``ratios`` (4, P, n), ``peaks`` (4, P, n), ``worst_ratio`` (P,),
    ``condition_error`` (P,), ``certified`` (P,), and the extrema ``(vmin, tmin, vmax, tmax)``.
    """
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
    fact = 1.0
    for k in range(s0.shape[2]):
        if k:
            c = c[..., 1:] * np.arange(1, c.shape[-1])
            fact *= k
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
    from .curves.polynomial import normalized_coefficients
    from .methods.min_time.fastpath.proven import search_many

    no = np.asarray(no_overshoot, bool)
    r = search_many(s0, s1, jl, no[:, None] if no.ndim == 1 else no, degree, parallel=parallel)
    P, n, w = s0.shape
    K = degree + 1
    ok = np.isfinite(r.T) & (r.T > 0)
    Tj = np.repeat(np.where(ok, r.T, 1.0), n)
    b = normalized_coefficients(s0.reshape(P * n, w), s1.reshape(P * n, w), Tj, degree)
    coeffs = (b / Tj[:, None] ** np.arange(K)[None, :]).reshape(P, n, K)
    coeffs[~ok] = np.nan
    return r, coeffs


# ----------------------------------------------------------------------------- cases
def _batchable(case, planner) -> bool:
    """True when the batched pass gives exactly what ``solve_case`` gives for this case."""
    from .methods.min_time.cases import window_skip_reason

    one_group = case.groups is None and (case.sync == "synchronized" or len(case.start) == 1)
    return (one_group and planner.accepts(case) is None and window_skip_reason(case) is not None
            and not case.baselines and not case.has_urdf  # (a robot: torque is sampled)
            and not getattr(case, "paper", None) and not getattr(case, "solver_options", None)
            and getattr(case, "time_limit_s", None) is None)


def case_arrays(cases):
    """Boundary states (P, n, m+1) and JointLimits (P, n) in SI of cases of one (n, degree).

    Why in bulk: converting each case through its methods (``states``, ``numeric_limits``)
    cost ~60 us per case, ten times the search; cases in radians with full state rows and
    limits given alike for all (one value, or one per joint) are read with a few numpy calls.
    """
    got = _bulk_arrays(cases)
    return got if got is not None else _case_arrays_one_by_one(cases)[:3]


def _bulk_arrays(cases):
    from .methods.min_time.fastpath import JointLimits

    n, m1 = cases[0].n_joints, (cases[0].degree - 1) // 2 + 1
    if any(c.units != "rad" or c.limits.position is not None or c.has_urdf for c in cases):
        return None
    try:
        s0, s1 = (np.array([getattr(c, k) for c in cases], float) for k in ("start", "end"))
        rates = [_bulk_rate([getattr(c.limits, k) for c in cases], n)
                 for k in ("velocity", "acceleration", "jerk")]
    except (ValueError, TypeError):  # ragged rows or limits given differently: one by one
        return None
    if s0.shape != (len(cases), n, m1) or s1.shape != s0.shape:
        return None
    nan = np.full((len(cases), n), np.nan)
    return s0, s1, JointLimits(nan, nan.copy(), *rates)


def _bulk_rate(values, n):
    """(P, n) array of one rate limit (inf = none) from each case's value (None, one, or n)."""
    if all(v is None for v in values):
        return np.full((len(values), n), np.inf)
    a = np.array(values, float)  # (ValueError for mixed forms)
    return np.broadcast_to(a[:, None] if a.ndim == 1 else a, (len(values), n)).copy()


def _case_arrays_one_by_one(cases):
    """As :func:`case_arrays` through each case's methods; also the SI Limits of each."""
    from .methods.min_time.fastpath import JointLimits

    states = [c.states() for c in cases]
    lims = [c.numeric_limits().for_joints(c.n_joints) for c in cases]
    n = cases[0].n_joints
    jls = [JointLimits.from_limits(L, (n,)) for L in lims]
    jl = JointLimits(*(np.stack([getattr(j, k) for j in jls]) for k in ("lo", "hi", "vmax", "amax", "jmax")))
    return np.stack([s[0] for s in states]), np.stack([s[1] for s in states]), jl, lims


def _shapes(cases, idx) -> dict[tuple[int, int], list[int]]:
    out: dict[tuple[int, int], list[int]] = {}
    for i in idx:
        out.setdefault((cases[i].n_joints, cases[i].degree), []).append(i)
    return out


def _search_stats(search_s: float, P: int) -> dict:
    return {"search_s": search_s / P, "scan_found": True, "window_min_s": None,
            "certificate": "exact margin at tm; minimum proven by the exchange bound",
            "batch": f"solve_many: one batched search of {P} problems (search_s is the share per problem)"}


def _batch_results(cases, planner, idx, parallel):
    """SolveResults of the batchable cases ``idx`` of one shape; the unproven ones are left
    out (returned as the second item) for ``solve_case``."""
    from .methods.min_time.base import proven_output
    from .methods.min_time.fastpath import NAMES
    from .solving import _finish

    sub = [cases[i] for i in idx]
    s0, s1, jl, lims = _case_arrays_one_by_one(sub)  # (the results carry each case's Limits)
    t = time.perf_counter()
    r, _ = plan_arrays(s0, s1, jl, [c.no_overshoot for c in sub], sub[0].degree, parallel)
    search_s = time.perf_counter() - t
    good = np.nonzero(r.proven & (r.margin >= 1e-13))[0]
    outs = [proven_output(sub[p], lims[p], float(r.T[p]),
                          {"constraint": NAMES[r.worst[p]], "joint": int(r.joint[p]),
                           "margin": float(r.margin[p]), "u": float(r.u[p])},
                          _search_stats(search_s, len(sub)), planner.solver_name) for p in good]
    if outs:  # one extrema pass over every trajectory, kept on each for its verification
        ext = piece_extrema(np.concatenate([o.trajectory.coeffs for o in outs]),
                            np.concatenate([o.trajectory.durations for o in outs]))
        for q, o in enumerate(outs):
            keep_extrema(o.trajectory, tuple(a[:, q:q + 1] for a in ext))
    done = {idx[p]: _finish(sub[p], planner, o, search_s / len(sub)) for p, o in zip(good, outs)}
    return done, _left(idx, good)


def _batch_arrays(cases, idx, parallel):
    """Array rows of the batchable cases ``idx`` (one shape) and the unproven ones left over."""
    sub = [cases[i] for i in idx]
    s0, s1, jl = case_arrays(sub)
    r, coeffs = plan_arrays(s0, s1, jl, [c.no_overshoot for c in sub], sub[0].degree, parallel)
    good = np.nonzero(r.proven & (r.margin >= 1e-13))[0]
    cert = certify_arrays(coeffs[good], r.T[good], s0[good], s1[good],
                          type(jl)(*(getattr(jl, k)[good] for k in ("lo", "hi", "vmax", "amax", "jmax"))))
    rows = {"index": np.asarray(idx)[good], "T": r.T[good], "coeffs": coeffs[good], **cert}
    return rows, _left(idx, good)


def _left(idx: list[int], good: np.ndarray) -> list[int]:
    """The entries of ``idx`` whose position is not in ``good`` (left for ``solve_case``)."""
    keep = np.ones(len(idx), bool)
    keep[good] = False
    return [i for i, k in zip(idx, keep) if k]


def _empty_arrays(cases) -> dict:
    P, n = len(cases), max((c.n_joints for c in cases), default=0)
    K = max((c.degree + 1 for c in cases), default=1)
    nan = lambda *s: np.full(s, np.nan)  # noqa: E731
    return {"duration_s": nan(P), "certified": np.zeros(P, bool), "worst_ratio": nan(P),
            "ratios": nan(4, P, n), "peaks": nan(4, P, n), "condition_error": nan(P),
            "coeffs": nan(P, n, K), "status": [Status.OPTIMAL] * P, "messages": [""] * P}


def _fill_from_result(a: dict, i: int, res) -> None:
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


def _many_arrays(cases, planner, batch_idx, parallel) -> ManyResult:
    from .solving import solve_case

    a = _empty_arrays(cases)
    rest = _left(list(range(len(cases))), np.asarray(batch_idx, int))
    for (_n, deg), idx in _shapes(cases, batch_idx).items():
        rows, left = _batch_arrays(cases, idx, parallel)
        rest += left
        g = rows["index"]
        a["duration_s"][g], a["certified"][g], a["worst_ratio"][g] = rows["T"], rows["certified"], rows["worst_ratio"]
        a["condition_error"][g] = rows["condition_error"]
        n = rows["coeffs"].shape[1]
        a["ratios"][:, g, :n], a["peaks"][:, g, :n] = rows["ratios"], rows["peaks"]
        a["coeffs"][g, :n] = 0.0
        a["coeffs"][g, :n, : deg + 1] = rows["coeffs"]
    results = {}
    for i in sorted(rest):
        results[i] = solve_case(cases[i], planner)
        _fill_from_result(a, i, results[i])
    return ManyResult(tuple(c.name for c in cases), tuple(a["status"]), a["duration_s"],
                      a["certified"], a["worst_ratio"], a["ratios"], a["peaks"],
                      a["condition_error"], a["coeffs"], tuple(a["messages"]), results)


def solve_many(cases, planner: str = "min_time_fast", *, as_arrays: bool = False,
               parallel: bool | None = None):
    """Plan and certify many independent cases of one kind, vectorized where it is exact.

    Parameters
    ----------
    cases : iterable of case models (one kind), e.g. ``MinTimeCase``
    planner : str
        ``"min_time_fast"`` on ``min_time_p2p`` cases takes the batched pass (module notes);
        any other planner or kind solves the cases one by one (as ``ot.solve``).
    as_arrays : bool
        Return one :class:`ManyResult` of arrays instead of a list of SolveResult (needs
        ``min_time_p2p`` cases and ``min_time_fast``).
    parallel : bool, optional
        Spread the batched search over numba's threads (default: for 256 problems or more).

    Returns
    -------
    list of SolveResult in the order of ``cases``, or ManyResult.

    Raises
    ------
    ValueError
        Cases of several kinds, or ``as_arrays`` with another planner or kind.
    """
    from .solving import get_planner, solve_case

    cases = list(cases)
    kinds = sorted({c.kind for c in cases})
    if len(kinds) > 1:
        raise ValueError(f"solve_many takes cases of one kind, got {kinds}")
    if not cases:
        return _many_arrays([], None, [], parallel) if as_arrays else []
    p = get_planner(planner, cases[0])
    if p.name != "min_time_fast" or kinds[0] != "min_time_p2p":
        if as_arrays:
            raise ValueError("as_arrays=True needs min_time_p2p cases and planner 'min_time_fast'")
        return [solve_case(c, p) for c in cases]
    p.warm_up()
    batch_idx = [i for i, c in enumerate(cases) if _batchable(c, p)]
    if as_arrays:
        return _many_arrays(cases, p, batch_idx, parallel)
    out: dict[int, object] = {}
    rest = _left(list(range(len(cases))), np.asarray(batch_idx, int))
    for idx in _shapes(cases, batch_idx).values():
        done, left = _batch_results(cases, p, idx, parallel)
        out.update(done)
        rest += left
    out.update({i: solve_case(cases[i], p) for i in rest})
    return [out[i] for i in range(len(cases))]
