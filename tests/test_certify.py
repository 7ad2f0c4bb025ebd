"""Certification of trajectories from other tools, against their own evaluators."""

import numpy as np
import pytest
import ruckig
from scipy.interpolate import CubicSpline

from optitraj.certification import certify, ruckig_to_trajectory
from optitraj.verify import Limits


def _ruckig(cur, tgt, vmax, amax, jmax, cur_v=None, cur_a=None, tgt_v=None):
    n = len(cur)
    inp = ruckig.InputParameter(n)
    inp.current_position, inp.target_position = cur, tgt
    if cur_v is not None:
        inp.current_velocity = cur_v
    if cur_a is not None:
        inp.current_acceleration = cur_a
    if tgt_v is not None:
        inp.target_velocity = tgt_v
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = vmax, amax, jmax
    tr = ruckig.Trajectory(n)
    res = ruckig.Ruckig(n).calculate(inp, tr)
    assert res in (ruckig.Result.Working, ruckig.Result.Finished)
    return tr


@pytest.mark.parametrize("seed", range(8))
def test_ruckig_conversion_is_exact(seed):
    rng = np.random.default_rng(seed)
    n = 3
    cur, tgt = rng.uniform(-1, 1, n).tolist(), rng.uniform(-1, 1, n).tolist()
    # initial velocity beyond the limit forces Ruckig's brake pre-trajectory on some seeds
    cur_v = rng.uniform(-1.5, 1.5, n).tolist()
    tr = _ruckig(cur, tgt, [1.0] * n, [2.0] * n, [10.0] * n, cur_v=cur_v,
                 cur_a=rng.uniform(-1, 1, n).tolist(), tgt_v=rng.uniform(-0.5, 0.5, n).tolist())
    T = ruckig_to_trajectory(tr)
    assert T.duration == pytest.approx(tr.duration, abs=1e-12)
    ts = np.linspace(0, tr.duration, 997)
    ref = np.array([tr.at_time(t) for t in ts])  # (N, 3 [p, v, a], n)
    for k in range(3):
        np.testing.assert_allclose(T.sample(ts, k), ref[:, k, :], atol=1e-9)


def test_ruckig_within_its_limits_is_certified_exactly():
    tr = _ruckig([0.0, 0.0], [1.0, -0.5], [1.0, 1.0], [2.0, 2.0], [10.0, 10.0])
    v = certify(tr, Limits(velocity=[1.0, 1.0], acceleration=[2.0, 2.0], jerk=[10.0, 10.0]))
    assert v.method == "exact" and v.certified
    assert v.worst_ratio == pytest.approx(1.0, abs=1e-9)


def test_ruckig_position_limits_are_not_enforced_by_it():
    # start moving fast away from the target: Ruckig must overshoot the start-side range
    tr = _ruckig([0.0], [0.1], [1.0], [1.0], [5.0], cur_v=[-0.9])
    v = certify(tr, Limits(position=[[-0.2, 0.2]]))
    assert not v.certified and v.violations[0].quantity == "position"
    assert v.violations[0].value < -0.2


def test_cubic_spline_overshoot_between_knots_is_found():
    x = np.array([0.0, 1.0, 3.0, 4.0])
    cs = CubicSpline(x, [0.0, 2.0, -1.0, 0.0], bc_type="clamped")
    grid_max = np.max(np.abs(cs(x, 1)))
    assert np.max(np.abs(cs(np.linspace(0, 4, 1001), 1))) > 1.1 * grid_max  # precondition
    v = certify(cs, {"velocity": float(grid_max) * 1.0001})
    assert v.method == "exact" and not v.certified  # the peak lies between the knots
    t = np.linspace(0, 4, 400001)
    assert v.peaks["velocity"][0] == pytest.approx(np.max(np.abs(cs(t, 1))), rel=1e-9)


