"""Paper 004, complete replanning with the jerk-limited time law (optitraj.methods.bezier.jerk*).

Oracles: the exact root-based verifier (v, a, j per axis) on the composed piecewise polynomial,
the paper's geometry as implemented independently in methods.bezier.fast.replan, finite
differences of the law, the orientation sampled at the law, the spec pipeline.
"""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from optitraj import solve
from optitraj.curves import quaternion as qt
from optitraj.curves.bezier import CubicBezier, SphericalBezier, compose
from optitraj.errors import SpecError
from optitraj.methods.bezier import jerk as mj
from optitraj.methods.bezier.fast import replan
from optitraj.methods.bezier.jerk_plan import (
    law_trajectory,
    orientation_peaks,
)
from optitraj.spec.loader import load_spec, parse_spec
from optitraj.verify import Limits, exact_peaks, verify

SPEC = Path(__file__).resolve().parents[1] / "problems" / "lightweight_arm_bezier.yaml"
ANG = dict(w_max=1.0, dw_max=2.0, ddw_max=10.0)


def states(rng, n, vscale=0.2):
    def vec(scale):
        v = rng.normal(size=(n, 3))
        v *= scale * rng.uniform(0.1, 1.0, (n, 1)) / np.linalg.norm(v, axis=1, keepdims=True)
        v[rng.uniform(size=n) < 0.2] = 0.0
        return v

    q0 = qt.normalize(rng.normal(size=(n, 4)))
    q1 = qt.mul(qt.from_rotvec(rng.normal(size=(n, 3)) * 0.5), q0)
    return {"p0": rng.uniform(-0.3, 0.3, (n, 3)), "v0": vec(vscale), "q0": q0, "w0": vec(0.2),
            "p1": rng.uniform(-0.3, 0.3, (n, 3)), "v1": vec(vscale), "q1": q1, "w1": vec(0.2)}


KEYS = ("p0", "v0", "q0", "w0", "p1", "v1", "q1", "w1")


def check_plan(r, s, vmax, amax, jmax):
    """Exact certificate of the position, ends of both laws, orientation on samples."""
    pos = compose(CubicBezier(r.control_points), law_trajectory(r.position))
    assert pos.tf == pytest.approx(r.duration, rel=1e-9)
    ver = verify(pos, Limits(velocity=vmax, acceleration=amax, jerk=jmax),
                 conditions=[(0.0, 0, s["p0"]), (0.0, 1, s["v0"]), (pos.tf, 0, s["p1"]),
                             (pos.tf, 1, s["v1"])])
    assert ver.method == "exact" and ver.certified, (ver.violations, ver.notes)
    sb = SphericalBezier(r.control_quaternions)
    ori = law_trajectory(r.orientation)
    assert ori.tf == pytest.approx(r.duration, rel=1e-9)
    mu = ori.sample(np.array([0.0, ori.tf]))[:, 0]
    np.testing.assert_allclose(mu, [0.0, 1.0], atol=1e-9)
    assert abs(sb.evaluate(1.0)[0] @ qt.normalize(s["q1"])) > 1 - 1e-12
    w = sb.rate(mu) * ori.sample(np.array([0.0, ori.tf]), 1)
    np.testing.assert_allclose(w, [s["w0"], s["w1"]], atol=1e-5)
    op = orientation_peaks(sb, ori, 801)
    assert op["speed"] <= ANG["w_max"] * 1.001
    assert op["acceleration"] <= ANG["dw_max"] * 1.02 and op["jerk"] <= ANG["ddw_max"] * 1.02
    return ver


vec3 = st.lists(st.floats(-1, 1, allow_nan=False), min_size=3, max_size=3).map(np.array)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(vec3, vec3, vec3, vec3, vec3, vec3, st.floats(0.3, 1.0), st.floats(0.5, 2.0),
       st.floats(1.0, 5.0), st.floats(5.0, 40.0), st.floats(0.1, 0.9))
