"""The Pinocchio adapter (optitraj.robots.pinocchio_dynamics) against independent oracles:

- agreement: our own RNE (optitraj.robots.rne, PUMA560 with Corke's parameters) and
  Pinocchio's RNEA on the SAME robot, built as a Pinocchio model from its DH and inertial
  parameters, to 1e-9 N m (measured: ~2e-14);
- energy balance for a, b, c along a path: ``p'.a = 2 E``, ``p'.b = dE/ds`` (E = p'^T M p' / 2,
  M from Pinocchio's CRBA, dE/ds by central differences) and ``p'.c = dV/ds`` (V the
  potential energy from Pinocchio, differenced) -- none of them uses RNEA;
- the jerk NLP's Chebyshev fit of a, b, c against the exact coefficients;
- the certified Panda path: its sampled torque peaks against an independent dense RNEA, and
  ``optitraj certify --robot panda`` / ``--urdf`` on its CSV."""

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

pin = pytest.importorskip("pinocchio")

import optitraj as ot  # noqa: E402
from optitraj.certification import certify  # noqa: E402
from optitraj.cli import app  # noqa: E402
from optitraj.methods.path_timing.cases import spline_path  # noqa: E402
from optitraj.methods.path_timing.dynamics import PathTorqueFit  # noqa: E402
from optitraj.robots.pinocchio_dynamics import dh_to_pinocchio  # noqa: E402
from optitraj.robots.puma560 import puma560_dynamics  # noqa: E402
from optitraj.robots.urdf import example_robot_path, load_named  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "problems" / "panda_path.yaml"


@pytest.mark.parametrize("armature", [True, False])
def test_our_rne_and_pinocchio_agree_on_the_puma560(armature):
    dh = puma560_dynamics(armature=armature)
    pd = dh_to_pinocchio(dh)
    rng = np.random.default_rng(7)
    q, qd, qdd = rng.uniform(-3, 3, (3, 500, 6))
    err = np.abs(dh.rne(q, qd, qdd) - pd.rne(q, qd, qdd)).max()
    assert err <= 1e-9, err
    z = np.zeros(3)
    assert np.abs(dh.rne(q, qd, qdd, gravity=z) - pd.rne(q, qd, qdd, gravity=z)).max() <= 1e-9
    assert np.abs(dh.mass_matrix(q[0]) - pd.mass_matrix(q[0])).max() <= 1e-9
    a1, b1, c1 = dh.path_coefficients(q, qd, qdd)
    a2, b2, c2 = pd.path_coefficients(q, qd, qdd)
    assert max(np.abs(a1 - a2).max(), np.abs(b1 - b2).max(), np.abs(c1 - c2).max()) <= 1e-9


def _panda_path():
    q = np.array([[0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8], [0.6, -0.1, 0.3, -1.8, 0.3, 2.0, 0.4],
                  [1.1, 0.4, 0.0, -1.4, 0.0, 2.3, 0.0]])
    return spline_path(np.array([0.0, 0.45, 1.0]), q)


def test_path_coefficients_balance_energy():
    d = load_named("panda").dynamics()
    m, data = d.model, d.model.createData()
    path = _panda_path()
    s, h = np.linspace(0.05, 0.95, 13), 1e-5
    a, b, c = d.path_coefficients(path(s), path(s, 1), path(s, 2))

    def E(x):  # kinetic energy per unit s'^2
        p, ps = path(x), path(x, 1)
        return 0.5 * ps @ pin.crba(m, data, p) @ ps

    def V(x):
        return pin.computePotentialEnergy(m, data, path(x))

    for k, x in enumerate(s):
        ps = path(x, 1)
        assert abs(ps @ a[k] - 2 * E(x)) <= 1e-10 * (1 + abs(E(x)))
        dE = (E(x + h) - E(x - h)) / (2 * h)
        assert abs(ps @ b[k] - dE) <= 1e-6 * (1 + abs(dE)), (ps @ b[k], dE)
        dV = (V(x + h) - V(x - h)) / (2 * h)
        assert abs(ps @ c[k] - dV) <= 1e-6 * (1 + abs(dV)), (ps @ c[k], dV)


