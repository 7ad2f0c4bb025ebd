"""The numeric contract: the ranges of times, positions and limits a valid spec may hold.

A case that passes its model's checks is also checked here, by the loader, so that a spec
that validates can be planned and certified in double precision. Every rule is stated in SI
units (after the case's ``units``) and, where it compares two numbers, relative to the case's
own scale; every problem names the field, the value and the rule (README, "A spec"):

1. **Durations** (``tm``, ``duration``, ``T_total``, ``T1``, ``T2``, ``move_time``, ``show_tm``,
   ``tm_range``) lie in [:data:`T_MIN`, :data:`T_MAX`]; instants (``times``, ``t0``,
   ``shift_t0``, ``t_start``) within ±:data:`T_MAX`.
2. **Close times**: consecutive ``times`` differ by at least ``max(T_MIN, RESOLUTION x the
   largest |time|)``.
3. **Magnitudes**: positions and prescribed derivatives (boundary velocities, accelerations,
   jerks) are at most :data:`X_MAX` in magnitude.
4. **Near-repeated path waypoints** (cases without times: ``path_min_time``,
   ``waypoints_min_time``, ``multipoint_*``): consecutive waypoints are at least
   ``RESOLUTION x`` the path's scale apart (its chord length or its largest |position|,
   whichever is larger); B-spline knots that differ do so by ``RESOLUTION x`` their range.
5. **Limits against the motion**: a velocity, acceleration or jerk limit ``L`` and a joint's
   range of motion ``D`` give the time ``(D / L)^(1/k)`` any motion needs; it may not exceed
   ``T_MAX``. Where the case chooses the motion time (minimum-time kinds), the largest such
   time over the limits, the case's time scale, may not be below ``T_MIN``; and no limit may
   be so far above the others that its time, for the largest range of motion, is below
   ``RESOLUTION x`` the case's time scale (it could not bind, and its rows defeat a solver's
   scaling).
6. **Weights and path rates**: objective weights (``energy_weight``, ``jerk_weight``,
   ``xi_def``) at most :data:`W_MAX`; path velocities ``ds/dt`` (``start_path_velocity``,
   ``end_path_velocity``) at most ``1 / T_MIN``.
7. **Simulations**: controller rate at most :data:`ZOH_MAX`, bandwidth at most
   :data:`BANDWIDTH_MAX`, output spacing at least :data:`DT_MIN`, plant factors
   (``plant_mismatch``) at most :data:`MISMATCH_MAX`; an angular limit (``angular``) lets a
   half turn take at most :data:`T_MAX`. A simulation longer than its step bound
   (``optitraj.control.sim.MAX_SAMPLES``, ...) ends in status ``time_limit``.

Why these numbers: float64 carries ~16 digits (eps = 2.2e-16). A relative step of 1e-6 keeps
10 significant digits in the differences of neighbouring times or waypoints, which a
polynomial of degree <= 15 turns into rounding errors near the certificate's tolerance (1e-9);
smaller steps are below what the planners and the certificate can represent. Within
[1e-6, 1e6] s and |x| <= 1e6, the powers T^+-15 of a degree-15 polynomial's coefficients stay
within 1e+-90 and the coefficients themselves far inside the float range (no overflow, no
division by a zero length).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .common import UNIT_SCALE

T_MIN = 1e-6
T_MAX = 1e6
X_MAX = 1e6
RESOLUTION = 1e-6
W_MAX = 1e9
#: simulation kinds (tracking, mixing_control): fastest controller rate [Hz], finest output
#: spacing [s], largest closed-loop bandwidth [rad/s] (rule 7)
ZOH_MAX, DT_MIN, BANDWIDTH_MAX = 1e4, 1e-4, 1e3
#: largest factor (or payload in kg) of a simulated plant's parameters (rule 7)
MISMATCH_MAX = 1e3

#: objective weights (rule 6)
WEIGHTS = ("energy_weight", "jerk_weight", "xi_def")
#: rates of the path parameter s in [0, 1], 1/s (rule 6)
PATH_RATES = ("start_path_velocity", "end_path_velocity")

DURATIONS = ("tm", "duration", "T_total", "T1", "T2", "move_time", "show_tm")
INSTANTS = ("t0", "shift_t0", "t_start")
#: fields of time-free cases whose rows are a path (no times: the step between rows matters)
PATH_ROWS = ("positions", "points")
_RATE = (("velocity", 1), ("acceleration", 2), ("jerk", 3))
_SI = {1: "s", 2: "s²", 3: "s³"}

Problems = list[tuple[tuple, str]]


def _g(x: float) -> str:
    return f"{x:.6g}"


def _scales(case: Any, n: int) -> np.ndarray:
    """SI factor of each of ``n`` joints (from ``units``: one for all or one per joint)."""
    u = getattr(case, "units", "rad")
    if not isinstance(u, list):
        u = [u] * n
    u = (list(u) + [None] * n)[:n]
    return np.array([UNIT_SCALE.get(x, 1.0) if isinstance(x, str) else 1.0 for x in u])


def _unit(case: Any) -> str:
    u = getattr(case, "units", None)
    return u if isinstance(u, str) else "(case units)"


def _name(case: Any, j: int) -> str:
    try:
        return str(case.joint_names[j])
    except Exception:  # noqa: BLE001 - a name is a courtesy; the index says the same
        return f"joint {j + 1}"


def _matrix(rows: Any) -> np.ndarray | None:
    """Rows of numbers or of lists as an (R, n) float array, or None when ragged/empty."""
    if not isinstance(rows, (list, tuple)) or not rows:
        return None
    try:
        a = np.asarray(rows, float)
    except (TypeError, ValueError):
        return None
    return a[:, None] if a.ndim == 1 else (a if a.ndim == 2 else None)


def time_issues(case: Any) -> Problems:
    """Rules 1 and 2: durations, instants and the spacing of ``times``."""
    p: Problems = []
    for key in DURATIONS + ("tm_range",):
        v = getattr(case, key, None)
        vals = list(v) if key == "tm_range" and v is not None else [v]
        for i, x in enumerate(vals):
            if isinstance(x, (int, float)) and not T_MIN <= x <= T_MAX:
                path = (key, i) if key == "tm_range" else (key,)
                p.append((path, f"{x!r} s is outside the numeric contract's range of durations "
                          f"[{T_MIN:g}, {T_MAX:g}] s"))
    for key in INSTANTS:
        x = getattr(case, key, None)
        if isinstance(x, (int, float)) and abs(x) > T_MAX:
            p.append(((key,), f"{x!r} s is outside the numeric contract's range of times "
                      f"±{T_MAX:g} s"))
    t = getattr(case, "times", None)
    if isinstance(t, list) and len(t) >= 2:
        p += _spacing_issues(np.asarray(t, float))
    return p


def _spacing_issues(t: np.ndarray) -> Problems:
    p: Problems = []
    big = np.flatnonzero(np.abs(t) > T_MAX)
    for i in big:
        p.append((("times", int(i)), f"{float(t[i])!r} s is outside the numeric contract's range of "
                  f"times ±{T_MAX:g} s"))
    if big.size:
        return p
    scale = float(np.max(np.abs(t)))
    gap = max(T_MIN, RESOLUTION * scale)
    for i in np.flatnonzero(np.diff(t) < gap):
        p.append((("times", int(i) + 1), f"{float(t[i + 1])!r} s is {_g(t[i + 1] - t[i])} s "
                  f"after times[{i}] = {float(t[i])!r} s; the numeric contract needs consecutive times at "
                  f"least max({T_MIN:g} s, {RESOLUTION:g} x the largest |time| {_g(scale)} s) "
                  f"= {_g(gap)} s apart"))
    return p


def position_rows(case: Any) -> list[tuple[tuple, np.ndarray]]:
    """(field path, rows (R, n) in the case's units) of every position field of a case.

    ``start``/``end`` rows of point-to-point kinds are one row per joint ``[x, v, a, ...]``:
    their first column is returned, as a row of positions.
    """
    out: list[tuple[tuple, np.ndarray]] = []
    for key in ("positions", "points", "bezier"):
        a = _matrix(getattr(case, key, None))
        if a is not None:
            out.append(((key,), a))
    bs = getattr(case, "bspline", None)
    a = _matrix(getattr(bs, "control_points", None))
    if a is not None:
        out.append((("bspline", "control_points"), a))
    for pair in (("start", "end"), ("q_start", "q_end"), ("line_from", "line_to")):
        rows = [getattr(case, k, None) for k in pair]
        if all(isinstance(r, (list, tuple)) and r for r in rows):
            if all(isinstance(x, (list, tuple)) and x for r in rows for x in r):
                rows = [[x[0] for x in r] for r in rows]  # [x, v, a, ...] per joint
            a = _matrix(rows)
            if a is not None:
                out.append(((pair[0],), a))
    return out


def _walk(v: Any, path: tuple):
    """(path, number) of every number in nested lists."""
    if isinstance(v, (list, tuple)):
        for i, x in enumerate(v):
            yield from _walk(x, path + (i,))
    elif isinstance(v, (int, float)) and not isinstance(v, bool):
        yield path, float(v)


#: fields holding one value (or one [x, v, a, ...] row) per joint; the others hold rows
_PER_JOINT = ("start", "end", "q_start", "q_end", "line_from", "line_to", "start_velocity",
              "start_acceleration", "end_velocity", "end_acceleration")


def _joint(key: str, rel: tuple) -> int:
    """Joint index of a number at ``rel`` inside field ``key``."""
    if key in _PER_JOINT:
        return rel[0] if rel else 0
    return rel[1] if len(rel) > 1 else 0


def magnitude_issues(case: Any) -> Problems:
    """Rule 3: positions and prescribed derivatives at most X_MAX (SI) in magnitude."""
    keys = ("positions", "points", "bezier") + _PER_JOINT + ("velocities", "accelerations", "jerks")
    fields = [((k,), getattr(case, k, None)) for k in keys]
    bs = getattr(case, "bspline", None)
    fields.append((("bspline", "control_points"), getattr(bs, "control_points", None)))
    p: Problems = []
    for base, v in fields:
        if v is None:
            continue
        nums = list(_walk(v, base))
        n = 1 + max((_joint(base[0], path[len(base):]) for path, _ in nums), default=0)
        sc = _scales(case, n)
        for path, x in nums:
            if abs(x) * sc[_joint(base[0], path[len(base):])] > X_MAX:
                p.append((path, f"{x!r} {_unit(case)} is beyond the numeric contract's range "
                          f"of positions and their derivatives, ±{X_MAX:g} (in rad or m)"))
    return p


def path_issues(case: Any) -> Problems:
    """Rule 4: near-repeated waypoints of a time-free path, near-equal B-spline knots."""
    p: Problems = []
    if getattr(case, "times", None) is None:
        for key in PATH_ROWS:
            q = _matrix(getattr(case, key, None))
            if q is None or q.shape[0] < 2:
                continue
            q = q * _scales(case, q.shape[1])[None, :]
            steps = np.linalg.norm(np.diff(q, axis=0), axis=1)
            scale = max(float(np.sum(steps)), float(np.max(np.abs(q))))
            rows = getattr(case, key)
            for i in np.flatnonzero((steps > 0) & (steps < RESOLUTION * scale)):
                p.append(((key, int(i) + 1), f"{rows[i + 1]!r} is {_g(steps[i])} (rad or m) from "
                          f"the previous waypoint; the numeric contract needs consecutive waypoints at least "
                          f"{RESOLUTION:g} x the path's scale {_g(scale)} (its length or its "
                          f"largest |position|) apart, or remove the repeat"))
    bs = getattr(case, "bspline", None)
    knots = getattr(bs, "knots", None)
    if isinstance(knots, list) and len(knots) >= 2:
        t = np.asarray(knots, float)
        span = float(t[-1] - t[0])
        d = np.diff(t)
        for i in np.flatnonzero((d > 0) & (d < RESOLUTION * span)):
            p.append((("bspline", "knots", int(i) + 1), f"{float(t[i + 1])!r} is {_g(d[i])} after the "
                      f"previous knot; knots that differ must differ by at least {RESOLUTION:g} x "
                      f"the knot range {_g(span)} (or be equal)"))
    return p


def _chooses_time(case: Any) -> bool:
    return all(getattr(case, k, None) is None for k in DURATIONS + ("times", "tm_range"))


def limit_issues(case: Any) -> Problems:
    """Rule 5: the time each rate limit needs for the joints' range of motion."""
    lim = getattr(case, "limits", None)
    rows = position_rows(case)
    if lim is None or not rows or not all(hasattr(lim, k) for k, _ in _RATE):
        return []
    n = rows[0][1].shape[1]
    if any(r.shape[1] != n for _, r in rows):
        return []
    # (of control points only the ends lie on the curve: the range between them is what
    # the motion surely covers)
    q = np.vstack([r[[0, -1]] if path[0] in ("bezier", "bspline") else r for path, r in rows])
    q = q * _scales(case, n)[None, :]
    D = np.max(q, axis=0) - np.min(q, axis=0)
    p: Problems = []
    longest, source = 0.0, ""
    for key, k in _RATE:
        v = getattr(lim, key)
        if v is None:
            continue
        vals = np.broadcast_to(np.asarray(v, float), (n,)) if not isinstance(v, list) or \
            len(v) == n else None
        if vals is None:
            continue
        L = vals * _scales(case, n)
        for j in np.flatnonzero(D > 0):
            T = (D[j] / L[j]) ** (1.0 / k)
            if T > longest:
                longest, source = T, key
            if T > T_MAX:
                path = ("limits", key, int(j)) if isinstance(v, list) else ("limits", key)
                p.append((path, f"{_g(vals[j])} {_unit(case)}/{_SI[k]}: moving {_name(case, j)} "
                          f"over its range of {_g(D[j])} (rad or m) at this {key} takes at least "
                          f"{_g(T)} s, beyond the numeric contract's longest motion {T_MAX:g} s"))
    if not p and _chooses_time(case) and 0.0 < longest < T_MIN:
        p.append((("limits",), f"the limits let the whole motion take about {_g(longest)} s "
                  f"(set by the {source} limit), below the numeric contract's shortest motion "
                  f"{T_MIN:g} s: check the limits' values and units"))
    if not p and _chooses_time(case) and longest > 0.0:
        p += _unbinding_limits(case, lim, n, float(np.max(D)), longest)
    return p


def _unbinding_limits(case: Any, lim: Any, n: int, reach: float, longest: float) -> Problems:
    """Rule 5, last part: a limit so far above the others that it cannot bind.

    Why: a planner that chooses the motion time puts every limit into its program; one of
    1e303 beside limits of order 1 makes rows that no solver scales (seen: IPOPT stuck inside
    one iteration past its time limit). Measured against the largest range of motion
    ``reach`` and the motion's time scale ``longest`` (rule 5), not a joint's own range: a
    joint that hardly moves keeps any sensible limit.
    """
    p: Problems = []
    for key, k in _RATE:
        v = getattr(lim, key)
        if v is None or (isinstance(v, list) and len(v) != n):
            continue
        L = np.broadcast_to(np.asarray(v, float), (n,)) * _scales(case, n)
        user = np.broadcast_to(np.asarray(v, float), (n,))
        for j in range(n if isinstance(v, list) else 1):
            T = (reach / L[j]) ** (1.0 / k)
            if T < RESOLUTION * longest:
                path = ("limits", key, j) if isinstance(v, list) else ("limits", key)
                p.append((path, f"{_g(user[j])} {_unit(case)}/{_SI[k]} is so far above the other "
                          f"limits that it cannot bind: moving {_g(reach)} (rad or m) at it takes "
                          f"{_g(T)} s, under {RESOLUTION:g} x the motion's time scale "
                          f"{_g(longest)} s (the numeric contract); omit it or give a value in "
                          "that range"))
    return p


def scalar_issues(case: Any) -> Problems:
    """Rules 6 and 7: objective weights, path rates and simulation steps."""
    p: Problems = []
    for key in WEIGHTS:
        for path, x in _walk(getattr(case, key, None), (key,)):
            if abs(x) > W_MAX:
                p.append((path, f"{x!r} is beyond the numeric contract's largest objective "
                          f"weight {W_MAX:g}"))
    for key, bound, word in (("zoh_rate_hz", ZOH_MAX, "fastest controller rate"),
                             ("bandwidth", BANDWIDTH_MAX, "largest bandwidth")):
        x = getattr(case, key, None)
        if isinstance(x, (int, float)) and x > bound:
            p.append(((key,), f"{x!r} is beyond the numeric contract's {word} {bound:g} (a "
                      "simulation this fine or this stiff takes minutes or never ends)"))
    ang = getattr(case, "angular", None)
    for key, k in (("max_speed", 1), ("max_acceleration", 2), ("max_deceleration", 2),
                   ("max_jerk", 3)):
        x = getattr(ang, key, None)
        if isinstance(x, (int, float)) and x > 0 and (np.pi / x) ** (1.0 / k) > T_MAX:
            p.append((("angular", key), f"{x!r} rad/{_SI[k]}: a half turn at this limit takes "
                      f"{_g((np.pi / x) ** (1.0 / k))} s, beyond the numeric contract's longest "
                      f"motion {T_MAX:g} s"))
    mismatch = getattr(case, "plant_mismatch", None)
    for key, x in (mismatch.items() if isinstance(mismatch, dict) else ()):
        if isinstance(x, (int, float)) and abs(x) > MISMATCH_MAX:
            p.append((("plant_mismatch", key), f"{x!r} is beyond the numeric contract's largest "
                      f"plant factor {MISMATCH_MAX:g} (a plant this far from the model is too "
                      "stiff to simulate)"))
    x = getattr(case, "sample_dt_s", None)
    if isinstance(x, (int, float)) and x < DT_MIN:
        p.append((("sample_dt_s",), f"{x!r} s is below the numeric contract's finest sample "
                  f"spacing {DT_MIN:g} s"))
    for key in PATH_RATES:
        x = getattr(case, key, None)
        if isinstance(x, (int, float)) and abs(x) > 1 / T_MIN:
            p.append(((key,), f"{x!r} 1/s is beyond the numeric contract's fastest path rate "
                      f"1/{T_MIN:g} s = {1 / T_MIN:g} 1/s"))
    return p


def contract_issues(case: Any) -> Problems:
    """Every violation of the numeric contract by a validated case, as (field path, message)."""
    # Why errstate: the checks compare numbers up to the float range (a knot of 1e308, a
    # limit of 1e-300); an inf or 0 they give is a comparison result, not a warning to print
    with np.errstate(all="ignore"):
        p = time_issues(case) + scalar_issues(case)
        mag = magnitude_issues(case)
        if not mag:  # (a position beyond the range is the cause; paths and limits follow)
            p += path_issues(case) + limit_issues(case)
    return p + mag


def bindable_limits(velocity, acceleration, jerk, q: np.ndarray,
                    ratio: float = RESOLUTION) -> tuple:
    """The rate limits (SI, each (n,) or None) with every limit that cannot bind (rule 5's last
    part, with ``ratio`` for RESOLUTION) lowered to the largest value that still counts, for a
    planner's own program.

    For motions whose waypoints only the planner knows (poses solved by IK): the loader cannot
    apply rule 5 to them. Lowering such a limit changes no optimum (the motion never comes
    near it) and the result is still certified against the case's own limits.

    Parameters
    ----------
    velocity, acceleration, jerk : array (n,) or None
    q : array (R, n)
        The waypoints (SI).
    """
    out = [velocity, acceleration, jerk]
    q = np.asarray(q, float)
    reach = float(np.max(np.ptp(q, axis=0))) if q.size else 0.0
    if not reach > 0.0:
        return tuple(out)
    with np.errstate(all="ignore"):
        times = [(reach / np.asarray(L, float)) ** (1.0 / k)
                 for L, (_, k) in zip(out, _RATE) if L is not None]
        longest = max((float(np.max(t)) for t in times), default=0.0)
        if not longest > 0.0:
            return tuple(out)
        for i, (L, (_, k)) in enumerate(zip(out, _RATE)):
            if L is not None:
                out[i] = np.minimum(np.asarray(L, float), reach / (ratio * longest) ** k)
    return tuple(out)