def test_toppra_output_is_certified_exactly():
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    way = np.array([[0, 0], [0.5, 0.3], [1.0, -0.2], [1.2, 0.4]])
    path = ta.SplineInterpolator(np.linspace(0, 1, 4), way)
    vlim, alim = np.array([[-1, 1], [-1, 1]]), np.array([[-2, 2], [-2, 2]])
    inst = algo.TOPPRA([constraint.JointVelocityConstraint(vlim),
                        constraint.JointAccelerationConstraint(alim)], path,
                       parametrizer="ParametrizeSpline")
    jnt = inst.compute_trajectory()
    v = certify(jnt, Limits(velocity=1.0, acceleration=2.0))
    assert v.method == "exact"
    # acceleration is piecewise linear with steep jerk: include the knots in the dense grid
    t = np.union1d(np.linspace(0, jnt.duration, 200001), jnt.cspl.x)
    np.testing.assert_allclose(v.peaks["acceleration"], np.max(np.abs(jnt(t, 2)), axis=0), rtol=1e-6)
    # TOPP-RA enforces its limits only at grid points: report the truth whichever way it falls
    assert v.worst_ratio == pytest.approx(max(np.max(np.abs(jnt(t, 1))), np.max(np.abs(jnt(t, 2))) / 2), rel=1e-6)


def test_bare_toppra_path_is_refused_not_read_as_time():
    # a SplineInterpolator is q(s), s in [0, 1]: read as q(t) it would "certify" a 1-second motion
    import toppra as ta

    path = ta.SplineInterpolator(np.linspace(0, 1, 4), np.array([[0, 0], [0.5, 0.3], [1.0, -0.2], [1.2, 0.4]]))
    with pytest.raises(TypeError, match="geometric path q\\(s\\), not a timed trajectory"):
        certify(path, Limits(velocity=1.0))


def test_unsupported_object_is_a_type_error():
    with pytest.raises(TypeError, match="cannot certify"):
        certify(object(), Limits())


def test_toppra_const_accel_is_converted_exactly_and_certified():
    # ParametrizeConstAccel: a cubic path spline composed with piecewise-quadratic s(t),
    # converted to degree-6 pieces; compared with toppra's own evaluation, knots included
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    from optitraj.certification import toppra_to_trajectory

    way = np.array([[0.0, 0.0], [0.5, 0.3], [1.0, -0.2], [1.2, 0.4], [0.7, 0.1]])
    path = ta.SplineInterpolator(np.linspace(0, 1, 5), way)
    inst = algo.TOPPRA([constraint.JointVelocityConstraint(np.array([[-1, 1], [-1, 1]])),
                        constraint.JointAccelerationConstraint(np.array([[-2, 2], [-2, 2]]))],
                       path, gridpoints=np.linspace(0, 1, 38), parametrizer="ParametrizeConstAccel")
    out = inst.compute_trajectory()
    tr = toppra_to_trajectory(out, ("a", "b"))
    assert tr.joint_names == ("a", "b") and tr.coeffs.shape[2] == 7
    assert tr.t0 == 0.0 and tr.tf == pytest.approx(out.duration, rel=1e-12)
    # 37 grid intervals, 3 of them cut where s(t) crosses an interior knot of the path spline
    assert tr.n_segments == 37 + 3
    t = np.union1d(np.linspace(0, out.duration, 4001), tr.breaks)
    for k in range(3):
        np.testing.assert_allclose(tr.sample(t, k), out(t, k), atol=1e-9)
    v = certify(out, Limits(velocity=1.0, acceleration=2.0))
    assert v.method == "exact"
    # the acceleration jumps at the grid points: the dense set includes the left limits
    td = np.union1d(t, tr.breaks[1:] - 1e-11)
    dense = [np.max(np.abs(out(td, k)), axis=0) for k in (1, 2)]
    np.testing.assert_allclose(v.peaks["velocity"], dense[0], rtol=1e-6)
    np.testing.assert_allclose(v.peaks["acceleration"], dense[1], rtol=1e-6)
    assert v.peaks["velocity"].min() >= 0.0 and np.all(v.peaks["velocity"] >= dense[0] * (1 - 1e-12))


