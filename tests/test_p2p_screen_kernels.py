"""Compiled pieces of the single point-to-point solve (issue 26) against the numpy forms they
replaced: the precheck screen (``min_time.cases.screen``), the joint limits it builds, and the
overshoot's reduction over motion segments made of whole pieces (``metrics._overshoot_runs``)."""

from __future__ import annotations

import numpy as np

import optitraj as ot
from optitraj import metrics
from optitraj.extrema import piece_extrema
from optitraj.extrema_kernel import writable
from optitraj.methods.min_time import fastpath as fp
from optitraj.methods.min_time.cases import joint_limits, screen
from optitraj.verify import Limits


def _screen_numpy(s0, s1, lim: Limits, no_overshoot: bool) -> bool:
    """The precheck's tests as array operations (the code before the kernel)."""
    bad = np.zeros(s0.shape[0], bool)
    if lim.position is not None:
        lo, hi = lim.position[:, 0], lim.position[:, 1]
        for x in (s0[:, 0], s1[:, 0]):
            bad |= ~((lo <= x) & (x <= hi))
    for k, L in ((1, lim.velocity), (2, lim.acceleration)):
        if L is not None and s0.shape[1] > k:
            bad |= (np.abs(s0[:, k]) > L * (1 + 1e-12)) | (np.abs(s1[:, k]) > L * (1 + 1e-12))
    if no_overshoot and s0.shape[1] > 1:
        D = s1[:, 0] - s0[:, 0]
        moving = np.any(s0[:, 1:] != 0, axis=1) | np.any(s1[:, 1:] != 0, axis=1)
        sg = np.sign(D)
        bad |= ((D == 0) & moving) | ((D != 0) & ((sg * s0[:, 1] < 0) | (sg * s1[:, 1] < 0)))
    return bool(bad.any())


def _states(rng, n: int, r: int) -> np.ndarray:
    a = rng.normal(0, 1, (n, r)).round(int(rng.integers(0, 3)))
    a[rng.random((n, r)) < 0.3] = 0
    return a


def test_screen_and_joint_limits_equal_the_numpy_forms():
    rng = np.random.default_rng(1)
    seen = [0, 0]
    for _ in range(1500):
        n, r = int(rng.integers(1, 5)), int(rng.integers(1, 5))
        s0, s1 = _states(rng, n, r), _states(rng, n, r)
        if rng.random() < 0.2:
            s1 = s0.copy()
        if rng.random() < 0.1:
            s0[:, 1:] = 0
            s1[:, 1:] = 0
        kw = {}
        if rng.random() < 0.5:
            kw["position"] = np.sort(rng.normal(0, 2, (n, 2)), axis=1) + np.array([0, 1e-3])
        for name, p in (("velocity", 0.7), ("acceleration", 0.7), ("jerk", 0.3)):
            if rng.random() < p:
                kw[name] = rng.uniform(0.1, 2, n)
        lim = Limits(**kw)
        no = bool(rng.random() < 0.5)
        bad, still = screen(s0, s1, lim, no, joint_limits(lim, n))
        assert bad == _screen_numpy(s0, s1, lim, no)
        assert still == bool(np.all(s0 == s1) and np.all(s0[:, 1:] == 0))
        old, new = fp.JointLimits.from_limits(lim.for_joints(n), (n,)), joint_limits(lim, n)
        for k in ("lo", "hi", "vmax", "amax", "jmax"):
            a, b = getattr(old, k), getattr(new, k)
            assert a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True)
        seen[0] += bad
        seen[1] += still
    assert seen[0] > 100 and seen[1] > 10  # both outcomes drawn often


def test_overshoot_over_runs_of_pieces_equals_reduceat():
    rng = np.random.default_rng(3)
    for _ in range(300):
        S, n, K = int(rng.integers(1, 8)), int(rng.integers(1, 4)), int(rng.integers(1, 7))
        br = np.concatenate([[rng.normal()], rng.uniform(0.05, 1, S)]).cumsum()
        tr = ot.Trajectory(br, rng.normal(0, 1, (S, n, K)) * (rng.random((S, n, K)) < 0.8))
        b = br[np.unique(np.concatenate([[0, S], rng.integers(0, S + 1, 3)]))]
        got = metrics.overshoot(tr, breaks=b)
        seg = metrics._piece_groups(tr, b)
        vmin, _, vmax, _ = piece_extrema(tr)
        starts = seg[:-1]
        red = [np.minimum.reduceat(vmin[k], starts, axis=0)[: starts.size] for k in range(2)], \
              [np.maximum.reduceat(vmax[k], starts, axis=0)[: starts.size] for k in range(2)]
        ends = tr.sample(b, 0)
        want = metrics._overshoot_core(*(writable(np.asarray(a, float)) for a in
                                         (ends, red[0][0], red[1][0], red[0][1], red[1][1])), 1e-9)
        for x, y in zip((got.percent, got.absolute, got.monotone), want):
            assert np.allclose(x, y, rtol=1e-12, atol=1e-12, equal_nan=True)
