"""Reading trajectory files (``optitraj certify``): CSV samples written by any tool
(:func:`read_csv`) and optitraj's own exact ``.trajectory.json`` (:func:`read_trajectory_json`).

Writing lives with the representation (:meth:`optitraj.trajectory.Trajectory.to_csv`,
``to_json``); reading is parsing user input, with a message naming the file and the problem.
"""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path

import numpy as np

from .errors import TrajectoryInputError
from .textfile import TextFileError, read_user_text
from .trajectory import CSV_PREFIXES, ORDER_NAMES, SampledTrajectory, Trajectory

_UNIT = re.compile(r"^(.*[^\s\[])\s*\[[^\[\]]*\]$")


def _strip_unit(h: str) -> str:
    """``q_theta[rad]`` -> ``q_theta`` and ``t[s]`` -> ``t``; any other name is kept whole (a
    joint may be called ``[b]``)."""
    m = _UNIT.match(h)
    if not m:
        return h
    base = m.group(1)
    prefix, _, name = base.partition("_")
    return base if base.lower() in ("t", "time") or (prefix in CSV_PREFIXES and name) else h


def read_csv(path: str | Path) -> SampledTrajectory:
    """Read a CSV trajectory (``t`` column, then position columns, optional derivatives).

    Accepted headers: the optitraj layout (``q_<j>``, ``qd_<j>``, ``qdd_<j>``, ``qddd_<j>``), or
    ``t`` followed by plain position columns (derivatives then estimated by finite differences).
    The file must be UTF-8 (a byte-order mark, as spreadsheet programs write, is accepted).
    """
    try:
        text = read_user_text(path, "CSV")
    except TextFileError as exc:
        raise TrajectoryInputError(f"{path}: {exc}") from None
    try:
        rows = list(csv.reader(io.StringIO(text)))
    except csv.Error as exc:
        raise TrajectoryInputError(f"{path}: not a readable CSV file ({exc})") from None
    rows = [r for r in rows if r and any(x.strip() for x in r)]
    if len(rows) < 3:
        raise TrajectoryInputError(f"{path}: need a header and at least 2 data rows")
    # a unit in brackets after a name (``q_theta[rad]``, ``t[s]``, as optitraj writes) is read
    # as a label: values are taken as they are
    header = [_strip_unit(h.strip()) for h in rows[0]]
    if header[0].lower() not in ("t", "time", "time_s", "t_s"):
        raise TrajectoryInputError(f"{path}: first column must be time ('t'), got '{header[0]}'")
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise TrajectoryInputError(f"{path}: column {dup[0]!r} appears more than once")
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != len(header):
            raise TrajectoryInputError(f"{path}: row {i} has {len(r)} columns, header {len(header)}")
    try:
        data = np.array([[float(x) for x in r] for r in rows[1:]])
    except ValueError as exc:
        raise TrajectoryInputError(f"{path}: non-numeric value ({exc})") from None
    if not np.all(np.isfinite(data)):
        bad = np.argwhere(~np.isfinite(data))[0]
        raise TrajectoryInputError(
            f"{path}: NaN/inf in row {bad[0] + 2}, column '{header[bad[1]]}'"
        )
    t = data[:, 0]
    if np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0))
        raise TrajectoryInputError(f"{path}: time must strictly increase (row {i + 3})")
    cols = header[1:]
    groups: dict[str, list[int]] = {p: [] for p in CSV_PREFIXES}
    names: dict[str, list[str]] = {p: [] for p in CSV_PREFIXES}
    for i, h in enumerate(cols, start=1):
        prefix, _, name = h.partition("_")
        if name and prefix in groups:
            groups[prefix].append(i)
            names[prefix].append(name)
    if groups["q"]:
        jn = tuple(names["q"])
        arrays: dict[str, np.ndarray | None] = {}
        for prefix, order_name in zip(CSV_PREFIXES, ORDER_NAMES):
            if groups[prefix]:
                if tuple(names[prefix]) != jn:
                    raise TrajectoryInputError(
                        f"{path}: columns {prefix}_* name joints {names[prefix]}, "
                        f"expected {list(jn)}"
                    )
                arrays[order_name] = data[:, groups[prefix]]
            else:
                arrays[order_name] = None
        return SampledTrajectory(t, arrays["position"], arrays["velocity"],
                                 arrays["acceleration"], arrays["jerk"], jn)
    derivs = [f"{pre}_*" for pre in CSV_PREFIXES[1:] if groups[pre]]
    if derivs:
        raise TrajectoryInputError(
            f"{path}: columns {', '.join(derivs)} but no position columns q_<joint>; "
            "a trajectory needs its positions (q_<joint>), derivatives are optional")
    if not cols:
        raise TrajectoryInputError(f"{path}: no joint columns after the time column")
    return SampledTrajectory(t, data[:, 1:], joint_names=tuple(cols))


def read_trajectory_json(path: str | Path) -> Trajectory:
    """Read the exact piecewise polynomial optitraj writes as ``<case>.trajectory.json``.

    Raises
    ------
    TrajectoryInputError
        Not UTF-8, not JSON, not an optitraj piecewise polynomial, or inconsistent shapes.
    """
    try:
        text = read_user_text(path, "trajectory JSON")
    except TextFileError as exc:
        raise TrajectoryInputError(f"{path}: {exc}") from None
    try:
        doc = json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise TrajectoryInputError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(doc, dict) or doc.get("type") != "piecewise_polynomial":
        raise TrajectoryInputError(f"{path}: not an optitraj trajectory (expected "
                                   "'type: piecewise_polynomial' with breaks and coeffs, as "
                                   "written beside each result as <case>.trajectory.json)")
    try:
        return Trajectory.from_dict(doc)
    except (KeyError, TypeError, ValueError) as exc:
        raise TrajectoryInputError(f"{path}: invalid piecewise polynomial ({exc})") from None

