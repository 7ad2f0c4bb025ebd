"""Failures found by the solving fuzz (``benchmarks/fuzz_specs.py --solve``, issue 32), each
with its golden message: a valid spec ends in a status with a user-level reason, within its
bounds, with no warning printed."""

from __future__ import annotations

import time
import warnings

import numpy as np
import pytest
from typer.testing import CliRunner

import optitraj as ot
from optitraj.cli import app
from optitraj.errors import SpecError

INTERNAL = ("coeffs", "breaks", "ndarray", "Traceback", "internal error", "dtype", "numpy",
            "max_joint_step", "solve_ivp")


def _tracking(**extra):
    case = {"name": "t", "kind": "tracking", "controller": "pid", "units": "deg",
            "joints": ["q1", "q2"], "q_start": [100, 100], "q_end": [6, 60],
            "limits": {"velocity": [50, 40], "acceleration": [100, 60]}, "bandwidth": 20.0}
    return ot.parse_spec({"name": "s", "cases": [{**case, **extra}]}).cases[0]


def _solve_quietly(case):
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        r = ot.solve(case)
    assert not [w for w in seen if not issubclass(w.category, DeprecationWarning)]
    assert not any(tok in f"{r.message} {r.suggestion}" for tok in INTERNAL), r.message
    return r


def test_a_sampled_controller_over_a_very_long_motion_stops_at_its_step_bound(monkeypatch):
    # fuzz: limits.velocity[0] 50 -> 1e-3 deg/s: a 1.8e5 s motion at 1 kHz (was: a hang)
    case = _tracking(limits={"velocity": [1e-3, 40], "acceleration": [100, 60]},
                     zoh_rate_hz=1000)
    from optitraj.control import sim

    def no_integration(*a, **k):  # (the bound is checked before any step: none is taken)
        raise AssertionError("the simulation integrated a step past its bound")

    monkeypatch.setattr(sim, "solve_ivp", no_integration)
    r = _solve_quietly(case)
    assert r.status.value == "time_limit" and not r.certified
    assert r.message == ("the closed-loop simulation of 176250 s at 1000 Hz needs 176250500 "
                         "controller samples, more than its bound of 20000: shorten the motion "
                         "(higher limits) or lower zoh_rate_hz")


def test_a_continuous_controller_stops_at_its_integrator_bound(monkeypatch):
    from optitraj.control import sim

    monkeypatch.setattr(sim, "MAX_RHS_EVALUATIONS", 3000)  # (the real bound takes ~8 s)
    case = _tracking(limits={"velocity": [1e-3, 40], "acceleration": [100, 60]})
    r = _solve_quietly(case)
    assert r.status.value == "time_limit"
    assert r.message.startswith("the closed-loop simulation reached its bound of 3000 "
                                "integrator steps at t = ")
    assert r.message.endswith(" s of 176250 s: the motion is too long or the controller too "
                              "stiff to simulate; shorten the motion (higher limits) or lower "
                              "the bandwidth")


def test_a_plant_factor_beyond_the_contract_is_found_by_the_loader():
    # fuzz: plant_mismatch.Fv2 1.5 -> 1.5e300 (was: "internal error: RuntimeError: solve_ivp
    # failed on [0.0, 3.525]: Required step size is less than spacing between numbers.")
    with pytest.raises(SpecError) as e:
        _tracking(plant_mismatch={"Fv2": 1.5e300})
    assert [str(i) for i in e.value.issues] == [
        "cases[0].plant_mismatch.Fv2: 1.5e+300 is beyond the numeric contract's largest plant "
        "factor 1000 (a plant this far from the model is too stiff to simulate)"]


def test_a_failed_integration_is_a_solver_failure_in_the_users_words():
    from optitraj.methods.scara.cases import TrackingCase

    ok = _tracking().model_dump()  # (built in Python: the loader's contract does not apply)
    case = TrackingCase.model_validate({**ok, "plant_mismatch": {"Fv2": 1.5e300}})
    r = _solve_quietly(case)
    assert r.status.value == "solver_failed"
    assert r.message.startswith(
        "the closed-loop simulation failed between t = 0 s and 3.525 s (Required step size is "
        "less than spacing between numbers): the plant or the controller is too stiff to "
        "integrate; check plant_mismatch and the bandwidth")


def test_a_very_long_compliance_simulation_stops_at_its_step_bound():
    spec = ot.load_spec("problems/lightweight_arm_bezier.yaml")
    case = spec.case("compliance_push").model_copy(update={"duration": 8e5})
    r = _solve_quietly(case)
    assert r.status.value == "time_limit" and r.trajectory is None
    assert r.message == ("the compliance simulation of 800000 s at a control period of 0.001 s "
                         "with 10 substeps needs 8000000010 plant steps, more than its bound of "
                         "500000: shorten duration or raise plant.dt")