def test_random_targets_are_planned_and_certified_exactly(p0, p1, v0, v1, w0, w1, dist, vmax,
                                                          amax, jmax, frac):
    s = {"p0": 0.3 * p0, "p1": 0.3 * p0 + dist * p1, "q0": qt.from_rpy(w0 * 3.0),
         "w0": 0.2 * w0 / max(1.0, np.linalg.norm(w0)), "w1": 0.2 * w1 / max(1.0, np.linalg.norm(w1))}
    s["q1"] = qt.mul(qt.from_rotvec(p1), s["q0"])
    s["v0"], s["v1"] = frac * vmax * v0, frac * vmax * v1  # strictly inside the limits
    if np.allclose(s["p0"], s["p1"]) and not (v0.any() or v1.any()):
        return
    r = mj.replan_jerk(*(s[k] for k in KEYS), vmax=vmax, amax=amax, jmax=jmax, **ANG)
    assert r is not None
    check_plan(r, s, vmax, amax, jmax)


def test_scalar_and_batched_agree_and_match_the_paper_geometry():
    s = states(np.random.default_rng(7), 24)
    rows = mj.replan_jerk_batch(**s, **ANG)
    for i in range(24):
        one = mj.replan_jerk(*(s[k][i] for k in KEYS), **ANG)
        np.testing.assert_allclose(rows[i, :47], np.concatenate(
            [[1.0, one.k], one.control_points.ravel(), one.control_quaternions.ravel(),
             one.position, one.orientation, [one.duration, *one.steps, *one.phi]]), rtol=0,
            atol=1e-12)
        row = mj.replan_jerk_batch(**{k: s[k][i:i + 1] for k in KEYS}, **ANG)[0]
        np.testing.assert_array_equal(row, rows[i])
        if one.steps == (0, 0):  # no fallback: exactly the paper's k and control points
            g = replan(*(tuple(s[k][i]) for k in KEYS), k_min=0.35, alpha=5.0)
            assert one.k == pytest.approx(g.k, abs=1e-14)
            np.testing.assert_allclose(one.control_points, g.control_points, atol=1e-14)
            np.testing.assert_allclose(np.abs(np.sum(one.control_quaternions
                                                     * np.array(g.control_quaternions), axis=1)),
                                       1, atol=1e-12)


def test_compiled_and_plain_python_kernels_agree():
    if not mj.COMPILED:
        pytest.skip("numba not installed: only the plain-Python kernel exists")
    s = states(np.random.default_rng(8), 6)
    lim = (0.35, 5.0, 2.0, 10.0, (1.0,) * 3, (2.0,) * 3, (10.0,) * 3, 1.0, 2.0, 10.0)
    for i in range(6):
        a, b = np.zeros(mj.OUT), np.zeros(mj.OUT)
        args = [tuple(map(float, s[k][i])) for k in KEYS]
        mj._replan_into(a, *args, *lim)
        mj._replan_into.py_func(b, *args, *lim)
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.floats(0, 1.5), st.floats(0, 1.5), st.floats(0.2, 5), st.floats(1, 50),
       st.floats(1.0, 3.0))
def test_double_s_law_rates_and_stretch(s0, s1, A, J, stretch_by):
    """Ends, monotone s, |s''| <= A and |s'''| <= J (finite differences), exact stretch."""
    V = max(s0, s1) + 0.5
    c = mj.best_law(s0, s1, 1 / V, 1 / A, 1e-12, 1 / J, 1e-12, 1e-12)  # only V, A, J bind
    if c[0] == 0.0:
        assert mj._ramp(s0, max(s0, s1), A, J)[1] + mj._ramp(max(s0, s1), s1, A, J)[1] > 0.99
        return
    law = mj.Law(*c[1:7])
    tr = law_trajectory(law)
    t = np.linspace(0, tr.tf, 4001)
    assert tr.sample(np.array([tr.tf]))[0, 0] == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(tr.sample(np.array([0.0, tr.tf]), 1)[:, 0], [s0, s1], atol=1e-9)
    sd = tr.sample(t, 1)[:, 0]
    assert np.all(sd >= -1e-12) and np.all(sd <= V * (1 + 1e-9))
    pk = exact_peaks(tr, 3)
    assert pk["acceleration"][0] <= A * (1 + 1e-9) and pk["jerk"][0] <= J * (1 + 1e-9)
    T = law.duration * stretch_by
    ok, vp, tc = mj.stretch(*law, T)
    if ok:
        longer = law_trajectory(law._replace(vp=vp, Tc=tc))
        assert longer.tf == pytest.approx(T, rel=1e-10)
        assert longer.sample(np.array([T]))[0, 0] == pytest.approx(1.0, abs=1e-9)


