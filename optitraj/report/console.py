"""What the command line prints: rich tables and lines built from results (user text is always
literal: ``Text`` objects, never console markup). The CLI only prints them."""

from __future__ import annotations

from pathlib import Path

from rich.table import Table
from rich.text import Text

from ..units import peak_text
from .writers import baseline_check, baseline_entries, fmt


def _fmt(x, nd=5) -> str:
    return fmt(x, nd)


def results_table(results, title: str) -> Table:
    t = Table(title=Text(title), title_justify="left")
    for col, just in (("case", "left"), ("method", "left"), ("status", "left"),
                      ("duration s", "right"), ("max|v|", "right"), ("max|a|", "right"),
                      ("max|j|", "right"), ("worst ratio", "right"), ("certified", "left"),
                      ("solve ms", "right")):
        t.add_column(col, justify=just)
    for r in results:
        m, v = r.metrics, r.verification
        style = "green" if r.ok else ("yellow" if r.status.ok else "red")
        how = "" if v is None else v.method + "".join(f" + {c.quantity} sampled" for c in v.sampled)
        cert = "–" if v is None else ("yes" if r.certified else "NO") + f" ({how})"
        t.add_row(Text(r.name), Text(r.method), Text(r.status.value, style=style), _fmt(r.duration_s),
                  peak_text(m, "velocity", 1), peak_text(m, "acceleration", 2),
                  peak_text(m, "jerk", 3),
                  _fmt(None if v is None or not v.ratios else v.worst_ratio, 4), cert,
                  f"{1000 * r.solve_time_s:.2f}")
    return t


def baselines_table(results) -> Table | None:
    """The baselines the cases asked for (``baselines:``), on the same inputs and through the
    same check; None when no case asked for one."""
    rows = baseline_entries((r.name, r.metrics) for r in results)
    if not rows:
        return None
    t = Table(title=Text("baselines on the same case (same inputs, limits and check)"),
              title_justify="left")
    for col, just in (("case", "left"), ("baseline", "left"), ("status", "left"),
                      ("duration s", "right"), ("/ ours", "right"), ("worst ratio", "right"),
                      ("certified", "left"), ("solve ms", "right")):
        t.add_column(col, justify=just)
    for case, name, b in rows:
        cert = "–" if "certified" not in b else baseline_check(b)
        solve = b.get("solve_time_s")
        t.add_row(Text(case), Text(name), Text(str(b.get("status"))), _fmt(b.get("duration_s")),
                  _fmt(b.get("duration_vs_polynomial"), 4), _fmt(b.get("worst_ratio"), 4), cert,
                  "–" if solve is None else f"{1000 * solve:.2f}")
    return t


def notes(results) -> list[Text]:
    """The message and suggestion lines of the cases that are not ok."""
    out = []
    for r in results:
        if r.message and not r.ok:
            out.append(Text.assemble("  ", (r.name, "bold"), ": ", r.message))
        if r.suggestion:
            out.append(Text(f"    suggestion: {r.suggestion}"))
    return out


def headline_table(rows: list[dict], n_runs: int) -> Table:
    """The benchmark headline (:func:`optitraj.bench.report.headline` rows, medians per family
    and method) for ``n_runs`` runs."""
    t = Table(title=f"benchmark headline ({n_runs} runs): optitraj / baseline on the same "
                    "problems, medians; < 1: optitraj shorter or faster", title_justify="left")
    for col in ("family", "optitraj method", "baseline (the 1.0)", "problems", "duration ratio",
                "planner: compute_s ratio", "end to end: total_s / their compute_s",
                "certified: ours / baseline"):
        t.add_column(col)
    for h in rows:
        t.add_row(Text(h["family"]), Text(h["method"]), Text(h["baseline"]), str(h["problems"]),
                  _fmt(h["median_duration_ratio"], 4), _fmt(h["median_planner_ratio"], 4),
                  _fmt(h["median_end_to_end_ratio"], 4),
                  f"{h['certified_pct']:.0f} % / {h['baseline_certified_pct']:.0f} %")
    return t


def kinds_table() -> Table:
    """Every case kind with its default planner, all planners that take it and its description."""
    from ..planners import DEFAULT_PLANNER, load_planners
    from ..spec.loader import CASE_MODELS

    planners = load_planners()
    t = Table(title="case kinds", title_justify="left")
    for col in ("kind", "default planner", "planners", "description"):
        t.add_column(col)
    for kind, model in sorted(CASE_MODELS.items()):
        names = [n for n, p in planners.items() if kind in p.kinds]
        doc = (model.__doc__ or "").strip().splitlines()[0]
        t.add_row(kind, DEFAULT_PLANNER.get(kind, "–"), ", ".join(names), doc)
    return t


def specs_table(folder: Path) -> Table:
    """The specs of a folder with their cases (or how many problems an invalid one has)."""
    from ..errors import UserError
    from ..spec.loader import load_spec

    t = Table(title=Text(f"problems in {folder}/"), title_justify="left")
    t.add_column("spec")
    t.add_column("cases")
    for f in sorted(folder.glob("*.yaml")):
        try:
            s = load_spec(f)
            t.add_row(Text(f.name), Text(", ".join(s.case_names)))
        except UserError as exc:
            t.add_row(Text(f.name), Text(f"invalid: {len(getattr(exc, 'issues', []))} problem(s)",
                                         style="red"))
    return t


def certify_lines(traj, ver) -> list:
    """The verdict of ``optitraj certify``, its notes and the violations table."""
    how = "exact (continuous time)" if ver.method == "exact" else \
        f"sampled at {ver.resolution:.4g} s resolution (not a proof between samples)"
    verdict = ("within limits", "green") if ver.certified else ("LIMITS EXCEEDED", "red")
    out: list = [Text.assemble(f"{traj}: ", verdict, f" — check {how}; worst ratio "
                               f"{ver.worst_ratio:.6g}")]
    if ver.notes:
        out.append(Text("  note: " + "; ".join(ver.notes)))
    if ver.violations:
        t = Table(title="violations (worst per joint and limit)", title_justify="left")
        for col in ("limit", "joint", "time s", "value", "limit value", "ratio"):
            t.add_column(col)
        for v in ver.violations:
            t.add_row(Text(v.quantity), Text(v.joint), f"{v.time:.6g}", f"{v.value:.6g}",
                      f"{v.limit:.6g}", f"{v.ratio:.6g}")
        out.append(t)
    return out
