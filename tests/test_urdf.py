"""URDF robots (optitraj.robots.urdf): example-robot-data models found, the arm's joints chosen,
limits read from the file and merged with a spec's (with their sources), bad input named by
field. Oracles: the URDF files' own <limit> tags (read here with a plain XML parser)."""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("pinocchio")

import optitraj as ot  # noqa: E402
from optitraj.cli import app  # noqa: E402
from optitraj.errors import SpecError  # noqa: E402
from optitraj.robots.urdf import (  # noqa: E402
    RobotModelError,
    example_robot_path,
    load_named,
    load_urdf,
    merged_limits,
)

ARM = [f"panda_joint{i}" for i in range(1, 8)]
PATH7 = "[[0, -0.6, 0, -2.2, 0, 1.6, 0.8], [0.3, -0.4, 0.2, -2.0, 0.2, 1.8, 0.6]]"


def _xml_limits(path: Path, names):
    root = ET.parse(path).getroot()
    lim = {j.get("name"): j.find("limit") for j in root.iter("joint")}
    return {k: np.array([float(lim[n].get(k)) for n in names]) for k in ("lower", "upper", "velocity", "effort")}


def test_panda_arm_joints_and_limits_come_from_its_urdf():
    r = load_named("panda")
    assert r.joint_names == tuple(ARM)
    assert r.locked == ("panda_finger_joint1", "panda_finger_joint2")  # a gripper, not the arm
    assert r.units == ("rad",) * 7
    ref = _xml_limits(example_robot_path("panda"), ARM)
    for k in ("lower", "upper", "velocity", "effort"):
        assert np.array_equal(r.limit(k), ref[k]), k
    assert np.array_equal(r.limit("effort"), [87] * 4 + [12] * 3)
    assert r.dynamics().n == 7


def test_ur5_and_a_chosen_subset():
    u = load_named("ur5")
    assert u.n == 6 and np.array_equal(u.limit("effort"), [150] * 3 + [28] * 3)
    two = load_named("panda", ["panda_joint1", "panda_joint2"])
    assert two.n == 2 and "panda_joint3" in two.locked and two.dynamics().n == 2


@pytest.mark.parametrize("call, field, words", [
    (lambda: load_named("nosuchbot"), "robot.model", "unknown robot model"),
    (lambda: load_urdf("/nonexistent/arm.urdf"), "robot.urdf", "no such URDF file"),
    (lambda: load_named("panda", ["panda_joint9"]), "joints", "no movable joint 'panda_joint9'"),
    (lambda: load_named("panda", ["panda_joint2", "panda_joint1"]), "joints", "URDF's order"),
])
def test_bad_robot_input_names_the_field(call, field, words):
    with pytest.raises(RobotModelError) as e:
        call()
    assert e.value.field == field and words in str(e.value)


def test_unreadable_urdf_and_missing_limits(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><joint")
    with pytest.raises(RobotModelError, match="cannot read the URDF"):
        load_urdf(bad)
    nolim = tmp_path / "nolim.urdf"
    nolim.write_text("""<robot name="r"><link name="a"/><link name="b">
      <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>""")
    r = load_urdf(nolim)
    with pytest.raises(RobotModelError) as e:
        merged_limits(r, {})
    assert e.value.field == "limits.velocity"
    vals, src = merged_limits(r, {"velocity": np.array([1.0])})
    assert src == {"position": "none", "velocity": "spec", "torque": "none"}
    # a continuous joint is one angle here, (cos, sin) inside Pinocchio
    d = r.dynamics()
    tau = d.rne(np.array([0.7]), np.array([0.0]), np.array([2.0]))
    assert abs(tau[0] - 2.0) < 1e-12  # izz = 1 about the axis, no gravity torque


def _spec(tmp_path, body: str) -> Path:
    p = tmp_path / "s.yaml"
    p.write_text("name: s\ncases:\n  - name: c\n    kind: path_min_time\n" + body)
    return p


def test_spec_limits_from_urdf_unless_overridden(tmp_path):
    p = _spec(tmp_path, f"    robot: {{model: panda}}\n    positions: {PATH7}\n"
              "    limits: {acceleration: 5, velocity: 1.0}\n")
    case = ot.load_spec(p).cases[0]
    src = case.limit_sources()
    assert src["limit_sources"] == {"position": "urdf", "velocity": "spec", "torque": "urdf",
                                    "acceleration": "spec", "jerk": "none"}
    assert src["joints"] == ARM and src["robot"] == "model:panda"
    lim = case.numeric_limits()
    assert np.array_equal(lim.velocity, [1.0] * 7)
    assert np.array_equal(lim.position[3], [-3.0718, -0.0698])
    assert np.array_equal(case.torque_limits(), [87] * 4 + [12] * 3)
    assert case.joint_names == tuple(ARM)
    r = ot.solve(case)
    assert r.certified and r.metrics["limit_sources"]["torque"] == "urdf"
    assert r.verification.sampled[0].quantity == "torque"


@pytest.mark.parametrize("body, field, words", [
    ("    robot: {model: nosuchbot}\n", "robot.model", "unknown robot model"),
    ("    robot: {model: panda}\n    joints: [panda_joint1, a, b, c, d, e, f]\n", "joints",
     "no movable joint 'a'"),
    ("    robot: {model: panda}\n    limits: {acceleration: 5, torque: [1, 2, 3]}\n",
     "limits.torque", "3 values for 7 joints"),
    ("    robot: {urdf: /nonexistent/arm.urdf}\n", "robot.urdf", "no such URDF file"),
    ("    robot: {urdf: a.urdf, model: panda}\n", "robot", "exactly one of urdf, model"),
])
def test_bad_spec_robot_is_one_line_per_field(tmp_path, body, field, words):
    if "limits" not in body:
        body += "    limits: {acceleration: 5}\n"
    p = _spec(tmp_path, f"    positions: {PATH7}\n" + body)
    with pytest.raises(SpecError) as e:
        ot.load_spec(p)
    msg = str(e.value)
    assert f"cases[0].{field}" in msg or f"cases.0.{field}" in msg or field in msg, msg
    assert words in msg, msg
    res = CliRunner().invoke(app, ["validate", str(p)])
    assert res.exit_code == 2 and "Traceback" not in res.output and words in res.output


def test_robot_joint_count_must_match_the_path(tmp_path):
    p = _spec(tmp_path, "    robot: {model: ur5}\n" f"    positions: {PATH7}\n"
              "    limits: {acceleration: 5}\n")
    with pytest.raises(SpecError, match="6 chosen joints"):
        ot.load_spec(p)
