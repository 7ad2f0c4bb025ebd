"""The jerk law's slow-down under torque limits (optitraj.methods.path_timing.jerk._torque_lam).

Oracle: the inverse dynamics themselves. Without friction, slowing a motion down by lam gives at
the SAME path points ``tau = g(q) + (tau - g(q)) / lam^2`` (checked on the PUMA560's RNE), and
the slow-down the samples ask brings every sampled torque of the stretched motion within the
limits, while a slightly smaller one does not.
"""

from __future__ import annotations

import numpy as np
import pytest

from optitraj.certification import sample_motion
from optitraj.methods.path_timing import jerk
from optitraj.robots.puma560 import puma560_dynamics
from optitraj.trajectory import Trajectory


def _motion(lam: float = 1.0) -> Trajectory:
    """A rest-to-rest quintic of the PUMA560's first three joints, slowed down by lam."""
    T = 0.6 * lam
    d = np.array([1.2, -0.9, 1.4, 0.0, 0.0, 0.0])
    tau = np.array([0, 0, 0, 10, -15, 6]) / T ** np.arange(6)
    c = np.outer(d, tau)
    c[:, 0] += np.array([0.1, -0.4, 0.3, 0.0, 0.2, 0.0])
    return Trajectory(np.array([0.0, T]), c[None], tuple(f"q{i}" for i in range(6)))


def test_slowing_down_scales_only_the_dynamic_part_of_the_torque():
    model = puma560_dynamics()
    lam = 1.37
    _, q, qd, qdd, _ = sample_motion(_motion(), 1e-2)
    tau = model.rne(q, qd, qdd)
    g = model.rne(q, np.zeros_like(qd), np.zeros_like(qdd))
    assert np.allclose(model.rne(q, qd / lam, qdd / lam**2), g + (tau - g) / lam**2, rtol=1e-10, atol=1e-9)


def test_the_slow_down_the_samples_ask_certifies_them():
    model = puma560_dynamics()
    res = 1e-3
    _, q, qd, qdd, _ = sample_motion(_motion(), res)
    tau = np.abs(model.rne(q, qd, qdd)).max(axis=0)
    g = np.abs(model.rne(q, np.zeros_like(qd), np.zeros_like(qdd))).max(axis=0)
    lim = np.maximum(0.8 * tau, 1.05 * g + 1e-3)  # binding on some joints, above gravity everywhere
    ratio, lam = jerk._torque_lam((model, lim, res), _motion())
    assert ratio > 1.0 and lam > 1.0
    # the same path points, slowed down: within the limits; a 1 % smaller slow-down is not
    def worst(f):
        return (np.abs(model.rne(q, qd / f, qdd / f**2)) / lim).max()
    assert worst(lam) <= 1 + 1e-9 and worst(0.99 * lam) > 1.0
    # and the stretched motion's own samples (other instants): within 1e-4 of the limits
    assert jerk._torque_lam((model, lim, res), _motion(lam))[0] <= 1 + 1e-4
    # gravity alone at the limit: no slow-down can help
    assert jerk._torque_lam((model, 0.99 * g + 1e-12, res), _motion())[1] is None


@pytest.mark.parametrize("lam", [1.0, 2.0])
def test_within_the_limits_asks_for_nothing(lam):
    model = puma560_dynamics()
    assert jerk._torque_lam((model, np.full(6, 1e4), 1e-3), _motion(lam)) == (pytest.approx(
        jerk._torque_lam((model, np.full(6, 1e4), 1e-3), _motion(lam))[0]), 1.0)
