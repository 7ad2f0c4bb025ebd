"""Result writers: ``result.json`` (the contract), per-case CSV and PNG, ``summary.md``.

Files are staged inside the output folder and moved into place at the end, under the
ownership rules of :mod:`optitraj.report.outdir` (a manifest of what optitraj wrote; other
files are never touched). A ``--case`` run merges into an earlier result of the same spec.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .. import __version__
from ..units import KAPPA_DEFINITION, kappa_text, peak_text
from .outdir import (
    OutputError,
    Staging,
    check_output_dir,
    new_run_id,
    recover,
    update_manifest,
    utc_now,
    write_text_atomic,
)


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


def _entry(r, papers: dict | None) -> tuple[dict, dict | None]:
    """(result.json record, paper numbers) of a SolveResult or of an earlier record."""
    if isinstance(r, dict):
        return r, (papers or {}).get(r.get("name"))
    return r.to_dict(), r.artifacts.get("paper")


def _paper_difference(key: str, paper, ours) -> tuple[str, bool]:
    """(difference text, whether it is a real difference) of one printed number.

    Why percentage points for ``*_pct`` quantities: a relative difference of two percentages
    (e.g. -66 % vs -12 % change) reads as nonsense; their difference in points does not.
    """
    if not isinstance(ours, (int, float)) or not val_ok(paper):
        return "n/a", False
    if key.endswith("_pct"):
        d = ours - paper
        return f"{d:+.3g} pp", abs(d) > 1.0
    rel = 100.0 * (ours - paper) / abs(paper)
    return f"{rel:+.3g} %", abs(rel) > 1.0


def val_ok(v) -> bool:
    return isinstance(v, (int, float)) and v != 0


def summary_markdown(results: Sequence, spec_path: str, title: str | None = None,
                     papers: dict[str, dict] | None = None,
                     images: set[str] | None = None, reproduction: str = "") -> str:
    """``summary.md`` of SolveResults and/or earlier ``result.json`` records (dicts).

    ``papers`` gives the paper's printed numbers of dict records by case name; ``images`` the
    cases with a ``<case>.png`` (default: every SolveResult with a trajectory).
    """
    lines = [f"# {title or Path(spec_path).stem}", "", f"Spec: `{spec_path}` — optitraj {__version__}", ""]
    lines += ["| case | method | status | duration [s] | max \\|v\\| | max \\|a\\| | max \\|j\\| "
              "| κ_jerk | certified | check |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    rows = [_entry(r, papers) for r in results]
    for d, _ in rows:
        m = d.get("metrics") or {}
        c = d.get("certificate")
        check = "–" if c is None else (c["method"] if c.get("resolution_s") is None
                                       else f"{c['method']} @ {c['resolution_s']:.3g} s")
        if c is not None and c.get("sampled"):
            check += "".join(f" + {x['quantity']} sampled @ {x['resolution_s']:.3g} s" for x in c["sampled"])
        lines.append(
            f"| {d['name']} | {d.get('method')} | {d.get('status')} | {fmt(d.get('duration_s'))} | "
            f"{peak_text(m, 'velocity', 1, 4)} | {peak_text(m, 'acceleration', 2, 4)} | "
            f"{peak_text(m, 'jerk', 3, 4)} | {kappa_text(m, d.get('units'))} | "
            f"{'yes' if d.get('certified') else 'NO'}"
            f"{' (known limitation)' if d.get('known_limitation') else ''} | {check} |")
    lines += ["", f"Peaks are exact maxima over continuous time (or over the samples, 'sampled'), in SI "
              f"units per joint. {KAPPA_DEFINITION}"]
    refs = [(d, p) for d, p in rows if p]
    if refs:
        lines += ["", "## Beside the paper's printed numbers", "",
                  "| case | quantity | paper | optitraj | difference | why |", "|---|---|---|---|---|---|"]
        for d, paper in refs:
            for key, val in paper.items():
                ours = (d.get("metrics") or {}).get(key)
                diff, differs = _paper_difference(key, val, ours)
                why = f"[{reproduction}]({reproduction})" if differs and reproduction else ""
                lines.append(f"| {d['name']} | {key} | {fmt(val, 6)} | {fmt(ours, 6)} | {diff} | {why} |")
        if reproduction:
            lines += ["", f"Every difference above 1 % (or 1 percentage point) is explained in "
                      f"`{reproduction}` (the reproduction notes of this paper, in the repository)."]
    lines += baselines_section([d for d, _ in rows])
    notes = [d for d, _ in rows if d.get("message") or d.get("suggestion")]
    if notes:
        lines += ["", "## Notes", ""]
        for d in notes:
            text = (d.get("message") or "") + (f" — suggestion: {d['suggestion']}" if d.get("suggestion") else "")
            lines.append(f"- **{d['name']}**: {text}")
    lines.append("")
    if images is None:
        images = {r.name for r in results if not isinstance(r, dict) and r.trajectory is not None}
    for d, _ in rows:
        if d["name"] in images:
            lines.append(f"![{d['name']}]({d['name']}.png)")
    lines.append("")
    return "\n".join(lines)


def baseline_check(b: dict) -> str:
    """``yes (exact + torque sampled)`` / ``NO (exact)``: a baseline's verdict and how."""
    how = str(b.get("check", "–")) + "".join(f" + {c.get('quantity')} sampled"
                                            for c in b.get("sampled_checks") or [])
    return ("yes" if b.get("certified") else "NO") + f" ({how})"


