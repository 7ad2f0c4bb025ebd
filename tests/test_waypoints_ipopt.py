"""waypoints_ipopt (issue 8): pass-through, boundary states, limit activity, agreement with the
paper-000 point-to-point solver, infeasibility diagnosis, time-vs-smoothness. The default bounds
are Bernstein control points (issue 12, tests/test_waypoints_bernstein.py); the grid + refinement
method (``bounds: grid``, the last fallback) keeps its tests here."""

import numpy as np
import pytest

import optitraj as ot

ROOT = __import__("pathlib").Path(__file__).parent.parent
LIM = {"velocity": [1.0, 1.2, 0.8], "acceleration": [2.0, 2.5, 1.5], "jerk": [10.0, 12.0, 8.0],
       "position": [-2.0, 2.0]}
Q = [[0.0, 0.2, -0.3], [0.6, -0.2, 0.1], [0.9, 0.4, 0.5], [0.2, 0.1, 0.9]]
V0, A0 = [0.3, -0.2, 0.1], [0.4, 0.0, -0.3]


def _case(**kw):
    c = {"name": "c", "kind": "waypoints_min_time", "positions": Q, "limits": LIM, **kw}
    return ot.parse_spec({"name": "t", "cases": [c]}).cases[0]


@pytest.fixture(scope="module")
def moving_start():
    return ot.solve(_case(start_velocity=V0, start_acceleration=A0))


@pytest.fixture(scope="module")
def moving_start_grid():
    return ot.solve(_case(start_velocity=V0, start_acceleration=A0, bounds="grid"))


def test_certified_exactly_and_passes_through_to_1e9(moving_start):
    r = moving_start
    assert r.status == ot.Status.OPTIMAL and r.certified and r.verification.method == "exact"
    tr = r.trajectory
    t_way = tr.breaks[:: r.metrics["pieces_per_segment"]]
    np.testing.assert_allclose(tr.sample(t_way, 0), np.array(Q), atol=1e-9)
    np.testing.assert_allclose(tr.sample(tr.t0, 1), V0, atol=1e-9)
    np.testing.assert_allclose(tr.sample(tr.t0, 2), A0, atol=1e-9)
    np.testing.assert_allclose(tr.sample(np.array([tr.tf]), 1, clip=False)[0], 0.0, atol=1e-9)
    np.testing.assert_allclose(tr.sample(np.array([tr.tf]), 2, clip=False)[0], 0.0, atol=1e-9)
    # C2 at every knot (quintic pieces)
    for tb in tr.breaks[1:-1]:
        for k in range(3):
            left = tr.sample(np.array([tb - 1e-10]), k, clip=False)[0]
            right = tr.sample(np.array([tb]), k)[0]
            np.testing.assert_allclose(left, right, atol=1e-6)


def test_some_limit_is_active_at_the_optimum(moving_start_grid, moving_start):
    # grid method: active up to the certification back-off (limits shrunk by the measured excess
    # of the last refinement rounds, ~1e-6 relative): never above, and within 1e-4 of the limit
    grid = moving_start_grid
    assert grid.certified and grid.metrics["bounds"] == "grid"
    assert grid.verification.worst_ratio == pytest.approx(1.0, abs=1e-4)
    assert grid.verification.worst_ratio <= 1.0 + 1e-9
    # Bernstein bounds are conservative: a little longer than the exact-limit optimum (S = 2:
    # 0.4-2 % measured on the bench family), never shorter than it by more than round-off
    assert grid.duration_s * (1 - 1e-6) <= moving_start.duration_s <= grid.duration_s * 1.03


def test_agrees_with_paper_000_solver_without_interior_waypoints():
    start = [[0.1, 0.3, 0.2], [-0.4, 0.0, 0.0]]
    end = [[1.2, 0.0, 0.0], [0.5, -0.1, 0.0]]
    lim = {"velocity": [1.0, 0.8], "acceleration": [2.0, 1.5], "jerk": [10.0, 8.0]}
    p2p = ot.parse_spec({"name": "p", "cases": [{
        "name": "p", "kind": "min_time_p2p", "start": start, "end": end, "limits": lim,
        "no_overshoot": False}]}).cases[0]
    ref = ot.solve(p2p, "min_time_ipopt")
    wp = ot.parse_spec({"name": "w", "cases": [{
        "name": "w", "kind": "waypoints_min_time", "positions": [[s[0] for s in start], [e[0] for e in end]],
        "start_velocity": [s[1] for s in start], "start_acceleration": [s[2] for s in start],
        "end_velocity": [e[1] for e in end], "end_acceleration": [e[2] for e in end],
        "limits": lim, "pieces_per_segment": 1, "bounds": "grid"}]}).cases[0]
    ours = ot.solve(wp)
    assert ref.certified and ours.certified
    assert ours.duration_s == pytest.approx(ref.duration_s, abs=1e-6)
    # one piece per segment: S = 2 is coarse here (19 % longer, measured); S = 4 is within 1.2 %
    bern = ot.solve(wp.model_copy(update={"bounds": "bernstein", "subdivisions": 4}))
    assert bern.certified and ref.duration_s * (1 - 1e-6) <= bern.duration_s <= ref.duration_s * 1.03


