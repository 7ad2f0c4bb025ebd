"""optitraj.control: gain rules, closed-loop simulation (continuous and ZOH), tracking cases.

Oracles: the linear closed loop of computed torque with an exact model (``e'' + Kv e' + Kp e =
0``, critically damped), the characteristic polynomial of the decoupled PID loop, convergence of
the sampled controller to the continuous one, and the lab's 0.01 rad requirement.
"""

from pathlib import Path

import numpy as np
import pytest

import optitraj
from optitraj.control import (
    PID,
    ComputedTorque,
    PDLaw,
    computed_torque_gains,
    pid_closed_loop_poles,
    pid_gains,
    simulate,
)
from optitraj.errors import SpecError
from optitraj.methods.scara.sync import rest_to_rest
from optitraj.robots.scara import Scara
from optitraj.spec import load_spec
from optitraj.verify import Limits, verify

SPEC = Path(__file__).parent.parent / "problems" / "scara_lab.yaml"
D2R = np.pi / 180
MODEL = Scara()
SHORT = rest_to_rest(np.array([10.0, 20.0]) * D2R, np.array([40.0, -10.0]) * D2R, 1.0)


def test_pid_gain_rules_and_poles():
    a, fv = np.array([3.0, 0.5]), np.array([2.0, 1.0])
    kp, kv, ki = pid_gains(a, fv, 20.0)
    w = 10.0
    assert np.allclose(kp, 6 * a * w ** 2) and np.allclose(kv, 3 * a * w - fv)
    assert np.allclose(ki, a * w ** 3)
    for p in pid_closed_loop_poles(a, fv, kp, kv, ki):
        assert np.all(p.real < 0)
    kp3, kv3, ki3 = pid_gains(a, fv, 20.0, rule="triple_pole")
    for p in pid_closed_loop_poles(a, fv, kp3, kv3, ki3):
        assert np.allclose(p, -w, atol=1e-3)       # triple root (numerically split ~1e-5)
    kpc, kvc = computed_torque_gains(20.0, 1.0, 2)
    assert np.allclose(kpc, w ** 2) and np.allclose(kvc, 2 * w)
    with pytest.raises(ValueError, match="too low"):
        pid_gains(a, fv, 0.1)


def test_computed_torque_exact_model_gives_the_linear_error_dynamics():
    w = 10.0
    kp, kv = computed_torque_gains(2 * w, 1.0, 2)
    e0 = np.array([0.02, -0.01])
    q0 = SHORT.sample(0.0) - e0
    sim = simulate(MODEL, ComputedTorque(MODEL, PDLaw(kp, kv)), SHORT, q0=q0, settle=0.5)
    want = e0[None, :] * ((1 + w * sim.t) * np.exp(-w * sim.t))[:, None]
    assert np.max(np.abs(sim.error - want)) < 1e-8


def test_zoh_converges_to_the_continuous_controller_and_holds_the_torque():
    a = MODEL.max_diagonal_inertia()
    ctrl = PID(*pid_gains(a, MODEL.viscous, 20.0))
    cont = simulate(MODEL, ctrl, SHORT, settle=0.2, rtol=1e-9, atol=1e-11)
    errs = []
    for rate in (100.0, 400.0):
        zoh = simulate(MODEL, ctrl, SHORT, settle=0.2, zoh_rate=rate, oversample=2,
                       rtol=1e-9, atol=1e-11)
        # torque held: equal on the two output points of each sampling interval
        assert np.allclose(zoh.torque[0:-1:2], zoh.torque[1::2])
        e = np.abs(zoh.max_abs_error - cont.max_abs_error).max()
        errs.append(e)
    assert errs[1] < errs[0] / 2           # first-order convergence in the sampling period
    assert errs[1] < 0.05 * cont.max_abs_error.max()