def test_waypoints_ipopt_grid_stops_at_the_time_limit(monkeypatch):
    # was: time_limit_s ignored by bounds: grid (7.8 s for a limit of 0.05 s, 9 solves).
    # Counted, not timed (a shared machine): IPOPT gets at most the limit as its wall time,
    # and no solve starts once the limit has passed (at most the one that ran into it; none
    # when building the program took the 0.05 s).
    from optitraj.methods.waypoints import grid

    solves, walls = [], []
    real_solve, real_wall = grid._solve_once, grid.set_wall_time
    monkeypatch.setattr(grid, "_solve_once", lambda *a: solves.append(1) or real_solve(*a))
    monkeypatch.setattr(grid, "set_wall_time", lambda B, w: walls.append(w) or real_wall(B, w))
    spec = ot.load_spec("problems/waypoints_min_time.yaml")
    case = spec.case("puma560_cartesian_waypoints").model_copy(
        update={"bounds": "grid", "time_limit_s": 0.05})
    r = _solve_quietly(case)
    assert len(solves) <= 1 and len(walls) == len(solves) and all(w <= 0.05 for w in walls)
    assert r.status.value == "time_limit" and r.trajectory is None
    assert r.message.startswith("the time limit time_limit_s = 0.05 s was reached (after ")


def test_the_time_limit_holds_for_the_whole_fallback_chain(monkeypatch):
    from optitraj.methods.waypoints import bernstein

    real = bernstein.solve_bernstein

    def slow(*a, **k):  # every attempt fails after 0.1 s: the chain would go on to the grid
        time.sleep(0.1)
        r = real(*a, **k)
        return {**r, "status": ot.Status.SOLVER_FAILED, "traj": None, "ver": None}

    monkeypatch.setattr(bernstein, "solve_bernstein", slow)
    spec = ot.load_spec("problems/waypoints_min_time.yaml")
    case = spec.case("seven_dof_tradeoff").model_copy(update={"time_limit_s": 0.05,
                                                                "subdivisions": 3})
    r = _solve_quietly(case)
    assert r.status.value == "time_limit"  # (S = 3 failed; S = 2, 1 and the grid not tried)
    assert r.message.startswith("bernstein S=3: IPOPT ")
    assert r.message.count("; ") == 1
    assert "; the time limit time_limit_s = 0.05 s was reached (after " in r.message


def test_an_out_of_reach_cartesian_line_fails_fast_and_names_the_time(monkeypatch):
    # fuzz: end.xyz[1] 0.4642 -> 4.642 (was: 31 s of IK at 1400 failing samples, and
    # "IK failed at 1402 point(s), first index 599")
    spec = ot.load_spec("problems/puma560_polynomial_cartesian.yaml")
    c = spec.case("quintic")
    end = c.end.model_copy(update={"xyz": [0.4764, 4.642, 0.2834]})
    from optitraj.methods.interpolation import cartesian

    poses, real = [], cartesian.ik_along  # counted, not timed: IK stops in the failing chunk

    class Counting:
        def __init__(self, robot):
            self.robot = robot

        def ik_path(self, Ts, *a, **k):
            poses.append(len(Ts))
            return self.robot.ik_path(Ts, *a, **k)

    monkeypatch.setattr(cartesian, "ik_along", lambda robot, *a: real(Counting(robot), *a))
    r = _solve_quietly(c.model_copy(update={"end": end}))
    assert sum(poses) <= 600 + cartesian.IK_CHUNK, poses  # (it fails at sample 600 of 2001)
    assert r.status.value == "infeasible"
    assert r.message == ("the end effector cannot follow the line from start to end: inverse "
                         "kinematics fails at t = 2.995 s (sample 600 of 2001), where the pose "
                         "is out of reach or at a joint limit; move start or end, or choose "
                         "another q_seed")


@pytest.mark.parametrize("rows, what, scale", [
    ("0,0\n1,1e308\n2,-1e308\n3,0\n", "velocity", "values up to 1e+308 over time steps down to 1 s"),
    ("0,0\n1e-300,1\n2e-300,2\n", "acceleration", "values up to 2 over time steps down to 1e-300 s"),
])
def test_certify_a_csv_beyond_double_precision_prints_no_numpy_warning(tmp_path, rows, what,
                                                                       scale):
    f = tmp_path / "t.csv"
    f.write_text("t,q_a\n" + rows)
    lim = tmp_path / "lim.yaml"
    lim.write_text("velocity: 1\nacceleration: 1\n")
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        out = CliRunner().invoke(app, ["certify", str(f), "-l", str(lim)])
    assert out.exit_code == 2 and not seen and "Warning" not in out.output
    assert (f"{f}: the {what} estimated from the samples by finite differences is not finite: "
            f"{scale} are beyond double precision; check the values' units and the time column"
            ) in " ".join(out.output.split())


