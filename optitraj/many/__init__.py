"""Many independent point-to-point minimum-time cases in one vectorized pass: ``solve_many``.

``solve_many(cases)`` plans every ``min_time_p2p`` case that the compiled search can PROVE
minimal without the exact tm windows (one synchronized group, no window asked for: see
:func:`optitraj.methods.min_time.cases.window_skip_reason`) in one call of the batched
kernel (:func:`optitraj.methods.min_time.fastpath.proven.search_many`), and certifies all the
resulting polynomials with ONE call of the exact extrema kernel over every problem's pieces
(:func:`piece_extrema`). Every other case (several groups, windows needed, baselines, a search
that is not proven, bad input) is solved one by one by :func:`optitraj.solving.solve_case`,
so each result is exactly what ``ot.solve(case, "min_time_fast")`` returns.

The array form (``as_arrays=True``, and :func:`solve_arrays`) takes one compiled pass that
searches, builds the coefficients and certifies each problem
(:mod:`optitraj.methods.min_time.fastpath.jit_batch`; there the search's one exact check at
its time is the certificate itself, ``solve_arrays(independent=True)`` keeps the two apart).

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

import itertools
import operator
import struct
import time

import numpy as np

from ..extrema import keep_extrema
from ..status import Status
from .arrays import (
    ATOL,
    QUANTITIES,
    RTOL,
    ManyResult,
    _left,
    certify_arrays,
    certify_arrays_numpy,
    empty_rows,
    fill_from_result,
    fill_rows,
    many_result,
    piece_extrema,
    plan_arrays,
    plan_certify,
    solve_arrays,
)

__all__ = ["ATOL", "QUANTITIES", "RTOL", "ManyResult", "case_arrays", "certify_arrays",
           "certify_arrays_numpy", "piece_extrema", "plan_arrays", "plan_certify", "solve_arrays",
           "solve_many"]

# ----------------------------------------------------------------------------- cases
def _batchable(cases, planner, alike=None) -> list[int]:
    """Positions of the cases for which the batched pass gives exactly what ``solve_case``
    gives; ``alike``: :func:`_alike` of the cases when they are (then the first case's
    verdict is every case's). (Why one call for all: the import below, once per case, was
    ~1 us of the ~2 us that reading a case's fields costs here.)"""
    from ..methods.min_time.cases import window_skip_reason

    if alike is not None and _fast_accepts(planner):
        return list(range(len(cases))) if _batchable_one(cases[0], planner, window_skip_reason) else []
    return [i for i, c in enumerate(cases) if _batchable_one(c, planner, window_skip_reason)]


#: every field :func:`_batchable_one` (with ``accepts`` and ``window_skip_reason``) and the bulk
#: reading of :func:`_alike_arrays` decide on, besides the states, limits and name
_SAME = ("kind", "groups", "sync", "energy_weight", "no_overshoot", "paper", "baselines", "robot",
         "solver_options", "time_limit_s", "degree", "units")
_same_fields = operator.itemgetter(*_SAME)
_DATA = ("start", "end", "limits", "name")


def _fast_accepts(planner) -> bool:
    """Whether ``planner.accepts`` is min_time_fast's own (it reads ``kind`` and
    ``energy_weight`` only), so that :func:`_alike` cases share its verdict."""
    from ..methods.min_time.fast import MinTimeFast

    return type(planner).accepts is MinTimeFast.accepts


def _alike(cases):
    """(starts, ends, limits, names) of cases that agree on every field of ``_SAME`` and on
    the number of joints, else None; then the first case's verdict of :func:`_batchable_one`
    is every case's. Why: asking each case (``accepts``, ``window_skip_reason``, its
    properties) was ~1 us per case of a ~4 us batched problem; the fields are read from each
    model's ``__dict__`` in C-level passes (a case without one of them: None), each case's
    tuple compared and dropped at once (Why: thousands of live tuples set off the garbage
    collector, ~0.3 us per case)."""
    try:
        dicts = list(map(vars, cases))
        if not all(map(operator.eq, map(_same_fields, dicts), itertools.repeat(_same_fields(dicts[0])))):
            return None
        starts, ends, lims, names = (list(map(operator.itemgetter(k), dicts)) for k in _DATA)
    except (KeyError, TypeError):
        return None
    lens = list(map(len, starts))
    return (starts, ends, lims, names) if lens.count(lens[0]) == len(lens) else None


def _batchable_one(case, planner, window_skip_reason) -> bool:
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
    from ..methods.min_time.fastpath import JointLimits

    n, m1 = cases[0].n_joints, (cases[0].degree - 1) // 2 + 1
    if any(c.units != "rad" or c.limits.position is not None or c.has_urdf for c in cases):
        return None
    try:
        s0, s1 = (_bulk_states([getattr(c, k) for c in cases], n, m1) for k in ("start", "end"))
        rates = [_bulk_rate([getattr(c.limits, k) for c in cases], n)
                 for k in ("velocity", "acceleration", "jerk")]
    except (ValueError, TypeError):  # ragged rows or limits given differently: one by one
        return None
    nan = np.full((len(cases), n), np.nan)
    return s0, s1, JointLimits(nan, nan.copy(), *rates)


def _bulk_states(rows, n, m1):
    """(P, n, m1) from P lists of n state rows of m1 values each; ValueError if any differs.

    Why ``fromiter`` over a flat chain and not ``np.array`` of the nested lists: ~3x faster
    (np.array discovers the shape of every nested list); the lengths are checked first."""
    ch = itertools.chain.from_iterable
    if set(map(len, rows)) != {n} or set(map(len, ch(rows))) != {m1}:
        raise ValueError("ragged states")
    return np.fromiter(ch(ch(rows)), float, count=len(rows) * n * m1).reshape(len(rows), n, m1)


def _bulk_rate(values, n):
    """(P, n) array of one rate limit (inf = none) from each case's value (None, one, or n)."""
    if values.count(None) == len(values):  # (C-level passes: a generator per value was
        return np.full((len(values), n), np.inf)  # ~0.1 us of a ~4 us batched problem)
    first = values[0]
    if len(set(map(id, values))) == 1:  # one limits object shared by every case: read once
        a = np.array(first, float)
        if a.ndim > 1:
            raise ValueError("a rate limit is one value or one per joint")
        return np.broadcast_to(a, (len(values), n)).copy()
    if set(map(type, values)) == {list} and set(map(len, values)) == {n}:  # one per joint in
        out = np.empty((len(values), n))  # every case: packed, as in _packed_states
        try:
            struct.Struct(f"{out.size}d").pack_into(out, 0, *itertools.chain.from_iterable(values))
            return out
        except struct.error:  # (a value that is not a number: as np.array below)
            pass
    a = np.array(values, float)  # (ValueError for mixed forms)
    return np.broadcast_to(a[:, None] if a.ndim == 1 else a, (len(values), n)).copy()


def _case_arrays_one_by_one(cases):
    """As :func:`case_arrays` through each case's methods; also the SI Limits of each."""
    from ..methods.min_time.fastpath import JointLimits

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
    from ..methods.min_time.base import proven_output
    from ..methods.min_time.fastpath import NAMES
    from ..solving import _finish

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
    rows, left = plan_certify(s0, s1, jl, [c.no_overshoot for c in sub], sub[0].degree, parallel)
    rows["index"] = np.asarray(idx)[rows["index"]]
    return rows, [idx[i] for i in left]


def _alike_arrays(cases, planner, parallel, got) -> ManyResult | None:
    """:func:`_many_arrays` of cases that are all batchable and :func:`_alike`, in radians,
    without position limits and with full state rows: the arrays read in one pass per field
    and the compiled pass's arrays taken whole (no per-shape rows to gather and scatter).
    None when the cases are not such (or numba is missing): the general path."""
    from ..methods.min_time.cases import window_skip_reason
    from ..methods.min_time.fastpath import JointLimits
    from .arrays import _plan_certify_full

    c0 = cases[0]
    if got is None or not _fast_accepts(planner) or c0.units != "rad" \
            or not _batchable_one(c0, planner, window_skip_reason):
        return None
    starts, ends, lims, names = got
    P, n, m1 = len(cases), len(starts[0]), (c0.degree - 1) // 2 + 1
    rates = _alike_rates(lims, n)
    s = _packed_states(starts, ends, n, m1)
    if rates is None or s is None:
        return None
    nan = np.full((P, n), np.nan)
    jl = JointLimits(nan, nan.copy(), *rates)
    full = _plan_certify_full(s[0], s[1], jl, np.zeros(P, bool), c0.degree, parallel, False)
    if full is None:
        return None
    a = {"duration_s": full["T"], **{k: full[k] for k in ("certified", "worst_ratio", "ratios", "peaks",
                                                           "condition_error", "coeffs")},
         "status": [Status.OPTIMAL] * P, "messages": [""] * P}
    from ..solving import solve_case

    results = {}
    for i in np.nonzero(~full["good"])[0].tolist():  # (unproven: one by one, as the general path)
        results[i] = solve_case(cases[i], planner)
        fill_from_result(a, i, results[i])
    return many_result(names, a, results)


def _packed_states(starts, ends, n, m1):
    """(2, P, n, m1) array of the start and end rows of P cases of n joints, or None unless
    every row has m1 values. Why ``struct``: packing the floats straight into the array is
    ~2x faster than ``np.fromiter`` over the same chain. Why the count suffices: the case
    model allows 1..m1 values per row and n rows in ``end``, so P * n * m1 values in all
    means every row is full. Why case by case (each case's start rows, then its end rows)
    and not every start before every end: a case's values lie near each other in memory, so
    each is read while its neighbours are in cache (~40 % less time on the bench's cases)."""
    P = len(starts)
    out = np.empty((P, 2, n, m1))
    ch = itertools.chain.from_iterable
    try:
        struct.Struct(f"{out.size}d").pack_into(out, 0, *ch(map(ch, map(operator.add, starts, ends))))
    except (struct.error, TypeError):  # (short rows, or a value that is not a number)
        return None
    return np.ascontiguousarray(out.transpose(1, 0, 2, 3))


def _alike_rates(lims, n):
    """(velocity, acceleration, jerk) limits (P, n) of P LimitsSpec without a position
    range, as :func:`_bulk_rate`; None when one has a position range or the values differ in
    form (one by one then)."""
    try:
        first = lims[0]
        if len(set(map(id, lims))) == 1:  # (one limits object shared by every case)
            cols = [[v] * len(lims) for v in (first.position, first.velocity, first.acceleration,
                                               first.jerk)]
        else:
            ld = list(map(vars, lims))
            cols = [list(map(operator.itemgetter(k), ld)) for k in ("position", "velocity", "acceleration", "jerk")]
        if cols[0].count(None) != len(lims):
            return None
        pair = _per_joint_pair(cols[1], cols[2], n)
        if pair is not None:
            return [*pair, _bulk_rate(cols[3], n)]
        return [_bulk_rate(list(v), n) for v in cols[1:]]
    except (ValueError, TypeError, AttributeError, KeyError):
        return None


def _per_joint_pair(vel, acc, n):
    """(velocity, acceleration) limits (P, n) when every case gives both as lists of n values
    (else None: :func:`_bulk_rate` then reads each), packed case by case (Why: a case's two
    lists lie near each other in memory; ~30 % less time than one pass per quantity). Lists
    shared by every case are left to :func:`_bulk_rate`, which reads them once."""
    if len(set(map(id, vel))) == 1 or len(set(map(id, acc))) == 1:
        return None
    if not (set(map(type, vel)) == {list} == set(map(type, acc)) and set(map(len, vel)) == {n} == set(map(len, acc))):
        return None
    out = np.empty((len(vel), 2, n))
    try:
        struct.Struct(f"{out.size}d").pack_into(out, 0, *itertools.chain.from_iterable(map(operator.add, vel, acc)))
    except struct.error:  # (a value that is not a number: as np.array in _bulk_rate)
        return None
    return out[:, 0].copy(), out[:, 1].copy()


def _many_arrays(cases, planner, batch_idx, parallel) -> ManyResult:
    from ..solving import solve_case

    P, n = len(cases), max((c.n_joints for c in cases), default=0)
    a = empty_rows(P, n, max((c.degree + 1 for c in cases), default=1))
    rest = _left(list(range(len(cases))), np.asarray(batch_idx, int))
    for idx in _shapes(cases, batch_idx).values():
        rows, left = _batch_arrays(cases, idx, parallel)
        rest += left
        fill_rows(a, rows)
    results = {}
    for i in sorted(rest):
        results[i] = solve_case(cases[i], planner)
        fill_from_result(a, i, results[i])
    return many_result(tuple(c.name for c in cases), a, results)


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
    from ..solving import get_planner, solve_case

    cases = list(cases)
    alike = _alike(cases) if cases else None  # (cases alike share one kind)
    kinds = [cases[0].kind] if alike is not None else sorted({c.kind for c in cases})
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
    if as_arrays:
        fast = _alike_arrays(cases, p, parallel, alike)
        return fast if fast is not None else _many_arrays(cases, p, _batchable(cases, p, alike), parallel)
    batch_idx = _batchable(cases, p, alike)
    out: dict[int, object] = {}
    rest = _left(list(range(len(cases))), np.asarray(batch_idx, int))
    for idx in _shapes(cases, batch_idx).values():
        done, left = _batch_results(cases, p, idx, parallel)
        out.update(done)
        rest += left
    out.update({i: solve_case(cases[i], p) for i in rest})
    return [out[i] for i in range(len(cases))]