def test_certify_accepts_every_input_form(tmp_path):
    from optitraj.trajectory import SampledTrajectory, Trajectory

    tr = Trajectory([0.0, 2.0], [[[0.0, 0.0, 0.75, -0.25]]], ("j",))  # rest to rest 0 -> 1
    lim = Limits(velocity=0.75, acceleration=1.5)
    direct = certify(tr, lim)
    assert direct.method == "exact" and direct.certified
    assert direct.peaks["velocity"][0] == pytest.approx(0.75)
    # a dict of spec fields, and a YAML file in degrees (converted to SI)
    assert certify(tr, {"velocity": 0.7}).violations[0].ratio == pytest.approx(0.75 / 0.7)
    f = tmp_path / "lim.yaml"
    f.write_text("units: deg\nvelocity: 40.0\n")  # 40 deg/s = 0.698 rad/s
    v = certify(tr, f)
    assert not v.certified and v.violations[0].limit == pytest.approx(40 * np.pi / 180)
    f.write_text("velocity: [1.0, 2.0]\n")  # two values for one joint
    with pytest.raises(Exception, match="velocity"):
        certify(tr, f)
    # a sampled trajectory is checked over its samples, labelled with their resolution
    t = np.linspace(0, 2, 201)
    s = SampledTrajectory(t, tr.sample(t, 0), tr.sample(t, 1), tr.sample(t, 2), tr.sample(t, 3))
    vs = certify(s, lim)
    assert vs.method == "sampled" and vs.resolution == pytest.approx(0.01)
    assert vs.peaks["velocity"][0] == pytest.approx(0.75)  # t = 1 is a sample
    # a CSV path
    tr.to_csv(tmp_path / "t.csv", dt=0.01)
    vc = certify(tmp_path / "t.csv", lim)
    assert vc.method == "sampled" and vc.peaks["velocity"][0] == pytest.approx(0.75, rel=1e-12)
    assert certify(tr).certified and certify(tr).ratios == {}


def _unsynchronized(target_velocity_d):
    n = 4
    inp = ruckig.InputParameter(n)
    inp.current_position, inp.target_position = [0.0, 0.0, 0.4, 0.0], [0.2, 2.0, 0.4, 0.3]
    inp.target_velocity = [0.0, 0.0, 0.0, target_velocity_d]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [1.0] * 4, [2.0] * 4, [10.0] * 4
    inp.synchronization = ruckig.Synchronization.No
    tr = ruckig.Trajectory(n)
    assert ruckig.Ruckig(n).calculate(inp, tr) in (ruckig.Result.Working, ruckig.Result.Finished)
    T = ruckig_to_trajectory(tr, ("a", "b", "c", "d"))
    ts = np.union1d(np.linspace(0, tr.duration, 1999), T.breaks)
    return tr, T, ts, np.array([tr.at_time(t) for t in ts])


