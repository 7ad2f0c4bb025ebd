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
from .units import TIME_UNITS, ColumnUnit, parse_unit, unit

_UNIT = re.compile(r"^(.*[^\s\[])\s*\[([^\[\]]*)\]$")
_TIME_NAMES = ("t", "time", "time_s", "t_s")


def _split_unit(h: str) -> tuple[str, str | None]:
    """``q_theta[rad]`` -> ``('q_theta', 'rad')``, ``t[s]`` -> ``('t', 's')``.

    A bracket after any other name is a unit only when it is a known one (``theta[deg]``);
    otherwise the name is kept whole (a joint may be called ``[b]``).
    """
    m = _UNIT.match(h)
    if not m:
        return h, None
    base, text = m.group(1), m.group(2)
    prefix, _, name = base.partition("_")
    if base.lower() in _TIME_NAMES or (prefix in CSV_PREFIXES and name):
        return base, text
    try:
        parse_unit(text)
    except ValueError:
        return h, None
    return base, text


def _column_unit(path, raw: str, text: str | None, order: int) -> ColumnUnit | None:
    """The unit of one joint column, checked against its derivative order."""
    if text is None:
        return None
    try:
        u = parse_unit(text)
    except ValueError as exc:
        raise TrajectoryInputError(f"{path}: column '{raw}': {exc}") from None
    if u.order != order:
        want = unit(u.base if u.base != "si" else "SI", order)
        raise TrajectoryInputError(
            f"{path}: column '{raw}' holds {ORDER_NAMES[order]} but [{text}] is a unit of "
            f"{ORDER_NAMES[u.order]}: write [{want}]")
    return u


def _time_scale(path, raw: str, text: str | None) -> float:
    if text is None:
        return 1.0
    key = text.strip().lower()
    if key not in TIME_UNITS:
        raise TrajectoryInputError(f"{path}: column '{raw}': unknown time unit [{text}] "
                                   f"(known: {', '.join(TIME_UNITS)})")
    return TIME_UNITS[key]


def _read_rows(path) -> list[list[str]]:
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
    return rows


def _numbers(path, rows, header) -> np.ndarray:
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
    if np.any(np.diff(data[:, 0]) <= 0):
        i = int(np.argmax(np.diff(data[:, 0]) <= 0))
        raise TrajectoryInputError(f"{path}: time must strictly increase (row {i + 3})")
    return data


def _joint_columns(header) -> tuple[dict[str, list[int]], dict[str, list[str]]]:
    """Column indices and joint names of each prefix ``q``, ``qd``, ``qdd``, ``qddd``."""
    groups: dict[str, list[int]] = {p: [] for p in CSV_PREFIXES}
    names: dict[str, list[str]] = {p: [] for p in CSV_PREFIXES}
    for i, h in enumerate(header[1:], start=1):
        prefix, _, name = h.partition("_")
        if name and prefix in groups:
            groups[prefix].append(i)
            names[prefix].append(name)
    return groups, names


def _check_joint_units(path, raw, cols: list[int], units: list) -> None:
    """A joint's columns all carry a unit or none, of one kind (angle or length)."""
    with_unit = [(c, u) for c, u in zip(cols, units) if u is not None]
    if not with_unit:
        return
    first, u0 = with_unit[0]
    for c, u in zip(cols, units):
        if u is None:
            raise TrajectoryInputError(
                f"{path}: column '{raw[c]}' has no unit but '{raw[first]}' has one: give every "
                "column of a joint its unit (or none: SI)")
        if u.kind != u0.kind:
            raise TrajectoryInputError(
                f"{path}: column '{raw[c]}': inconsistent unit ('{raw[first]}' is "
                f"{u0.kind or 'SI'}, [{u.text}] is {u.kind or 'SI'})")


