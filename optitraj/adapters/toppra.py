"""The one adapter to TOPP-RA (``toppra``): constraints, grid policies, instance, back-off.

Every method and baseline that re-times a path with TOPP-RA calls these functions, so the
grid a tool is given and how its limits are backed off are parameters written once:

- :func:`constraints`: symmetric joint velocity / acceleration limits (and, optionally, joint
  torque through an inverse-dynamics callable), all scaled by one factor;
- grid policies: :func:`uniform_grid` (``points`` equal steps of the path parameter),
  :func:`segment_grid` (``points`` per segment between given path parameters, shared ends
  once), or ``None`` (toppra's own ``propose_gridpoints``: what a user gets without choosing);
- :func:`instance`: ``toppra.algorithm.TOPPRA`` on a path with those constraints and grid;
- :func:`back_off`: re-run with the limits scaled down until an independent check passes,
  either by a fixed list of margins or by the measured excess ratio.

Why an adapter: TOPP-RA enforces its limits at the grid points only, so every caller needs a
grid and (where it certifies the result) a back-off; seven copies of that policy had drifted
apart. ``path_timing/topp.py`` builds its own instance (its collocated constraints and
reachability pass are a different problem) and is not routed through here yet.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..backends import quiet_toppra

quiet = quiet_toppra  # TOPP-RA's own logging at WARNING (a level on its logger, no handler)


def uniform_grid(points: int, lo: float = 0.0, hi: float = 1.0) -> np.ndarray:
    """``points + 1`` equally spaced path parameters on ``[lo, hi]``, shape ``(points + 1,)``."""
    return np.linspace(lo, hi, points + 1)


def segment_grid(ss: np.ndarray, per_segment: int) -> np.ndarray:
    """``per_segment`` equally spaced points on every ``[ss[i], ss[i+1]]``, joined (shape
    ``(M * (per_segment - 1) + 1,)`` for ``M`` segments): the waypoints are grid points."""
    ss = np.asarray(ss, float)
    return np.unique(np.concatenate([np.linspace(a, b, per_segment)
                                     for a, b in zip(ss[:-1], ss[1:])]))


def _symmetric(limit: np.ndarray, scale: float) -> np.ndarray:
    lim = np.asarray(limit, float)
    return np.stack([-lim, lim], axis=1) * scale


def constraints(velocity: np.ndarray | None = None, acceleration: np.ndarray | None = None, *,
                scale: float = 1.0, torque: np.ndarray | None = None,
                inverse_dynamics: Callable | None = None) -> list:
    """TOPP-RA constraints for ``|q'| <= velocity``, ``|q''| <= acceleration`` (shape ``(n,)``
    each, scaled by ``scale``) and optionally ``|tau| <= torque`` with
    ``tau = inverse_dynamics(q, qd, qdd)`` (no dry friction; torque is not scaled)."""
    import toppra.constraint as constraint

    out = []
    if velocity is not None:
        out.append(constraint.JointVelocityConstraint(_symmetric(velocity, scale)))
    if acceleration is not None:
        out.append(constraint.JointAccelerationConstraint(_symmetric(acceleration, scale)))
    if torque is not None:
        tau = np.asarray(torque, float)
        out.append(constraint.JointTorqueConstraint(inverse_dynamics, _symmetric(tau, 1.0),
                                                    np.zeros(tau.size)))
    return out


def instance(cons: list, path: Any, gridpoints: np.ndarray | None = None,
             parametrizer: str | None = None):
    """``toppra.algorithm.TOPPRA(cons, path, ...)``; ``gridpoints=None`` lets toppra propose
    its grid, ``parametrizer=None`` keeps toppra's default (``ParametrizeSpline``)."""
    import toppra.algorithm as algo

    kw: dict = {}
    if gridpoints is not None:
        kw["gridpoints"] = gridpoints
    if parametrizer is not None:
        kw["parametrizer"] = parametrizer
    return algo.TOPPRA(cons, path, **kw)


@dataclass(frozen=True)
class BackedOff:
    """The outcome of :func:`back_off`.

    Attributes
    ----------
    result : object or None
        What the last run returned (None: TOPP-RA found no parameterization).
    scale : float
        The limit scale of that run.
    ratio : float
        Its check's worst ratio (``<= 1`` passes; ``inf`` when there was no result).
    first_ratio : float
        The check's ratio at the first run (how far the unbacked-off result was off).
    passed : bool
        The check passed on the last run.
    runs : int
    """

    result: Any
    scale: float
    ratio: float
    first_ratio: float
    passed: bool
    runs: int


def back_off(run: Callable[[float], Any], check: Callable[[Any], float], *,
             margins: tuple[float, ...] | None = None, tries: int = 6,
             safety: float = 0.995) -> BackedOff:
    """Run ``run(scale)`` with the limits scaled down until ``check(result) <= 1``.

    Parameters
    ----------
    run : callable
        ``scale -> result`` (None when TOPP-RA finds no parameterization: stops at once).
    check : callable
        ``result -> worst ratio`` of an independent check (``<= 1`` passes).
    margins : tuple of float, optional
        Fixed scales, tried in order. Without them the scale starts at 1 and is multiplied by
        ``safety / ratio`` after every failed check, at most ``tries`` runs.
    tries, safety : int, float
        The adaptive policy (see ``margins``).

    Returns
    -------
    BackedOff
        The last run (passed or not: ``passed`` says which).
    """
    scales = iter(margins) if margins is not None else None
    scale = next(scales) if scales is not None else 1.0
    first, runs = None, 0
    while True:
        res = run(scale)
        runs += 1
        ratio = np.inf if res is None else float(check(res))
        first = ratio if first is None else first
        if res is None or ratio <= 1.0:
            return BackedOff(res, scale, ratio, first, res is not None, runs)
        nxt = next(scales, None) if scales is not None else (
            scale * safety / ratio if runs < tries else None)
        if nxt is None:
            return BackedOff(res, scale, ratio, first, False, runs)
        scale = nxt