def test_per_phase_bound_is_above_the_exact_peaks():
    s = states(np.random.default_rng(9), 12)
    rows = mj.replan_jerk_batch(**s, **ANG)
    v3, a3, j3 = (1.0,) * 3, (2.0,) * 3, (10.0,) * 3
    for row in rows:
        r = mj.unpack(row)
        pk = exact_peaks(compose(CubicBezier(r.control_points), law_trajectory(r.position)), 3)
        rv, ra, rj = mj.phase_ratios(row.copy(), 0, tuple(row[30:36]), v3, a3, j3)
        assert pk["velocity"].max() <= rv * 1.0 + 1e-12
        assert pk["acceleration"].max() / 2.0 <= ra + 1e-12
        assert pk["jerk"].max() / 10.0 <= rj + 1e-12
        assert max(rv, ra, rj) <= 1.0


def test_fallback_raises_k_where_the_paper_k_has_no_law_and_fails_only_on_a_limit():
    # B->C of the paper with a small k_min: eq. (3) gives k = 0, the clamp 0.05 s leaves end
    # curvature no law can follow within 2 m/s^2 -> k is raised, and the plan certifies
    s = {"p0": np.array([0.3433, 0.1718, 0.1583]), "v0": np.array([0, 0.2, 0.0]),
         "q0": qt.from_rpy([-0.061, 1.112, -1.712]), "w0": np.array([-0.2, 0, 0.0]),
         "p1": np.array([0.3433, 0.1721, 0.3905]), "v1": np.array([0, -0.2, 0.0]),
         "q1": qt.from_rpy([-2.958, 1.108, 1.704]), "w1": np.array([0, 0.2, 0.0])}
    r = mj.replan_jerk(*(s[k] for k in KEYS), k_min=0.05, **ANG)
    assert r.steps[0] >= 1 and r.k > 0.05
    check_plan(r, s, 1.0, 2.0, 10.0)
    # orientation: a tiny alpha makes the inner orientations too close -> alpha is raised
    r = mj.replan_jerk(*(s[k] for k in KEYS), alpha=0.2, **ANG)
    assert r.steps[1] >= 1 and max(r.phi) > 0.2 * 0.2 * np.sqrt(0.2 / 10)
    check_plan(r, s, 1.0, 2.0, 10.0)
    # a boundary velocity exactly on the limit leaves no margin: not planned
    s["v0"] = np.array([0.0, 1.0, 0.0])
    assert mj.replan_jerk(*(s[k] for k in KEYS), vmax=1.0, **ANG) is None


# ------------------------------------------------------------------------------ spec
@pytest.fixture(scope="module")
def spec():
    return load_spec(SPEC)