def test_infeasible_start_is_diagnosed_with_the_smallest_fix():
    # joint 1 starts 0.05 from its upper limit moving toward it at 0.9: needs 0.2025 to stop
    q = [[1.95, 0.0, 0.0], [1.0, 0.3, 0.2]]
    r = ot.solve(_case(positions=q, start_velocity=[0.9, 0.0, 0.0]))
    assert r.status == ot.Status.INFEASIBLE and r.trajectory is None
    assert "position limit (upper) of q1" in r.message and "binding near t = 0 + 0.45 s" in r.message
    assert "raise the acceleration limit of q1 to 8.1" in r.suggestion
    from optitraj.methods.waypoints.ipopt import precheck

    fixed = {**LIM, "acceleration": [8.1 * (1 + 1e-6), 2.5, 1.5]}
    assert precheck(_case(positions=q, start_velocity=[0.9, 0.0, 0.0], limits=fixed)) is None


def test_time_vs_smoothness_trade_off():
    fast = ot.solve(_case())
    smooth = ot.solve(_case(objective="time_jerk", jerk_weight=0.05))
    assert fast.certified and smooth.certified
    assert smooth.duration_s > fast.duration_s
    assert smooth.metrics["kappa_jerk"] < fast.metrics["kappa_jerk"]


def test_faster_than_chained_ruckig_and_structure_is_reused(monkeypatch):
    from optitraj.methods.waypoints import bernstein as wb
    from optitraj.methods.waypoints import grid_program as wg

    # Why empty caches: the first solve here must build the structure whatever ran before
    # (the test passes alone and in any order), the next ones of the same shape reuse it;
    # the default (Bernstein) solve and the grid fallback each keep one
    monkeypatch.setattr(wb, "_CACHE", {})
    monkeypatch.setattr(wg, "_CACHE", {})
    rng = np.random.default_rng(5)
    for i in range(2):
        q = rng.uniform(-1, 1, (4, 3)).round(3).tolist()
        ours = ot.solve(_case(positions=q))
        ruck = ot.solve(_case(positions=q), "ruckig_chain")
        assert ours.certified and ruck.certified
        assert ours.duration_s < ruck.duration_s
        # the default interior point builds nothing; IPOPT (asked for by solver_options) builds
        # its program for the first problem of a structure and reuses it
        assert ours.metrics["bounds"] == "bernstein S=1 ipm" and ours.solver_stats["build_s"] == 0
        ipo = ot.solve(_case(positions=q, solver_options={"mumps_pivot_order": 0}))
        assert ipo.certified and ipo.metrics["bounds"] == "bernstein S=1 fast"
        assert ipo.solver_stats["cached_structure"] == (i > 0)
        assert (ipo.solver_stats["build_s"] > 0) == (i == 0)


def test_bundled_spec_pareto_point_and_puma_case():
    spec = ot.load_spec(ROOT / "problems" / "waypoints_min_time.yaml")
    r = ot.solve(spec.case("puma560_cartesian_waypoints"))
    assert r.certified and r.trajectory.n_joints == 6


def test_fast_refinement_is_certified_close_to_thorough_with_fewer_solves(moving_start_grid):
    fast = ot.solve(_case(start_velocity=V0, start_acceleration=A0, refinement="fast", bounds="grid"))
    assert fast.status == ot.Status.OPTIMAL and fast.certified and fast.verification.method == "exact"
    thorough = moving_start_grid
    # measured on the bench family: durations 0.01-0.15 % longer, ~2x fewer IPOPT solves (here
    # +0.065 %). Why these bounds: both are certified for the same limits and thorough keeps the
    # better of its polished and shrunk optima, so fast is not shorter; fast divides a limit by
    # each violation ratio (~1e-3 above 1, measured), and scaling time by s scales v, a, j by
    # 1/s, 1/s^2, 1/s^3, so a 1e-3 shrink costs at most 0.1 % of duration per round
    excess = fast.duration_s / thorough.duration_s - 1
    assert -1e-9 <= excess <= 1.5e-3, excess
    assert len(fast.solver_stats["solves"]) <= len(thorough.solver_stats["solves"])
