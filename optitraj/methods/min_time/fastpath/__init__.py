"""Exact fast path for minimum-time boundary polynomials (paper 000, beyond the paper).

The boundary polynomial of odd degree ``D = 2m+1`` in normalized time ``u = t/T`` is
``y(u; T) = sum_i sum_k Y[i, k] u^i T^k`` (:func:`state_tensor`): its coefficients are
polynomials of degree ``<= m`` in the motion time ``T``. Every constraint of the problem is
then a bivariate polynomial ``g(u, T) >= 0`` that must hold for all ``u`` in [0, 1]:

- no overshoot: ``s * y'(u; T) >= 0`` with ``s = sign(xf - x0)``;
- velocity: ``v_max T -+ y'(u; T) >= 0``; acceleration ``a_max T^2 -+ y''``; jerk
  ``j_max T^3 -+ y'''``; position ``y - lo >= 0`` and ``hi - y >= 0``.

Two exact tools follow from that:

1. :func:`margins` -- feasibility of a given ``T`` (many problems at once): the extrema over
   the continuous ``u`` interval are taken at the ends and at the real roots of the next
   derivative (closed form up to degree 3, batched companion eigenvalues above, Newton-polished).
2. :func:`feasible_window` -- the whole feasible set in ``T`` (a union of intervals). Its
   boundaries can only be where some ``g`` touches zero at ``u = 0`` or ``u = 1`` (roots of
   ``g(0, T)``, ``g(1, T)``) or at an interior double root in ``u`` (roots of the resultant
   ``Res_u(g, g_u)(T)``). Between consecutive candidates feasibility is constant, so one exact
   check per interval classifies it; boundaries are then polished by bisection on the exact
   check. Beyond the largest candidate nothing changes, which decides whether the window is
   unbounded.

:func:`min_time_batch` is the vectorized search for the MINIMUM feasible ``T`` (the feasible
set need not be an interval, e.g. a bounded no-overshoot window): a geometric scan from the
necessary lower bound ``L`` (mean-value bounds ``|D|/v_max``, ``|vf-v0|/a_max``,
``|af-a0|/j_max``), pre-screened on a ``u`` grid (which can only over-estimate feasibility,
never miss it), confirmed exactly, then a safeguarded secant/bisection on the exact margin in
the first bracket (:func:`min_time_one`: the same for one problem in plain floats, Newton with
the exact slope where a rate limit binds). A feasible interval narrower than one scan step (ratio ``r``) could be
missed by the scan alone; :func:`feasible_window` has no such blind spot and the planners
cross-check the two.

Layout: :mod:`.poly` (state tensors, extrema, limits, scales), :mod:`.margins` (exact and
pre-screen margins), :mod:`.search` (vectorized minimum search),
:mod:`.scalar` (the same search for one problem in plain floats), :mod:`.window` (exact window),
:mod:`.jit` + :mod:`.jit_margin` + :mod:`.jit_quintic` + :mod:`.jit_sampled` + :mod:`.jit_scan`
(optional, numba: the scalar search compiled, and for quintics an exchange method whose sampled
constraints give a proven lower bound certified by one exact evaluation; :mod:`.jit_batch`:
search, coefficients and certificate of ``ot.solve_arrays`` in one pass; :func:`min_time_one` and
:func:`min_time_batch` use it by default when numba imports, ``jit=False`` or the environment
variable ``OPTITRAJ_NO_JIT=1`` selects the numpy / plain-Python code).
"""

from . import jit, proven
from .margins import NAMES, OVERSHOOT_TOL, end_multiplicity, end_signs_ok, group_margin, margins
from .poly import (
                      JointLimits,
                      MinTimeBatch,
                      _pad,  # (also as fp._pad: min_time/base.py, cases.py use the old names)
                      _rep,
                      _sub,
                      char_scales,
                      char_time,
                      coeffs_at,
                      deriv,
                      horner,
                      lower_bound,
                      reverse_tensor,
                      state_tensor,
                      unit_extrema,
)
from .scalar import min_time_one
from .search import min_time_batch
from .window import constraint_polys, feasible_window, scale_radii, window_candidates

pad_states = _pad  #: states ``(..., k)`` zero-padded (or cut) to ``m + 1`` derivative orders
take_limits = _sub  #: the :class:`JointLimits` of the problems ``idx``
repeat_limits = _rep  #: every problem's :class:`JointLimits` repeated ``P`` times (axis 0)

__all__ = ["NAMES", "OVERSHOOT_TOL", "JointLimits", "MinTimeBatch", "char_scales", "char_time",
           "coeffs_at", "constraint_polys", "deriv", "end_multiplicity", "end_signs_ok",
           "feasible_window", "group_margin", "horner", "jit", "lower_bound", "margins",
           "min_time_batch", "min_time_one", "proven", "reverse_tensor", "scale_radii", "state_tensor", "unit_extrema",
           "window_candidates", "pad_states", "repeat_limits", "take_limits"]
