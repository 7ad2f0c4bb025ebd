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


def run_task(task: Task) -> dict[str, Any]:
    """Validate and solve one task; return its JSON-able record (never raises for bad data)."""
    from ..errors import SpecError
    from ..solving import solve_case
    from ..spec.loader import parse_spec

    t0 = time.perf_counter()
    try:
        spec = parse_spec({"name": task.spec_name, "cases": [task.case]}, source=task.key)
    except SpecError as exc:
        return {"key": task.key, "params": task.params, "case": task.case.get("name"),
                "status": "invalid", "message": str(exc), "certified": False}
    result = solve_case(spec.cases[0], task.planner)
    rec = result.to_dict()
    rec.update({"key": task.key, "params": task.params, "case": result.name,
                "wall_time_s": time.perf_counter() - t0})
    return rec
