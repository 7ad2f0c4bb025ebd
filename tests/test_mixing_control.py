"""Paper 000 §5 mixing control: laws, gain rule, the `mixing_control` case.

Oracles: with an exact model the closed-loop error obeys the LINEAR ODE of the law
(``e'' = -Ka (e' - zeta)/Tf - Kv e' - Kp e``, ``zeta' = (e' - zeta)/Tf``) whatever the
nonlinear arm, solved here independently with a matrix exponential; the gain rule's poles are
a triple root at ``-w`` (analytic); under a model error the quasi-static error is
``(model error) / Kp`` so the after-transient error ratios follow the Kp ratios 1 : x : 3;
the start accelerations are ``qdd*(0) + x w^2 e0`` (exact model, filter at rest).
"""

import numpy as np
import pytest
from scipy.linalg import expm

from optitraj.control import simulate
from optitraj.control.mixing import MixingControl, MixingLaw, mixing_gains, mixing_law
from optitraj.control.models import RigidBody
from optitraj.errors import SpecError
from optitraj.solving import solve_case
from optitraj.spec import load_spec
from optitraj.spec.loader import parse_spec
from optitraj.trajectory import Trajectory

SPEC = "problems/power_cable_min_time.yaml"
W = 10.0


def error_matrix(law: MixingLaw, j: int = 0) -> np.ndarray:
    """State matrix of (e, e', zeta) (zeta absent without an acceleration loop)."""
    kp, kv, ka = law.kp[j], law.kv[j], law.ka[j]
    if not law.uses_acceleration:
        return np.array([[0.0, 1.0], [-kp, -kv]])
    tf = law.tf
    return np.array([[0.0, 1.0, 0.0], [-kp, -kv - ka / tf, ka / tf], [0.0, 1 / tf, -1 / tf]])


def linear_error(law, e0, ed0, t):
    A = error_matrix(law)
    x0 = np.array([e0, ed0, ed0][: A.shape[0]])
    return np.array([(expm(A * s) @ x0)[0] for s in t])


# ------------------------------------------------------------------------- gain rule
@pytest.mark.parametrize("variant,x", [("pv", 1.0), ("pa", 3.0), ("pva", 1.5), ("pva", 2.0),
                                       ("pva", 2.7)])
def test_gain_rule_places_a_triple_pole(variant, x):
    law = mixing_law(variant, W, x, n=2)
    assert np.allclose(np.poly(np.linalg.eigvals(error_matrix(law))),
                       np.poly([-W] * (2 if variant == "pv" else 3)), rtol=1e-9, atol=1e-6)
    c = law.characteristic_polynomials()[0]
    assert np.allclose(np.trim_zeros(c, "f") / np.trim_zeros(c, "f")[0],
                       np.poly([-W] * (2 if variant == "pv" else 3)))
    assert law.kp[0] == pytest.approx(x * W ** 2)


def test_rule_endpoints_and_bad_gains():
    assert mixing_gains("pv", W)["ka"][0] == 0
    assert mixing_gains("pa", W)["kv"][0] == pytest.approx(0)
    assert mixing_gains("pa", W)["ka"][0] == pytest.approx(8.0)
    with pytest.raises(ValueError, match="1 < x"):
        mixing_gains("pva", W, 3.0)
    with pytest.raises(ValueError, match="variant"):
        mixing_gains("pid", W)
    with pytest.raises(ValueError, match="tf"):
        MixingLaw([1.0], [0.0], [2.0], tf=0.0)
    with pytest.raises(ValueError, match="undamped"):
        MixingLaw([1.0], [0.0], [0.0])


def test_ideal_accelerometer_pa_is_undamped():
    """Tf -> 0 (an ideal acceleration measurement): (1 + Ka) s^2 + Kp, poles on the axis."""
    law = MixingLaw([300.0], [0.0], [8.0], tf=1e-7)
    slow = sorted(law.poles()[0], key=abs)[:2]
    assert max(abs(p.real) for p in slow) < 1e-4
    assert abs(slow[0].imag) == pytest.approx(np.sqrt(300.0 / 9.0), rel=1e-4)


class UnitMasses(RigidBody):
    n = 2

    def mass_matrix(self, q):
        return np.diag([2.0, 0.5])

    def coriolis(self, q, qd):
        return np.zeros(2)


