"""Robots described by a URDF: the actuated joints, their names and limits, a Pinocchio model.

- :func:`load_urdf` reads any URDF file; :func:`load_named` one of the robots that the
  ``example-robot-data`` package ships (:data:`MODELS`: ``panda``, ``ur5`` ...), found through
  the package's own installed-file list (its URDFs live under a cmeel prefix in site-packages,
  not in an importable module).
- The joints: by default every revolute, continuous or prismatic joint that is not a mimic
  joint and whose name does not say it is a gripper (``finger``, ``gripper``), in the URDF's
  order; Panda's two finger joints are not arm joints. ``joints=`` names them instead.
  The other movable joints are locked at their neutral position (Pinocchio's
  ``buildReducedModel``), so their links still count as inertia of the chain.
- Limits (SI: rad or m, rad/s or m/s, N m or N): ``lower``/``upper``/``velocity``/``effort`` of
  each joint's ``<limit>`` tag (NaN where the URDF gives none; a continuous joint has no
  position limit); :func:`merged_limits` fills a spec's missing limits from them and says
  where every value came from.

Why the URDF is also read as XML: Pinocchio fills a missing limit with a default, so only the
file tells whether the robot's author gave one; the dynamics itself is Pinocchio's, never ours.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .pinocchio_dynamics import EXTRA, RobotModelError

__all__ = ["EXTRA", "MODELS", "RobotModelError", "UrdfJoint", "UrdfRobot", "default_joints",
           "example_robot_path", "load_named",
           "load_urdf", "merged_limits", "read_joints"]

#: robots of ``example-robot-data`` a spec can name (``robot: {model: NAME}``), and their URDF
MODELS = {
    "panda": "panda_description/urdf/panda.urdf",
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "xarm7": "xarm_description/urdf/xarm7.urdf",
    "z1": "z1_description/urdf/z1.urdf",
    "so100": "so_arm_description/urdf/so100.urdf",
    "double_pendulum": "double_pendulum_description/urdf/double_pendulum_simple.urdf",
}
MOVABLE = ("revolute", "continuous", "prismatic")
GRIPPER_WORDS = ("finger", "gripper")


@dataclass(frozen=True)
class UrdfJoint:
    """One movable joint as the URDF declares it (limits NaN where the file gives none)."""

    name: str
    kind: str  # revolute, continuous or prismatic
    lower: float = float("nan")
    upper: float = float("nan")
    velocity: float = float("nan")
    effort: float = float("nan")
    mimic: bool = False

    @property
    def unit(self) -> str:
        """SI unit of the joint's position: ``rad`` or ``m``."""
        return "m" if self.kind == "prismatic" else "rad"


@dataclass(frozen=True, eq=False)
class UrdfRobot:
    """The chosen joints of a URDF robot and its reduced Pinocchio model.

    Attributes
    ----------
    source : str
        What was loaded: ``model:panda`` or the URDF path.
    urdf_path : Path
    joints : tuple of UrdfJoint, shape (n,)
        The actuated joints, in the order of the model's configuration.
    locked : tuple of str
        Movable joints of the URDF not chosen (held at their neutral position).
    """

    source: str
    urdf_path: Path
    joints: tuple[UrdfJoint, ...]
    locked: tuple[str, ...] = field(default=())

    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def units(self) -> tuple[str, ...]:
        return tuple(j.unit for j in self.joints)

    def limit(self, key: str) -> np.ndarray:
        """``lower``, ``upper``, ``velocity`` or ``effort`` per joint, shape (n,) (NaN: none)."""
        return np.array([getattr(j, key) for j in self.joints], float)

    def dynamics(self):
        """Inverse dynamics of the chosen joints (:class:`.pinocchio_dynamics.PinocchioDynamics`)."""
        from .pinocchio_dynamics import PinocchioDynamics

        return PinocchioDynamics.from_urdf(self.urdf_path, self.joint_names, self.source)


def example_robot_path(name: str) -> Path:
    """The installed URDF of an ``example-robot-data`` robot (:data:`MODELS`)."""
    import importlib.metadata as md

    if name not in MODELS:
        raise RobotModelError(f"unknown robot model {name!r}; known: {', '.join(sorted(MODELS))}",
                              "robot.model")
    try:
        dist = md.distribution("example-robot-data")
    except md.PackageNotFoundError:
        raise RobotModelError(f"robot model {name!r} needs {EXTRA}", "robot.model") from None
    tail = "robots/" + MODELS[name]
    for f in dist.files or ():
        if str(f).replace("\\", "/").endswith(tail):
            return Path(dist.locate_file(f))
    raise RobotModelError(f"example-robot-data has no {tail}", "robot.model")


def _attr(el, key: str) -> float:
    v = None if el is None else el.get(key)
    try:
        return float("nan") if v is None else float(v)
    except ValueError:
        return float("nan")


