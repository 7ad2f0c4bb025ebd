"""URDF robots in every case kind (issue 30): the Franka Panda and UR5 studies at their datasheet
limits, torque on samples for waypoint and point-to-point motion, COPP with torque rows, Cartesian
poses through Pinocchio IK, bad robot input named by field, and the robots extra.

Oracles: Pinocchio's RNEA and forward kinematics called directly on the URDF's own model (not
through optitraj's adapter), dense sampling of the exact trajectory, TOPP-RA against COPP on the
same path, grid and torque rows."""

import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

pin = pytest.importorskip("pinocchio")

import optitraj as ot  # noqa: E402
from optitraj.cli import app  # noqa: E402
from optitraj.errors import SpecError  # noqa: E402
from optitraj.robots.urdf import example_robot_path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PANDA = ROOT / "problems" / "franka_panda.yaml"
UR5 = ROOT / "problems" / "ur5.yaml"
OURS = {"path_topp", "waypoints_ipopt", "min_time_fast"}
FER_V = [2.175] * 4 + [2.61] * 3


@pytest.fixture(scope="module")
def panda():
    return {r.name: r for r in ot.solve(ot.load_spec(PANDA))}


def _raw_panda():
    """Pinocchio's Panda with the two finger joints locked at 0 (optitraj not involved)."""
    full = pin.buildModelFromUrdf(str(example_robot_path("panda")))
    m = pin.buildReducedModel(full, [full.getJointId("panda_finger_joint1"),
                                     full.getJointId("panda_finger_joint2")], np.zeros(full.nq))
    return m, m.createData()


def test_the_panda_study_certifies_every_case_of_ours_and_runs_every_peer(panda):
    assert set(panda) == set(ot.load_spec(PANDA).case_names)
    for name, r in panda.items():
        assert r.status.ok, (name, r.message)
        chk = r.verification.sampled
        assert [c.quantity for c in chk] == ["torque"], name
        # an exact motion is sampled every 1 ms at most; COPP's TOPP3 motion at its own samples
        step = getattr(r.trajectory, "resolution", 1e-3)
        assert chk[0].resolution <= step * (1 + 1e-9), name
        assert r.metrics["joints"] == [f"panda_joint{i}" for i in range(1, 8)]
        src = r.metrics["limit_sources"]
        assert src["position"] == "urdf" and src["velocity"] == "spec", (name, src)
        assert np.allclose(r.limits.velocity, FER_V)
        if r.method in OURS:
            assert r.certified, (name, r.message)
        for b, entry in r.metrics.get("baselines", {}).items():
            assert entry["status"] in ("optimal", "feasible"), (name, b, entry)
            assert entry["sampled_checks"][0]["quantity"] == "torque", (name, b)
    assert panda["waypoints"].metrics["limit_sources"]["torque"] == "urdf"  # efforts: 87, 12
    assert panda["path_torque"].metrics["limit_sources"]["torque"] == "spec"
    # the peers of a case kind are all there
    assert {"toppra_path_min_time", "copp_path_min_time"} <= set(panda["path_torque"].metrics["baselines"])
    assert set(panda["point_to_point_no_jerk"].metrics["baselines"]) == {"ruckig", "toppra"}
    assert set(panda["waypoints"].metrics["baselines"]) == {"ruckig_chain", "toppra_path", "copp_waypoints"}
    # every case of the study is ours, and certified
    assert all(r.certified and r.method in OURS for r in panda.values())


def test_copp_and_toppra_give_the_same_law_with_the_same_torque_rows(panda):
    b = panda["path_torque"].metrics["baselines"]
    t_ra, t_copp = b["toppra_path_min_time"]["duration_s"], b["copp_path_min_time"]["duration_s"]
    assert abs(t_copp - t_ra) <= 1e-6 * t_ra
    tq = [e["sampled_checks"][0]["peaks"] for e in (b["toppra_path_min_time"], b["copp_path_min_time"])]
    assert np.allclose(tq[0], tq[1], rtol=1e-6, atol=1e-6)
    # ours is certified, theirs exceed between stations; the durations agree to the grid's
    assert abs(panda["path_torque"].duration_s / t_ra - 1) < 0.01


@pytest.mark.parametrize("name", ["point_to_point", "waypoints"])
def test_torque_peaks_of_unplanned_kinds_agree_with_a_dense_independent_rnea(panda, name):
    r = panda[name]
    chk = r.verification.sampled[0]
    m, data = _raw_panda()
    tr = r.trajectory
    t = np.linspace(tr.t0, tr.tf, 20001)
    q, qd, qdd = (tr.sample(t, k) for k in range(3))
    tau = np.array([pin.rnea(m, data, q[i], qd[i], qdd[i]) for i in range(t.size)])
    dense = np.abs(tau).max(axis=0)
    assert np.all(np.abs(dense - chk.peak) <= 2e-3 * chk.limit), (dense, chk.peak)
    assert np.array_equal(chk.limit, [87.0] * 4 + [12.0] * 3)
    assert r.certified == bool(np.all(dense <= chk.limit * (1 + 1e-3)))


