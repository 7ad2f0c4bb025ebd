"""Certify a trajectory made by ANY tool against limits, independently.

Users report that time-parameterization tools exceed their own limits between grid points.
:func:`certify` says by how much, where (time, joint, which limit) and the worst ratio:

- exactly, over continuous time, when the input's structure is known: an optitraj
  :class:`~optitraj.trajectory.Trajectory`, a scipy ``PPoly``/``CubicSpline``, a TOPP-RA
  parametrizer with a cubic spline in time (``.cspl``), or a Ruckig ``Trajectory`` (its
  piecewise-constant-jerk phases are converted to an exact piecewise cubic);
- over the samples, at the stated resolution, for anything else (a CSV log, arrays).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field

from .spec.common import UNIT_SCALE, LimitsSpec, Unit
from .trajectory import SampledTrajectory, Trajectory, read_csv
from .verify import Limits, Verification, verify


class LimitsFile(LimitsSpec):
    """A YAML file of limits for ``optitraj certify`` (LimitsSpec plus ``units``)."""

    units: Unit = Field("rad", description="Unit of the limit values (results are SI).")


def load_limits(path: str | Path, n: int) -> Limits:
    """Read a limits YAML file for ``n`` joints (field errors raise SpecError)."""
    from .errors import SpecError, SpecIssue
    from .spec.loader import load_model

    lf: LimitsFile = load_model(path, LimitsFile)
    issues = lf.joint_count_issues(n)
    if issues:
        raise SpecError(str(path), [SpecIssue(".".join(map(str, p)), m) for p, m in issues])
    return lf.to_limits(n, UNIT_SCALE[lf.units])


def ruckig_to_trajectory(traj, joint_names: tuple[str, ...] = ()) -> Trajectory:
    """Exact piecewise-cubic form of a Ruckig ``Trajectory`` (community version).

    Each DoF's profile is an optional brake pre-trajectory followed by 7 constant-jerk phases
    (``profile.t`` durations, ``profile.j`` jerks, ``profile.p/v/a`` phase start states); after
    its last phase the DoF holds its final state until the trajectory ends.
    """
    duration = float(traj.duration)
    per_dof: list[list[tuple[float, float, float, float, float, float]]] = []
    for section_profiles in zip(*traj.profiles):  # iterate DoFs across sections
        pieces = []
        t = 0.0
        for prof in section_profiles:
            if len(traj.profiles) > 1:
                raise ValueError("multi-section Ruckig trajectories (waypoints) are not supported")
            b = prof.brake
            for k in range(2):
                dt = float(b.t[k]) if b.duration > 0 else 0.0
                if dt > 0:
                    pieces.append((t, dt, b.p[k], b.v[k], b.a[k], b.j[k]))
                    t += dt
            for k in range(7):
                dt = float(prof.t[k])
                if dt > 0:
                    pieces.append((t, dt, prof.p[k], prof.v[k], prof.a[k], prof.j[k]))
                    t += dt
        per_dof.append(pieces)
    if not per_dof:
        raise ValueError("empty Ruckig trajectory")
    # common breakpoints: the union of every DoF's phase boundaries
    cuts = sorted({0.0, duration, *[p[0] for d in per_dof for p in d],
                   *[p[0] + p[1] for d in per_dof for p in d]})
    cuts = [c for c in cuts if c <= duration + 1e-12]
    breaks = np.array(cuts)
    breaks = breaks[np.concatenate([[True], np.diff(breaks) > 1e-12])]
    breaks[-1] = max(breaks[-1], duration)
    S, n = breaks.size - 1, len(per_dof)
    coeffs = np.zeros((S, n, 4))
    for j, pieces in enumerate(per_dof):
        for s in range(S):
            ts = breaks[s]
            piece = None
            for pc in pieces:
                if pc[0] - 1e-12 <= ts < pc[0] + pc[1] - 1e-12:
                    piece = pc
                    break
            if piece is None:  # hold the final state
                last = pieces[-1] if pieces else (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
                p0, v0, a0, jj = _advance(last, last[1])
                if pieces:
                    coeffs[s, j] = [p0, 0.0, 0.0, 0.0] if abs(v0) < 1e-9 and abs(a0) < 1e-9 \
                        else [p0, v0, a0 / 2, 0.0]
                else:
                    coeffs[s, j] = [float(traj.at_time(0.0)[0][j]), 0, 0, 0]
                continue
            p0, v0, a0, jj = _advance(piece, ts - piece[0])
            coeffs[s, j] = [p0, v0, a0 / 2.0, jj / 6.0]
    return Trajectory(breaks, coeffs, joint_names)


def _advance(piece, dt):
    _, _, p, v, a, j = (float(x) for x in piece)
    return (p + v * dt + a * dt**2 / 2 + j * dt**3 / 6, v + a * dt + j * dt**2 / 2, a + j * dt, j)


def as_trajectory(obj: Any, joint_names: tuple[str, ...] = ()) -> Trajectory | SampledTrajectory:
    """Convert a supported object (or CSV path) to an optitraj trajectory."""
    if isinstance(obj, (Trajectory, SampledTrajectory)):
        return obj
    if isinstance(obj, (str, Path)):
        return read_csv(obj)
    if hasattr(obj, "c") and hasattr(obj, "x"):  # scipy PPoly / CubicSpline
        return Trajectory.from_ppoly(obj, joint_names)
    if hasattr(obj, "cspl"):  # toppra ParametrizeSpline
        return Trajectory.from_ppoly(obj.cspl, joint_names)
    if hasattr(obj, "profiles") and hasattr(obj, "at_time"):  # ruckig.Trajectory
        return ruckig_to_trajectory(obj, joint_names)
    raise TypeError(f"cannot certify an object of type {type(obj).__name__}; pass a Trajectory, "
                    "SampledTrajectory, scipy PPoly, toppra parametrizer, ruckig Trajectory or "
                    "a CSV path")


def certify(traj: Any, limits: Limits | dict | str | Path | None = None, *,
            rtol: float = 1e-9, joint_names: tuple[str, ...] = ()) -> Verification:
    """Independent limit check of a trajectory from any tool.

    Parameters
    ----------
    traj : Trajectory, SampledTrajectory, scipy PPoly, toppra parametrizer, ruckig Trajectory,
        or path to a CSV file (``t`` then ``q_<joint>`` [``qd_``, ``qdd_``, ``qddd_``] columns).
    limits : Limits, dict of LimitsSpec fields, or path to a limits YAML file.

    Returns
    -------
    Verification
        ``method`` is ``exact`` or ``sampled`` (with ``resolution``); ``violations`` lists the
        worst excess per joint and limit with its time; ``worst_ratio`` is the largest
        peak/limit.
    """
    tr = as_trajectory(traj, joint_names)
    if isinstance(limits, (str, Path)):
        lim = load_limits(limits, tr.n_joints)
    elif isinstance(limits, dict):
        lim = LimitsSpec.model_validate(limits).to_limits(tr.n_joints)
    else:
        lim = limits or Limits()
    return verify(tr, lim, rtol=rtol)
