"""The compiled reachability pass (optitraj.methods.path_timing.reach) against toppra's solver.

Oracle: toppra's own TOPPRA algorithm (Seidel 2-D LPs, Python per stage) on the same path, the
same grid and the same collocated constraint (``collocated_constraint``); its rows are read
back from the constraint object toppra's solver wrapper builds. toppra's forward pass lowers
every state by ``min(1e-8, 1e-4 x)``; our pass does the same by default (``margin``), and with
``margin=0`` it is compared with toppra run with that margin scaled down to 1e-12.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from optitraj.bench.suite import gen_path
from optitraj.methods.path_timing.cases import path_parameter, spline_path
from optitraj.methods.path_timing.collocation import collocated_rows
from optitraj.methods.path_timing.dynamics import collocated_torque_constraint
from optitraj.methods.path_timing.reach import INFEASIBLE, OK, TROUBLE, reachability
from optitraj.methods.path_timing.topp import (
    THETAS,
    collocated_constraint,
    const_accel_law,
    path_grid,
    solve_reach,
    solve_topp,
    solve_toppra,
)
from optitraj.spec.loader import load_spec, parse_spec

SPEC = Path(__file__).resolve().parents[1] / "problems" / "path_min_time.yaml"


def _case(raw: dict):
    return parse_spec({"name": "t", "cases": [{**raw, "name": "c"}]}).cases[0]


def _setup(case):
    lim = case.numeric_limits()
    tl = case.torque_limits()
    tq = None if tl is None else (case.dynamics(), tl)
    path = case.path()
    return path, path_grid(path, case.grid_per_segment), lim.velocity, lim.acceleration, tq


def _duration(grid, sd):
    return const_accel_law(grid, sd)[0][-1]


def _agree(grid, sd, ref, rtol=1e-6):
    """Same speeds within rtol (relative; absolute near rest) and the same duration."""
    assert sd is not None and ref is not None
    err = np.abs(sd - ref) / np.maximum(ref, 1e-3 * ref.max())
    assert err.max() <= rtol, err.max()
    assert _duration(grid, sd) == pytest.approx(_duration(grid, ref), rel=rtol)


def _toppra_rows(cons, path, grid):
    """The rows toppra's solver wrapper builds from a constraint: (a, b, c) as ``a u + b x + c
    <= 0`` per stage (its ``a.dot(F.T)``, ...), and its x bound."""
    a, b, c, F, g, _, xb = cons.compute_constraint_params(path, grid)
    return a @ F.T, b @ F.T, c @ F.T - g, xb


def _as_one_sided(a, b, lo, hi):
    """Our two-sided rows as ``a u + b x + c <= 0`` (upper sides, then lower sides)."""
    up = np.isfinite(hi)
    dn = np.isfinite(lo)
    return (np.concatenate([a[:, up[0]], -a[:, dn[0]]], axis=1),
            np.concatenate([b[:, up[0]], -b[:, dn[0]]], axis=1),
            np.concatenate([-hi[:, up[0]], lo[:, dn[0]]], axis=1))


def _same_rows(ours, theirs):
    """Row sets equal up to order (sorted per stage by coefficients)."""
    for i in range(ours[0].shape[0]):
        A = np.stack([x[i] for x in ours], axis=1)
        B = np.stack([x[i] for x in theirs], axis=1)
        A, B = A[np.lexsort(A.T[::-1])], B[np.lexsort(B.T[::-1])]
        assert np.allclose(A, B, rtol=1e-13, atol=1e-12)


def test_rows_are_the_collocated_constraint_rows():
    case = _case(gen_path(5, np.random.default_rng(3), 7))
    path, grid, vmax, amax, _ = _setup(case)
    a, b, lo, hi, xmax = collocated_rows(path, grid, vmax, amax, THETAS)
    ta, tb, tc, xb = _toppra_rows(collocated_constraint(vmax, amax), path, grid)
    _same_rows(_as_one_sided(a, b, lo, hi), (ta[:-1], tb[:-1], tc[:-1]))  # stage N: unused
    assert np.array_equal(xmax, xb[:-1, 1]) and np.all(xb[:, 0] == 0)


def test_torque_rows_are_the_collocated_torque_rows():
    (case,) = [c for c in load_spec(SPEC).cases if c.name == "puma560_torque"]
    path, grid, vmax, amax, (model, tmax) = _setup(case)
    a, b, lo, hi, _ = collocated_rows(path, grid, vmax, amax, THETAS, (model, tmax))
    m = vmax.size * (2 * len(THETAS) - 1)  # the kinematic rows come first
    ours = _as_one_sided(a[:, m:], b[:, m:], lo[:, m:], hi[:, m:])
    ta, tb, tc, _ = _toppra_rows(collocated_torque_constraint(model, tmax, THETAS), path, grid)
    _same_rows(ours, (ta[:-1], tb[:-1], tc[:-1]))


@pytest.mark.parametrize("size", [4, 10, 20, 40])
def test_same_speeds_as_toppra_on_random_7_joint_paths(size):
    rng = np.random.default_rng(100 + size)
    for _ in range(2 if size < 40 else 1):
        path, grid, vmax, amax, _ = _setup(_case(gen_path(size, rng, 7)))
        st_, sd = solve_reach(path, grid, vmax, amax, 0.0, 0.0)
        assert st_ == OK
        _agree(grid, sd, solve_toppra(path, grid, vmax, amax, 0.0, 0.0))


@pytest.mark.parametrize("name", [c.name for c in load_spec(SPEC).cases])
def test_same_speeds_as_toppra_on_the_bundled_cases(name):
    (case,) = [c for c in load_spec(SPEC).cases if c.name == name]
    path, grid, vmax, amax, tq = _setup(case)
    sd0, sd1 = case.start_path_velocity, case.end_path_velocity
    st_, sd = solve_reach(path, grid, vmax, amax, sd0, sd1, tq)
    assert st_ == OK
    _agree(grid, sd, solve_toppra(path, grid, vmax, amax, sd0, sd1, tq))
    assert sd[0] == pytest.approx(sd0, abs=1e-12) and sd[-1] == pytest.approx(sd1, abs=1e-12)


def test_without_margin_the_exact_optimum_is_toppras_with_a_tiny_margin(monkeypatch):
    """``margin=0`` is the greedy optimum itself: never longer than toppra's law, and equal to
    toppra's with its margin scaled down 1e4 times (the difference scales with the margin)."""
    import toppra.algorithm.reachabilitybased.reachability_algorithm as ra

    path, grid, vmax, amax, _ = _setup(_case(gen_path(20, np.random.default_rng(5), 7)))
    rows = collocated_rows(path, grid, vmax, amax, THETAS)
    st_, xs, _ = reachability(*rows, np.diff(grid), 0.0, 0.0, margin=0.0)
    assert st_ == OK
    exact = np.sqrt(xs)
    stock = solve_toppra(path, grid, vmax, amax, 0.0, 0.0)
    assert _duration(grid, exact) <= _duration(grid, stock)
    monkeypatch.setattr(ra, "TINY", 1e-12)
    _agree(grid, exact, solve_toppra(path, grid, vmax, amax, 0.0, 0.0), rtol=1e-6)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31), n=st.integers(1, 7), wps=st.integers(2, 7),
       vscale=st.floats(0.2, 5.0), ascale=st.floats(0.5, 50.0),
       ends=st.sampled_from([(0.0, 0.0), (0.3, 0.0), (0.0, 0.5), (0.4, 0.4), (50.0, 0.0)]))