def read_joints(path: Path) -> list[UrdfJoint]:
    """Every movable joint of a URDF file, in the file's order (XML only, no dynamics)."""
    try:
        root = ET.parse(path).getroot()
    except FileNotFoundError:
        raise RobotModelError(f"no such URDF file: {path}", "robot.urdf") from None
    except (ET.ParseError, OSError, UnicodeDecodeError) as e:
        raise RobotModelError(f"cannot read the URDF {path}: {e}", "robot.urdf") from None
    out = []
    for j in root.iter("joint"):
        kind = j.get("type", "")
        if kind not in MOVABLE or j.get("name") is None:
            continue
        lim = j.find("limit")
        lo, hi = (_attr(lim, "lower"), _attr(lim, "upper")) if kind != "continuous" else (np.nan,) * 2
        eff = _attr(lim, "effort")
        out.append(UrdfJoint(j.get("name"), kind, lo, hi, _attr(lim, "velocity"),
                             eff if eff > 0 else float("nan"), j.find("mimic") is not None))
    if not out:
        raise RobotModelError(f"the URDF {path} has no revolute, continuous or prismatic joint",
                              "robot.urdf")
    return out


def default_joints(joints: list[UrdfJoint]) -> list[str]:
    """The arm's joints: movable, not a mimic joint, not named like a gripper joint."""
    return [j.name for j in joints
            if not j.mimic and not any(w in j.name.lower() for w in GRIPPER_WORDS)]


def load_urdf(path: str | Path, joints: list[str] | tuple[str, ...] | None = None,
              source: str | None = None) -> UrdfRobot:
    """A URDF robot with the chosen actuated joints (default :func:`default_joints`).

    Raises
    ------
    RobotModelError
        The file is missing or unreadable, has no movable joint, or ``joints`` names a joint it
        lacks (``field`` says which spec field to blame).
    """
    path = Path(path)
    declared = read_joints(path)
    by_name = {j.name: j for j in declared}
    names = default_joints(declared) if joints is None else list(joints)
    missing = [x for x in names if x not in by_name]
    if missing:
        raise RobotModelError(f"the URDF {path.name} has no movable joint {missing[0]!r}; its "
                              f"movable joints: {', '.join(by_name)}", "joints")
    if len(set(names)) != len(names) or not names:
        raise RobotModelError("name each joint once (at least one)", "joints")
    order = [j.name for j in declared if j.name in names]  # the model's configuration order
    if joints is not None and order != names:
        raise RobotModelError(f"list the joints in the URDF's order: {', '.join(order)}", "joints")
    locked = tuple(j.name for j in declared if j.name not in names)
    return UrdfRobot(source or str(path), path, tuple(by_name[x] for x in names), locked)


def load_named(name: str, joints=None) -> UrdfRobot:
    """:func:`load_urdf` on an ``example-robot-data`` robot (``panda``, ``ur5``, ...)."""
    return load_urdf(example_robot_path(name), joints, f"model:{name}")


def merged_limits(robot: UrdfRobot, spec: dict) -> tuple[dict, dict]:
    """The spec's limits with the missing ones taken from the URDF, and where each came from.

    Parameters
    ----------
    robot : UrdfRobot
    spec : dict
        ``position`` (n, 2), ``velocity``, ``torque`` (n,) in SI, or None where the spec is
        silent (the other limits are the spec's alone).

    Returns
    -------
    values : dict
        ``position`` (n, 2), ``velocity``, ``torque`` (n,) or None.
    sources : dict
        Per quantity ``"spec"``, ``"urdf"`` or ``"none"``.

    Raises
    ------
    RobotModelError
        The spec gives no velocity limit and the URDF lacks one for a chosen joint.
    """
    urdf = {"position": np.stack([robot.limit("lower"), robot.limit("upper")], 1),
            "velocity": robot.limit("velocity"), "torque": robot.limit("effort")}
    values, sources = {}, {}
    for key, ours in urdf.items():
        if spec.get(key) is not None:
            values[key], sources[key] = np.asarray(spec[key], float), "spec"
            continue
        bad = np.isnan(ours).any(axis=-1) if ours.ndim > 1 else np.isnan(ours)
        if key == "velocity" and bad.any():
            raise RobotModelError(
                f"the URDF gives no velocity limit for joint {robot.joint_names[int(np.argmax(bad))]}: "
                "give limits.velocity", "limits.velocity")
        if key == "position" and bad.any() and not bad.all():
            ours = np.where(bad[:, None], np.array([-np.inf, np.inf]), ours)
        if bad.all() or (key == "torque" and bad.any()):
            values[key], sources[key] = None, "none"
        else:
            values[key], sources[key] = ours, "urdf"
    return values, sources
