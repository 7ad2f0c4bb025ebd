"""Paper 004 §4 / §5.2: active compliance on a point-mass end effector.

Oracles: the static equilibrium of the admittance + PD + constant force (analytic), the
behaviours the paper describes (stop and back off in the obstacle's axis only; yield to a push,
then rejoin), eq. (14) checked on the log, and the threshold (a sub-threshold force changes
nothing).
"""

from pathlib import Path

import numpy as np
import pytest

from optitraj import solve
from optitraj.control.compliance import (
    AdmittanceParams,
    PlantParams,
    Push,
    Wall,
    line_plan,
    simulate,
)
from optitraj.spec.loader import load_spec

ADM = AdmittanceParams(f_min=2.5, k_hi=150.0, k_lo=50.0, f_sat=20.0, tau_b=0.5, v_max=0.3, a_max=1.5)
SPEC = Path(__file__).resolve().parents[1] / "problems" / "lightweight_arm_bezier.yaml"


def test_stiffness_decreases_with_force():
    f = np.linspace(0, 40, 81)
    k = ADM.stiffness(f)
    assert np.all(np.diff(k) <= 0) and k[0] == 150.0 and k[-1] == 50.0


def test_static_equilibrium_under_a_constant_push_matches_the_analytic_value():
    still = line_plan([0.4, 0, 0.3], [0.4, 0, 0.3], 0.0, 1.0)
    F = 10.0
    log = simulate(still, 6.0, [Push(axis=2, magnitude=F, t_on=0.0, t_off=100.0, ramp=0.05)], ADM,
                   PlantParams(noise=0.0))
    xe = (F - 2.5) / ADM.stiffness(np.array(F))
    # command X_r + X_e, plus the PD controller's static deflection F / K_c
    assert log.x_e[-1, 2] == pytest.approx(xe, rel=1e-3)
    assert log.x[-1, 2] - 0.3 == pytest.approx(xe + F / 3000.0, rel=1e-3)
    np.testing.assert_allclose(log.x[-1, :2], [0.4, 0.0], atol=1e-12)


def test_below_threshold_the_plan_is_followed():
    plan = line_plan([0.3, 0, 0.3], [0.5, 0, 0.3], 0.2, 1.5)
    log = simulate(plan, 2.5, [Push(axis=0, magnitude=-2.0, t_on=0.5, t_off=2.0)], ADM,
                   PlantParams(noise=0.0))
    free = simulate(plan, 2.5, [], ADM, PlantParams(noise=0.0))
    assert np.all(log.x_e == 0.0) and not log.held.any()
    np.testing.assert_allclose(log.ref, free.ref, atol=1e-15)  # the reference is the plan's
    # only the PD controller's deflection under the 2 N force (<= 2/3000 m) differs
    assert np.max(np.abs(log.x - free.x)) < 2.0 / 3000.0 * 1.05


@pytest.fixture(scope="module")
def results():
    spec = load_spec(SPEC)
    return {c: solve(spec.case(c)) for c in ("compliance_obstacle", "compliance_push")}


def test_obstacle_stops_and_backs_off_in_that_axis_only(results):
    r = results["compliance_obstacle"]
    assert r.ok
    log = r.artifacts["log"]
    m = r.metrics
    assert m["threshold_axes"] == ["y"] and m["eq14_holds"]
    _check_eq14_and_axes(r, wall_axis=1)
    k = int(np.argmax(log.x[:, 1]))
    assert log.x[k, 1] < 0.05 + 3.3 / 1000.0 + 1e-3  # stopped within the force it may exert
    assert log.x[-1, 1] < log.x[k, 1]  # backed off after the peak
    assert log.plan[-1, 1] - log.x[-1, 1] > 0.1  # did not follow the plan into the wall
    assert m["other_axes_max_tracking_error_m"] < 1e-3  # x (and z) kept following
    assert log.x[-1, 0] == pytest.approx(0.5, abs=1e-3)
    assert 2.5 < m["max_contact_force_N"] < 5.0


def test_push_yields_then_rejoins_the_plan(results):
    r = results["compliance_push"]
    assert r.ok
    log, m = r.artifacts["log"], r.metrics
    assert m["eq14_holds"] and m["threshold_axes"] == ["z"]
    _check_eq14_and_axes(r, wall_axis=2)
    during = (log.t > 2.6) & (log.t < 3.45)  # force ramps down from 3.5 s
    assert np.all(np.diff(log.x[during, 2]) > -1e-4)  # moves along +z while pushed (plan: -z)
    assert m["max_yield_along_push_m"] > 0.05
    assert m["t_rejoin_s"] is not None and 3.6 < m["t_rejoin_s"] < 8.0
    after = log.t >= m["t_rejoin_s"]
    assert np.max(np.linalg.norm(log.x[after] - log.plan[after], axis=1)) < 2e-3
    np.testing.assert_allclose(log.x[:, :2], log.plan[:, :2], atol=1e-12)


def test_wall_force_is_a_one_sided_spring():
    w = Wall(axis=1, position=0.05, stiffness=1000.0, damping=0.0)
    assert np.all(w.force(np.array([0, 0.04, 0]), np.zeros(3), 0.0) == 0)
    np.testing.assert_allclose(w.force(np.array([0, 0.052, 0]), np.zeros(3), 0.0), [0, -2.0, 0])


def _check_eq14_and_axes(r, wall_axis):
    """eq. 14 and the threshold axes recomputed from the log, sample by sample, and shown to
    be non-vacuous: many over-threshold samples on which the PLAN moves into the force (the
    reference would follow it there without eq. 14)."""
    log, m = r.artifacts["log"], r.metrics
    f_min = 2.5  # the spec's admittance f_min (both cases)
    over_steps, plan_into_force, against = 0, 0, 0
    for i in range(log.t.size - 1):
        for j in range(3):
            f = log.f_meas[i, j]
            if abs(f) > f_min:
                step = log.ref[i + 1, j] - log.ref[i, j]  # the step computed from f_meas[i]
                over_steps += 1
                plan_into_force += (log.plan[i + 1, j] - log.plan[i, j]) * np.sign(f) < -1e-12
                against += step * np.sign(f) < -1e-15
    assert against == 0 and m["eq14_holds"]
    assert over_steps >= 100 and plan_into_force >= 20, (over_steps, plan_into_force)
    axes = sorted({"xyz"[j] for j in range(3) if np.any(np.abs(log.f_meas[:, j]) > f_min)})
    assert m["threshold_axes"] == axes == ["xyz"[wall_axis]]
    # the true (noise-free) contact force acts only along that axis
    others = [j for j in range(3) if j != wall_axis]
    assert np.all(log.f_true[:, others] == 0.0) and np.max(np.abs(log.f_true[:, wall_axis])) > f_min
    # and the first threshold crossing is the first sample over f_min
    first = int(np.argmax(np.any(np.abs(log.f_meas) > f_min, axis=1)))
    assert m["t_threshold_s"] == log.t[first]
