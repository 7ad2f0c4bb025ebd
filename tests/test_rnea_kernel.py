"""The compiled RNEA (optitraj.robots.rnea_kernel) against Pinocchio's own ``rnea``.

Oracle: ``pinocchio.rnea`` called sample by sample on the same model (configurations in
Pinocchio's layout: cos/sin for a continuous joint). Models: the Panda and the UR5 of
example-robot-data, and a hand-written URDF with everything the kernel claims to take: a
prismatic joint, unaligned axes, a continuous joint, rotated joint origins, full inertia
tensors with an offset centre of mass, a branch (two children of one link), armature.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pin = pytest.importorskip("pinocchio")

from optitraj.extrema_kernel import COMPILED  # noqa: E402
from optitraj.robots.pinocchio_dynamics import PinocchioDynamics  # noqa: E402
from optitraj.robots.rnea_kernel import chain_of  # noqa: E402

pytestmark = pytest.mark.skipif(not COMPILED, reason="the compiled kernel needs numba")

LINK = """<link name="{name}"><inertial><origin xyz="{c}" rpy="0 0 0"/><mass value="{m}"/>
<inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/></inertial></link>"""
JOINT = """<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{limit}</joint>"""


def tricky_urdf(path):
    rng = np.random.default_rng(4)
    links = ["base"] + [f"l{i}" for i in range(6)]
    parts = ['<robot name="tricky">', '<link name="base"/>']
    for name in links[1:]:
        ixx, iyy, izz = rng.uniform(0.01, 0.1, 3)
        parts.append(LINK.format(name=name, c=" ".join(f"{x:.3f}" for x in rng.uniform(-0.1, 0.1, 3)),
                                 m=f"{rng.uniform(0.5, 3):.3f}", ixx=ixx + 0.05, iyy=iyy + 0.05,
                                 izz=izz + 0.05, ixy=0.004, ixz=-0.003, iyz=0.002))
    joints = [  # (name, kind, parent, child, axis): l3 and l4 both hang from l2 (a branch)
        ("j0", "revolute", "base", "l0", "0 0 1"),
        ("j1", "prismatic", "l0", "l1", "0.3 0.4 0.866"),
        ("j2", "continuous", "l1", "l2", "1 0 0"),
        ("j3", "revolute", "l2", "l3", "0.6 -0.48 0.64"),
        ("j4", "revolute", "l2", "l4", "0 1 0"),
        ("j5", "prismatic", "l4", "l5", "1 0 0"),
    ]
    for name, kind, parent, child, axis in joints:
        limit = '' if kind == "continuous" else '<limit lower="-3" upper="3" effort="100" velocity="3"/>'
        parts.append(JOINT.format(name=name, kind=kind, parent=parent, child=child, axis=axis, limit=limit,
                                  xyz=" ".join(f"{x:.3f}" for x in rng.uniform(-0.3, 0.3, 3)),
                                  rpy=" ".join(f"{x:.3f}" for x in rng.uniform(-1, 1, 3))))
    parts.append("</robot>")
    path.write_text("\n".join(parts))
    return path


def pin_config(model, q):
    """Pinocchio's configuration of one angle or length per joint (cos, sin: continuous)."""
    cfg = np.zeros(model.nq)
    for i in range(1, model.njoints):
        j = model.joints[i]
        if j.nq == 2:
            cfg[j.idx_q], cfg[j.idx_q + 1] = np.cos(q[i - 1]), np.sin(q[i - 1])
        else:
            cfg[j.idx_q] = q[i - 1]
    return cfg


def pinocchio_loop(model, q, qd, qdd):
    data = model.createData()
    return np.array([pin.rnea(model, data, pin_config(model, q[k]), qd[k], qdd[k]) for k in range(q.shape[0])])