def baseline_entries(cases) -> list[tuple[str, str, dict]]:
    """``(case, baseline, record)`` of every baseline run, from ``(case name, metrics)`` pairs."""
    return [(case, name, b) for case, m in cases
            for name, b in ((m or {}).get("baselines") or {}).items() if isinstance(b, dict)]


def baselines_section(records: Sequence[dict]) -> list[str]:
    """``summary.md`` lines comparing each case with the baselines it asked for (``baselines:``).

    Why here and not only in ``result.json`` (``metrics.baselines``): the comparison on the same
    case (same path or boundary states, same limits) is the point of asking for it, and the
    baselines' outputs go through the same check as ours, which is what a reader looks for.
    """
    out = []
    for case, name, b in baseline_entries((d["name"], d.get("metrics")) for d in records):
        if "duration_s" not in b:  # not run (unsupported) or failed: say why
            out.append(f"| {case} | {name} | {b.get('status')} | – | – | – | – | "
                       f"{b.get('reason') or b.get('message') or ''} | – |")
            continue
        # the worst violation; else what the baseline's planner says it does not enforce
        notes = [(b.get("violations") or [b.get("message") or ""])[0]]
        if (b.get("condition_error") or 0.0) > 1e-9:
            notes.append(f"boundary conditions missed by {b['condition_error']:.3g}")
        viol = "; ".join(x for x in notes if x)
        solve = b.get("solve_time_s")
        out.append(
            f"| {case} | {name} | {b.get('status')} | {fmt(b.get('duration_s'))} | "
            f"{fmt(b.get('duration_vs_polynomial'))} | {baseline_check(b)} | "
            f"{fmt(b.get('worst_ratio'), 5)} | {viol} | "
            f"{'–' if solve is None else f'{1e3 * solve:.3g}'} |")
    if not out:
        return []
    return ["", "## Baselines on the same case", "",
            "Each baseline ran on the case's own inputs and limits; its output went through the "
            "same check as ours. `duration / ours` < 1 is faster than ours (an uncertified "
            "result may be faster because it exceeds a limit). Solve time includes the exact "
            "conversion of its output.", "",
            "| case | baseline | status | duration [s] | duration / ours | certified | worst ratio | "
            "worst violation / note | solve [ms] |",
            "|---|---|---|---|---|---|---|---|---|", *out]


def planned_files(case_names: Sequence[str], plots: bool = True) -> list[str]:
    """The file names a solve of these cases writes (method-specific plots come on top)."""
    names = ["result.json", "summary.md"]
    for c in case_names:
        names += [f"{c}.csv", f"{c}.trajectory.json"] + ([f"{c}.png"] if plots else [])
    return names


def check_solve_output(out: str | Path, spec_path: str | Path, case_names: Sequence[str],
                       merge: bool, overwrite: bool = False, plots: bool = True) -> None:
    """Everything :func:`write_results` would refuse, checked before solving (OutputError)."""
    man = check_output_dir(out, "solve", overwrite, planned_files(case_names, plots))
    if merge and man is not None:
        _previous_cases(Path(out), man, spec_path)


