"""Pieces shared by optitraj's hand-written interior-point solvers.

The banded interior-point methods of the waypoint program (``methods/waypoints/ipm.py``) and of
the jerk-limited path law (``methods/path_timing/jerk_ipm.py``) follow IPOPT's outline; what
they share beyond their own rows and Newton matrices lives here.
"""

from __future__ import annotations


def filter_accepts(theta: float, phi: float, theta0: float, phi0: float, dphi: float, step: float,
                   theta_max: float, theta_min: float) -> bool:
    """IPOPT's filter-type acceptance test without a filter memory, for one trial step.

    ``theta``, ``phi``: the constraint violation and the barrier function at the trial point;
    ``theta0``, ``phi0`` at the current one; ``dphi`` the barrier's directional derivative;
    ``step`` the primal step length. A point above ``theta_max`` is refused; an objective step
    (descent, switching condition, small violation) must satisfy Armijo on the barrier;
    otherwise either the violation or the barrier must decrease enough.
    """
    if theta > theta_max:
        return False
    if dphi < 0 and step * (-dphi) ** 2.3 > theta0 ** 1.1 and theta0 <= theta_min:
        return phi <= phi0 + 1e-4 * step * dphi  # an objective step: Armijo
    return theta <= (1 - 1e-5) * theta0 or phi <= phi0 - 1e-8 * theta0