def test_actual_motion_is_a_sampled_trajectory_the_verifier_can_check():
    kp, kv = computed_torque_gains(20.0, 1.0, 2)
    sim = simulate(MODEL, ComputedTorque(MODEL, PDLaw(kp, kv)), SHORT, settle=0.1)
    v = verify(sim.actual(), Limits(None, np.array([1.0, 1.0]), np.array([5.0, 5.0])))
    assert v.method == "sampled" and v.certified and sim.actual().estimated == ("jerk",)
    tight = verify(sim.actual(), Limits(None, np.array([0.1, 0.1])))
    assert not tight.certified


def test_simulate_rejects_bad_input():
    ctrl = PID(np.ones(2), np.ones(2), np.ones(2))
    one_joint = rest_to_rest(np.zeros(1), np.ones(1), 1.0)
    with pytest.raises(ValueError, match="joints"):
        simulate(MODEL, ctrl, one_joint)
    with pytest.raises(ValueError, match="zoh_rate"):
        simulate(MODEL, ctrl, SHORT, zoh_rate=-5)


@pytest.fixture(scope="module")
def spec():
    return load_spec(SPEC)


@pytest.mark.parametrize("name", ["pid", "computed_torque"])
def test_both_controllers_meet_the_lab_requirement(spec, name):
    r = optitraj.solve(spec.case(name))
    assert r.ok and r.certified and r.metrics["meets_error_limit"]
    err = np.array(r.metrics["max_abs_error_rad"])
    assert np.all(err < 0.01)
    if name == "computed_torque":
        # exact model, continuous: the error equation is homogeneous with zero initial error,
        # so only integration round-off remains
        assert np.all(err < 1e-9)
    else:
        assert np.all(err > 1e-5)               # PID has no feedforward: a real error
    assert [f.kind for f in r.artifacts["figures"].values()] == ["tracking"]


def test_tracking_bad_input_names_the_field(tmp_path):
    body = """name: bad
cases:
  - name: c
    kind: tracking
    controller: computed_torque
    q_start: [0, 0]
    q_end: [1, 1]
    limits: {velocity: 1, acceleration: 1}
    plant_mismatch: {mass2: 1.2}
  - name: d
    kind: tracking
    controller: pid
    q_start: [0, 0]
    q_end: [1, 1]
    limits: {velocity: 1, acceleration: 1}
    bandwidth: 0.5
  - name: e
    kind: tracking
    controller: lqr
    q_start: [0, 0, 0]
    q_end: [1, 1, 1]
    limits: {velocity: 1, acceleration: 1}
"""
    p = tmp_path / "bad.yaml"
    p.write_text(body)
    with pytest.raises(SpecError) as info:
        load_spec(p)
    locs = [i.loc for i in info.value.issues]
    assert "cases[0].plant_mismatch.mass2" in locs
    assert "cases[1].bandwidth" in locs
    assert "cases[2].controller" in locs


def test_mismatch_run_reports_an_error_limit_failure_as_infeasible(spec):
    case = spec.case("computed_torque_mismatch").model_copy(update={"error_limit_rad": 1e-4})
    r = optitraj.solve(case)
    assert r.status.value == "infeasible" and "tracking error" in r.message


def test_rtb_adapter_matches_the_toolbox_newton_euler():
    rtb = pytest.importorskip("roboticstoolbox")
    from optitraj.control import RTBModel, forward_dynamics, inverse_dynamics

    robot = rtb.models.DH.Puma560().nofriction()
    model = RTBModel(robot, viscous=(0.5,) * 6)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q, qd, qdd = rng.normal(size=6), rng.normal(size=6), rng.normal(size=6)
        tau = inverse_dynamics(model, q, qd, qdd)
        assert np.allclose(tau - 0.5 * qd, robot.rne(q, qd, qdd), atol=1e-9)
        assert np.allclose(forward_dynamics(model, q, qd, tau), qdd, atol=1e-8)
        # the velocity term is rne's, not robot.coriolis(q, qd) @ qd (which disagrees)
        assert np.allclose(model.coriolis(q, qd),
                           robot.rne(q, qd, 0 * q) - robot.rne(q, 0 * q, 0 * q), atol=1e-9)
