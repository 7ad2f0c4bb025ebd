"""3-vector and rotation arithmetic on component tuples, with the elementary functions of numpy
(numbers, arrays: vectorized over samples) or CasADi (symbols) chosen by the argument type.

Why: the 6-RSS kinematics (:mod:`.rss_parallel`) is written once and gives both numeric values
and CasADi expressions for the optimization.
"""

from __future__ import annotations

import numpy as np


def _is_casadi(*xs) -> bool:
    for x in xs:
        mod = type(x).__module__
        if mod.startswith("casadi"):
            return True
        if isinstance(x, (tuple, list)) and _is_casadi(*x):
            return True
    return False


class _Ops:
    """Elementary functions of one backend (numpy for numbers/arrays, CasADi for symbols)."""

    def __init__(self, symbolic: bool):
        if symbolic:
            import casadi as ca

            self.sin, self.cos, self.sqrt = ca.sin, ca.cos, ca.sqrt
            self.atan2, self.acos = ca.atan2, ca.acos
        else:
            self.sin, self.cos, self.sqrt = np.sin, np.cos, np.sqrt
            self.atan2, self.acos = np.arctan2, np.arccos


def ops_for(*xs) -> _Ops:
    return _Ops(_is_casadi(*xs))


# ---------------------------------------------------------------------------- small algebra
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def add(*vs):
    return tuple(sum(v[k] for v in vs) for k in range(3))


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


def matvec(M, v):
    return tuple(M[r][0] * v[0] + M[r][1] * v[1] + M[r][2] * v[2] for r in range(3))


def rotation(alpha, beta, gamma, o: _Ops):
    """``T = R_x(alpha) R_y(beta) R_z(gamma)`` as nested tuples (rows)."""
    ca_, sa = o.cos(alpha), o.sin(alpha)
    cb, sb = o.cos(beta), o.sin(beta)
    cg, sg = o.cos(gamma), o.sin(gamma)
    return ((cb * cg, -cb * sg, sb),
            (sa * sb * cg + ca_ * sg, -sa * sb * sg + ca_ * cg, -sa * cb),
            (-ca_ * sb * cg + sa * sg, ca_ * sb * sg + sa * cg, ca_ * cb))


def rotation_partials(alpha, beta, gamma, o: _Ops):
    """``(dT/dalpha, dT/dbeta, dT/dgamma)`` for :func:`rotation` (the ``T'`` of eq. 4)."""
    ca_, sa = o.cos(alpha), o.sin(alpha)
    cb, sb = o.cos(beta), o.sin(beta)
    cg, sg = o.cos(gamma), o.sin(gamma)
    da = ((0 * cb, 0 * cb, 0 * cb),
          (ca_ * sb * cg - sa * sg, -ca_ * sb * sg - sa * cg, -ca_ * cb),
          (sa * sb * cg + ca_ * sg, -sa * sb * sg + ca_ * cg, sa * cb))
    db = ((-sb * cg, sb * sg, cb),
          (sa * cb * cg, -sa * cb * sg, sa * sb),
          (-ca_ * cb * cg, ca_ * cb * sg, -ca_ * sb))
    dg = ((-cb * sg, -cb * cg, 0 * cb),
          (-sa * sb * sg + ca_ * cg, -sa * sb * cg - ca_ * sg, 0 * cb),
          (ca_ * sb * sg + sa * cg, ca_ * sb * cg - sa * sg, 0 * cb))
    return da, db, dg


def euler_rate_matrix(alpha, beta, o: _Ops):
    """``E`` with ``omega = E [alpha', beta', gamma']`` (space frame) for ``R_x R_y R_z``."""
    ca_, sa = o.cos(alpha), o.sin(alpha)
    cb, sb = o.cos(beta), o.sin(beta)
    return ((1 + 0 * ca_, 0 * ca_, sb), (0 * ca_, ca_, -sa * cb), (0 * ca_, sa, ca_ * cb))
