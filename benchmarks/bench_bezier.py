"""Paper 004 real-time claim: Bezier replanning latency vs Ruckig, in one process.

Prints, for the same random start/target states (position + orientation, 6-D):

* latency of one closed-form replanning (k of eq. 3/5, control points, inner orientations of
  eq. 8, path rates, natural synchronized duration) -- ``optitraj.methods.bezier.fast.replan``;
* latency of the CVXPY/Clarabel QP for k (parametrized problem built once, solve per call);
* latency of Ruckig ``calculate()`` for 6 DoF (x, y, z and the rotation vector of
  ``o_{i+1} o_i^-1``) with comparable limits (1 m/s, 2 m/s^2, 10 m/s^3; 1 rad/s, 2 rad/s^2,
  10 rad/s^3);
* batched (vectorized numpy) replanning of 10,000 targets, per target;
* the geometry-only timings above are labelled as such: they are NOT a complete trajectory and
  are not compared with a target (Ruckig's ``calculate()`` is a complete one);
* motion comparison on a subset: duration and peak jerk of the complete verified Bezier plan
  (``plan_segment``: limits, TOPP-RA where needed, synchronization) vs Ruckig;
* the COMPLETE replanning with the jerk-limited law (:func:`complete`): geometry + both time
  laws (``optitraj.methods.bezier.jerk.replan_jerk_into``) vs Ruckig ``calculate()``, latency
  (scalar and batched), exact certification of every plan for v, a, j, durations; the targets
  (complete <= 3x Ruckig; batched per target <= Ruckig per call) are checked here only.

Like for like: Ruckig gets the SAME boundary states as our law, accelerations included (ours
start and end at ``C''(0) s0^2`` etc., not at rest): :func:`end_accelerations` reads them from
each plan (linear: exact; angular: a one-sided difference of the angular velocity over 1e-6 of
the duration; Ruckig's orientation DoFs are the rotation vector of ``o_{i+1} o_i^-1``, whose
rates at the start are the angular velocity and acceleration -- at the end, the same
approximation the velocities already use).

Usage: ``.venv/bin/python benchmarks/bench_bezier.py [--quick]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from optitraj.curves import quaternion as qt
from optitraj.methods.bezier.fast import replan, replan_batch

LIM = dict(k_min=0.35, alpha=5.0, dec=2.0, jerk=10.0, vmax=1.0, amax=2.0, w_max=1.0)


def random_states(n: int, seed: int = 1) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)

    def vec(scale, zero_frac):
        v = rng.normal(size=(n, 3))
        v *= scale * rng.uniform(0.2, 1.0, (n, 1)) / np.linalg.norm(v, axis=1, keepdims=True)
        v[rng.uniform(size=n) < zero_frac] = 0.0
        return v

    q0 = qt.normalize(rng.normal(size=(n, 4)))
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    q1 = qt.mul(qt.from_rotvec(axis * rng.uniform(0.1, 1.0, (n, 1))), q0)
    return {"p0": rng.uniform(-0.3, 0.3, (n, 3)), "v0": vec(0.2, 0.2), "q0": q0,
            "w0": vec(0.2, 0.2), "p1": rng.uniform(-0.3, 0.3, (n, 3)), "v1": vec(0.2, 0.2),
            "q1": q1, "w1": vec(0.2, 0.2)}


def per_call(fn, n_calls: int, repeats: int = 5) -> float:
    best = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for i in range(n_calls):
            fn(i)
        best.append((time.perf_counter() - t0) / n_calls)
    return float(np.median(best))


def end_accelerations(pos, sb, law) -> tuple[list[float], list[float]]:
    """Start and end accelerations (6-D: x, y, z, then angular) of one plan of ours.

    ``pos``: the position trajectory; ``sb`` the orientation's spherical Bezier and ``law`` its
    time law (``sample(t, order)``, ``tf``).
    """
    a = pos.sample(np.array([0.0, pos.tf]), 2)
    T = float(law.tf)
    h = 1e-6 * T

    def w(t):
        t = np.atleast_1d(float(t))
        return (sb.rate(np.clip(law.sample(t)[:, 0], 0.0, 1.0)) * law.sample(t, 1))[0]

    return ([*a[0], *((w(h) - w(0.0)) / h)], [*a[1], *((w(T) - w(T - h)) / h)])


def ruckig_takes(otg, inp, traj, Result) -> bool:
    """Whether Ruckig accepts and solves ``inp`` (it raises on a state beyond its limits)."""
    from ruckig import RuckigError

    try:
        return otg.calculate(inp, traj) in (Result.Working, Result.Finished)
    except RuckigError:
        return False


def ruckig_setup():
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    otg, inp, traj = Ruckig(6), InputParameter(6), Trajectory(6)
    inp.max_velocity = [1.0] * 3 + [1.0] * 3
    inp.max_acceleration = [2.0] * 3 + [2.0] * 3
    inp.max_jerk = [10.0] * 3 + [10.0] * 3
    return otg, inp, traj, Result


def ruckig_inputs(S, i):
    rv = qt.to_rotvec(qt.mul(S["q1"][i], qt.conj(S["q0"][i])))
    return ([*S["p0"][i], 0, 0, 0], [*S["v0"][i], *S["w0"][i]],
            [*S["p1"][i], *rv], [*S["v1"][i], *S["w1"][i]])


def main(quick: bool = False) -> None:
    n_lat = 300 if quick else 2000
    S = random_states(max(n_lat, 200))
    L = {k: [tuple(map(float, r)) for r in S[k]] for k in S}  # plain tuples: what a loop holds

    t_cf = per_call(lambda i: replan(L["p0"][i], L["v0"][i], L["q0"][i], L["w0"][i], L["p1"][i],
                                     L["v1"][i], L["q1"][i], L["w1"][i], **LIM), n_lat)

    from optitraj.methods.bezier.qp import solve_k_qp

    solve_k_qp(S["p0"][0], S["p1"][0], S["v0"][0], S["v1"][0], 0.35)  # build + compile once
    n_qp = 50 if quick else 300
    t_qp = per_call(lambda i: solve_k_qp(S["p0"][i], S["p1"][i], S["v0"][i], S["v1"][i], 0.35),
                    n_qp, repeats=3)

    otg, inp, traj, Result = ruckig_setup()
    R = [ruckig_inputs(S, i) for i in range(n_lat)]

    def rk(i):  # zero boundary accelerations: a reference latency only (no target below)
        inp.current_position, inp.current_velocity, inp.target_position, inp.target_velocity = R[i]
        inp.current_acceleration = [0.0] * 6
        inp.target_acceleration = [0.0] * 6
        return otg.calculate(inp, traj)

    bad = sum(rk(i) not in (Result.Working, Result.Finished) for i in range(n_lat))
    t_rk = per_call(rk, n_lat)

    N = 10_000
    B = random_states(N, seed=2)
    replan_batch(**{k: B[k][:10] for k in B}, **LIM)
    reps = []
    for _ in range(5):
        t0 = time.perf_counter()
        replan_batch(**B, **LIM)
        reps.append((time.perf_counter() - t0) / N)
    t_b = float(np.median(reps))
    # agreement of scalar and batched k (same formulas, two implementations)
    kk = np.array([replan(*(S[k][i] for k in ("p0", "v0", "q0", "w0", "p1", "v1", "q1", "w1")),
                          **LIM).k for i in range(50)])
    kb = replan_batch(**{k: S[k][:50] for k in S}, **LIM)["k"]

    print("paper 004 GEOMETRY-ONLY latency (k, control points, inner orientations, path rates; "
          "no time law, not a complete trajectory: not comparable with Ruckig, no target here; "
          "the complete replanning vs Ruckig is the last section)")
    print(f"  geometry only, closed form (scalar)  : {t_cf * 1e6:9.2f} us / replanning")
    print(f"  geometry only, CVXPY + Clarabel QP (k): {t_qp * 1e6:9.2f} us / call")
    print(f"  geometry only, batched numpy, N = {N}: {t_b * 1e6:9.3f} us / target "
          f"(total {t_b * N * 1e3:.2f} ms)")
    print(f"  for scale: Ruckig calculate(), 6 DoF, rest accelerations: {t_rk * 1e6:9.2f} us / call "
          f"({bad} non-working)")
    print(f"  ratio CVXPY / closed form   : {t_qp / t_cf:7.1f}")
    print(f"  scalar vs batched k, max |diff| over 50: {np.max(np.abs(kk - kb)):.2e}")
    n_j = 30 if quick else 200
    js = np.array([(solve_k_qp(S["p0"][i], S["p1"][i], S["v0"][i], S["v1"][i], 0.35).J,
                    solve_k_qp(S["p0"][i], S["p1"][i], S["v0"][i], S["v1"][i], 0.35, two=True).J)
                   for i in range(n_j)])
    gain = 1 - js[:, 1] / js[:, 0]
    print(f"\nbending energy J, single k vs kA/kB (k >= 0.35 s) on {n_j} targets: two-k lower by "
          f"median {100 * np.median(gain):.1f} %, max {100 * gain.max():.1f} %, "
          f"strictly lower on {np.mean(gain > 1e-9) * 100:.0f} % (never higher: "
          f"{bool(np.all(js[:, 1] <= js[:, 0] + 1e-9))})")
    motions(S, 8 if quick else 40, "fixed", 5.0)
    motions(S, 8 if quick else 40, "limits", 20.0)
    complete(quick)


def motions(S, n: int, k_floor: str, alpha: float) -> None:
    """Duration and peak jerk: complete verified Bezier plan vs Ruckig (time-optimal)."""
    from optitraj.certification import ruckig_to_trajectory
    from optitraj.methods.bezier.planner import (
        BezierReplanCase,
        SegmentInfeasible,
        plan_segment,
    )
    from optitraj.verify import exact_peaks

    otg, inp, traj, Result = ruckig_setup()
    rows, skipped, rejected = [], 0, 0
    for i in range(n):
        wp = []
        for e in ("0", "1"):
            wp.append({"xyz": S["p" + e][i].tolist(), "quaternion": S["q" + e][i].tolist(),
                       "velocity": S["v" + e][i].tolist(), "omega": S["w" + e][i].tolist()})
        case = BezierReplanCase.model_validate({
            "name": f"t{i}", "waypoints": wp, "k_min": 0.35, "k_floor": k_floor,
            "limits": {"velocity": 1.0, "acceleration": 2.0},
            "angular": {"max_speed": 1.0, "max_acceleration": 2.0, "max_deceleration": 2.0,
                        "max_jerk": 10.0, "alpha": alpha}})
        a = {"p": S["p0"][i], "v": S["v0"][i], "q": S["q0"][i], "w": S["w0"][i], "first": True}
        b = {"p": S["p1"][i], "v": S["v1"][i], "q": S["q1"][i], "w": S["w1"][i]}
        try:
            seg = plan_segment(a, b, case, name=f"t{i}")
        except SegmentInfeasible:
            skipped += 1
            continue
        (inp.current_position, inp.current_velocity, inp.target_position,
         inp.target_velocity) = ruckig_inputs(S, i)
        inp.current_acceleration, inp.target_acceleration = end_accelerations(
            seg.position, seg.spherical, seg.ori_law)
        if not ruckig_takes(otg, inp, traj, Result):
            rejected += 1
            continue
        rt = ruckig_to_trajectory(traj)
        jb = float(np.max(exact_peaks(seg.position, 3)["jerk"]))
        jr = float(np.max(exact_peaks(rt, 3)["jerk"][:3]))
        rows.append((seg.duration, traj.duration, jb, jr))
    r = np.array(rows)
    print(f"\nmotions, k_floor={k_floor}, alpha={alpha}: {len(rows)} of {n} targets planned "
          f"({skipped} with no Bezier time law within the limits; {rejected} where Ruckig "
          "rejects our boundary state, an end acceleration beyond its per-axis limit)")
    print(f"  duration  Bezier / Ruckig : median {np.median(r[:, 0] / r[:, 1]):.3f}, "
          f"min {np.min(r[:, 0] / r[:, 1]):.3f}, max {np.max(r[:, 0] / r[:, 1]):.3f}")
    print(f"  peak position jerk [m/s^3]: Bezier median {np.median(r[:, 2]):.3g} "
          f"(max {np.max(r[:, 2]):.3g}); Ruckig median {np.median(r[:, 3]):.3g} (limit 10)")


def _interleaved(fns, n_calls: list[int], repeats: int) -> list[float]:
    """Median per-call time of each fn (``n_calls[j]`` calls per round), the fns measured
    alternately in each round (same machine load)."""
    runs = [[] for _ in fns]
    for _ in range(repeats):
        for j, fn in enumerate(fns):
            t0 = time.perf_counter()
            for i in range(n_calls[j]):
                fn(i)
            runs[j].append((time.perf_counter() - t0) / n_calls[j])
    return [float(np.median(r)) for r in runs]


def traj_pos_duration(otg, inp, traj, S, i, acc) -> float:
    """Ruckig's duration for the position DoFs alone (x, y, z), same limits and boundary
    accelerations ``acc`` (start, end; 6-D each, the first three used)."""
    from ruckig import InputParameter, Ruckig, Trajectory

    o3, i3, t3 = Ruckig(3), InputParameter(3), Trajectory(3)
    i3.max_velocity, i3.max_acceleration, i3.max_jerk = [1.0] * 3, [2.0] * 3, [10.0] * 3
    cp, cv, tp, tv = ruckig_inputs(S, i)
    i3.current_position, i3.current_velocity = cp[:3], cv[:3]
    i3.target_position, i3.target_velocity = tp[:3], tv[:3]
    i3.current_acceleration, i3.target_acceleration = acc[0][:3], acc[1][:3]
    o3.calculate(i3, t3)
    return float(t3.duration)


def path_following(points: np.ndarray, v0: np.ndarray, v1: np.ndarray, t_law: float) -> tuple:
    """``path_topp`` on one cubic Bezier position curve with the bench's per-axis limits.

    The path speeds at the ends are those of the boundary velocities (``|v| / |B'(s)|``);
    returns (duration, ``t_law``, certified 0/1, solve time s).
    """
    import optitraj
    from optitraj.spec.loader import parse_spec

    P = np.asarray(points, float)
    d0, d1 = 3 * (P[1] - P[0]), 3 * (P[3] - P[2])
    sd = [float(np.linalg.norm(v) / np.linalg.norm(d)) if np.linalg.norm(d) > 1e-12 else 0.0
          for v, d in ((v0, d0), (v1, d1))]
    case = parse_spec({"name": "b", "cases": [{
        "name": "bezier", "kind": "path_min_time", "units": "m", "bezier": P.tolist(),
        "start_path_velocity": sd[0], "end_path_velocity": sd[1],
        "limits": {"velocity": 1.0, "acceleration": 2.0, "jerk": 10.0}}]}).cases[0]
    r = optitraj.solve(case, planner="path_topp")
    return (r.duration_s if r.trajectory is not None else np.nan, t_law, float(r.certified),
            r.solve_time_s)


def plan_accelerations(rows) -> list[tuple[list[float], list[float]]]:
    """Boundary accelerations of each planned row (zeros where no plan: Ruckig then gets rest)."""
    from optitraj.curves.bezier import CubicBezier, SphericalBezier, compose
    from optitraj.methods.bezier import jerk as mj
    from optitraj.methods.bezier.jerk_plan import law_trajectory

    out = []
    for row in rows:
        r = mj.unpack(row)
        if r is None:
            out.append(([0.0] * 6, [0.0] * 6))
            continue
        pos = compose(CubicBezier(r.control_points), law_trajectory(r.position))
        out.append(end_accelerations(pos, SphericalBezier(r.control_quaternions),
                                     law_trajectory(r.orientation)))
    return out


def complete(quick: bool = False) -> None:
    """Complete replanning (geometry + jerk-limited laws) vs Ruckig, like for like.

    Both sides, timed: from the boundary states already in memory to a complete timed
    trajectory in a preallocated output (Ruckig: ``calculate(input, trajectory)``, the 7-phase
    profiles of 6 DoF; ours: ``replan_jerk_into(out, ...)``, k, control points, inner
    orientations and the two double-S laws, synchronized). Neither side is certified or
    sampled inside the timing; the certificate (exact, v/a/j per axis) runs afterwards.
    """
    from optitraj.curves.bezier import CubicBezier, SphericalBezier, compose
    from optitraj.methods.bezier import jerk as mj
    from optitraj.methods.bezier.jerk_plan import (
        law_trajectory,
        orientation_peaks,
    )
    from optitraj.verify import Limits, verify

    n_lat, M = (300, 40) if quick else (2000, 200)
    S = random_states(max(n_lat, M), seed=3)
    L = {k: [tuple(map(float, r)) for r in S[k]] for k in S}
    lim = dict(k_min=0.35, alpha=5.0, dec=2.0, jerk=10.0, vmax=(1.0,) * 3, amax=(2.0,) * 3,
               jmax=(10.0,) * 3, w_max=1.0, dw_max=2.0, ddw_max=10.0)
    out = np.zeros(mj.OUT)
    keys = ("p0", "v0", "q0", "w0", "p1", "v1", "q1", "w1")
    args = [tuple(L[k][i] for k in keys) for i in range(n_lat)]
    mj.replan_jerk_into(out, *args[0], **lim)  # load / compile once, not timed
    otg, inp, traj, Result = ruckig_setup()
    R = [ruckig_inputs(S, i) for i in range(n_lat)]
    A = plan_accelerations(mj.replan_jerk_batch(**{k: S[k][:n_lat] for k in S}, **lim))
    for i in range(n_lat):
        inp.current_position, inp.current_velocity, inp.target_position, inp.target_velocity = R[i]
        inp.current_acceleration, inp.target_acceleration = A[i]
        if not ruckig_takes(otg, inp, traj, Result):  # same problem or none: rest for both
            A[i] = ([0.0] * 6, [0.0] * 6)

    def rk(i):  # the same boundary states as our law, accelerations included
        inp.current_position, inp.current_velocity, inp.target_position, inp.target_velocity = R[i]
        inp.current_acceleration, inp.target_acceleration = A[i]
        return otg.calculate(inp, traj)

    def ours(i):
        return mj.replan_jerk_into(out, *args[i], **lim)

    N = 10_000
    B = random_states(N, seed=4)
    buf = np.zeros((N, mj.OUT))
    bl = lim
    mj.replan_jerk_batch(**{k: B[k][:4] for k in B}, **bl)

    def batch(i):  # one call = a batch of 1000 targets (10 calls cover the N targets)
        sl = slice(1000 * (i % 10), 1000 * (i % 10 + 1))
        mj.replan_jerk_batch(**{k: B[k][sl] for k in B}, **bl, out=buf[sl])

    # Why interleaved rounds: the machine is shared; each round times both sides back to back
    t_rk, t_c, t_b = _interleaved([rk, ours, batch], [n_lat, n_lat, 10], 7)
    t_b /= 1000
    sb_rows = mj.replan_jerk_batch(**{k: S[k][:M] for k in S}, **bl)
    # certificate (not timed) and durations on M targets
    limits = Limits(velocity=1.0, acceleration=2.0, jerk=10.0)
    n_ok = n_plan = ori_ok = 0
    ratios, ratios_pos, ratios_ns, worst, steps = [], [], [], 0.0, 0
    path_rows: list[tuple] = []
    n_path = 5 if quick else 20
    from ruckig import InputParameter, Ruckig, Trajectory

    o3, i3, t3 = Ruckig(3), InputParameter(3), Trajectory(3)
    i3.max_velocity, i3.max_acceleration, i3.max_jerk = [1.0] * 3, [2.0] * 3, [10.0] * 3
    for i in range(M):
        r = mj.unpack(sb_rows[i])
        if r is None:
            continue
        n_plan += 1
        steps += r.steps != (0, 0)
        pos = compose(CubicBezier(r.control_points), law_trajectory(r.position))
        ver = verify(pos, limits, conditions=[(0.0, 1, S["v0"][i]), (pos.tf, 1, S["v1"][i]),
                                              (0.0, 0, S["p0"][i]), (pos.tf, 0, S["p1"][i])])
        n_ok += ver.certified
        worst = max(worst, ver.worst_ratio)
        op = orientation_peaks(SphericalBezier(r.control_quaternions),
                               law_trajectory(r.orientation), 801)
        ori_ok += (op["speed"] <= 1.0 + 1e-6 and op["acceleration"] <= 2.0 * 1.01
                   and op["jerk"] <= 10.0 * 1.01)
        (inp.current_position, inp.current_velocity, inp.target_position,
         inp.target_velocity) = ruckig_inputs(S, i)
        inp.current_acceleration, inp.target_acceleration = A[i]
        otg.calculate(inp, traj)
        ratios.append(r.duration / traj.duration)
        cp, cv, tp, tv = ruckig_inputs(S, i)
        i3.current_position, i3.current_velocity = cp[:3], cv[:3]
        i3.target_position, i3.target_velocity = tp[:3], tv[:3]
        i3.current_acceleration, i3.target_acceleration = A[i][0][:3], A[i][1][:3]
        o3.calculate(i3, t3)
        row = sb_rows[i].copy()  # the position law alone (before synchronization)
        c = mj.coefficients(row, 0, lim["vmax"], lim["amax"], lim["jmax"])
        p0 = mj.best_law(row[30], row[32], *c)
        pr = mj.refined(row, 0, p0, lim["vmax"], lim["amax"], lim["jmax"])
        ratios_pos.append(mj._dur(pr) / t3.duration)
        if len(path_rows) < n_path:  # the same curve, time-optimal path following (not timed above)
            path_rows.append(path_following(r.control_points, S["v0"][i], S["v1"][i], mj._dur(pr)))
        i3.current_position, i3.current_velocity = cp[3:], cv[3:]
        i3.target_position, i3.target_velocity = tp[3:], tv[3:]
        i3.current_acceleration, i3.target_acceleration = A[i][0][3:], A[i][1][3:]
        i3.max_velocity, i3.max_acceleration, i3.max_jerk = ([x / 3 ** 0.5] * 3 for x in (1.0, 2.0, 10.0))
        took = ruckig_takes(o3, i3, t3, Result)  # our end state may exceed the reduced limits
        i3.max_velocity, i3.max_acceleration, i3.max_jerk = [1.0] * 3, [2.0] * 3, [10.0] * 3
        if took:
            ratios_ns.append(r.duration / max(traj_pos_duration(otg, inp, traj, S, i, A[i]), t3.duration))
    q = np.percentile(ratios, [0, 10, 50, 90, 100])
    print("\ncomplete replanning, jerk-limited law (geometry + position and orientation laws, "
          "synchronized) vs Ruckig 6 DoF calculate(); same targets, same limits "
          "(1 m/s, 2 m/s^2, 10 m/s^3 per axis; 1 rad/s, 2 rad/s^2, 10 rad/s^3)")
    print(f"  complete replanning (scalar)    : {t_c * 1e6:8.2f} us   (compiled: {mj.COMPILED})")
    print(f"  Ruckig calculate(), 6 DoF       : {t_rk * 1e6:8.2f} us")
    print(f"  batched complete, N = {N}   : {t_b * 1e6:8.3f} us / target")
    print(f"  plans with a fallback step (k or alpha raised): {steps}/{n_plan}")
    print(f"  worst certified ratio (peak / limit, v a j): {worst:.3f}; orientation within its "
          f"limits on samples: {ori_ok}/{n_plan}")
    print(f"  duration / Ruckig 6 DoF: min {q[0]:.3f}, p10 {q[1]:.3f}, median {q[2]:.3f}, "
          f"p90 {q[3]:.3f}, max {q[4]:.3f}")
    print(f"  position law alone (before synchronization) / Ruckig 3 DoF x, y, z: median "
          f"{np.median(ratios_pos):.3f}")
    print(f"  duration / Ruckig with orientation limits / sqrt(3) per axis (so that its |w|, "
          f"|dw|, |ddw| stay within ours, which are norms), {len(ratios_ns)} targets it takes: "
          f"median {np.median(ratios_ns):.3f}")
    if path_rows:
        pr_ = np.array(path_rows, float)  # (T path_topp, T position law, certified, solve s)
        ok = pr_[:, 2] > 0
        rr = pr_[ok, 0] / pr_[ok, 1]
        print(f"  time-optimal path following (path_topp, jerk-limited NLP) on the same "
              f"Bezier curve and per-axis v/a/j limits, {len(path_rows)} plans: certified "
              f"{int(ok.sum())}/{len(path_rows)}; duration / the position law alone: median "
              + (f"{np.median(rr):.3f} (min {rr.min():.3f}, max {rr.max():.3f})" if ok.any() else "-")
              + f"; solve median {np.median(pr_[:, 3]) * 1e3:.0f} ms")
    print(f"complete replanning / Ruckig: {t_c / t_rk:.3f}   (target <= 3)   "
          f"{'OK' if t_c <= 3 * t_rk else 'MISSED'}")
    print(f"batched complete / Ruckig: {t_b / t_rk:.3f}   (target <= 1)   "
          f"{'OK' if t_b <= t_rk else 'MISSED'}")
    print(f"complete plans certified (v, a, j): {n_ok}/{M}")
    print(f"duration / Ruckig median: {q[2]:.3f}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    main(ap.parse_args().quick)
