"""Bernstein control points of a polynomial's derivatives on equal sub-intervals.

A polynomial lies in the convex hull of its Bernstein control points on any interval, so
bounding the control points bounds the polynomial at every instant of that interval; used by
the waypoint planner's limits by construction and by its LP polish.
"""

from __future__ import annotations

from math import comb, factorial

import numpy as np


def bernstein_matrix(degree: int, order: int, subdivisions: int, ends: bool = True) -> np.ndarray:
    """Control points of the ``order``-th derivative of a polynomial on S equal sub-intervals.

    Parameters
    ----------
    degree : int
        Degree D of ``y(u) = sum_p b_p u^p`` on u in [0, 1].
    order : int
        Derivative order k (0 = the polynomial itself).
    subdivisions : int
        Number S of equal sub-intervals of [0, 1].
    ends : bool
        Keep the control points at u = 0 and u = 1 (they equal ``y^(k)(0)`` and ``y^(k)(1)``).

    Returns
    -------
    array, shape (R, D+1)
        ``C @ b`` are the control points (the shared point of neighbouring sub-intervals once),
        each multiplying the monomial coefficients ``b``.
    """
    d = degree - order
    # derivative: c_r = b_{r+k} (r+k)!/r!
    Dk = np.zeros((d + 1, degree + 1))
    for r in range(d + 1):
        Dk[r, r + order] = factorial(r + order) / factorial(r)
    # monomial -> Bernstein on [0, 1]: beta_i = sum_{j<=i} C(i,j)/C(d,j) c_j
    Bm = np.array([[comb(i, j) / comb(d, j) if j <= i else 0.0 for j in range(d + 1)] for i in range(d + 1)])
    rows = []
    h = 1.0 / subdivisions
    for s in range(subdivisions):
        a = s * h
        # restriction to [a, a+h]: c'_j = sum_{r>=j} c_r C(r,j) a^(r-j) h^j
        Rs = np.array([[comb(r, j) * a ** (r - j) * h ** j if r >= j else 0.0 for r in range(d + 1)]
                       for j in range(d + 1)])
        ctrl = Bm @ Rs @ Dk
        rows.append(ctrl if s == 0 else ctrl[1:])
    C = np.vstack(rows)
    return C if ends else C[1:-1]