def test_chebyshev_fit_of_the_jerk_rows():
    import casadi as ca

    d = load_named("panda").dynamics()
    path = _panda_path()
    fit = PathTorqueFit(d, path)
    assert fit.fit_error <= 1e-7
    u, kn, sdd, sd2 = (ca.SX.sym(x) for x in ("u", "kn", "sdd", "sd2"))
    f = ca.Function("f", [u, kn, sdd, sd2], [fit.symbolic_torque(u, kn, sdd, sd2)])
    for k in range(path.knots.size - 1):
        x0, x1 = path.knots[k], path.knots[k + 1]
        for uu in (0.0, 0.37, 1.0):
            s = x0 + uu * (x1 - x0)
            a, b, c = d.path_coefficients(path(s)[None], path(s, 1)[None], path(s, 2)[None])
            ref = a[0] * 3.0 + b[0] * 2.0 + c[0]
            got = np.asarray(f(uu, x0, 3.0, 2.0)).ravel()
            assert np.abs(got - ref).max() <= 1e-6 * (1 + np.abs(ref).max())


@pytest.fixture(scope="module")
def panda_result():
    return ot.solve(ot.load_spec(SPEC).case("panda_torque"))


def test_panda_torque_peaks_agree_with_an_independent_dense_rnea(panda_result):
    r = panda_result
    assert r.certified
    chk = r.verification.sampled[0]
    assert chk.quantity == "torque" and chk.resolution <= 1e-3
    assert 0.999 < chk.ratio.max() <= 1 + 1e-9  # torque binds (joint 2 at 55 N m)
    m = pin.buildReducedModel(pin.buildModelFromUrdf(str(example_robot_path("panda"))), [8, 9],
                              np.zeros(9))
    data = m.createData()
    tr = r.trajectory
    t = np.linspace(tr.t0, tr.tf, 20001)
    q, qd, qdd = (tr.sample(t, k) for k in range(3))
    tau = np.array([pin.rnea(m, data, q[i], qd[i], qdd[i]) for i in range(t.size)])
    dense = np.abs(tau).max(axis=0)
    # 1 ms samples vs 0.05 ms: the same peaks to a small fraction of a percent
    assert np.all(np.abs(dense - chk.peak) <= 2e-3 * chk.limit), (dense, chk.peak)


def test_certify_with_a_robot(panda_result, tmp_path):
    tr = panda_result.trajectory
    ver = certify(tr, {"velocity": 10.0}, robot="panda")
    peak = panda_result.verification.sampled[0].peak
    # the solve's check is on the case's limits; the same trajectory and robot: same peaks
    assert np.allclose(ver.sampled[0].peak, peak, rtol=0, atol=1e-9)
    assert ver.sampled[0].limit.tolist() == [87.0] * 4 + [12.0] * 3  # the URDF's efforts
    csv = tmp_path / "log.csv"
    tr.to_csv(csv, dt=1e-3)
    lim = tmp_path / "L.yaml"
    lim.write_text("velocity: 10\ntorque: [87, 55, 87, 40, 12, 12, 12]\n")
    res = CliRunner().invoke(app, ["certify", str(csv), "-l", str(lim), "--robot", "panda"])
    assert res.exit_code in (0, 1) and "torque" in res.output, res.output
    lim.write_text("velocity: 10\ntorque: [87, 30, 87, 40, 12, 12, 12]\n")
    res = CliRunner().invoke(app, ["certify", str(csv), "-l", str(lim), "--urdf",
                                   str(example_robot_path("panda"))])
    assert res.exit_code == 1 and "torque" in res.output, res.output
    res = CliRunner().invoke(app, ["certify", str(csv), "-l", str(lim), "--robot", "ur5"])
    assert res.exit_code == 2 and "Traceback" not in res.output, res.output
    res = CliRunner().invoke(app, ["certify", str(csv), "-l", str(lim), "--urdf", "/no/such.urdf"])
    assert res.exit_code == 2 and "no such URDF file" in res.output, res.output