@pytest.mark.parametrize("variant", ["pv", "pa", "pva"])
def test_closed_loop_error_is_the_linear_ode(variant):
    ref = Trajectory(np.array([0.0, 2.0]), np.array([[[0, 0.3, 0, 0.1], [1, -0.2, 0.05, 0]]]))
    e0, ed0 = np.array([0.02, -0.01]), np.array([0.05, 0.0])
    law = mixing_law(variant, W, 2.0, 2, edot0=ed0)
    sim = simulate(UnitMasses(), MixingControl(UnitMasses(), law), ref,
                   q0=ref.sample(0.0, 0) - e0, qd0=ref.sample(0.0, 1) - ed0, dt_out=0.01)
    for j in range(2):
        assert np.allclose(sim.error[::20, j], linear_error(law, e0[j], ed0[j], sim.t[::20]),
                           atol=1e-9)


# ------------------------------------------------------------------------- the arm case
@pytest.fixture(scope="module")
def solved():
    case = next(c for c in load_spec(SPEC).cases if c.name == "mixing_control")
    return case, solve_case(case)


def test_reference_is_the_certified_min_time_motion(solved):
    case, res = solved
    assert res.status.ok and res.certified and res.verification.method == "exact"
    assert res.metrics["min_time_s"] == pytest.approx(res.trajectory.duration)
    assert res.verification.worst_ratio == pytest.approx(1.0, abs=1e-6)  # a limit is active


def test_nominal_tracking_is_exact(solved):
    _, res = solved
    for v in ("pv", "pa", "pva"):
        m = res.metrics["mixing"][v]["nominal"]
        assert max(m["max_abs_error_si"]) < 1e-8
        assert m["within_limits"] and m["check_method"] == "sampled"
        assert 0.004 < m["check_resolution_s"] <= 0.005 * (1 + 1e-9)  # sample_dt_s at most


def test_initial_error_decays_as_the_linear_error_ode(solved):
    case, res = solved
    sims = res.artifacts["simulations"]
    e0 = np.array(case.initial_error) * case.scales
    for v in ("pv", "pa", "pva"):
        sim = sims[(v, "initial_error")]
        law = mixing_law(v, case.bandwidth, case.pva_x, 3)
        k = slice(None, None, 100)
        for j in range(3):
            assert np.allclose(sim.error[k, j], linear_error(law, e0[j], 0.0, sim.t[k]),
                               atol=1e-9 + 1e-7 * abs(e0[j]))
        assert np.all(np.abs(sim.final_error) < 1e-6 * np.abs(e0))
        # start acceleration = qdd*(0) + x w^2 e0 (the filter starts at rest)
        x = {"pv": 1.0, "pa": 3.0, "pva": case.pva_x}[v]
        assert np.allclose(sim.qdd[0], sim.qdd_ref[0] + x * case.bandwidth ** 2 * e0, rtol=1e-9)
        m = res.metrics["mixing"][v]["initial_error"]
        assert not m["within_limits"] and m["worst_violation"]["quantity"] == "acceleration"
        assert m["within_limits_after_transient"]


def test_mismatch_error_follows_the_position_gain(solved):
    """Quasi-static error ~ model error / Kp: after the transient PV : PVA : PA = 1 : 1/x : 1/3."""
    case, res = solved
    mx = res.metrics["mixing"]
    late = {v: np.array(mx[v]["mismatch"]["max_abs_error_after_transient"]) for v in mx}
    assert np.allclose(late["pv"] / late["pa"], 3.0, rtol=0.1)
    assert np.allclose(late["pv"] / late["pva"], case.pva_x, rtol=0.1)
    peak = {v: np.array(mx[v]["mismatch"]["max_abs_error"]) for v in mx}
    assert np.all(peak["pa"] <= peak["pva"]) and np.all(peak["pva"] <= peak["pv"])
    assert np.all(peak["pv"] > 1e-4 * np.array([1, 1, 1]))  # a real error, in case units
    # the unmodelled payload weight accelerates the arm at t = 0 whatever the gains
    acc0 = {v: res.artifacts["simulations"][(v, "mismatch")].qdd[0] for v in mx}
    assert np.allclose(acc0["pv"], acc0["pa"]) and np.allclose(acc0["pv"], acc0["pva"])
    assert not mx["pv"]["mismatch"]["within_limits"]


# ------------------------------------------------------------------------- spec errors
def _case(**over):
    base = {"name": "m", "kind": "mixing_control", "joints": ["theta1", "d1", "d2"],
            "units": ["rad", "mm", "mm"], "start": [[0.8], [20.0], [10.0]],
            "end": [[1.5], [120.0], [80.0]], "initial_error": [0.01, 2.0, -2.0],
            "limits": {"velocity": [0.2, 10.0, 10.0], "acceleration": [0.1, 5.0, 5.0]}}
    base.update(over)
    return {"name": "s", "cases": [base]}