def test_ruckig_unsynchronized_dofs_hold_their_end_state():
    # without synchronization each DoF finishes at its own time and then holds its target at
    # rest (a, d); a DoF already there (c) never moves
    tr, T, ts, ref = _unsynchronized(0.0)
    assert T.joint_names == ("a", "b", "c", "d") and T.tf == pytest.approx(tr.duration, rel=1e-12)
    for k in range(3):
        np.testing.assert_allclose(T.sample(ts, k), ref[:, k, :], atol=1e-9)
    t_a = float(sum(tr.profiles[0][0].t))  # DoF a (7 phases, no brake) is done long before b
    assert t_a < 0.5 * tr.duration
    late = ts > t_a + 1e-9
    np.testing.assert_allclose(T.sample(ts[late], 0)[:, 0], 0.2, atol=1e-12)
    np.testing.assert_allclose(T.sample(ts[late], 1)[:, 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(T.sample(ts, 0)[:, 2], 0.4, atol=1e-12)
    v = certify(tr, Limits(velocity=1.0, acceleration=2.0, jerk=10.0))
    assert v.certified and v.method == "exact"
    assert v.peaks["jerk"].tolist() == pytest.approx([10.0, 10.0, 0.0, 10.0])


def test_ruckig_unsynchronized_dof_that_arrives_moving_keeps_its_velocity():
    # was a bug: the hold restarted from the end state at every later breakpoint
    tr, T, ts, ref = _unsynchronized(0.25)
    t_d = float(sum(tr.profiles[0][3].t))
    after = ts > t_d + 1e-9
    assert t_d < tr.duration and after.sum() > 100
    np.testing.assert_allclose(ref[after, 1, 3], 0.25, atol=1e-12)  # Ruckig: constant velocity
    np.testing.assert_allclose(T.sample(ts[after], 1)[:, 3], 0.25, atol=1e-12)
    np.testing.assert_allclose(T.sample(ts, 0), ref[:, 0, :], atol=1e-9)


def test_ruckig_dof_arriving_with_acceleration_goes_on_as_ruckig_evaluates_it():
    # an unsynchronized DoF whose target has a velocity AND an acceleration: after its last
    # phase Ruckig continues it at constant acceleration; the exact form must do the same
    n = 2
    inp = ruckig.InputParameter(n)
    inp.current_position, inp.target_position = [0.0, 0.0], [0.2, 1.0]
    inp.target_velocity, inp.target_acceleration = [0.3, 0.0], [0.5, 0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [1.0] * n, [2.0] * n, [10.0] * n
    inp.synchronization = ruckig.Synchronization.No
    tr = ruckig.Trajectory(n)
    assert ruckig.Ruckig(n).calculate(inp, tr) in (ruckig.Result.Working, ruckig.Result.Finished)
    t_a = float(sum(tr.profiles[0][0].t))
    assert t_a < 0.5 * tr.duration  # DoF 0 has long finished when DoF 1 arrives
    T = ruckig_to_trajectory(tr)
    ts = np.union1d(np.linspace(0, tr.duration, 999), T.breaks)
    ref = np.array([tr.at_time(t) for t in ts])
    for k in range(3):
        np.testing.assert_allclose(T.sample(ts, k), ref[:, k, :], atol=1e-9)
    late = ts > t_a
    # independent of both: constant acceleration 0.5 from (0.2, 0.3) at t_a
    dt = ts[late] - t_a
    np.testing.assert_allclose(T.sample(ts[late], 0)[:, 0], 0.2 + 0.3 * dt + 0.25 * dt**2, atol=1e-9)


def test_ruckig_without_motion_is_refused_with_a_clear_message():
    n = 2
    inp = ruckig.InputParameter(n)
    inp.current_position = inp.target_position = [0.1, 0.2]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [1.0] * n, [1.0] * n, [1.0] * n
    tr = ruckig.Trajectory(n)
    ruckig.Ruckig(n).calculate(inp, tr)
    assert tr.duration == 0.0
    with pytest.raises(ValueError, match="zero duration .*no motion to certify"):
        certify(tr, Limits(velocity=1.0))
    with pytest.raises(ValueError, match="empty Ruckig trajectory"):
        certify(ruckig.Trajectory(0), Limits(velocity=1.0))


@pytest.mark.parametrize("attrs", [("at_time",), ("profiles",), ("x",), ("c",), ("_path",), ("_us",)])
def test_certify_refuses_an_object_with_only_part_of_an_interface(attrs):
    # e.g. a user's own class with an at_time() method: the documented TypeError, not an
    # AttributeError from inside a converter it was mistaken for
    from types import SimpleNamespace

    obj = SimpleNamespace(**{a: (lambda t: ([0.0], [0.0], [0.0])) for a in attrs})
    with pytest.raises(TypeError, match="cannot certify an object of type SimpleNamespace"):
        certify(obj, Limits(velocity=1.0))


def _toppra_vs_own_evaluation(out, tr):
    """Largest |difference| of q, q', q'' between the exact form and TOPP-RA's evaluation."""
    t = np.union1d(np.linspace(0, float(out.duration), 1501), tr.breaks)
    t = np.union1d(t, 0.5 * (tr.breaks[:-1] + tr.breaks[1:]))  # inside every piece
    return [float(np.max(np.abs(tr.sample(t, k) - np.asarray(out(t, k)).reshape(t.size, -1))))
            for k in range(3)]


# Why natural/clamped splines and coarse grids: under scipy's default not-a-knot condition the
# first two and last two spline intervals are ONE cubic, so picking the wrong interval there
# goes unnoticed; a coarse grid puts several knots (and a slow start) inside one grid interval
@pytest.mark.parametrize("knots, bc, grid", [
    ([0.0, 0.04, 0.5, 1.0], "natural", [0.0, 0.5, 1.0]),       # a knot just after a start at rest
    ([0.0, 0.1, 0.2, 0.3, 0.55, 0.8, 1.0], "clamped", [0.0, 0.45, 1.0]),  # 3 knots per interval
    ([0.0, 0.3, 0.6, 0.7, 0.96, 1.0], "natural", [0.0, 0.5, 0.9, 1.0]),   # a knot before the stop
])
def test_toppra_const_accel_picks_the_spline_interval_of_every_piece(knots, bc, grid):
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    from optitraj.certification import toppra_to_trajectory

    rng = np.random.default_rng(len(knots))
    way = np.cumsum(rng.uniform(0.05, 0.4, (len(knots), 2)), axis=0)
    path = ta.SplineInterpolator(np.array(knots), way, bc_type=bc)
    inst = algo.TOPPRA([constraint.JointVelocityConstraint(np.array([[-1, 1]] * 2)),
                        constraint.JointAccelerationConstraint(np.array([[-2, 2]] * 2))],
                       path, gridpoints=np.array(grid), parametrizer="ParametrizeConstAccel")
    out = inst.compute_trajectory(0, 0)
    tr = toppra_to_trajectory(out)
    # one piece per spline interval crossed in each grid interval
    crossings = sum(np.sum((np.array(knots) > a) & (np.array(knots) < b)) for a, b in zip(grid[:-1], grid[1:]))
    assert tr.n_segments == len(grid) - 1 + crossings
    assert max(_toppra_vs_own_evaluation(out, tr)) < 1e-8


def test_toppra_const_accel_cruise_and_one_joint_paths_are_exact():
    # a grid interval at constant path speed (zero path acceleration: s(t) is linear there and
    # the knot crossings solve a linear equation), on a 2-joint path and on a 1-D path
    from toppra import SplineInterpolator
    from toppra.parametrizer import ParametrizeConstAccel

    from optitraj.certification import toppra_to_trajectory

    knots = np.linspace(0, 1, 7)
    way = np.array([[0, 0], [0.2, 0.1], [0.3, 0.5], [0.6, 0.4], [0.7, 0.9], [0.9, 0.8], [1, 1]])
    grid, sd = np.array([0.0, 0.1, 0.9, 1.0]), np.array([0.0, 0.8, 0.8, 0.0])
    ca = ParametrizeConstAccel(SplineInterpolator(knots, way, bc_type="clamped"), grid, sd)
    assert ca._us[1] == 0.0
    tr = toppra_to_trajectory(ca)
    assert tr.n_segments == 3 + 5  # knots 1/6 .. 5/6 all lie in the cruise interval
    assert max(_toppra_vs_own_evaluation(ca, tr)) < 1e-8
    # 1-D waypoints (one joint): the same as the same path given as one column. (TOPP-RA's own
    # derivatives of a 1-D path broadcast to a matrix, so the column form is the reference.)
    q = np.array([0.0, 0.3, 0.5, 0.2, 0.1])
    one = toppra_to_trajectory(ParametrizeConstAccel(SplineInterpolator(knots[:5] * 1.5, q, bc_type="natural"),
                                                     grid * 1.5, sd))
    col = ParametrizeConstAccel(SplineInterpolator(knots[:5] * 1.5, q[:, None], bc_type="natural"), grid * 1.5, sd)
    assert one.n_joints == 1
    assert max(_toppra_vs_own_evaluation(col, one)) < 1e-8


def test_toppra_path_that_is_not_a_spline_is_refused_clearly():
    import toppra as ta
    from toppra.parametrizer import ParametrizeConstAccel

    out = ParametrizeConstAccel(ta.PolynomialPath(np.array([[0, 1, -0.5], [0, 0.5, 0.2]])),
                                np.linspace(0, 1, 4), np.array([0.0, 0.5, 0.7, 0.0]))
    with pytest.raises(TypeError, match="toppra path must be a SplineInterpolator"):
        certify(out, Limits(velocity=1.0))


def test_ruckig_short_motion_is_converted_exactly():
    # a fast move well under a second (the other cases last seconds)
    tr = _ruckig([0.0, 0.1], [0.05, -0.02], [2.0, 2.0], [20.0, 20.0], [400.0, 400.0], cur_v=[0.5, 0.0])
    assert 0.0 < tr.duration < 0.5
    T = ruckig_to_trajectory(tr)
    ts = np.union1d(np.linspace(0, tr.duration, 401), T.breaks)
    ref = np.array([tr.at_time(t) for t in ts])
    for k in range(3):
        np.testing.assert_allclose(T.sample(ts, k), ref[:, k, :], atol=1e-9)
    v = certify(tr, Limits(velocity=2.0, acceleration=20.0, jerk=400.0))
    assert v.method == "exact" and v.certified and v.worst_ratio == pytest.approx(1.0, abs=1e-9)