def _previous_cases(out: Path, man: dict, spec_path: str | Path) -> list[dict]:
    """The records of an earlier result.json of the same spec (for a --case merge)."""
    if man.get("spec_path") != str(Path(spec_path).resolve()):
        raise OutputError(f"-o {out}: holds results of {man.get('spec_path')}; --case merges only "
                          "into results of the same spec (solve every case, or use another folder)")
    unreadable = OutputError(f"-o {out}: result.json is missing or unreadable, so --case cannot "
                             "merge into it; solve every case")
    try:
        cases = json.loads((out / "result.json").read_text())["cases"]
    except (OSError, ValueError, KeyError, TypeError):
        raise unreadable from None
    # Why explicit checks, not an assert: asserts vanish under python -O
    if not isinstance(cases, list) or not all(isinstance(c, dict) and "name" in c for c in cases):
        raise unreadable
    return cases


def write_results(results: Sequence, out_dir: str | Path, spec_path: str,
                  plots: bool = True, csv_dt: float | None = None,
                  extra_files: dict[str, str] | None = None, *, overwrite: bool = False,
                  merge: bool = False, case_order: Sequence[str] | None = None,
                  papers: dict[str, dict] | None = None, reproduction: str = "",
                  title: str | None = None, csv_rate: float | None = None) -> Path:
    """Write result.json, <case>.csv, <case>.png and summary.md into ``out_dir``.

    Files are staged and moved into place at the end; only files an earlier optitraj run wrote
    there (its manifest) are replaced or removed (see :mod:`optitraj.report.outdir`).

    Parameters
    ----------
    overwrite : bool
        Allow writing into a non-empty folder optitraj did not write (same-named files are
        replaced, nothing else is touched).
    merge : bool
        Keep the cases of an earlier result of the same spec that ``results`` does not re-solve
        (their records in result.json and their files); ``--case`` runs use this.
    case_order : sequence of str
        Order of the cases in result.json after a merge (the spec's order).
    papers : dict
        The paper's printed numbers of kept cases, by name (for summary.md).
    title : str, optional
        summary.md's heading: the spec's ``name`` (default: the file's stem).
    csv_rate : float, optional
        Sample each CSV at this rate [Hz] from the start, uniformly (the last sample at or
        before the end). Default: 1000 uniform intervals plus every breakpoint of the
        trajectory (steps may then be much shorter than the rest).
    """
    results = list(results)
    with Staging(out_dir, "solve", overwrite, protect=[spec_path]) as st:
        tmp = st.path
        case_files: dict[str, list[str]] = {}
        for r in results:
            before = set(os.listdir(tmp))
            if r.trajectory is not None:
                write_case_csv(r.trajectory, tmp / f"{r.name}.csv", r.units or None, csv_dt,
                               csv_rate)
                if r.trajectory.exact:  # the exact coefficients, reloadable with Trajectory.from_dict
                    r.trajectory.to_json(tmp / f"{r.name}.trajectory.json")
                if plots:
                    from .plots import plot_result

                    plot_result(r, tmp / f"{r.name}.png")
                for fname, fig in (r.artifacts.get("figures") or {}).items():
                    from .figures import draw

                    draw(fig, tmp / fname)
            case_files[r.name] = sorted(set(os.listdir(tmp)) - before)
        entries: list = list(results)
        keep: list[str] = []
        if merge and st.previous is not None:
            new_names = {r.name for r in results}
            prev_files = st.previous.get("cases") or {}
            for rec in _previous_cases(st.out, st.previous, spec_path):
                if rec["name"] in new_names:
                    continue
                files = [f for f in prev_files.get(rec["name"], []) if (st.out / f).is_file()]
                keep += files
                case_files[rec["name"]] = files
                entries.append(rec)
            order = {n: i for i, n in enumerate(case_order or [])}
            entries.sort(key=lambda e: order.get(e["name"] if isinstance(e, dict) else e.name,
                                                 len(order)))
        records = [e if isinstance(e, dict) else e.to_dict() for e in entries]
        doc = {"spec": str(spec_path), "optitraj_version": __version__, "cases": records}
        (tmp / "result.json").write_text(json.dumps(doc, indent=2, allow_nan=False))
        images = {n for n, fs in case_files.items() if f"{n}.png" in fs}
        (tmp / "summary.md").write_text(summary_markdown(entries, spec_path, title=title,
                                                         papers=papers, images=images,
                                                         reproduction=reproduction))
        for fname, text in (extra_files or {}).items():
            (tmp / fname).write_text(text)
        st.commit({"spec": str(spec_path), "spec_path": str(Path(spec_path).resolve()),
                   "cases": case_files}, keep=keep)
    return st.out