def test_agrees_with_toppra_on_random_paths_and_limits(seed, n, wps, vscale, ascale, ends):
    """Same speeds, or both infeasible (an end speed too high to stop from)."""
    rng = np.random.default_rng(seed)
    q = np.cumsum(rng.uniform(-1, 1, (wps, n)), axis=0)
    if n > 1:
        q[:, 0] = q[0, 0]  # a joint that does not move: rows with a = b = 0
    path = spline_path(path_parameter(q, "chord"), q)
    grid = path_grid(path, 20)
    vmax, amax = vscale * rng.uniform(0.5, 1.5, n), ascale * rng.uniform(0.5, 1.5, n)
    st_, sd = solve_reach(path, grid, vmax, amax, *ends)
    ref = solve_toppra(path, grid, vmax, amax, *ends)
    assert st_ in (OK, INFEASIBLE)
    if ref is None:
        assert st_ == INFEASIBLE
    else:
        assert st_ == OK
        _agree(grid, sd, ref)


def test_unreachable_end_speed_is_infeasible_and_solve_topp_says_none():
    path, grid, vmax, amax, _ = _setup(_case(gen_path(4, np.random.default_rng(1), 3)))
    assert solve_reach(path, grid, vmax, amax, 0.0, 1e3)[0] == INFEASIBLE
    assert solve_topp(path, grid, vmax, amax, 0.0, 1e3) is None
    assert solve_toppra(path, grid, vmax, amax, 0.0, 1e3) is None