@pytest.mark.parametrize("name", ["replan_ABCD_jerk", "random_targets_jerk"])
def test_spec_cases_hold_v_a_j_inside_segments_and_are_not_c2_at_moving_targets(spec, name):
    # the paper's curves are only C1 at a target: moving through it, the acceleration jumps
    # by (C2''(0) - C1''(1)) s'^2, an impulse of jerk; the certificate says so (not certified)
    case = spec.case(name)
    r = solve(case)
    assert r.status.ok and not r.certified and r.verification.method == "exact"
    assert not r.verification.violations  # v, a and j hold inside every piece
    assert "a jerk limit needs a continuous motion up to acceleration: the acceleration of " in r.message
    assert r.verification.limits.jerk is not None
    pk = r.verification.extrema.peak
    assert np.all(pk["jerk"] <= case.jmax() * (1 + 1e-9))
    assert {s["time_law"] for s in r.metrics["segments"]} == {"jerk"}
    t_wp = np.concatenate([[0], np.cumsum(r.metrics["segment_durations_s"])])
    tr = r.trajectory  # independent: the acceleration just before and after each inner target
    jumps = [np.abs(tr.sample(np.array([t + 1e-9]), 2) - tr.sample(np.array([t - 1e-9]), 2)).max()
             for t in t_wp[1:-1]]
    assert max(jumps) > 1e-2
    q, w = r.artifacts["orientation"](t_wp)
    for i, wp in enumerate(case.waypoints):
        assert abs(q[i] @ qt.from_rpy(wp.rpy)) > 1 - 1e-12
        np.testing.assert_allclose(w[i], wp.omega, atol=1e-5)
    for s in r.metrics["segments"]:
        assert s["peak_angular_speed_sampled"] <= case.angular.max_speed * 1.001
        assert s["peak_angular_acceleration_sampled"] <= case.angular.max_acceleration * 1.02


def test_jerk_law_needs_a_jerk_limit_and_the_closed_form_k():
    d = {"name": "t", "kind": "bezier_replan", "time_law": "jerk", "k_floor": "limits",
         "limits": {"velocity": 1.0, "acceleration": 2.0},
         "waypoints": [{"xyz": [0, 0, 0], "rpy": [0, 0, 0]},
                       {"xyz": [0.2, 0.1, 0], "rpy": [0.2, 0, 0.3]}]}
    with pytest.raises(SpecError) as e:
        parse_spec({"name": "s", "cases": [d]})
    got = sorted(str(i).split(":")[0] for i in e.value.issues)
    assert got == ["cases[0].k_floor", "cases[0].limits.jerk"]
    d.pop("k_floor")
    d["limits"]["jerk"] = 10.0
    d["method"] = "bezier_qp"
    r = solve(parse_spec({"name": "s", "cases": [d]}).cases[0])
    assert r.status.value != "optimal" and "bezier_closed_form" in r.message


def test_boundary_velocity_on_the_limit_is_infeasible_with_the_reason():
    d = {"name": "t", "kind": "bezier_replan", "time_law": "jerk",
         "limits": {"velocity": 1.0, "acceleration": 2.0, "jerk": 10.0},
         "waypoints": [{"xyz": [0, 0, 0], "rpy": [0, 0, 0], "velocity": [1.0, 0, 0]},
                       {"xyz": [0.2, 0.1, 0], "rpy": [0.2, 0, 0.3]}]}
    r = solve(parse_spec({"name": "s", "cases": [d]}).cases[0])
    assert r.status.value == "infeasible" and "on or above a limit" in r.message


def test_a_known_limitation_is_reported_not_certified_and_exits_0(tmp_path):
    """The spec's known_limitation: the result still says NOT certified (with the certificate's
    reason), optitraj solve exits 0 for it, and exits 1 if the case is ever certified."""
    from typer.testing import CliRunner

    from optitraj.cli import app

    res = CliRunner().invoke(app, ["solve", str(SPEC), "-c", "replan_ABCD_jerk", "-o", str(tmp_path / "o")],
                             env={"COLUMNS": "240"})
    assert res.exit_code == 0, res.output
    assert "NO (exact), known limitation" in res.output and "jumps by" in res.output
    import json

    doc = json.loads((tmp_path / "o" / "result.json").read_text())
    rec = doc["cases"][0]
    assert rec["certified"] is False and rec["known_limitation"].startswith("the paper's curves are only C1")
    # the same note on a case that IS certified: exit 1 (the note cannot go stale)
    bad = tmp_path / "s.yaml"
    bad.write_text("name: s\ncases:\n  - name: c\n    kind: min_time_p2p\n    start: [[0]]\n"
                   "    end: [[1]]\n    limits: {velocity: 1, acceleration: 2}\n"
                   "    known_limitation: not really\n")
    res = CliRunner().invoke(app, ["solve", str(bad)], env={"COLUMNS": "240"})
    assert res.exit_code == 1 and "UNEXPECTED" in res.output, res.output