def read_csv_units(path: str | Path) -> tuple[SampledTrajectory, tuple[str | None, ...]]:
    """:func:`read_csv`, and the position unit each joint's header named (None: none given).

    Values are converted to SI from the units in brackets (``q_a[deg]``, ``qd_a[deg/s]``,
    ``t[ms]``); a column without a unit is taken as SI.

    Raises
    ------
    TrajectoryInputError
        Unreadable file, bad header, or an unknown or inconsistent unit (naming the column).
    """
    rows = _read_rows(path)
    raw = [h.strip() for h in rows[0]]
    split = [_split_unit(h) for h in raw]
    header = [name for name, _ in split]
    if header[0].lower() not in _TIME_NAMES:
        raise TrajectoryInputError(f"{path}: first column must be time ('t'), got '{header[0]}'")
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise TrajectoryInputError(f"{path}: column {dup[0]!r} appears more than once")
    data = _numbers(path, rows, header)
    data[:, 0] *= _time_scale(path, raw[0], split[0][1])
    groups, names = _joint_columns(header)
    if not groups["q"]:
        return _plain_columns(path, header, raw, split, data, groups)
    jn = tuple(names["q"])
    arrays: dict[str, np.ndarray | None] = {}
    per_joint: list[list[tuple[int, int]]] = [[] for _ in jn]  # (column, order) per joint
    for k, (prefix, order_name) in enumerate(zip(CSV_PREFIXES, ORDER_NAMES)):
        if not groups[prefix]:
            arrays[order_name] = None
            continue
        if tuple(names[prefix]) != jn:
            raise TrajectoryInputError(f"{path}: columns {prefix}_* name joints "
                                       f"{names[prefix]}, expected {list(jn)}")
        for j, c in enumerate(groups[prefix]):
            per_joint[j].append((c, k))
        arrays[order_name] = data[:, groups[prefix]]
    units = _convert(path, raw, split, per_joint, arrays)
    return _sampled(path, data[:, 0], arrays["position"], arrays["velocity"],
                    arrays["acceleration"], arrays["jerk"], jn), units


def _sampled(path, t, pos, vel=None, acc=None, jerk=None, names=()) -> SampledTrajectory:
    """The samples as a trajectory; a derivative that overflows is the file's problem.

    Why: a finite-difference estimate of samples near the float range (1e308) or of time
    steps near zero overflows; that is said about the file, without numpy's warnings.
    """
    try:
        return SampledTrajectory(t, pos, vel, acc, jerk, names)
    except ValueError as exc:
        text = str(exc)
        if "estimated by finite differences" in text:
            what = text.split(" ")[0]
            steps = np.diff(t)
            raise TrajectoryInputError(
                f"{path}: the {what} estimated from the samples by finite differences is not "
                f"finite: values up to {np.max(np.abs(pos)):.3g} over time steps down to "
                f"{np.min(steps):.3g} s are beyond double precision; check the values' units "
                "and the time column") from None
        raise TrajectoryInputError(f"{path}: {text}") from None


def _convert(path, raw, split, per_joint, arrays) -> tuple[str | None, ...]:
    """Scale each joint column of ``arrays`` to SI in place; the joints' position units."""
    out = []
    for j, cols in enumerate(per_joint):
        units = [_column_unit(path, raw[c], split[c][1], k) for c, k in cols]
        _check_joint_units(path, raw, [c for c, _ in cols], units)
        for (_, k), u in zip(cols, units):
            if u is not None and u.scale != 1.0:
                arrays[ORDER_NAMES[k]][:, j] *= u.scale
        out.append(None if units[0] is None or units[0].base == "si" else units[0].base)
    return tuple(out)


def _plain_columns(path, header, raw, split, data, groups):
    """``t`` followed by plain position columns (no ``q_`` prefix)."""
    derivs = [f"{pre}_*" for pre in CSV_PREFIXES[1:] if groups[pre]]
    if derivs:
        raise TrajectoryInputError(
            f"{path}: columns {', '.join(derivs)} but no position columns q_<joint>; "
            "a trajectory needs its positions (q_<joint>), derivatives are optional")
    cols = header[1:]
    if not cols:
        raise TrajectoryInputError(f"{path}: no joint columns after the time column")
    units = [_column_unit(path, raw[c], split[c][1], 0) for c in range(1, len(header))]
    pos = data[:, 1:]
    for j, u in enumerate(units):
        if u is not None:
            pos[:, j] *= u.scale
    return (_sampled(path, data[:, 0], pos, names=tuple(cols)),
            tuple(None if u is None or u.base == "si" else u.base for u in units))


def read_csv(path: str | Path) -> SampledTrajectory:
    """Read a CSV trajectory (``t`` column, then position columns, optional derivatives).

    Accepted headers: the optitraj layout (``q_<j>``, ``qd_<j>``, ``qdd_<j>``, ``qddd_<j>``), or
    ``t`` followed by plain position columns (derivatives then estimated by finite differences).
    A unit in brackets after a name (``q_a[deg]``, ``qd_a[deg/s]``, ``qdd_a[mm/s^2]``,
    ``t[s]``) converts that column to SI; a column without one is taken as SI. The file must be
    UTF-8 (a byte-order mark, as spreadsheet programs write, is accepted).
    """
    return read_csv_units(path)[0]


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