def test_trouble_falls_back_to_toppra():
    """A start speed^2 outside K_0 by less than toppra's SMALL (1e-5): toppra's rule decides."""
    path, grid, vmax, amax, _ = _setup(_case(gen_path(4, np.random.default_rng(2), 3)))
    rows = collocated_rows(path, grid, vmax, amax, THETAS)
    _, _, K = reachability(*rows, np.diff(grid), 0.0, 0.0)
    sd0 = float(np.sqrt(K[0, 1] + 1e-7))
    assert solve_reach(path, grid, vmax, amax, sd0, 0.0)[0] == TROUBLE
    assert solve_topp(path, grid, vmax, amax, sd0, 0.0, solver="compiled") is None
    ref = solve_toppra(path, grid, vmax, amax, sd0, 0.0)
    got = solve_topp(path, grid, vmax, amax, sd0, 0.0)
    assert (got is None and ref is None) or np.array_equal(got, ref)


def test_a_tiny_grid_interval_is_harmless():
    path, grid, vmax, amax, _ = _setup(_case(gen_path(5, np.random.default_rng(4), 7)))
    fine = np.sort(np.append(grid, grid[7] + 1e-13))
    st_, sd = solve_reach(path, fine, vmax, amax, 0.0, 0.0)
    assert st_ == OK and np.all(np.isfinite(sd))
    ref = solve_reach(path, grid, vmax, amax, 0.0, 0.0)[1]
    assert _duration(fine, sd) == pytest.approx(_duration(grid, ref), rel=1e-9)