def write_case_csv(traj, path: Path, units, dt: float | None = None,
                   rate: float | None = None) -> None:
    """A case's CSV: :meth:`~optitraj.trajectory.Trajectory.to_csv`'s grid (uniform plus every
    breakpoint), or with ``rate`` [Hz] samples at ``t0 + k / rate`` only, for a controller that
    plays a fixed rate."""
    if rate is None:
        traj.to_csv(path, dt=dt, units=units)
        return
    import csv

    import numpy as np

    from ..trajectory import csv_header

    n = int(np.floor((traj.tf - traj.t0) * rate * (1 + 1e-12))) + 1
    t = traj.t0 + np.arange(n) / rate
    data = np.hstack([t[:, None]] + [traj.sample(t, k) for k in range(4)])
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(csv_header(traj.joint_names, units))
        w.writerows([repr(float(x)) for x in row] for row in data)


def index_markdown(entries: dict[str, dict], run_id: str, started: str) -> str:
    """Top-level ``summary.md`` of a folder of specs: one row per spec, saying which run wrote it.

    ``entries`` maps a spec's file stem to its index entry (see :class:`FolderIndex`).
    """
    mine = [s for s, e in entries.items() if e.get("run_id") == run_id and e.get("state") == "written"]
    todo = [s for s, e in entries.items() if e.get("state") == "pending"]
    lines = ["# optitraj results", "", f"optitraj {__version__} — run `{run_id}` started {started}: "
             f"{len(mine)} of {len(mine) + len(todo)} specs written by this run.", ""]
    if todo:
        lines += [f"**Not (yet) written by this run:** {', '.join(todo)} — their folders hold "
                  "results of an earlier run, if any (see the last column).", ""]
    lines += ["| spec | cases | solved & certified | not ok | written by |", "|---|---|---|---|---|"]
    for stem, e in entries.items():
        if e.get("written_at") is None:
            when = "not written yet"
        else:
            who = "this run" if e.get("run_id") == run_id and e.get("state") == "written" else "EARLIER run"
            when = f"{who} `{e.get('run_id')}` at {e['written_at']}"
        name = e.get("spec_name") or stem
        lines.append(f"| [{name}]({stem}/summary.md) | {e.get('cases', '–')} | "
                     f"{len(e.get('ok', []))} | {', '.join(e.get('bad', [])) or '–'} | {when} |")
    lines.append("")
    return "\n".join(lines)


class FolderIndex:
    """``OUT/summary.md`` and ``OUT/.optitraj-manifest.json`` of ``optitraj solve FOLDER -o OUT``.

    Both are rewritten after every spec, so a run interrupted between specs is visible: the
    specs it has not written yet are listed as such, with the run that wrote their folder.
    """

    def __init__(self, out: str | Path, stems: Sequence[str], overwrite: bool = False):
        self.out, self.stems, self.overwrite = Path(out), list(stems), overwrite
        self.run_id, self.started = new_run_id(), utc_now()
        self.entries: dict[str, dict] = {}

    def check(self) -> None:
        """Before solving: the folder can be written (OutputError otherwise)."""
        check_output_dir(self.out, "solve-folder", self.overwrite, ["summary.md"])

    def start(self) -> None:
        """Create the folder and mark every spec of this run as pending."""
        recover(self.out)
        prev = check_output_dir(self.out, "solve-folder", self.overwrite, ["summary.md"]) or {}
        self.out.mkdir(parents=True, exist_ok=True)
        old = prev.get("specs") or {}
        self.entries = {s: e for s, e in old.items() if s not in self.stems}
        for s in self.stems:
            self.entries[s] = {**old.get(s, {}), "state": "pending"}
        self._write()

    def done(self, stem: str, spec_name: str, results: Sequence) -> None:
        """Record that this run wrote ``OUT/<stem>/`` now."""
        self.entries[stem] = {"state": "written", "run_id": self.run_id, "written_at": utc_now(),
                              "spec_name": spec_name, "cases": len(results),
                              "ok": [r.name for r in results if r.ok],
                              "bad": [f"{r.name} ({r.status.value}" + (", known limitation)"
                                      if getattr(r, "known_limitation", "") and r.as_expected else ")")
                                      for r in results if not r.ok]}
        self._write()

    def _write(self) -> None:
        write_text_atomic(self.out / "summary.md", index_markdown(self.entries, self.run_id, self.started))
        update_manifest(self.out, {"tool": "optitraj", "kind": "solve-folder",
                                   "optitraj_version": __version__, "run_id": self.run_id,
                                   "started_at": self.started, "written_at": utc_now(),
                                   "specs": self.entries, "files": ["summary.md"]})
