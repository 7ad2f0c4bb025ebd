"""Certify a trajectory made by ANY tool against limits, independently.

Users report that time-parameterization tools exceed their own limits between grid points.
:func:`certify` says by how much, where (time, joint, which limit) and the worst ratio:

- exactly, over continuous time, when the input's structure is known: an optitraj
  :class:`~optitraj.trajectory.Trajectory`, a scipy ``PPoly``/``CubicSpline``, a TOPP-RA
  parametrizer (``ParametrizeSpline``: a cubic spline in time; ``ParametrizeConstAccel``: a
  cubic path spline composed with piecewise-quadratic s(t)), or a Ruckig ``Trajectory`` (its
  piecewise-constant-jerk phases are converted to an exact piecewise cubic);
- over the samples, at the stated resolution, for anything else (a CSV log, arrays).

With a robot (``robot=`` an example-robot-data name, or ``urdf=`` a file), joint torque is
checked too, by the robot's inverse dynamics (Pinocchio's RNEA, :mod:`optitraj.robots`) on
samples: an exact trajectory at both ends of every piece and at most ``torque_resolution_s``
apart inside it (both one-sided values at a break), a sampled one at its own samples. Torque is
never exact (``tau(t)`` is not a polynomial); the report says so and at which resolution. The
torque limits are the limits file's ``torque``, else the URDF's efforts.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field

from .extrema_kernel import _njit
from .spec.common import UNIT_SCALE, LimitsSpec, PositiveOrList, Unit
from .trajectory import SampledTrajectory, Trajectory
from .trajectory_io import read_csv, read_csv_units, read_trajectory_json
from .verify import Limits, SampledCheck, Verification, verify, with_sampled


class LimitsFile(LimitsSpec):
    """A YAML file of limits for ``optitraj certify`` (LimitsSpec plus ``units`` and ``torque``)."""

    units: Unit = Field("rad", description="Unit of the limit values (results are SI).")
    torque: PositiveOrList | None = Field(
        None, description="|joint torque| bound [N m; N for a prismatic joint], one value or one "
        "per joint; checked with a robot (certify --robot / --urdf), else the URDF's efforts.")

    def joint_count_issues(self, n: int) -> list[tuple[tuple, str]]:
        out = super().joint_count_issues(n)
        if isinstance(self.torque, list) and len(self.torque) != n:
            out.append((("torque",), f"{len(self.torque)} values for {n} joints"))
        return out


def load_limits(path: str | Path, n: int) -> Limits:
    """Read a limits YAML file for ``n`` joints, in SI (field errors raise SpecError)."""
    return load_limits_file(path, n)[0]


def load_limits_file(path: str | Path, n: int) -> tuple[Limits, str | None]:
    """:func:`load_limits` and the file's ``units`` (``rad``, ``deg``, ``m``, ``mm``; None when
    the file does not say: its values are SI, of whichever kind the joints are)."""

    lf = load_limits_model(path, n, torque_ok=False)
    return lf.to_limits(n, UNIT_SCALE[lf.units]), lf.units if "units" in lf.model_fields_set else None


def load_limits_model(path: str | Path, n: int, torque_ok: bool) -> LimitsFile:
    """The validated limits file (``torque_ok``: a torque limit alone is something to check)."""
    from .errors import SpecError, SpecIssue
    from .spec.loader import load_model

    lf: LimitsFile = load_model(path, LimitsFile)
    if not torque_ok and all(getattr(lf, k) is None
                             for k in ("position", "velocity", "acceleration", "jerk")):
        # Why: a file with no limit would certify anything ("within limits", exit 0).
        raise SpecError(str(path), [SpecIssue("<root>", "no limit given: nothing to check (give "
                                              "position, velocity, acceleration and/or jerk)")])
    issues = lf.joint_count_issues(n)
    if issues:
        raise SpecError(str(path), [SpecIssue(".".join(map(str, p)), m) for p, m in issues])
    return lf


@dataclass(frozen=True)
class CertifyReport:
    """A :class:`~optitraj.verify.Verification` with the units to show it in.

    Attributes
    ----------
    verification : Verification
        Everything in SI.
    si_units : tuple of str, shape (n,)
        SI unit of each joint's position (``rad``, ``m``; ``SI`` when nobody said).
    user_units : tuple of (str or None), shape (n,)
        The unit the user wrote the joint's limits (else its CSV column) in, when it is not
        SI (``deg``, ``mm``): values are shown in it beside SI. None otherwise.
    joint_names : tuple of str, shape (n,)
    """

    verification: Verification
    si_units: tuple[str, ...]
    user_units: tuple[str | None, ...]
    joint_names: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """The verification's JSON record with the joints' SI units."""
        return {**self.verification.to_dict(), "joint_names": list(self.joint_names),
                "units": list(self.si_units)}


def _joint_units(traj_path, names, csv_units, limit_unit: str | None):
    """(si_units, user_units) of a CSV's joints and the limits file's unit; a limits file in
    deg for a joint the CSV gives in m (or the reverse) is refused, naming the column."""
    from .errors import TrajectoryInputError
    from .units import INPUT_UNITS, SI_OF, UNKNOWN

    si, user = [], []
    for name, cu in zip(names, csv_units):
        if cu is not None and limit_unit is not None and SI_OF[cu] != SI_OF[limit_unit]:
            raise TrajectoryInputError(
                f"{traj_path}: column 'q_{name}' is in [{cu}] but the limits are in "
                f"{limit_unit} (units: {limit_unit}): a joint is an angle or a length, not both")
        base = cu or limit_unit
        si.append(INPUT_UNITS[base][1] if base else UNKNOWN)
        shown = limit_unit if limit_unit in ("deg", "mm") else cu
        user.append(shown if shown in ("deg", "mm") else None)
    return tuple(si), tuple(user)


def certify_report(traj: Any, limits: Limits | dict | str | Path | None = None, *,
                   rtol: float = 1e-9, joint_names: tuple[str, ...] = (), robot: str | None = None,
                   urdf: str | Path | None = None, torque_resolution_s: float = 1e-3) -> CertifyReport:
    """:func:`certify`, with the units of the input (CSV header, limits file) for display.

    Raises
    ------
    TrajectoryInputError
        A CSV's unit is unknown or contradicts the limits file's ``units``; the robot cannot
        be loaded or does not fit the trajectory's joints.
    """
    csv_units = None
    if isinstance(traj, (str, Path)) and Path(traj).suffix != ".json":
        tr, csv_units = read_csv_units(traj)
    else:
        tr = as_trajectory(traj, joint_names)
    limit_unit, torque = None, None
    with_robot = robot is not None or urdf is not None
    if isinstance(limits, (str, Path)):
        lf = load_limits_model(limits, tr.n_joints, with_robot)
        lim, torque = lf.to_limits(tr.n_joints, UNIT_SCALE[lf.units]), lf.torque
        limit_unit = lf.units if "units" in lf.model_fields_set else None
    elif isinstance(limits, dict):
        lim = LimitsSpec.model_validate(limits).to_limits(tr.n_joints)
    else:
        lim = limits or Limits()
    names = tr.joint_names or tuple(f"q{i + 1}" for i in range(tr.n_joints))
    si, user = _joint_units(traj, names, csv_units or (None,) * tr.n_joints, limit_unit)
    ver = verify(tr, lim, rtol=rtol)
    if with_robot:
        check = robot_torque_check(tr, robot, urdf, torque, torque_resolution_s)
        ver = with_sampled(ver, [check], names, rtol=rtol)
    return CertifyReport(ver, si, user, names)


def robot_torque_check(tr, robot: str | None, urdf: str | Path | None, torque=None,
                       resolution_s: float = 1e-3) -> SampledCheck:
    """The sampled torque check of ``tr`` on a robot (see the module notes).

    ``robot`` names an example-robot-data model, ``urdf`` a file; the trajectory's joints are
    the robot's by name when every name is one of its joints, else its default joints in
    order. ``torque``: limit(s) [N m], else the URDF's efforts.
    """
    from .errors import TrajectoryInputError
    from .robots.urdf import RobotModelError, load_named, load_urdf, read_joints

    try:
        path = Path(urdf) if urdf is not None else None
        if path is None:
            from .robots.urdf import example_robot_path

            path = example_robot_path(robot)
        movable = {j.name for j in read_joints(path)}
        chosen = tr.joint_names if set(tr.joint_names) <= movable else None
        rb = load_named(robot, chosen) if urdf is None else load_urdf(path, chosen)
        if rb.n != tr.n_joints:
            raise RobotModelError(f"{rb.source} has {rb.n} joints ({', '.join(rb.joint_names)}), "
                                  f"the trajectory {tr.n_joints}")
        tl = rb.limit("effort") if torque is None else np.broadcast_to(
            np.asarray(torque, float), (rb.n,))
        if np.isnan(tl).any():
            raise RobotModelError(f"the URDF gives no effort limit for joint "
                                  f"{rb.joint_names[int(np.argmax(np.isnan(tl)))]}: give torque "
                                  "in the limits file")
        model = rb.dynamics()
    except RobotModelError as e:
        raise TrajectoryInputError(f"robot: {e}") from None
    if isinstance(tr, SampledTrajectory):
        t, q, qd, qdd, step = tr.t, tr.position, tr.velocity, tr.acceleration, tr.resolution
    else:
        t, q, qd, qdd, step = sample_motion(tr, resolution_s)
    return torque_check_samples(model, t, q, qd, qdd, step, tl)


#: samples of one sampled check (torque): a finer resolution is coarsened to fit, and the
#: check states the step it used. Why: a valid spec may hold a motion of 1e6 s, whose 1 ms
#: samples would need terabytes (seen: 192 GiB asked for a 5e5 s Panda path)
MAX_MOTION_SAMPLES = 100_000


def sample_motion(traj: Trajectory, resolution: float, with_pieces: bool = False):
    """Times and ``q, q', q''`` (each (M, n)) at both ends of every piece and <= resolution apart
    (the resolution coarsened so that at most ~:data:`MAX_MOTION_SAMPLES` samples are taken).

    Returns
    -------
    t (M,), q, qd, qdd (M, n), actual largest step [s] (and the piece of each sample (M,))
    """
    from .extrema_kernel import motion_samples
    from .extrema_reference import motion_samples_numpy

    h = np.asarray(traj.durations, float)
    resolution = max(float(resolution), float(np.sum(h)) / MAX_MOTION_SAMPLES)
    m = np.maximum(np.ceil(h / resolution - 1e-9).astype(int), 1)
    got = motion_samples(traj.coeffs, traj.breaks, m)  # (compiled; numpy's the reference)
    t, q, qd, qdd, seg = got if got is not None else motion_samples_numpy(traj.coeffs, traj.breaks, m)
    if with_pieces:
        return t, q, qd, qdd, float(np.max(h / m)), seg
    return t, q, qd, qdd, float(np.max(h / m))


def torque_check_samples(model, t, q, qd, qdd, step: float, limit) -> SampledCheck:
    """Peak ``|tau|`` per joint over samples (``model.rne``) against ``limit`` (n,)."""
    tau = np.abs(model.rne(q, qd, qdd))
    i = np.argmax(tau, axis=0)
    peak = tau[i, np.arange(tau.shape[1])]
    lim = np.asarray(limit, float)
    return SampledCheck("torque", "N m", step, int(np.size(t)), peak, np.asarray(t)[i], lim,
                        peak / lim)


def ruckig_to_trajectory(traj, joint_names: tuple[str, ...] = ()) -> Trajectory:
    """Exact piecewise-cubic form of a Ruckig ``Trajectory`` (community version).

    Each DoF's profile is an optional brake pre-trajectory followed by 7 constant-jerk phases
    (``profile.t`` durations, ``profile.j`` jerks, ``profile.p/v/a`` phase start states); after
    its last phase the DoF holds its final state until the trajectory ends.
    """
    duration = float(traj.duration)
    profiles = traj.profiles
    if len(profiles) > 1:
        raise ValueError("multi-section Ruckig trajectories (waypoints) are not supported")
    per_dof = [_phases(prof) for section in zip(*profiles) for prof in section]
    if not per_dof:
        raise ValueError("empty Ruckig trajectory (no degrees of freedom)")
    if not duration > 0:
        # Why a message of its own: a trajectory already at its target has no piece to check,
        # and the piecewise form would fail with an internal message about its breakpoints
        raise ValueError("the Ruckig trajectory has zero duration (already at its target): "
                         "there is no motion to certify")
    # common breakpoints: the union of every DoF's phase boundaries
    cuts = sorted({0.0, duration, *[p[0] for d in per_dof for p in d],
                   *[p[0] + p[1] for d in per_dof for p in d]})
    cuts = [c for c in cuts if c <= duration + 1e-12]
    breaks = np.array(cuts)
    breaks = breaks[np.concatenate([[True], np.diff(breaks) > 1e-12])]
    breaks[-1] = duration  # the last kept cut is within 1e-12 of it (or is it)
    S, n = breaks.size - 1, len(per_dof)
    ts = breaks[:-1]
    # every DoF's phases in one array, padded after its last: (n, M, 6) = start, duration,
    # p, v, a, j (Why one array: per-DoF numpy calls were ~90 % of the conversion)
    M = max(1, max(len(d) for d in per_dof))
    P = np.zeros((n, M, 6))
    P[..., 0] = np.inf  # (a padded phase starts after every break; a DoF without phases
    cnt = np.array([len(d) for d in per_dof])  # gets one empty phase at 0, overwritten below)
    P[cnt == 0, 0, 0] = 0.0
    for j, d in enumerate(per_dof):
        if d:
            P[j, : len(d)] = d
    coeffs = np.zeros((S, n, 4))
    _ruckig_pieces(P, cnt, ts, coeffs)
    still = cnt == 0  # a DoF that never moves
    if still.any():
        coeffs[:, still] = 0.0
        coeffs[:, still, 0] = np.asarray(traj.at_time(0.0)[0], float)[still]
    return Trajectory(breaks, coeffs, joint_names)


@_njit
def _ruckig_pieces(P, cnt, ts, out):
    """Cubic coefficients (S, n, 4) at the breaks ``ts`` of every DoF's phases ``P`` (n, M, 6)
    = (start, duration, p, v, a, j), ``cnt`` phases each: the phase holding each break
    (``start - 1e-12 <= t < end - 1e-12``; phases are consecutive), its state advanced to the
    break; after its last phase a DoF goes on from its end state at constant acceleration
    (as Ruckig's own evaluation), held at rest when it arrived at rest. Why compiled: ~40 numpy
    operations on a few dozen values cost ~130 us per 7-DoF motion, 60x Ruckig's calculate()."""
    n = P.shape[0]
    for j in range(n):
        m = cnt[j]
        if m == 0:
            continue
        L = P[j, m - 1]
        # the end state of the last phase, then advanced with zero jerk to each later break
        d = L[1]
        pe = L[2] + L[3] * d + L[4] * (d * d) / 2 + L[5] * (d * d * d) / 6
        ve = L[3] + L[4] * d + L[5] * (d * d) / 2
        ae = L[4] + L[5] * d
        i = 0
        for s in range(ts.shape[0]):
            t = ts[s]
            while i + 1 < m and P[j, i + 1, 0] - 1e-12 <= t:
                i += 1
            st = P[j, i, 0]
            if st - 1e-12 <= t < st + P[j, i, 1] - 1e-12:
                dt = t - st
                p, v, a, jj = P[j, i, 2], P[j, i, 3], P[j, i, 4], P[j, i, 5]
                out[s, j, 0] = p + v * dt + a * (dt * dt) / 2 + jj * (dt * dt * dt) / 6
                out[s, j, 1] = v + a * dt + jj * (dt * dt) / 2
                out[s, j, 2] = (a + jj * dt) / 2.0
                out[s, j, 3] = jj / 6.0
            else:
                dt = t - L[0] - L[1]
                pa, va, aa = pe + ve * dt + ae * (dt * dt) / 2, ve + ae * dt, ae
                held = abs(va) < 1e-9 and abs(aa) < 1e-9
                out[s, j, 0] = pa
                out[s, j, 1] = 0.0 if held else va
                out[s, j, 2] = 0.0 if held else aa / 2
                out[s, j, 3] = 0.0


def _phases(prof) -> list[tuple[float, float, float, float, float, float]]:
    """(start, duration, p, v, a, j) of each phase of one DoF's profile with a duration > 0:
    the brake pre-trajectory's two, then the seven (each list read once from Ruckig)."""
    out, t = [], 0.0
    b = prof.brake
    if b.duration > 0:
        for row in zip(b.t[:2], b.p, b.v, b.a, b.j):
            dt = float(row[0])
            if dt > 0:
                out.append((t, dt, *row[1:]))
                t += dt
    for row in zip(prof.t, prof.p, prof.v, prof.a, prof.j):
        dt = float(row[0])
        if dt > 0:
            out.append((t, dt, *row[1:]))
            t += dt
    return out


def toppra_to_trajectory(param, joint_names: tuple[str, ...] = ()) -> Trajectory:
    """Exact piecewise polynomial of a TOPP-RA ``ParametrizeConstAccel`` output.

    TOPP-RA's constant-acceleration parametrization gives ``s(t)`` piecewise quadratic between
    its grid points; composed with a ``SplineInterpolator`` path (a cubic spline in ``s``) the
    joint motion is piecewise polynomial of degree 6 in ``t`` (``2 d`` for a path of degree ``d``). Each grid interval is split
    where ``s(t)`` crosses a knot of the path spline, and the composition is expanded exactly.
    """
    from .curves.composition import compose, knot_crossings

    pp = getattr(param._path, "cspl", None)
    if pp is None:
        raise TypeError("toppra path must be a SplineInterpolator (cubic spline in s)")
    knots = np.asarray(pp.x, float)
    c = np.asarray(pp.c, float)  # (D, K-1, n) descending; D = 4 for a cubic spline
    if c.ndim == 2:
        c = c[:, :, None]
    ss, vs, ts, us = (np.asarray(a, float) for a in (param._ss, param._velocities, param._ts,
                                                      param._us))
    T = np.diff(ts)
    # every grid interval, cut where s(t) crosses a path knot inside it
    piece, cut = knot_crossings(ss[:-1], vs[:-1], us, T, knots)
    live = np.flatnonzero(T > 0)
    keep = T[piece] > 0
    idx = np.concatenate([live, piece[keep]])
    start = np.concatenate([np.zeros(live.size), cut[keep]])
    order = np.lexsort((start, idx))
    idx, start = idx[order], start[order]
    nxt = np.append(start[1:], 0.0)
    end = np.where(np.append(idx[1:] == idx[:-1], False), nxt, T[idx])
    ok = end - start > 1e-15
    idx, a, b = idx[ok], start[ok], end[ok]
    u = us[idx]
    sa = ss[idx] + vs[idx] * a + u * a * a / 2
    va = vs[idx] + u * a
    mid = sa + (va + u * (b - a) / 2) * (b - a) / 2
    seg = np.clip(np.searchsorted(knots, mid, side="right") - 1, 0, knots.size - 2)
    law = np.stack([sa, va, u / 2], axis=1)  # s(tau), tau from the piece start
    breaks = np.concatenate([[ts[0]], ts[idx] + b])
    path = np.transpose(c[::-1], (1, 2, 0))  # (K-1, n, D) ascending in s - knot
    return compose(path, knots, seg, law, breaks, joint_names)


def as_trajectory(obj: Any, joint_names: tuple[str, ...] = ()) -> Trajectory | SampledTrajectory:
    """Convert a supported object (or CSV path) to an optitraj trajectory."""
    if isinstance(obj, (Trajectory, SampledTrajectory)):
        return obj
    if isinstance(obj, (str, Path)):
        # optitraj's own exact coefficients are checked exactly; anything else is CSV samples
        return read_trajectory_json(obj) if Path(obj).suffix == ".json" else read_csv(obj)
    if hasattr(obj, "c") and hasattr(obj, "x"):  # scipy PPoly / CubicSpline
        return Trajectory.from_ppoly(obj, joint_names)
    if hasattr(obj, "_us") and hasattr(obj, "_path"):  # toppra ParametrizeConstAccel
        return toppra_to_trajectory(obj, joint_names)
    if hasattr(obj, "cspl"):
        # Why by class name: toppra's ParametrizeSpline (q of TIME) is a subclass of its
        # SplineInterpolator (q of the path parameter s); both keep the spline in ``cspl``. A
        # bare path has no timing: certifying it with s read as seconds would be a wrong answer
        if any(k.__name__ == "ParametrizeSpline" for k in type(obj).__mro__):
            return Trajectory.from_ppoly(obj.cspl, joint_names)
        raise TypeError(f"a toppra {type(obj).__name__} is a geometric path q(s), not a timed "
                        "trajectory: time it first (e.g. toppra.algorithm.TOPPRA(...)"
                        ".compute_trajectory(), or optitraj's path_min_time case kind)")
    if hasattr(obj, "profiles") and hasattr(obj, "at_time"):  # ruckig.Trajectory
        return ruckig_to_trajectory(obj, joint_names)
    raise TypeError(f"cannot certify an object of type {type(obj).__name__}; pass a Trajectory, "
                    "SampledTrajectory, scipy PPoly, toppra parametrizer, ruckig Trajectory or "
                    "a CSV path")


def certify(traj: Any, limits: Limits | dict | str | Path | None = None, *,
            rtol: float = 1e-9, joint_names: tuple[str, ...] = (), robot: str | None = None,
            urdf: str | Path | None = None, torque_resolution_s: float = 1e-3) -> Verification:
    """Independent limit check of a trajectory from any tool.

    Parameters
    ----------
    traj : Trajectory, SampledTrajectory, scipy PPoly, toppra parametrizer, ruckig Trajectory,
        or path to a CSV file (``t`` then ``q_<joint>`` [``qd_``, ``qdd_``, ``qddd_``] columns,
        checked over its samples; a unit in brackets such as ``q_a[deg]``, ``qd_a[deg/s]``
        converts the column to SI, a column without one is SI) or to optitraj's
        ``<case>.trajectory.json`` (checked exactly).
    limits : Limits, dict of LimitsSpec fields (SI), or path to a limits YAML file (in its
        ``units``, SI by default; with a robot it may give ``torque``).
    robot, urdf : str, optional
        An example-robot-data model (``panda``, ``ur5``, ...) or a URDF file: joint torque is
        checked too, on samples every ``torque_resolution_s`` seconds at most.

    Returns
    -------
    Verification
        ``method`` is ``exact`` or ``sampled`` (with ``resolution``); ``violations`` lists the
        worst excess per joint and limit with its time; ``worst_ratio`` is the largest
        peak/limit.
    """
    return certify_report(traj, limits, rtol=rtol, joint_names=joint_names, robot=robot,
                          urdf=urdf, torque_resolution_s=torque_resolution_s).verification