def test_the_python_kernel_gives_the_compiled_result():
    """``OPTITRAJ_NO_JIT=1``: the same source run as Python (in a fresh interpreter)."""
    code = ("import numpy as np, sys\n"
            "from optitraj.methods.path_timing import reach\n"
            "from optitraj.bench.suite import gen_path\n"
            "from optitraj.spec.loader import parse_spec\n"
            "from optitraj.methods.path_timing.topp import solve_reach, path_grid\n"
            "raw = gen_path(3, np.random.default_rng(9), 2)\n"
            "c = parse_spec({'name': 't', 'cases': [{**raw, 'name': 'c'}]}).cases[0]\n"
            "lim = c.numeric_limits(); p = c.path(); g = path_grid(p, 10)\n"
            "st, sd = solve_reach(p, g, lim.velocity, lim.acceleration, 0.0, 0.0)\n"
            "print(reach._reach.__class__.__name__, st, repr(sd.tolist()))\n")
    env = {**os.environ, "OPTITRAJ_NO_JIT": "1"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.split(" ", 2)
    assert out[0] == "function" and int(out[1]) == OK
    raw = gen_path(3, np.random.default_rng(9), 2)
    path, _, vmax, amax, _ = _setup(_case(raw))
    sd = solve_reach(path, path_grid(path, 10), vmax, amax, 0.0, 0.0)[1]
    assert np.allclose(np.array(eval(out[2])), sd, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("size", [3, 10])
def test_closed_form_peaks_are_the_certificates(size):
    """The back-off decision's closed-form peaks along s = the certificate's exact extrema of
    the composed degree-6 motion (optitraj.verify), to round-off."""
    from optitraj.methods.path_timing.exact import peaks
    from optitraj.methods.path_timing.topp import compose_on_path, grid_law_peaks

    path, grid, vmax, amax, _ = _setup(_case(gen_path(size, np.random.default_rng(size), 7)))
    for sd in (solve_topp(path, grid, vmax, amax, 0.0, 0.0),
               np.random.default_rng(0).uniform(0.1, 1.0, grid.size)):  # any profile
        traj = compose_on_path(path, *const_accel_law(grid, sd))
        for mine, cert in zip(grid_law_peaks(path, grid, sd), peaks(traj, 2)):
            assert np.allclose(mine, cert, rtol=1e-12, atol=0)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 40), side=st.sampled_from([1.0, -1.0]),
       scale=st.sampled_from([1e-6, 1.0, 1e4]))
def test_coupling_cut_is_the_plain_min_and_max_bit_for_bit(seed, n, side, scale):
    """``_cut`` divides only where a line can move a bound; the bounds are those of every
    line's ``r / c`` (the plain formulation), with c of both signs, ties and zero slopes."""
    from optitraj.methods.path_timing.reach import _cut

    rng = np.random.default_rng(seed)
    p, q = rng.normal(size=n) * scale, rng.normal(size=n) * 50
    q[rng.random(n) < 0.2] = -1.0 / 0.01  # c = 0 for d2 = 0.01
    p[n // 2:] = p[: n - n // 2]  # repeated lines
    d2, k = 0.01, float(rng.normal() * scale)
    xlo, xhi = float(rng.uniform(-1, 0) * scale), float(rng.uniform(0, 1) * scale)
    lo, hi, ok = xlo, xhi, True
    for i in range(n):  # the plain formulation (before the division test)
        c, r = side * (1.0 + d2 * q[i]), side * (k - d2 * p[i])
        if c > 0.0:
            hi = min(hi, r / c)
        elif c < 0.0:
            lo = max(lo, r / c)
        elif r < 0.0:
            ok = False
            break
    got = _cut(p, q, n, d2, k, side, xlo, xhi)
    assert got[2] == ok
    if ok:
        assert got[0] == lo and got[1] == hi


def test_lines_report_their_values_at_zero():
    """``_lines``' ``L0, U0`` are ``_interval``'s L(0), U(0) exactly: what lets the backward
    pass skip the scan of a stage's lower end at x = 0."""
    from optitraj.methods.path_timing.reach import _interval, _lines

    path, grid, vmax, amax, tq = _setup(_case(gen_path(6, np.random.default_rng(6), 7)))
    (case,) = [c for c in load_spec(SPEC).cases if c.name == "puma560_torque"]
    for rows in (collocated_rows(path, grid, vmax, amax, THETAS),
                 collocated_rows(*_setup(case)[:4], THETAS, _setup(case)[4])):
        m = rows[0].shape[1] + 1
        pl, ql, pu, qu = (np.empty(m) for _ in range(4))
        for i in range(rows[0].shape[0]):
            nl, nu, _, _, ok, L0, U0 = _lines(*rows[:4], i, rows[4], pl, ql, pu, qu)
            L, _, U, _ = _interval(0.0, pl, ql, nl, pu, qu, nu)
            assert ok and L0 == L and U0 == U
