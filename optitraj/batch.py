"""Parameter sweeps and batches of independent solves, streamed to disk and resumable.

``optitraj batch SPEC --sweep 'limits.velocity=0.5:2.0:4'`` expands every selected case over
the Cartesian product of the sweeps (paths are relative to a case), validates every task before
anything runs, then solves them through an executor (local processes or Dask). Each finished
solve is written at once as ``OUT/records/<key>.json`` (temp file + rename), so an interrupted
sweep loses nothing and ``resume=True`` skips what is already there.
"""

from __future__ import annotations

import copy
import csv
import io
import itertools
import json
import re
import shlex
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .errors import SpecError, SpecIssue, UserError
from .execute.tasks import Task, chunked, run_chunk, task_key
from .report.outdir import recover, write_text_atomic
from .units import KAPPA_DEFINITION, kappa_text

_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")


@dataclass(frozen=True)
class Sweep:
    """One swept field: ``path`` inside a case and the values it takes."""

    path: str
    values: tuple

    @classmethod
    def parse(cls, text: str) -> "Sweep":
        """``path=start:stop:num`` (linspace), ``path=log:start:stop:num``, or ``path=a,b,c``."""
        if "=" not in text:
            raise UserError(f"--sweep {text!r}: expected 'path.to.field=start:stop:num' or 'path=a,b,c'")
        path, _, rhs = text.partition("=")
        path = path.strip()
        _split_path(path, text)
        try:
            if ":" in rhs:
                parts = rhs.split(":")
                log = parts[0] == "log"
                if log:
                    parts = parts[1:]
                if len(parts) != 3:
                    raise ValueError
                a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
                if n < 1 or (log and (a <= 0 or b <= 0)):
                    raise ValueError
                vals = np.geomspace(a, b, n) if log else np.linspace(a, b, n)
                values = tuple(float(v) for v in vals)
            else:
                values = tuple(yaml.safe_load(v) for v in rhs.split(","))
        except (ValueError, yaml.YAMLError):
            raise UserError(f"--sweep {text!r}: values must be 'start:stop:num' (num >= 1), "
                            "'log:start:stop:num' (> 0) or a comma-separated list") from None
        return cls(path, values)


def _split_path(path: str, text: str = "") -> list:
    tokens = []
    for part in path.split("."):
        m_all = list(_TOKEN.finditer(part))
        if not m_all or "".join(m.group(0) for m in m_all) != part:
            raise UserError(f"--sweep {text or path!r}: bad field path {path!r}")
        for m in m_all:
            tokens.append(m.group(1) if m.group(1) else int(m.group(2)))
    return tokens


def set_path(data: dict, path: str, value: Any) -> None:
    """Set ``a.b[2].c`` inside nested dicts/lists, creating missing mappings."""
    tokens = _split_path(path)
    cur: Any = data
    for tok, nxt in zip(tokens[:-1], tokens[1:]):
        if isinstance(tok, int):
            cur = cur[tok]
        else:
            if cur.get(tok) is None:
                cur[tok] = [] if isinstance(nxt, int) else {}
            cur = cur[tok]
    last = tokens[-1]
    if isinstance(last, int):
        cur[last] = value
    else:
        cur[last] = value


def build_tasks(spec_path: str | Path, sweeps: Iterable[Sweep] = (), cases: list[str] | None = None,
                planner: str | None = None) -> list[Task]:
    """Expand a spec into validated tasks (raises SpecError listing every bad task)."""
    from .spec.loader import load_spec, parse_spec

    spec = load_spec(spec_path)  # every problem of the file itself first
    raw = yaml.safe_load(Path(spec_path).read_text())
    sweeps = list(sweeps)
    selected = [c for c in raw["cases"] if cases is None or c.get("name") in cases]
    if cases:
        missing = set(cases) - {c.get("name") for c in selected}
        if missing:
            raise UserError(f"--case: no case named {', '.join(sorted(missing))} "
                            f"(cases: {', '.join(spec.case_names)})")
    tasks, issues = [], []
    combos = list(itertools.product(*[s.values for s in sweeps])) if sweeps else [()]
    for case in selected:
        for combo in combos:
            data = copy.deepcopy(case)
            params = {}
            for s, v in zip(sweeps, combo):
                try:
                    set_path(data, s.path, v)
                except (KeyError, IndexError, TypeError):
                    issues.append(SpecIssue(f"{case['name']}.{s.path}", "cannot set this path "
                                            "(no such list entry or not a mapping)"))
                    continue
                params[s.path] = v
            key = task_key(case["name"], params, planner)
            try:
                parse_spec({"name": spec.name, "cases": [data]}, source=key)
            except SpecError as exc:
                issues += [SpecIssue(f"{key}: {i.loc}", i.message) for i in exc.issues]
                continue
            tasks.append(Task(key, spec.name, data, params, planner))
    if issues:
        raise SpecError(f"{spec_path} (sweep)", issues)
    return tasks