def test_cartesian_poses_are_reached_and_the_deviation_is_measured(panda):
    r = panda["cartesian_poses"]
    case = ot.load_spec(PANDA).case("cartesian_poses")
    m, data = _raw_panda()
    fid = m.getFrameId("panda_hand")
    times = np.concatenate([[0.0], np.cumsum(r.metrics["segment_durations_s"])])
    for t, pose in zip(times, case.from_poses.poses):
        pin.framesForwardKinematics(m, data, r.trajectory.sample(np.array([t]), 0)[0])
        got = data.oMf[fid]
        assert np.linalg.norm(got.translation - pose.xyz) < 1e-8
        assert np.linalg.norm(pin.log3(got.rotation.T @ pose.matrix()[:3, :3])) < 1e-8
    cart = r.metrics["cartesian"]
    assert cart["frame"] == "panda_hand" and cart["ik_position_error_m"] < 1e-9
    # an independent, 5x denser measure of the distance from the straight segments
    t = np.linspace(r.trajectory.t0, r.trajectory.tf, 5 * cart["samples"])
    q = r.trajectory.sample(t, 0)
    pts = np.array([p.xyz for p in case.from_poses.poses])
    worst = 0.0
    for qi in q:
        pin.framesForwardKinematics(m, data, qi)
        x = data.oMf[fid].translation
        d = [np.linalg.norm(x - (a + np.clip((x - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1) * (b - a)))
             for a, b in zip(pts[:-1], pts[1:])]
        worst = max(worst, min(d))
    assert 0.0 < cart["deviation_from_segments_m"] <= worst + 1e-9
    assert worst - cart["deviation_from_segments_m"] < 1e-4


def test_the_ur5_study_solves_and_certifies():
    spec = ot.load_spec(UR5)
    cheap = [c.model_copy(update={"baselines": []}) for c in spec.cases
             if c.name in ("path_torque", "point_to_point", "waypoints")]
    for r in ot.solve(cheap):
        assert r.certified, (r.name, r.message)
        assert r.metrics["limit_sources"]["velocity"] == "spec"  # datasheet pi, not the URDF's
        assert r.verification.sampled[0].limit.tolist() == [150.0] * 3 + [28.0] * 3


def test_an_unreachable_pose_is_a_status_naming_the_pose():
    case = ot.load_spec(PANDA).case("cartesian_poses")
    far = case.from_poses.poses[1].model_copy(update={"xyz": (2.5, 0.0, 0.5)})
    fp = case.from_poses.model_copy(update={"poses": [case.from_poses.poses[0], far]})
    r = ot.solve(case.model_copy(update={"from_poses": fp}))
    assert r.status.value == "invalid"
    assert r.message.startswith("from_poses.poses[1]: inverse kinematics did not reach the pose "
                                "(position error "), r.message
    assert "out of reach, or beyond the joint limits" in r.message


NOLIM = """<robot name="r"><link name="a"/><link name="b">
<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
<joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"""
W7 = "    positions: [[0, -0.6, 0, -2.2, 0, 1.6, 0.8], [0.3, -0.4, 0.2, -2.0, 0.2, 1.8, 0.6]]\n"
P2P7 = "    start: [[0], [0], [0], [-2], [0], [1], [0]]\n    end: [[1], [0], [0], [-2], [0], [1], [0]]\n"
POSES = ("    from_poses:\n      frame: {frame}\n      q_seed: [0, -0.6, 0, -2.2, 0, 1.6, 0.8]\n"
         "      poses:\n        - {{xyz: [0.4, 0.0, 0.5], rpy: [3.14159, 0, 0]}}\n"
         "        - {{xyz: [0.5, 0.1, 0.5], rpy: [3.14159, 0, 0]}}\n")
BAD = [  # (kind, body, the one golden line)
    ("waypoints_min_time", "    robot: {urdf: nosuch.urdf}\n" + W7,
     "cases[0].robot.urdf: no such URDF file: nosuch.urdf (line 5)"),
    ("waypoints_min_time", "    robot: {urdf: broken.urdf}\n" + W7,
     "cases[0].robot.urdf: cannot read the URDF broken.urdf: unclosed token: line 1, column 16 (line 5)"),
    ("waypoints_min_time", "    robot: {urdf: nolim.urdf}\n    positions: [[0], [1]]\n",
     "cases[0].limits.velocity: the URDF gives no velocity limit for joint j: give limits.velocity (line 7)"),
    ("min_time_p2p", "    robot: {model: pandaa}\n" + P2P7,
     "cases[0].robot.model: unknown robot model 'pandaa'; known: double_pendulum, panda, so100, ur10, "
     "ur3, ur5, xarm7, z1 (line 5)"),
    ("waypoints_min_time", "    robot: {model: panda}\n    joints: [panda_joint1, panda_joint9]\n"
     "    positions: [[0, 0], [1, 1]]\n",
     "cases[0].joints: the URDF panda.urdf has no movable joint 'panda_joint9'; its movable joints: "
     "panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7, "
     "panda_finger_joint1, panda_finger_joint2 (line 6)"),
    ("min_time_p2p", "    robot: {model: ur5}\n" + P2P7,
     "cases[0].robot: 6 chosen joints (shoulder_pan_joint, shoulder_lift_joint, elbow_joint, "
     "wrist_1_joint, wrist_2_joint, wrist_3_joint), the motion 7 (line 5)"),
    ("waypoints_min_time", "    robot: {model: panda}\n" + POSES.format(frame="panda_hnd"),
     "cases[0].from_poses.frame: the robot has no frame 'panda_hnd'; its frames: panda_link0, "),
    ("waypoints_min_time", "    robot: {model: panda}\n    units: mm\n" + W7,
     "cases[0].units: joint panda_joint1 is revolute: units rad or deg, not mm (line 6)"),
]


@pytest.mark.parametrize("kind, body, golden", BAD, ids=[f"{i}" for i in range(len(BAD))])
def test_bad_robot_input_is_one_golden_line_and_exit_2(tmp_path, monkeypatch, kind, body, golden):
    monkeypatch.chdir(tmp_path)  # (a URDF path is relative to the working directory)
    (tmp_path / "broken.urdf").write_text("<robot name='x'><joint")
    (tmp_path / "nolim.urdf").write_text(NOLIM)
    limits = "    limits: {acceleration: 5}\n" if "acceleration" not in body else ""
    p = tmp_path / "s.yaml"
    p.write_text(f"name: s\ncases:\n  - name: c\n    kind: {kind}\n" + body + limits)
    with pytest.raises(SpecError) as e:
        ot.load_spec(p)
    got = [str(i) for i in e.value.issues]
    assert len(got) == 1 and got[0].startswith(golden), got
    res = CliRunner().invoke(app, ["validate", str(p)])
    assert res.exit_code == 2 and "Traceback" not in res.output, res.output


def test_without_the_robots_extra_a_robot_spec_says_which_extra(tmp_path, monkeypatch):
    p = tmp_path / "s.yaml"
    p.write_text("name: s\ncases:\n  - name: c\n    kind: min_time_p2p\n    robot: {model: panda}\n"
                 + P2P7 + "    limits: {acceleration: 5}\n")
    monkeypatch.setitem(sys.modules, "pinocchio", None)  # (import pinocchio: ImportError)
    with pytest.raises(SpecError) as e:
        ot.load_spec(p)
    assert [str(i) for i in e.value.issues] == [
        "cases[0].robot: a URDF robot needs the robots extra: pip install 'optitraj[robots]' "
        "(Pinocchio's pin and example-robot-data) (line 5)"]


def test_validate_says_where_each_limit_comes_from():
    res = CliRunner().invoke(app, ["validate", str(UR5)], env={"COLUMNS": "400"})
    assert res.exit_code == 0, res.output
    line = next(ln for ln in res.output.splitlines() if ln.strip().startswith("point_to_point:"))
    assert line.strip() == (
        "point_to_point: robot model:ur5, 6 joints (shoulder_pan_joint, shoulder_lift_joint, "
        "elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint); limits from: position urdf, "
        "velocity spec, torque urdf, acceleration spec, jerk spec")


def test_the_figure_of_a_robot_case_has_a_torque_panel_at_the_checked_values(panda, tmp_path):
    from optitraj.report.plots import _torque_panel, plot_result

    r = panda["path_torque"]
    chk, tau = _torque_panel(r)
    # joint j at its own peak time (a piece end: either side, the acceleration may jump there)
    at = np.max([np.abs(tau(chk.peak_time + d))[np.arange(7), np.arange(7)]
                 for d in (-1e-10, 0.0, 1e-10)], axis=0)
    assert np.allclose(at, chk.peak, rtol=1e-6, atol=1e-9)
    assert plot_result(r, tmp_path / "p.png").stat().st_size > 10_000
    assert _torque_panel(ot.solve(ot.parse_spec({"name": "x", "cases": [{
        "name": "c", "kind": "min_time_p2p", "start": [[0]], "end": [[1]],
        "limits": {"velocity": 1, "acceleration": 2}}]}).cases[0])) is None
