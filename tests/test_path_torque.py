"""path_min_time with joint torque limits (PUMA560): the spec case, TOPP-RA, the sampled check.

Oracles: roboticstoolbox-python's ``rne`` on the returned motion (an inverse dynamics
independent of ours), the same case solved without the torque limit (the limit is active iff
the unconstrained optimum breaks it), and TOPP-RA with ``JointTorqueConstraint`` on the same
path and limits.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import optitraj
from optitraj.methods.path_timing.exact import stretch
from optitraj.methods.path_timing.topp import compose_on_path
from optitraj.spec.loader import load_spec, parse_spec
from optitraj.verify import verify, with_sampled

SPEC = Path(__file__).resolve().parents[1] / "problems" / "path_min_time.yaml"
TAU = np.array([40.0, 80.0, 30.0, 5.0, 5.0, 5.0])


@pytest.fixture(scope="module")
def puma_case():
    return next(c for c in load_spec(SPEC).cases if c.name == "puma560_torque")


@pytest.fixture(scope="module")
def result(puma_case):
    return optitraj.solve(puma_case)


def test_certified_exact_kinematics_sampled_torque(result):
    v = result.verification
    assert result.certified and v.method == "exact"
    (tq,) = v.sampled
    assert tq.quantity == "torque" and tq.resolution <= 1e-3 and tq.samples > result.duration_s / 1e-3
    assert result.to_dict()["certificate"]["sampled"][0]["method"] == "sampled"
    assert any("torque checked by sampling" in n for n in v.notes)


def test_torque_within_limits_by_an_independent_inverse_dynamics(result):
    rtb = pytest.importorskip("roboticstoolbox")
    rob = rtb.models.DH.Puma560().nofriction(coulomb=True, viscous=True)
    tr = result.trajectory
    t = np.sort(np.random.default_rng(5).uniform(tr.t0, tr.tf, 1500))
    q, qd, qdd = (tr.sample(t, k) for k in range(3))
    tau = np.array([rob.rne(a, b, c) for a, b, c in zip(q, qd, qdd)])
    # 1e-5: random times fall between the certificate's samples (1 ms apart); measured on
    # 20001 uniform samples, the peak ratio is 0.9999996
    assert np.max(np.abs(tau) / TAU) <= 1 + 1e-5


def test_torque_limit_is_active_at_the_optimum(puma_case, result):
    (tq,) = result.verification.sampled
    assert tq.ratio.max() >= 1 - 1e-4  # some joint on its torque limit
    free = optitraj.solve(puma_case.model_copy(update={
        "limits": puma_case.limits.model_copy(update={"torque": None}), "baselines": []}))
    tau_free = puma_case.dynamics().rne(*(free.trajectory.sample(
        np.linspace(0, free.duration_s, 2001), k) for k in range(3)))
    assert np.max(np.abs(tau_free) / TAU) > 1.01  # without the limit the optimum breaks it
    assert free.duration_s < result.duration_s * (1 - 1e-3)


def test_duration_agrees_with_toppra_under_the_same_torque_limits(result):
    b = result.metrics["baselines"]["toppra_path_min_time"]
    # the issue's no-jerk target band 0.98-1.03: TOPP-RA enforces torque at its grid points
    # only (so it may be shorter by what it exceeds), ours at 3 collocation points per grid
    # interval and on the samples; measured 1.0009
    assert 0.98 <= result.duration_s / b["duration_s"] <= 1.03
    (tq,) = b["sampled_checks"]  # TOPP-RA's output, checked by the same sampled check
    assert tq["quantity"] == "torque" and tq["resolution_s"] <= 1e-3
    assert b["certified"] is (tq["worst_ratio"] <= 1 + 1e-9 and b["worst_ratio"] <= 1 + 1e-9)


def test_sampled_check_catches_an_over_limit_law(puma_case, result):
    breaks, law = result.artifacts["time_law"].breaks, result.artifacts["time_law"].coeffs[:, 0, :]
    fast = compose_on_path(puma_case.path(), *stretch(breaks, law, 0.95))  # 5 % faster
    ver = with_sampled(verify(fast, result.limits), puma_case.sampled_checks(fast))
    assert not ver.certified
    assert "torque" in {x.quantity for x in ver.violations}
    assert ver.worst_ratio > 1.0


def test_jerk_and_torque_together(result):
    (r,) = optitraj.solve(SPEC, cases=["puma560_torque_jerk"])
    assert r.certified, r.message
    (tq,) = r.verification.sampled
    assert tq.ratio.max() <= 1 + 1e-9 and tq.ratio.max() >= 0.99  # torque still binds
    jmax = np.array([200.0, 200.0, 200.0, 800.0, 800.0, 800.0])
    assert np.all(r.verification.peaks["jerk"] <= jmax * (1 + 1e-9))  # exact peaks
    assert r.duration_s > result.duration_s  # the jerk limit costs time


def test_robot_needs_joint_angles():
    from optitraj.errors import SpecError

    raw = {"name": "c", "kind": "path_min_time", "robot": "puma560", "units": "m",
           "positions": [[0.0] * 6, [0.1] * 6], "limits": {"velocity": 1.0, "acceleration": 1.0}}
    with pytest.raises(SpecError) as info:
        parse_spec({"name": "t", "cases": [raw]})
    assert [str(i).split(" (")[0] for i in info.value.issues] == [
        "cases[0].units: robot puma560 has revolute joints: units rad or deg"]
