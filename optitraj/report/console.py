"""What the command line prints: rich tables and lines built from results (user text is always
literal: ``Text`` objects, never console markup). The CLI only prints them."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from rich.table import Table
from rich.text import Text

from ..units import peak_text
from .writers import baseline_check, baseline_entries, fmt


def _fmt(x, nd=5) -> str:
    return fmt(x, nd)


#: width of output that is not a terminal and says no COLUMNS (a log file, a pipe)
PIPE_WIDTH = 160


def output_width(stream) -> int | None:
    """Console width for ``stream``: None on a terminal (rich measures it, COLUMNS first),
    else ``COLUMNS`` when set, else :data:`PIPE_WIDTH`."""
    import os

    isatty = getattr(stream, "isatty", None)
    if isatty is not None and isatty():
        return None
    cols = os.environ.get("COLUMNS", "")
    return int(cols) if cols.isdigit() and int(cols) > 0 else PIPE_WIDTH


@dataclass(frozen=True)
class Col:
    """One table column: header, cells, justification; lower ``rank`` is kept first."""

    header: str
    cells: list
    justify: str = "left"
    rank: int = 0

    @property
    def width(self) -> int:
        """Cells are never cut: the column is as wide as its widest line (header included)."""
        lines = self.header.split("\n") + [ln for c in self.cells for ln in str(c).split("\n")]
        return max(Text(ln).cell_len for ln in lines) + 3  # padding 2 + one border


def fit_table(title: str, cols: list[Col], width: int | None, see: str = "summary.md") -> Table:
    """A table of the columns that fit in ``width`` terminal cells, chosen by rank.

    Why: rich squeezes a table that is too wide by cutting cells (``ur5_…``, ``2.32…``); a
    case name or a number cut is wrong, so less important columns are left out instead, and
    the caption says which (and how to see them). The first column is always kept.
    """
    keep = list(cols)
    if width is not None and 1 + sum(c.width for c in cols) > width:
        chosen, total = {0}, 1 + cols[0].width
        for i in sorted(range(1, len(cols)), key=lambda i: cols[i].rank):
            if total + cols[i].width <= width:  # by rank, and any narrower one that still fits
                chosen.add(i)
                total += cols[i].width
        keep = [c for i, c in enumerate(cols) if i in chosen]
    dropped = [c.header.replace("\n", " ") for c in cols if c not in keep]
    caption = (Text(f"not shown at {width} columns: {', '.join(dropped)} (see {see}, or a "
                    "wider terminal / COLUMNS=N)", style="dim") if dropped else None)
    t = Table(title=Text(title), title_justify="left", caption=caption, caption_justify="left")
    for c in keep:
        t.add_column(c.header, justify=c.justify, no_wrap=True)
    for row in zip(*(c.cells for c in keep)):
        t.add_row(*row)
    return t


def results_table(results, title: str, width: int | None = None) -> Table:
    """The results of ``optitraj solve``: every column when ``width`` is None, else those that
    fit (case, status, certified, worst ratio, duration first)."""
    rows = []
    for r in results:
        m, v = r.metrics, r.verification
        style = "green" if r.ok else ("yellow" if r.status.ok else "red")
        how = "" if v is None else v.method + "".join(f" + {c.quantity} sampled" for c in v.sampled)
        cert = "–" if v is None else ("yes" if r.certified else "NO") + f" ({how})"
        if getattr(r, "known_limitation", "") and v is not None:
            cert += ", known limitation" if not r.certified else ", UNEXPECTED"
            style = "green" if r.as_expected else "red"
        rows.append([Text(r.name), Text(r.method), Text(r.status.value, style=style),
                     _fmt(r.duration_s), peak_text(m, "velocity", 1),
                     peak_text(m, "acceleration", 2), peak_text(m, "jerk", 3),
                     _fmt(None if v is None or not v.ratios else v.worst_ratio, 4), Text(cert),
                     f"{1000 * r.solve_time_s:.2f}"])
    spec = (("case", "left", 0), ("method", "left", 6), ("status", "left", 1),
            ("duration s", "right", 3), ("max|v|", "right", 5), ("max|a|", "right", 7),
            ("max|j|", "right", 8), ("worst ratio", "right", 4), ("certified", "left", 2),
            ("solve ms", "right", 9))
    cols = [Col(h, [row[i] for row in rows], j, k) for i, (h, j, k) in enumerate(spec)]
    return fit_table(title, cols, width)


def baselines_table(results, width: int | None = None) -> Table | None:
    """The baselines the cases asked for (``baselines:``), on the same inputs and through the
    same check; None when no case asked for one."""
    entries = baseline_entries((r.name, r.metrics) for r in results)
    if not entries:
        return None
    rows = []
    for case, name, b in entries:
        cert = "–" if "certified" not in b else baseline_check(b)
        solve = b.get("solve_time_s")
        rows.append([Text(case), Text(name), Text(str(b.get("status"))), _fmt(b.get("duration_s")),
                     _fmt(b.get("duration_vs_polynomial"), 4), _fmt(b.get("worst_ratio"), 4),
                     Text(cert), "–" if solve is None else f"{1000 * solve:.2f}"])
    spec = (("case", "left", 0), ("baseline", "left", 1), ("status", "left", 2),
            ("duration s", "right", 4), ("/ ours", "right", 5), ("worst ratio", "right", 6),
            ("certified", "left", 3), ("solve ms", "right", 7))
    cols = [Col(h, [row[i] for row in rows], j, k) for i, (h, j, k) in enumerate(spec)]
    return fit_table("baselines on the same case (same inputs, limits and check)", cols, width)


def notes(results) -> list[Text]:
    """The message and suggestion lines of the cases that are not ok."""
    out = []
    for r in results:
        if r.message and not r.ok:
            out.append(Text.assemble("  ", (r.name, "bold"), ": ", r.message))
        if r.suggestion:
            out.append(Text(f"    suggestion: {r.suggestion}"))
    return out


def wrapped(col: Col, others: list[Col], width: int | None, least: int = 24) -> Col:
    """``col`` with its text cells wrapped at word boundaries (never inside a word or a name) to
    the room the ``others`` leave in ``width``; unchanged when it fits or the room is < ``least``."""
    import textwrap

    room = (width or 0) - 1 - sum(c.width for c in others) - 3
    if width is None or col.width - 3 <= room or room < least:
        return col
    cells = ["\n".join(textwrap.wrap(str(c), room, break_long_words=False,
                                     break_on_hyphens=False)) or str(c) for c in col.cells]
    return Col(col.header, cells, col.justify, col.rank)


@dataclass(frozen=True)
class Fitted:
    """A table fitted to the console it is printed on (rich passes the width at print time)."""

    build: Callable[[int | None], Table]

    def __rich_console__(self, console, options):
        yield self.build(options.max_width)


def headline_table(rows: list[dict], n_runs: int) -> Fitted:
    """The benchmark headline (:func:`optitraj.bench.report.headline` rows, medians per family
    and method) for ``n_runs`` runs, with the columns that fit the console (family, methods,
    duration ratio and certified first); ``.build(width)`` gives the table at ``width``."""
    cells = [[Text(h["family"]), Text(h["method"]), Text(h["baseline"]), str(h["problems"]),
              _fmt(h["median_duration_ratio"], 4), _fmt(h["median_planner_ratio"], 4),
              _fmt(h["median_end_to_end_ratio"], 4),
              f"{h['certified_pct']:.0f} / {h['baseline_certified_pct']:.0f} %"] for h in rows]
    spec = (("family", "left", 0), ("optitraj method", "left", 1), ("baseline\n(the 1.0)", "left", 2),
            ("problems", "right", 6), ("duration\nratio", "right", 3),
            ("planner:\ncompute_s ratio", "right", 5),
            ("end to end: total_s\n/ their compute_s", "right", 7),
            ("certified %:\nours / base", "right", 4))
    cols = [Col(h, [row[i] for row in cells], j, k) for i, (h, j, k) in enumerate(spec)]
    title = (f"benchmark headline ({n_runs} runs): optitraj / baseline on the same problems, "
             "medians; < 1: optitraj shorter or faster")
    return Fitted(lambda width: fit_table(title, cols, width, see="report.md"))


def kinds_table(width: int | None = None) -> Table:
    """Every case kind with its default planner, all planners that take it and its description
    (planners one per line; at ``width`` the description wraps, then columns are dropped)."""
    from ..planners import DEFAULT_PLANNER, load_planners
    from ..spec.loader import CASE_MODELS

    planners = load_planners()
    rows = [[kind, DEFAULT_PLANNER.get(kind, "–"),
             "\n".join(n for n, p in planners.items() if kind in p.kinds),
             (model.__doc__ or "").strip().splitlines()[0]]
            for kind, model in sorted(CASE_MODELS.items())]
    cols = [Col(h, [r[i] for r in rows], "left", k)
            for i, (h, k) in enumerate((("kind", 0), ("default planner", 1), ("planners", 3),
                                        ("description", 2)))]
    desc = wrapped(cols[3], cols[:3], width)  # beside every column, else beside kind + default
    cols[3] = desc if desc is not cols[3] else wrapped(cols[3], cols[:2], width)
    return fit_table("case kinds", cols, width, see="docs/reference/<kind>.md")


def specs_table(folder: Path, width: int | None = None) -> Table:
    """The specs of a folder with their cases (or how many problems an invalid one has); at
    ``width`` the list of cases wraps between names."""
    from ..errors import UserError
    from ..spec.loader import load_spec

    names, cases = [], []
    for f in sorted(folder.glob("*.yaml")):
        names.append(Text(f.name))
        try:
            cases.append(", ".join(load_spec(f).case_names))
        except UserError as exc:
            cases.append(Text(f"invalid: {len(getattr(exc, 'issues', []))} problem(s)", style="red"))
    spec_col = Col("spec", names)
    plain = Col("cases", [c for c in cases if isinstance(c, str)])
    wrap = wrapped(plain, [spec_col], width)
    it = iter(wrap.cells)
    cells = [c if isinstance(c, Text) else Text(next(it)) for c in cases]
    return fit_table(f"problems in {folder}/", [spec_col, Col("cases", cells)], width)


ORDER = {"position": 0, "velocity": 1, "acceleration": 2, "jerk": 3}


def worst_limit(report) -> str:
    """Which limit and joint give the worst ratio, with value and limit in their units
    (``'velocity of a at t=1 s: 0.7069 rad/s (40.5 deg/s), limit 1.047 rad/s (60 deg/s)'``)."""
    import numpy as np

    from ..units import in_user_unit

    ver = report.verification
    best = max(((float(np.max(r)), q, int(np.argmax(r))) for q, r in ver.ratios.items()
                if q in ORDER and np.size(r)), default=None)
    if best is None:
        return ""
    _, q, j = best
    names = report.joint_names
    si, user = report.si_units[j], report.user_units[j]
    ex, lim = ver.extrema, getattr(ver.limits, q)
    if q == "position":
        lo, hi = lim[j]
        return (f"position of {names[j]}: range {in_user_unit(ex.minimum[q][j], si, user, 0)} .. "
                f"{in_user_unit(ex.maximum[q][j], si, user, 0)}, limits "
                f"{in_user_unit(lo, si, user, 0)} .. {in_user_unit(hi, si, user, 0)}")
    return (f"{q} of {names[j]} at t={ex.peak_time[q][j]:.6g} s: "
            f"{in_user_unit(ex.peak[q][j], si, user, ORDER[q])}, limit "
            f"{in_user_unit(lim[j], si, user, ORDER[q])}")


def certify_lines(traj, report) -> list:
    """The verdict of ``optitraj certify`` (:class:`~optitraj.certification.CertifyReport`),
    its notes and the violations table, every value with its unit."""
    from ..units import in_user_unit

    ver = report.verification
    how = "exact (continuous time)" if ver.method == "exact" else \
        f"sampled at {ver.resolution:.4g} s resolution (not a proof between samples)"
    verdict = ("within limits", "green") if ver.certified else ("LIMITS EXCEEDED", "red")
    worst = worst_limit(report)
    out: list = [Text.assemble(f"{traj}: ", verdict, f" — check {how}; worst ratio "
                               f"{ver.worst_ratio:.6g}" + (f" ({worst})" if worst else ""))]
    if ver.notes:
        out.append(Text("  note: " + "; ".join(ver.notes)))
    if ver.violations:
        t = Table(title="violations (worst per joint and limit)", title_justify="left")
        for col in ("limit", "joint", "time s", "value", "limit value", "ratio"):
            t.add_column(col, justify="left" if col in ("limit", "joint") else "right")
        index = {n: i for i, n in enumerate(report.joint_names)}
        for v in ver.violations:
            j = index.get(v.joint, 0)
            si, user, k = report.si_units[j], report.user_units[j], ORDER.get(v.quantity, 0)
            t.add_row(Text(v.quantity), Text(v.joint), f"{v.time:.6g}",
                      in_user_unit(abs(v.value) if k else v.value, si, user, k),
                      in_user_unit(v.limit, si, user, k), f"{v.ratio:.6g}")
        out.append(t)
    return out
