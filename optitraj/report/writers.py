"""Result writers: ``result.json`` (the contract), per-case CSV and PNG, ``summary.md``.

Everything is written into a temporary sibling directory that is renamed into place at the
end, so a failed or interrupted run never leaves a half-written output directory.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .. import __version__


@contextmanager
def atomic_dir(out_dir: str | Path) -> Iterator[Path]:
    """Yield a temporary sibling directory that replaces ``out_dir`` only on success.

    Why: a failed or interrupted run must never leave a half-written output directory; an
    existing one is swapped out only once the new one is complete.
    """
    out = Path(out_dir).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        yield tmp
        if out.exists():
            old = out.with_name(f".{out.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            out.rename(old)
            tmp.rename(out)
            shutil.rmtree(old)
        else:
            tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def results_document(results: Sequence, spec_path: str) -> dict[str, Any]:
    """The ``result.json`` document for a list of :class:`~optitraj.solving.SolveResult`."""
    return {"spec": str(spec_path), "optitraj_version": __version__,
            "cases": [r.to_dict() for r in results]}


def fmt(x, nd=4) -> str:
    """Compact number for tables ('–' for missing)."""
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.{nd}g}"
    return str(x)


def summary_markdown(results: Sequence, spec_path: str, title: str | None = None) -> str:
    lines = [f"# {title or Path(spec_path).stem}", "", f"Spec: `{spec_path}` — optitraj {__version__}", ""]
    lines += ["| case | method | status | duration [s] | max \\|v\\| | max \\|a\\| | max \\|j\\| "
              "| κ_jerk | certified | check |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        m = r.metrics
        v = r.verification
        check = "–" if v is None else (v.method if v.resolution is None
                                       else f"{v.method} @ {v.resolution:.3g} s")
        lines.append(
            f"| {r.name} | {r.method} | {r.status.value} | {fmt(r.duration_s)} | "
            f"{fmt(m.get('max_peak_velocity'))} | {fmt(m.get('max_peak_acceleration'))} | "
            f"{fmt(m.get('max_peak_jerk'))} | {fmt(m.get('kappa_jerk'))} | "
            f"{'yes' if r.certified else 'NO'} | {check} |")
    refs = [r for r in results if r.artifacts.get("paper")]
    if refs:
        lines += ["", "## Beside the paper's printed numbers", "",
                  "| case | quantity | paper | optitraj | difference |", "|---|---|---|---|---|"]
        for r in refs:
            for key, val in r.artifacts["paper"].items():
                ours = r.metrics.get(key)
                if isinstance(ours, (int, float)) and val:
                    diff = f"{100.0 * (ours - val) / abs(val):+.3g} %"
                else:
                    diff = "n/a"
                lines.append(f"| {r.name} | {key} | {fmt(val, 6)} | {fmt(ours, 6)} | {diff} |")
    notes = [r for r in results if r.message or r.suggestion]
    if notes:
        lines += ["", "## Notes", ""]
        for r in notes:
            text = r.message + (f" — suggestion: {r.suggestion}" if r.suggestion else "")
            lines.append(f"- **{r.name}**: {text}")
    lines.append("")
    for r in results:
        if r.trajectory is not None:
            lines.append(f"![{r.name}]({r.name}.png)")
    lines.append("")
    return "\n".join(lines)


def write_results(results: Sequence, out_dir: str | Path, spec_path: str,
                  plots: bool = True, csv_dt: float | None = None,
                  extra_files: dict[str, str] | None = None) -> Path:
    """Write result.json, <case>.csv, <case>.png and summary.md atomically into ``out_dir``.

    An existing ``out_dir`` is replaced only once the new one is complete.
    """
    with atomic_dir(out_dir) as tmp:
        doc = results_document(results, spec_path)
        (tmp / "result.json").write_text(json.dumps(doc, indent=2, allow_nan=False))
        for r in results:
            if r.trajectory is None:
                continue
            r.trajectory.to_csv(tmp / f"{r.name}.csv", dt=csv_dt)
            if r.trajectory.exact:  # the exact coefficients, reloadable with Trajectory.from_dict
                r.trajectory.to_json(tmp / f"{r.name}.trajectory.json")
            if plots:
                from .plots import plot_result

                plot_result(r, tmp / f"{r.name}.png")
            for fname, fig in (r.artifacts.get("figures") or {}).items():
                from .figures import draw

                draw(fig, tmp / fname)
        (tmp / "summary.md").write_text(summary_markdown(results, spec_path))
        for fname, text in (extra_files or {}).items():
            (tmp / fname).write_text(text)
    return Path(out_dir).resolve()


def index_markdown(index) -> str:
    """Top-level summary of several solved specs: [(spec_path, spec, results), ...]."""
    lines = ["# optitraj results", "", f"optitraj {__version__}", "",
             "| spec | cases | solved & certified | not ok |", "|---|---|---|---|"]
    for path, spec, results in index:
        ok = [r.name for r in results if r.ok]
        bad = [f"{r.name} ({r.status.value})" for r in results if not r.ok]
        lines.append(f"| [{spec.name}]({Path(path).stem}/summary.md) | {len(results)} | "
                     f"{len(ok)} | {', '.join(bad) or '–'} |")
    lines.append("")
    return "\n".join(lines)
