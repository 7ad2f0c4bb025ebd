"""waypoints_ipopt with limits by construction (issue 12): the Bernstein control-point bound
against the exact extrema, the fallback chain, the spec options."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import optitraj as ot
from optitraj.methods.waypoints.bernstein import bernstein_matrix, control_point_peaks

LIM = {"velocity": [1.0, 1.2, 0.8], "acceleration": [2.0, 2.5, 1.5], "jerk": [10.0, 12.0, 8.0],
       "position": [-2.0, 2.0]}
Q = [[0.0, 0.2, -0.3], [0.6, -0.2, 0.1], [0.9, 0.4, 0.5], [0.2, 0.1, 0.9]]


def _case(**kw):
    c = {"name": "c", "kind": "waypoints_min_time", "positions": Q, "limits": LIM, **kw}
    return ot.parse_spec({"name": "t", "cases": [c]}).cases[0]


@given(degree=st.sampled_from([3, 5, 7]), order=st.integers(0, 3), S=st.integers(1, 4),
       seed=st.integers(0, 2**31 - 1))
@settings(max_examples=60, deadline=None)
def test_control_points_reproduce_the_polynomial_on_each_sub_interval(degree, order, S, seed):
    # oracle: numpy's polynomial evaluation of the derivative vs the Bernstein form
    from math import comb

    rng = np.random.default_rng(seed)
    b = rng.normal(size=degree + 1)
    C = bernstein_matrix(degree, order, S)
    d = degree - order
    ctrl = C @ b
    dpoly = np.polynomial.Polynomial(b).deriv(order) if order else np.polynomial.Polynomial(b)
    for s in range(S):
        beta = ctrl[s * d:(s + 1) * d + 1]  # neighbouring sub-intervals share one point
        x = rng.uniform(0, 1, 5)
        bern = sum(beta[i] * comb(d, i) * x**i * (1 - x) ** (d - i) for i in range(d + 1))
        np.testing.assert_allclose(bern, dpoly((s + x) / S), rtol=1e-9, atol=1e-9)


@given(seed=st.integers(0, 2**31 - 1), S=st.integers(1, 3), n_pieces=st.integers(1, 3),
       slack=st.floats(1.0, 1.5))
@settings(max_examples=60, deadline=None)
def test_exact_peaks_never_exceed_limits_satisfied_by_the_control_points(seed, S, n_pieces, slack):
    # random quintic pieces; limits chosen so that every control point satisfies them (the
    # largest |control point| times a slack >= 1): the exact root-based peaks stay below
    rng = np.random.default_rng(seed)
    durations = rng.uniform(0.05, 3.0, n_pieces)
    traj = ot.Trajectory(np.concatenate([[0.0], np.cumsum(durations)]), rng.normal(size=(n_pieces, 2, 6)))
    cp = control_point_peaks(traj, S)
    exact = ot.exact_peaks(traj)
    for k, name in enumerate(("position", "velocity", "acceleration", "jerk")):
        limit = cp[k] * slack
        assert np.all(exact[name] <= limit * (1 + 1e-12)), (name, exact[name], limit)
    # halving every sub-interval tightens the bound (de Casteljau), and it stays an upper bound
    fine = control_point_peaks(traj, 2 * S)
    for k, name in enumerate(("position", "velocity", "acceleration", "jerk")):
        assert np.all(exact[name] <= fine[k] * (1 + 1e-12))
        assert np.all(fine[k] <= cp[k] * (1 + 1e-12))

def test_default_is_one_bernstein_solve_certified_exactly():
    r = ot.solve(_case(start_velocity=[0.3, -0.2, 0.1], start_acceleration=[0.4, 0.0, -0.3]))
    assert r.status.ok and r.certified and r.verification.method == "exact"
    assert r.metrics["bounds"] == "bernstein S=1 ipm" and len(r.solver_stats["solves"]) == 1
    assert r.solver_stats["solves"][0]["polish"]["duration_scale"] == 1.0
    # conservative by construction: never above a limit, but some limit close to active
    assert 0.97 <= r.verification.worst_ratio <= 1.0
    two = ot.solve(_case(start_velocity=[0.3, -0.2, 0.1], start_acceleration=[0.4, 0.0, -0.3], subdivisions=2,
                         accuracy="tight"))
    assert two.status == ot.Status.OPTIMAL and two.certified and two.metrics["bounds"] == "bernstein S=2"
    assert two.metrics["constraints"] > r.metrics["constraints"]


def test_fast_and_tight_agree_on_the_duration():
    # the fast mode stops IPOPT early and takes the states from the LP: its duration is the
    # tight solve's up to the loose tolerance (measured 0.0-0.3 % on the bench family)
    kw = {"start_velocity": [0.3, -0.2, 0.1], "start_acceleration": [0.4, 0.0, -0.3]}
    fast, tight = ot.solve(_case(**kw)), ot.solve(_case(accuracy="tight", **kw))
    assert fast.certified and tight.certified and tight.metrics["bounds"] == "bernstein S=1"
    assert tight.duration_s * (1 - 1e-3) <= fast.duration_s <= tight.duration_s * 1.005
    assert fast.metrics["constraints"] < tight.metrics["constraints"]  # no position rows in the NLP


def test_fallback_chain_reaches_the_grid_method_and_is_certified():
    # a one-iteration cap makes every Bernstein solve stop early: the chain goes S=2 ipm ->
    # S=2 fast -> S=2 -> S=1 -> grid + refinement, and says so
    r = ot.solve(_case(positions=Q[:2], ipopt_max_iter=1, subdivisions=2))  # one segment: the grid part is quick
    assert r.certified and r.status.ok
    fb = r.solver_stats["fallback"]
    assert fb[:4] == ["bernstein S=2 ipm: interior point max_iter",
                      "bernstein S=2 fast: IPOPT Maximum_Iterations_Exceeded",
                      "bernstein S=2: IPOPT Maximum_Iterations_Exceeded",
                      "bernstein S=1: IPOPT Maximum_Iterations_Exceeded"]
    assert fb[4] == "grid" and r.metrics["bounds"] == "grid (fallback)"
    ref = ot.solve(_case(positions=Q[:2]))
    assert r.duration_s <= ref.duration_s * (1 + 1e-6)  # the exact-limit method is not worse


def test_start_acceleration_above_its_limit_is_infeasible_with_reason():
    r = ot.solve(_case(start_acceleration=[0.0, 3.0, 0.0]))
    assert r.status == ot.Status.INFEASIBLE and r.trajectory is None
    assert r.message == "start acceleration of q2 is 3, above its limit 2.5"
    assert r.suggestion == "raise the acceleration limit of q2 to 3"


def test_bad_subdivisions_names_the_field():
    with pytest.raises(ot.SpecError) as info:
        _case(subdivisions=0)
    assert any(str(i).startswith("cases[0].subdivisions") for i in info.value.issues)