def test_a_sampled_check_of_a_very_long_motion_is_coarsened_not_allocated():
    # fuzz: a Panda path with an acceleration limit of 1.25e-11 (a 5e5 s motion): the torque
    # check asked numpy for 192 GiB of 1 ms samples
    from optitraj.certification import MAX_MOTION_SAMPLES, sample_motion
    from optitraj.trajectory import Trajectory

    traj = Trajectory(np.array([0.0, 3e5, 6e5]), np.zeros((2, 1, 4)))
    t, q, qd, qdd, step = sample_motion(traj, 1e-3)
    assert t.size <= MAX_MOTION_SAMPLES + 2 * 2 and t[0] == 0 and t[-1] == 6e5
    assert step == pytest.approx(6e5 / MAX_MOTION_SAMPLES)


def test_built_programs_are_cached_within_a_bound():
    # a long-lived worker met a new program per path and time limit: CasADi's std::bad_alloc
    from optitraj.backends import BoundedCache, from_cache

    cache = BoundedCache(2)
    for k in range(5):
        from_cache(cache, k, lambda k=k: k * 10)
    assert list(cache) == [3, 4]
    assert from_cache(cache, 3, lambda: None) == (30, True) and list(cache) == [4, 3]


def test_a_limit_far_above_the_motion_neither_prints_nor_throws_ipopt_off(capfd):
    # fuzz: scara multipoint_no_stop, limits.velocity[0] 50 -> 5e101 deg/s (was: CasADi's
    # "solver:nlp_g failed: NaN detected for output g" printed on stderr, 10 s of IPOPT)
    spec = ot.load_spec("problems/scara_lab.yaml")
    c = spec.case("multipoint_no_stop")
    lim = c.limits.model_copy(update={"velocity": [5e101, 40.0]})
    r = _solve_quietly(c.model_copy(update={"limits": lim}))
    assert r.certified and r.status.value in ("optimal", "feasible")
    out, err = capfd.readouterr()
    assert not out and not err


def test_the_simulations_of_a_mixing_case_share_one_step_bound(monkeypatch):
    # a long motion would take the bound 9 times in a row (3 variants x 3 scenarios)
    from optitraj.control import sim

    monkeypatch.setattr(sim, "MAX_RHS_EVALUATIONS", 5000)  # (one bundled simulation: ~9700)
    spec = ot.load_spec("problems/power_cable_min_time.yaml")
    r = _solve_quietly(spec.case("mixing_control"))
    assert r.status.value == "time_limit" and not r.certified
    assert r.message.startswith("PV nominal: the closed-loop simulation reached its bound of "
                                "5000 integrator steps at t = ")
    assert r.message.endswith("(what was left of the 5000 steps the case's simulations share)")


def test_a_hold_too_long_for_the_controller_stops_at_the_integrator_bound():
    # fuzz: pid_zoh, zoh_rate_hz 1000 -> 1 (an unstable sampled loop; was: a hang)
    # (no wall-clock bound: on a fresh clone the first solve includes numba's compilation; the
    # integrator bound in the message is what ends the simulation)
    case = _tracking(zoh_rate_hz=1.0)
    r = _solve_quietly(case)
    assert r.status.value == "time_limit"
    assert r.message == ("the closed-loop simulation reached its bound of 100100 integrator "
                         "steps at t = 2.28951 s of 4.025 s: the loop sampled at 1 Hz is unstable "
                         "or too stiff to simulate; raise zoh_rate_hz or lower the bandwidth")
    assert r.message.endswith(" s of 4.025 s: the loop sampled at 1 Hz is unstable or too stiff "
                              "to simulate; raise zoh_rate_hz or lower the bandwidth")


def test_solvers_bound_to_one_path_are_few(monkeypatch):
    # fuzz (UR5 path_torque_jerk): each new path's torque-fit solvers held ~100 MB; 16 of
    # them took the worker past its 3 GB ("FatropInterface::init ... Gradient generation failed")
    from types import SimpleNamespace

    from optitraj.methods.path_timing import jerk_nlp

    monkeypatch.setattr(jerk_nlp, "_SOLVERS", {})
    monkeypatch.setattr(jerk_nlp, "_ipopt_solver", lambda *a: object())
    for i in range(10):
        dyn = SimpleNamespace(name=f"robot:path:{i}", armature=np.zeros(2))
        jerk_nlp._solver(2, 3, dyn=dyn)
    jerk_nlp._solver(2, 3)  # (a solver of no path is not counted)
    names = [k[9] and k[9][0] for k in jerk_nlp._SOLVERS]
    assert names == [f"robot:path:{i}" for i in range(6, 10)] + [None]