def _write_atomic(path: Path, text: str) -> None:
    # Why: the temp name is one that a later run recognises and removes if this one is killed
    write_text_atomic(path, text)


def run_batch(tasks: list[Task], out_dir: str | Path, executor, resume: bool = False,
              on_record: Callable[[dict], None] | None = None) -> list[dict]:
    """Run tasks, writing ``records/<key>.json`` as each finishes; return all records.

    Raises
    ------
    optitraj.execute.WorkersLost
        The local pool lost more workers than it may restart; the records written so far stay.
    """
    out = Path(out_dir)
    rec_dir = out / "records"
    rec_dir.mkdir(parents=True, exist_ok=True)
    recover(rec_dir)
    done: dict[str, dict] = {}
    if resume:
        for f in rec_dir.glob("*.json"):
            try:
                done[f.stem] = json.loads(f.read_text())
            except (OSError, json.JSONDecodeError):
                pass  # a corrupt record is simply redone
    todo = [t for t in tasks if t.key not in done]
    for t in tasks:
        if t.key in done and on_record:
            on_record(done[t.key])
    # point-to-point tasks go in chunks through solve_many; records still stream per chunk
    for chunk, recs in executor.map_unordered(run_chunk, chunked(todo)):
        for task, rec in zip(chunk, recs):
            _write_atomic(rec_dir / f"{task.key}.json", json.dumps(rec, allow_nan=False, default=str))
            done[task.key] = rec
            if on_record:
                on_record(rec)
    return [done[t.key] for t in tasks]


def resume_command(spec, out, sweeps, cases, planner, workers: int, scheduler) -> str:
    """The shell command that continues an interrupted ``optitraj batch`` (adds ``--resume``)."""
    cmd = ["optitraj", "batch", str(spec), "-o", str(out)]
    cmd += [a for x in sweeps or [] for a in ("--sweep", x)]
    cmd += [a for x in cases or [] for a in ("--case", x)]
    cmd += (["--planner", planner] if planner else []) + ["--workers", str(workers)]
    cmd += (["--scheduler", scheduler] if scheduler else []) + ["--resume"]
    return shlex.join(cmd)


BATCH_FILES = ("records", "batch.csv", "batch.md", "batch.png")  # what a batch writes in OUT

COLUMNS = ("key", "case", "status", "certified", "duration_s", "objective", "solve_time_s",
           "max_violation", "kappa_jerk", "max_peak_velocity", "max_peak_acceleration",
           "max_peak_jerk")


def records_table(records: list[dict]) -> str:
    """CSV text, one row per record; swept parameters as extra leading columns."""
    params = sorted({k for r in records for k in r.get("params", {})})
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(list(params) + list(COLUMNS))
    for r in records:
        m = r.get("metrics") or {}
        row = [r.get("params", {}).get(p) for p in params]
        row += [r.get(c, m.get(c)) for c in COLUMNS]
        w.writerow(row)
    return buf.getvalue()


def write_summary(records: list[dict], out_dir: str | Path, spec_path: str) -> None:
    """batch.csv, batch.md and (one swept parameter) a plot of duration/kappa_jerk vs it."""
    out = Path(out_dir)
    _write_atomic(out / "batch.csv", records_table(records))
    params = sorted({k for r in records for k in r.get("params", {})})
    ok = sum(1 for r in records if r.get("certified"))
    lines = [f"# batch: {spec_path}", "", f"{len(records)} solves, {ok} certified.", "",
             "| " + " | ".join(params + ["case", "status", "duration s", "κ_jerk", "certified"]) + " |",
             "|" + "---|" * (len(params) + 5)]
    for r in records:
        m = r.get("metrics") or {}
        vals = [f"{r['params'].get(p):.6g}" if isinstance(r["params"].get(p), float)
                else str(r["params"].get(p)) for p in params]
        dur = r.get("duration_s")
        vals += [str(r.get("case")), str(r.get("status")),
                 "–" if dur is None else f"{dur:.6g}", kappa_text(m, r.get("units"), nd=6),
                 "yes" if r.get("certified") else "NO"]
        lines.append("| " + " | ".join(vals) + " |")
    lines += ["", KAPPA_DEFINITION]
    if len(params) == 1:
        from .report.batch import plot_sweep

        plot_sweep(records, params[0], out / "batch.png")
        lines += ["", "![sweep](batch.png)"]
    _write_atomic(out / "batch.md", "\n".join(lines) + "\n")
