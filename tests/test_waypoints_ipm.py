"""Issue 29, third round: the banded interior-point solve of the Bernstein program (the default
for ``accuracy: fast``). Oracles: finite differences for its rows, gradients and condensed
Newton matrix (against the dense J^T S J + H), IPOPT on the same program (fast and tight, within
0.5 %), the Bernstein rows at the answer, and the exact certificate."""

import numpy as np
import pytest
from test_waypoints_speed import _bench_case

import optitraj as ot
from optitraj.methods.waypoints import bernstein as wb
from optitraj.methods.waypoints import ipm
from optitraj.methods.waypoints.polish import _local_rows

IPOPT = {"mumps_pivot_order": 0}  # (any solver_options select IPOPT; this is its kept value)


_case = _bench_case  # the bench family, at rest or with a moving start (test_waypoints_speed)


def _dense(ab: np.ndarray) -> np.ndarray:
    N = ab.shape[1]
    A = np.zeros((N, N))
    for d in range(ab.shape[0]):
        idx = np.arange(N - d)
        A[idx + d, idx] = A[idx, idx + d] = ab[d, :N - d]
    return A


def test_rows_gradients_and_banded_newton_matrix_match_finite_differences():
    rng = np.random.default_rng(0)
    K, n, m, pieces = 4, 3, 2, 2  # two segments, two pieces each: free knot positions too
    q = rng.uniform(-1, 1, (3, n))
    b0, b1 = rng.uniform(-0.3, 0.3, (m, n)), np.zeros((m, n))
    C, row_k = _local_rows(5, 1, [1, 2, 3])
    st = ipm.Structure(K, n, m, pieces, q, b0, b1, C, row_k)
    x = rng.uniform(0.5, 1.0, st.N)
    Lk, w = rng.uniform(0.5, 2.0, (n, C.shape[0])), rng.uniform(0.5, 2.0, (K, n, C.shape[0]))
    rw = ipm.Rows(st, x, Lk, w)
    lp, lm = rng.uniform(0.1, 1, rw.sp.shape), rng.uniform(0.1, 1, rw.sm.shape)
    h, eye = 1e-6, np.eye(st.N)

    def phi(x):  # lambda^T c(x), c = -slack
        r = ipm.Rows(st, x, Lk, w, derivs=False)
        return -(lp * r.sp).sum() - (lm * r.sm).sum()

    grad = np.array([(phi(x + h * e) - phi(x - h * e)) / (2 * h) for e in eye])
    np.testing.assert_allclose(rw.jt(st, lp, lm), grad, atol=1e-5 * np.abs(grad).max())
    J = np.array([np.concatenate([-a.ravel(), -b.ravel()]) for a, b in (rw.jdx(st, e) for e in eye)]).T
    hess = np.array([(ipm.Rows(st, x + h * e, Lk, w).jt(st, lp, lm) - ipm.Rows(st, x - h * e, Lk, w).jt(st, lp, lm))
                     / (2 * h) for e in eye])
    sig = np.concatenate([(lp / rw.sp).ravel(), (lm / rw.sm).ravel()])
    dsum = rng.uniform(0, 1, st.N)
    want = hess + J.T @ (sig[:, None] * J) + np.diag(dsum)
    got = _dense(ipm._condensed(st, rw, lp, lm, dsum, rw.sp, rw.sm))
    np.testing.assert_allclose(got, want, atol=1e-6 * np.abs(want).max())
    assert st.bw < st.N - 1  # banded: the knot-by-knot order keeps the pieces local


@pytest.mark.parametrize("seed,W,moving", [(21, 8, False), (22, 12, True), (23, 16, False)])
def test_agrees_with_ipopt_within_half_a_percent_and_every_row_holds(seed, W, moving):
    r = ot.solve(_case(seed, W, moving))
    assert r.certified and r.verification.method == "exact" and r.status.ok
    assert r.metrics["bounds"] == "bernstein S=1 ipm" and not r.solver_stats["fallback"]
    assert r.solver == "banded interior point (optitraj)"
    fast = ot.solve(_case(seed, W, moving, solver_options=IPOPT))
    tight = ot.solve(_case(seed, W, moving, accuracy="tight"))
    assert fast.metrics["bounds"] == "bernstein S=1 fast" and tight.metrics["bounds"] == "bernstein S=1"
    # within 0.5 % of IPOPT solved to 1e-8; never 0.5 % longer than IPOPT's loose stop (it can be
    # shorter than that: on (22, 12, moving) IPOPT fast is 0.55 % above tight, the ipm 0.002 %)
    assert abs(r.duration_s / tight.duration_s - 1) <= 5e-3, (r.duration_s, tight.duration_s)
    assert r.duration_s <= fast.duration_s * (1 + 5e-3), (r.duration_s, fast.duration_s)
    # every Bernstein row of the answer within its limit (the by-construction property)
    lim = _case(seed, W, moving).numeric_limits()
    peaks = wb.control_point_peaks(r.trajectory, 1)
    for k, cap in ((1, lim.velocity), (2, lim.acceleration), (3, lim.jerk)):
        assert np.all(peaks[k] <= cap * (1 + 1e-12)), (k, peaks[k] / cap)


@pytest.mark.parametrize("extra", [{"degree": 7}, {"limits": {"jerk": None}}, {"pieces_per_segment": 1}])
def test_septic_no_jerk_limit_and_one_piece_per_segment(extra):
    r = ot.solve(_case(32, 6, True, **extra))
    ref = ot.solve(_case(32, 6, True, solver_options=IPOPT, **extra))
    assert r.certified and ref.certified
    assert r.metrics["bounds"] == "bernstein S=1 ipm" and ref.metrics["bounds"] == "bernstein S=1 fast"
    assert r.duration_s <= ref.duration_s * (1 + 5e-3)


def test_a_failing_interior_point_hands_over_to_ipopt(monkeypatch):
    def broken(*a, **k):
        raise ValueError("broken on purpose")

    monkeypatch.setattr(ipm, "run_ipm", broken)
    r = ot.solve(_case(41, 5, False))
    assert r.certified and r.metrics["bounds"] == "bernstein S=1 fast" and r.solver == "ipopt"
    assert r.solver_stats["fallback"] == ["bernstein S=1 ipm: interior point ValueError: broken on purpose"]


def test_screened_polish_lp_adds_a_dropped_row_the_answer_violates():
    from scipy.sparse import csr_matrix, hstack

    from optitraj.methods.waypoints.polish import _closest_states

    # row 0 (x1 + x2 >= 1.95) is violated at x0 = 0 and enters the LP; row 1 (x1 <= 1.9) is far
    # inside at x0 and is left out, but the first LP's answer (1.95, 0) violates it: it is added
    # and the answer is the full LP's, (1.9, 0.05)
    A = csr_matrix(np.array([[1.0, 1.0], [1.0, 0.0]]))
    lo, hi = np.array([1.95, -2.0]), np.array([3.0, 1.9])
    x = _closest_states(A, hstack([A, -A], format="csr"), lo, hi, np.zeros(2), np.full(2, -5.0), np.full(2, 5.0),
                        np.array([1.0, 2.0]))
    np.testing.assert_allclose(x, [1.9, 0.05], atol=1e-9)
