"""Independent solve tasks: picklable descriptions and the function that runs one.

A task carries the RAW case data (after sweep overrides) rather than a pydantic object so that
it pickles cheaply to any worker; the worker validates it again (cheap) and solves it.
"""

from __future__ import annotations

import hashlib
import json
import re
import time
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Task:
    """One independent solve.

    Attributes
    ----------
    key : str
        Stable identifier (file-name safe); a finished task's record is ``<key>.json``.
    spec_name : str
    case : dict
        Raw case data as in the YAML file, with overrides applied.
    params : dict
        The swept values, ``{"limits.velocity": 0.5}``.
    planner : str or None
    """

    key: str
    spec_name: str
    case: dict
    params: dict = field(default_factory=dict)
    planner: str | None = None


def task_key(case_name: str, params: dict, planner: str | None = None) -> str:
    """Readable, unique, file-name-safe key for a case + parameter values (+ planner)."""
    text = json.dumps({"c": case_name, "p": params, "m": planner}, sort_keys=True)
    digest = hashlib.sha1(text.encode()).hexdigest()[:10]
    label = "_".join(f"{k.split('.')[-1]}={v:.6g}" if isinstance(v, float) else f"{k.split('.')[-1]}={v}"
                     for k, v in params.items())
    slug = re.sub(r"[^A-Za-z0-9_.=-]+", "-", f"{case_name}{'__' + label if label else ''}")[:80]
    return f"{slug}__{digest}"


CHUNK = 64  # point-to-point tasks solved together by one worker (see run_chunk)


def _parse(task: Task):
    """The validated case of a task, or its ``invalid`` record."""
    from ..errors import SpecError
    from ..spec.loader import parse_spec

    try:
        return parse_spec({"name": task.spec_name, "cases": [task.case]}, source=task.key).cases[0]
    except SpecError as exc:
        return {"key": task.key, "params": task.params, "case": task.case.get("name"),
                "status": "invalid", "message": str(exc), "certified": False}


def _record(task: Task, result, wall_s: float) -> dict[str, Any]:
    rec = result.to_dict()
    rec.update({"key": task.key, "params": task.params, "case": result.name, "wall_time_s": wall_s})
    return rec


def run_task(task: Task) -> dict[str, Any]:
    """Validate and solve one task; return its JSON-able record (never raises for bad data)."""
    from ..solving import solve_case

    t0 = time.perf_counter()
    case = _parse(task)
    if isinstance(case, dict):
        return case
    return _record(task, solve_case(case, task.planner), time.perf_counter() - t0)


def chunked(tasks: list[Task]) -> list[tuple[Task, ...]]:
    """Work items for :func:`run_chunk`: point-to-point tasks in groups of :data:`CHUNK` (one
    planner each), every other task alone (Why: a slow NLP task in a chunk would hold back the
    records of the fast ones, and the pool balances single tasks best)."""
    p2p: dict[Any, list[Task]] = {}
    out: list[tuple[Task, ...]] = []
    for t in tasks:
        if t.case.get("kind") == "min_time_p2p":
            p2p.setdefault(t.planner, []).append(t)
        else:
            out.append((t,))
    for group in p2p.values():
        out += [tuple(group[i: i + CHUNK]) for i in range(0, len(group), CHUNK)]
    return out


def run_chunk(tasks: tuple[Task, ...]) -> list[dict[str, Any]]:
    """The records of a work item, in its order: point-to-point cases through
    :func:`optitraj.solve_many` (one batched search and certificate; each record the same as
    :func:`run_task` gives, ``wall_time_s`` the item's time per task), others one by one."""
    from ..many import solve_many
    from ..solving import get_planner

    if len(tasks) == 1:
        return [run_task(tasks[0])]
    t0 = time.perf_counter()
    cases = [_parse(t) for t in tasks]
    groups: dict[str, list[int]] = {}  # the planner each case gets from solve_case's rule
    for i, c in enumerate(cases):
        if not isinstance(c, dict):
            groups.setdefault(get_planner(tasks[i].planner, c).name, []).append(i)
    results = {}
    for name, idx in groups.items():
        results.update(zip(idx, solve_many([cases[i] for i in idx], name)))
    wall = (time.perf_counter() - t0) / len(tasks)
    return [_record(tasks[i], results[i], wall) if i in results else c
            for i, c in enumerate(cases)]
