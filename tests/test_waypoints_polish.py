"""The LP polish of ``accuracy: fast`` (issue 12): for given piece durations, the knot states it
returns satisfy every Bernstein control-point bound, hence the exact limits; durations that no
states can follow are reported as infeasible."""

import numpy as np
from hypothesis import event, given, settings
from hypothesis import strategies as st

import optitraj as ot
from optitraj.methods.waypoints.bernstein import (
    BACKOFF,
    BACKOFF_MUL,
    control_point_peaks,
    piece_coeffs,
    warm_start,
)
from optitraj.methods.waypoints.polish import polish_states


def _case(q, lim, degree=5):
    return ot.parse_spec({"name": "t", "cases": [{"name": "c", "kind": "waypoints_min_time", "positions": q,
                                                    "limits": lim, "degree": degree}]}).cases[0]


def _random(seed, W, n, degree=5):
    rng = np.random.default_rng(seed)
    q = np.clip(np.cumsum(rng.uniform(-0.6, 0.6, (W, n)), axis=0), -1.5, 1.5).round(4)
    v = rng.uniform(0.8, 2.0, n)
    lim = {"velocity": v.round(3).tolist(), "acceleration": (2.5 * v).round(3).tolist(),
           "jerk": (15 * v).round(3).tolist(), "position": [-2.0, 2.0]}
    return q, _case(q.tolist(), lim, degree), rng


def _assemble(T, q, qf, dv, b0, b1, pieces, deg=5):
    K = T.size
    knots, it = [], iter(qf)
    for k in range(K + 1):
        knots.append(q[k // pieces] if k % pieces == 0 else next(it))
    states = [b0] + list(dv) + [b1]
    return ot.Trajectory(np.concatenate([[0.0], np.cumsum(T)]), piece_coeffs(T, states, np.array(knots), deg))


@given(seed=st.integers(0, 2**31 - 1), W=st.integers(2, 6), shrink=st.floats(0.6, 1.0), S=st.integers(1, 2),
       degree=st.sampled_from([5, 7]))
@settings(max_examples=30, deadline=None)
def test_polished_states_satisfy_every_control_point_bound_and_the_exact_limits(seed, W, shrink, S, degree):
    q, case, rng = _random(seed, W, 3, degree)
    lim = case.numeric_limits()
    n, pieces, m = 3, case.pieces_per_segment, (degree - 1) // 2
    b0, b1 = np.zeros((m, n)), np.zeros((m, n))
    T_seg, _ = warm_start(case, lim, q, b0, b1, S)
    T = np.repeat(T_seg / pieces, pieces) * shrink  # some of these are infeasible, most are not
    K = T.size
    target_q = rng.uniform(-1, 1, (sum(1 for k in range(1, K) if k % pieces), n))
    target_d = rng.normal(size=(K - 1, m, n))  # far from feasible on purpose
    out = polish_states(T, q, b0, b1, lim, degree, pieces, S, target_q, target_d, BACKOFF, BACKOFF_MUL)
    event("infeasible durations" if out is None else "polished")
    if out is None:
        return
    traj = _assemble(T, q, *out, b0, b1, pieces, degree)
    # oracle 1: the control points (convex hull) respect the limits
    cp = control_point_peaks(traj, S)
    for k, cap in ((1, lim.velocity), (2, lim.acceleration), (3, lim.jerk)):
        assert np.all(cp[k] <= cap * (1 + 1e-9)), (k, cp[k], cap)
    # oracle 2: the exact root-based certificate, independent of the bound
    v = ot.verify(traj, lim)
    assert v.certified, v.worst_ratio
    np.testing.assert_allclose(traj.sample(traj.breaks[::pieces]), q, atol=1e-9)  # through the waypoints


def test_feasible_states_are_kept_and_impossible_durations_are_reported():
    q, case, _ = _random(3, 5, 3)
    lim = case.numeric_limits()
    b0, b1 = np.zeros((2, 3)), np.zeros((2, 3))
    T_seg, chain = warm_start(case, lim, q, b0, b1, 1)  # the stretched chain satisfies every row
    pieces = case.pieces_per_segment
    T = np.repeat(T_seg / pieces, pieces)
    t_knots = np.concatenate([[0.0], np.cumsum(T)])
    free = [k for k in range(1, T.size) if k % pieces]
    tq = chain.sample(t_knots[free])
    td = np.stack([chain.sample(t_knots[1:-1], o) for o in (1, 2)], axis=1)
    qf, dv = polish_states(T, q, b0, b1, lim, 5, pieces, 1, tq, td, BACKOFF, BACKOFF_MUL)
    np.testing.assert_allclose(qf, tq, atol=1e-12)  # already feasible: unchanged
    np.testing.assert_allclose(dv, td, atol=1e-12)
    # a segment shorter than |dq| / v_max cannot be followed by any states (mean-value theorem)
    dq = np.abs(np.diff(q, axis=0))
    too_short = np.repeat((dq / lim.velocity).max(axis=1) * 0.9 / pieces, pieces)
    assert polish_states(too_short, q, b0, b1, lim, 5, pieces, 1, tq, td, BACKOFF, BACKOFF_MUL) is None
