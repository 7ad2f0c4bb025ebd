"""Run the suite: for every problem, every applicable method on the same inputs.

One task = one problem: all its methods run in the same worker process, interleaved over the
repeats (method A, B, C, A, B, C, ...), so their solve times are comparable; the median is
reported. Every output goes through the same independent certification (``solve()``).
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .suite import Suite, family_cases


@dataclass(frozen=True)
class BenchProblem:
    family: str
    size: int
    case: dict
    methods: tuple[str, ...] | None = None
    repeats: int = 3
    spec_name: str = "bench"
    extras: dict = field(default_factory=dict)


def chord_deviation(samples: np.ndarray, waypoints: np.ndarray) -> float:
    """Largest joint-space distance of the samples from the polyline through the waypoints.

    How far a motion bulges away from the straight chords between waypoints (a shape measure,
    not a tracking error: path-following planners follow their spline exactly and still score
    > 0 here). Recorded as ``chord_deviation``; ``path_deviation`` is the planners' own metric,
    the distance from the path they follow (zero by construction for ``path_topp``).

    Parameters
    ----------
    samples : array (N, n)
        Joint positions along the motion.
    waypoints : array (M+1, n)
        The waypoints the chords join.

    Returns
    -------
    float
        The largest distance, in the joints' unit.
    """
    best = np.full(samples.shape[0], np.inf)
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        d = b - a
        L2 = float(d @ d)
        u = np.clip(((samples - a) @ d) / L2, 0.0, 1.0) if L2 > 0 else np.zeros(samples.shape[0])
        best = np.minimum(best, np.linalg.norm(samples - (a + u[:, None] * d), axis=1))
    return float(np.max(best))


def _waypoints_of(case) -> np.ndarray | None:
    if hasattr(case, "q") and callable(case.q):
        return case.q()
    return None


#: the clocks of a run, medians over the repeats (see :func:`clocks`)
CLOCKS = ("compute_s", "total_s", "solve_time_s")


def clocks(r) -> dict[str, float]:
    """The two clocks of one result, plus the planner's wall time.

    ``compute_s``: the tool's own computation (a baseline's planner records it, e.g. Ruckig's
    ``calculate()``; for our planners the whole ``plan``, every stage). ``total_s``: from the
    case's inputs to the certified result (planner, conversion, check, metrics), set by
    :func:`optitraj.solving.solve_case`. ``solve_time_s``: the planner's ``plan`` call.
    """
    st = r.solver_stats
    return {"compute_s": float(st.get("compute_s", r.solve_time_s)),
            "total_s": float(st.get("total_s", r.solve_time_s)),
            "solve_time_s": float(r.solve_time_s)}


def run_problem(p: BenchProblem) -> list[dict[str, Any]]:
    """All methods on one problem; returns one record per method."""
    from ..planners import load_planners
    from ..solving import solve_case
    from ..spec.loader import parse_spec

    case = parse_spec({"name": p.spec_name, "cases": [p.case]}).cases[0]
    names = list(p.methods) if p.methods else sorted(
        n for n, pl in load_planners().items() if case.kind in pl.kinds)
    results: dict[str, Any] = {}
    times: dict[str, dict[str, list[float]]] = {n: {k: [] for k in CLOCKS} for n in names}
    for _ in range(p.repeats):
        for n in names:
            r = solve_case(case, n)
            for k, v in clocks(r).items():
                times[n][k].append(v)
            results[n] = r
    wp = _waypoints_of(case)
    recs = []
    for n in names:
        r = results[n]
        v = r.verification
        rec: dict[str, Any] = {
            "family": p.family, "problem": case.name, "size": p.size, "method": n,
            "status": r.status.value, "duration_s": r.duration_s,
            "certified": r.certified,
            "certificate": None if v is None else (v.method if v.resolution is None
                                                  else f"{v.method}@{v.resolution:.3g}s"),
            **{k: statistics.median(v) for k, v in times[n].items()},
            "message": r.message,
        }
        if v is not None:
            for q in ("position", "velocity", "acceleration", "jerk"):
                rr = v.ratios.get(q)
                rec[f"{q}_ratio"] = None if rr is None else float(np.max(rr))
            rec["worst_ratio"] = v.worst_ratio
            rec["kappa_jerk"] = r.metrics.get("kappa_jerk")
            rec["overshoot_percent"] = float(np.max(r.metrics.get("overshoot_percent", [0.0])))
            if wp is not None and r.trajectory is not None:
                t = r.trajectory.time_grid(n=2000)
                rec["chord_deviation"] = chord_deviation(r.trajectory.sample(t), wp)
        recs.append(rec)
    durations = [x["duration_s"] for x in recs if x["duration_s"] and x["status"] in ("optimal", "feasible")]
    best = min(durations) if durations else None
    for x in recs:
        x["duration_ratio"] = (x["duration_s"] / best) if best and x["duration_s"] else None
    return recs


def suite_problems(suite: Suite, root: Path) -> tuple[list[BenchProblem], list[str]]:
    """Problems of the suite and notes on families that could not be generated."""
    import yaml

    problems, notes = [], []
    for entry in suite.specs:
        raw = yaml.safe_load((root / entry.spec).read_text())
        for c in raw["cases"]:
            if entry.cases is None or c["name"] in entry.cases:
                problems.append(BenchProblem(Path(entry.spec).stem, 0, c,
                                             tuple(entry.methods) if entry.methods else None,
                                             suite.repeats, raw["name"]))
    for fam in suite.families:
        cases = family_cases(fam)
        if cases is None:
            notes.append(f"family {fam.name!r}: N/A (its case kind is not available in this build)")
            continue
        for size, c in cases:
            problems.append(BenchProblem(fam.name, size, c,
                                         tuple(fam.methods) if fam.methods else None,
                                         fam.repeats or suite.repeats))
    return problems, notes


def run_suite(suite: Suite, root: Path, executor, on_done=None) -> tuple[list[dict], list[str]]:
    """Run every problem through ``executor``; return (records, notes)."""
    problems, notes = suite_problems(suite, root)
    records: list[dict] = []
    for _, recs in executor.map_unordered(run_problem, problems):
        records.extend(recs)
        if on_done:
            on_done(recs)
    order = {(p.family, p.case["name"]): i for i, p in enumerate(problems)}
    records.sort(key=lambda r: (order.get((r["family"], r["problem"]), 0), r["method"]))
    return records, notes