def _models(tmp_path_factory):
    from optitraj.robots.urdf import load_named

    out = {}
    for name in ("panda", "ur5"):
        ur = load_named(name)
        out[name] = PinocchioDynamics.from_urdf(ur.urdf_path, tuple(j.name for j in ur.joints), name)
    path = tricky_urdf(tmp_path_factory.mktemp("urdf") / "tricky.urdf")
    out["tricky"] = PinocchioDynamics(pin.buildModelFromUrdf(str(path)), "tricky")
    return out


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    return _models(tmp_path_factory)


@pytest.mark.parametrize("name", ["panda", "ur5", "tricky"])
def test_compiled_rnea_equals_pinocchio(models, name):
    dyn = models[name]
    model = dyn.model
    assert chain_of(model) is not None
    rng = np.random.default_rng(1)
    n, N = dyn.n, 400
    q, qd, qdd = rng.uniform(-2.5, 2.5, (N, n)), rng.uniform(-3, 3, (N, n)), rng.uniform(-8, 8, (N, n))
    ref = pinocchio_loop(model, q, qd, qdd)
    got = dyn.rne(q, qd, qdd)
    scale = np.max(np.abs(ref))
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * scale)
    # one sample, the gravity override, and armature (kept in the chain: read again when set)
    np.testing.assert_allclose(dyn.rne(q[3], qd[3], qdd[3]), ref[3], rtol=0, atol=1e-12 * scale)
    z = np.zeros(3)
    no_g = pinocchio_loop(_with_gravity(model, z), q[:20], qd[:20], qdd[:20])
    np.testing.assert_allclose(dyn.rne(q[:20], qd[:20], qdd[:20], gravity=z), no_g, rtol=0, atol=1e-12 * scale)
    saved = model.armature.copy()
    try:
        model.armature = rng.uniform(0.0, 0.2, n)
        np.testing.assert_allclose(dyn.rne(q[:20], qd[:20], qdd[:20]), pinocchio_loop(model, q[:20], qd[:20], qdd[:20]),
                                   rtol=0, atol=1e-12 * scale)
    finally:
        model.armature = saved


def _with_gravity(model, g):
    m = model.copy()
    m.gravity = pin.Motion(np.asarray(g, float), np.zeros(3))
    return m


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(1e-3, 1e3))
def test_random_states_at_any_scale(tmp_path_factory, seed, scale):
    dyn = _CACHE.get("tricky") or _CACHE.setdefault("tricky", _models(tmp_path_factory)["tricky"])
    rng = np.random.default_rng(seed)
    n = dyn.n
    q = rng.uniform(-np.pi, np.pi, (5, n))
    qd, qdd = rng.normal(size=(5, n)) * scale, rng.normal(size=(5, n)) * scale ** 2
    ref = pinocchio_loop(dyn.model, q, qd, qdd)
    np.testing.assert_allclose(dyn.rne(q, qd, qdd), ref, rtol=0, atol=1e-12 * max(1.0, np.max(np.abs(ref))))


_CACHE: dict = {}


def test_unsupported_joints_are_left_to_pinocchio():
    model = pin.Model()
    jid = model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    model.appendBodyToJoint(jid, pin.Inertia.Random(), pin.SE3.Identity())
    assert chain_of(model) is None
    free = pin.Model()
    free.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "free")
    assert chain_of(free) is None


@pytest.mark.parametrize("name", ["panda", "ur5", "tricky"])
def test_compiled_frame_positions_equal_pinocchio(models, name):
    from optitraj.robots.pinocchio_kinematics import PinocchioKinematics

    dyn = models[name]
    model = dyn.model
    rng = np.random.default_rng(2)
    q = rng.uniform(-2.5, 2.5, (50, dyn.n))
    data = model.createData()
    for fid in (model.nframes - 1, 1, model.nframes // 2):  # the tip, a frame on the base, one between
        kin = PinocchioKinematics(dyn, model.frames[fid].name)
        got = kin.positions(q)
        ref = np.empty_like(got)
        for k in range(q.shape[0]):
            pin.framesForwardKinematics(model, data, pin_config(model, q[k]))
            ref[k] = data.oMf[kin.fid].translation
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)