@pytest.mark.parametrize("over,field", [
    ({"pva_x": 3.0}, "pva_x"), ({"variants": ["pv", "pv"]}, "variants"),
    ({"variants": ["pid"]}, "variants"), ({"initial_error": [0.1, 2.0]}, "initial_error"),
    ({"units": ["mm", "mm", "mm"]}, "units"), ({"bandwidth": -1.0}, "bandwidth"),
    ({"payload_factor": -0.2}, "payload_factor"),
    ({"start": [[0.8], [20.0]], "end": [[1.5], [120.0]], "joints": ["a", "b"],
      "units": "rad", "initial_error": [0.0, 0.0]}, "start"),
    ({"limits": {"position": [0.0, 1.0]}}, "limits"),
])
def test_bad_fields_are_named(over, field):
    with pytest.raises(SpecError) as info:
        parse_spec(_case(**over))
    assert any(field in str(i) for i in info.value.issues), [str(i) for i in info.value.issues]


def test_reference_planners_agree_and_margin_scales_the_reference(solved):
    from optitraj.methods.mixing.planner import plan_reference

    case, res = solved
    fast = case.model_copy(update={"reference_planner": "min_time_fast"})
    (_, _), _, tm_fast, _ = plan_reference(fast)
    assert tm_fast == pytest.approx(res.metrics["min_time_s"], abs=1e-6)
    slow = case.model_copy(update={"reference_limit_scale": 0.9})
    (traj, _), _, tm_slow, _ = plan_reference(slow)
    assert tm_slow > tm_fast
    lim = res.limits
    v = np.abs(traj.sample(np.linspace(0, tm_slow, 2001), 1))
    assert np.all(v <= 0.9 * lim.velocity + 1e-12)


def test_require_within_limits_makes_a_violation_infeasible():
    data = _case(variants=["pv"], require_within_limits=True, settle_s=0.0,
                 limits={"position": [[0.0, 3.14159265], [0.0, 150.0], [0.0, 91.0]],
                         "velocity": [0.2, 10.0, 10.0], "acceleration": [0.1, 5.0, 5.0]})
    res = solve_case(parse_spec(data).cases[0])
    assert res.status.value == "infeasible"
    assert "leaves its limits" in res.message and "('pv', 'initial_error')" in res.message
    assert res.verification is not None and res.verification.certified  # the reference itself


@pytest.mark.parametrize("over,status,text", [
    ({"start": [[0.8, 0.5], [20.0], [10.0]]}, "infeasible", "start velocity 0.5 exceeds"),
    ({"start": [[1.5], [120.0], [80.0]]}, "invalid", "nothing to track"),
    ({"start": [[0.8, -0.05], [20.0], [10.0]]}, "infeasible", "points away from the target"),
])
def test_bad_motion_gets_a_clear_status(over, status, text):
    res = solve_case(parse_spec(_case(variants=["pv"], **over)).cases[0])
    assert res.status.value == status and text in res.message


def test_within_limits_flags_agree_with_the_simulated_arrays(solved):
    # independent of optitraj.verify: the recorded q, qd, qdd against the case's limits
    case, res = solved
    lim = case.numeric_limits().for_joints(3)
    sims = res.artifacts["simulations"]
    seen = {True: 0, False: 0}
    for (var, scen), sim in sims.items():
        m = res.metrics["mixing"][var][scen]
        ratios = {"velocity": np.max(np.abs(sim.qd), axis=0) / lim.velocity,
                  "acceleration": np.max(np.abs(sim.qdd), axis=0) / lim.acceleration}
        lo, hi = lim.position[:, 0], lim.position[:, 1]
        c, half = (lo + hi) / 2, (hi - lo) / 2
        ratios["position"] = np.maximum(np.max(sim.q, axis=0) - c, c - np.min(sim.q, axis=0)) / half
        within = all(np.all(r <= 1 + 1e-9) for r in ratios.values())
        assert m["within_limits"] == within, (var, scen, ratios)
        for k, r in ratios.items():
            np.testing.assert_allclose(m["ratios"][k], r, atol=1e-6)  # (stored to 6 decimals)
        assert m["worst_ratio"] == pytest.approx(max(float(np.max(r)) for r in ratios.values()),
                                                 rel=1e-12)
        late = sim.t >= sim.t[0] + m["transient_s"]
        within_late = (np.all(np.abs(sim.qd[late]) <= lim.velocity * (1 + 1e-9))
                       and np.all(np.abs(sim.qdd[late]) <= lim.acceleration * (1 + 1e-9))
                       and np.all((sim.q[late] >= lo - 1e-9 * half) & (sim.q[late] <= hi + 1e-9 * half)))
        assert m["within_limits_after_transient"] == bool(within_late), (var, scen)
        seen[within] += 1
    assert seen[True] >= 3 and seen[False] >= 3  # both outcomes occur: the flag is not constant