def test_a_limit_that_cannot_bind_is_found_by_the_loader():
    # fuzz: scara multipoint_no_stop, limits.velocity[0] 50 -> 5e101 deg/s
    data = {"name": "s", "cases": [{
        "name": "c", "kind": "multipoint_no_stop", "units": "deg", "joints": ["q1", "q2"],
        "points": [[130, 130], [50, 90], [6, 60]],
        "limits": {"velocity": [5e101, 40], "acceleration": [100, 60]}}]}
    with pytest.raises(SpecError) as e:
        ot.parse_spec(data)
    assert [str(i) for i in e.value.issues] == [
        "cases[0].limits.velocity[0]: 5e+101 deg/s is so far above the other limits that it "
        "cannot bind: moving 2.16421 (rad or m) at it takes 2.48e-100 s, under 1e-06 x the "
        "motion's time scale 1.75 s (the numeric contract); omit it or give a value in that range"]


def test_waypoints_ipopt_lowers_a_limit_that_cannot_bind():
    # fuzz: franka_panda cartesian_poses (waypoints from IK, unseen by the loader), jerk
    # 7500 -> 7.5e303: IPOPT stuck inside one iteration, far past time_limit_s (a hang)
    spec = ot.load_spec("problems/waypoints_min_time.yaml")
    c = spec.case("seven_dof_min_time")
    jerk = [7.5e303] + [20.0] * 6  # (the bundled 20 on every joint)
    case = c.model_copy(update={"limits": c.limits.model_copy(update={"jerk": jerk}),
                                "time_limit_s": 5.0})
    r = _solve_quietly(case)
    # (not timed, a shared machine: the hang ended at the time limit; now one solve converges)
    assert [s["return_status"] for s in r.solver_stats["solves"]] == ["converged"]
    assert r.status.value == "optimal" and r.solver_stats["solves"][0]["iterations"] < 100
    assert r.certified and r.limits.jerk[0] == 7.5e303  # (checked against the case's limits)


@pytest.mark.parametrize("wp, field, value, stretched", [
    (1, "velocity", [0.0, 1e-16, 0.0], "1.1934e+16"),
    (0, "xyz", [0.3433, -2.26e299, 0.1583], "2e+300"),
])
def test_a_bezier_segment_timed_beyond_double_precision_is_invalid(wp, field, value, stretched):
    # fuzz: bezier_replan waypoints[1].velocity[1] 0.2 -> 1e-16, waypoints[0].xyz[1] -> -2.26e299
    # (was: "internal error: ZeroDivisionError: float division by zero")
    spec = ot.load_spec("problems/lightweight_arm_bezier.yaml")
    c = spec.case("replan_ABCD")
    wps = list(c.waypoints)
    wps[wp] = wps[wp].model_copy(update={field: value})
    r = _solve_quietly(c.model_copy(update={"waypoints": wps}))
    assert r.status.value == "invalid"
    assert r.message == (f"a segment's orientation would be stretched over {stretched} s, more "
                         "than 1e+12 x its own time law's 0.921929 s: the segment's position and "
                         "orientation timings are too far apart for double precision; check the "
                         "waypoints' positions and velocities")


def test_a_huge_angular_deceleration_is_no_overflow():
    # fuzz: bezier_replan angular.max_deceleration 2 -> 2e300 (was: "internal error:
    # OverflowError: (34, 'Numerical result out of range')" from dec_max**2)
    spec = ot.load_spec("problems/lightweight_arm_bezier.yaml")
    c = spec.case("replan_ABCD")
    ang = c.angular.model_copy(update={"max_deceleration": 2e300})
    r = _solve_quietly(c.model_copy(update={"angular": ang}))
    assert r.certified


def test_a_tiny_angular_limit_is_found_by_the_loader():
    import yaml

    data = yaml.safe_load(open("problems/lightweight_arm_bezier.yaml"))
    case = data["cases"][0]
    case["angular"] = {**case["angular"], "max_deceleration": 2e-300}
    with pytest.raises(SpecError) as e:
        ot.parse_spec({"name": "s", "cases": [case]})
    assert [str(i) for i in e.value.issues] == [
        "cases[0].angular.max_deceleration: 2e-300 rad/s²: a half turn at this limit takes "
        "1.25331e+150 s, beyond the numeric contract's longest motion 1e+06 s"]
