"""Benchmark outputs: results.csv (+ parquet), report.md and a self-contained report.html."""

from __future__ import annotations

import base64
import csv
import platform
from collections import defaultdict
from importlib import metadata, resources
from pathlib import Path

import jinja2
from markdown_it import MarkdownIt

from ..report.bench import median_finite

FIELDS = ("family", "problem", "size", "method", "status", "duration_s", "duration_ratio",
          "certified", "certificate", "worst_ratio", "position_ratio", "velocity_ratio",
          "acceleration_ratio", "jerk_ratio", "kappa_jerk", "overshoot_percent",
          "path_deviation", "solve_time_s", "message")


def method_group(name: str) -> str:
    if name.startswith("ruckig"):
        return "Ruckig"
    if name.startswith("toppra"):
        return "TOPP-RA"
    return "optitraj"


def _f(x, nd=3):
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.{nd}g}"
    return str(x)


def write_csv(records: list[dict], path: Path) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in records:
            w.writerow(r)


def write_parquet(records: list[dict], path: Path) -> bool:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return False
    cols = {k: [r.get(k) for r in records] for k in FIELDS}
    pq.write_table(pa.table(cols), path)
    return True


def family_summary(records: list[dict]) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    by_fam: dict[str, list[dict]] = defaultdict(list)
    for r in records:
        by_fam[r["family"]].append(r)
    for fam, rs in by_fam.items():
        rows = []
        for m in sorted({r["method"] for r in rs}):
            mr = [r for r in rs if r["method"] == m]
            rows.append({
                "method": m, "problems": len(mr),
                "certified_pct": 100.0 * sum(r["certified"] for r in mr) / len(mr),
                "median_duration_ratio": median_finite([r.get("duration_ratio") for r in mr]),
                "median_solve_ms": None if median_finite([r["solve_time_s"] for r in mr]) is None
                else 1000 * median_finite([r["solve_time_s"] for r in mr]),
                "worst_ratio": max((r.get("worst_ratio") or 0.0) for r in mr),
                "median_kappa_jerk": median_finite([r.get("kappa_jerk") for r in mr]),
                "median_path_deviation": median_finite([r.get("path_deviation") for r in mr]),
            })
        out[fam] = rows
    return out


def headline(records: list[dict]) -> list[dict]:
    """Per family and optitraj method: median duration and solve-time ratios vs each baseline."""
    rows = []
    by_problem: dict[tuple, dict[str, dict]] = defaultdict(dict)
    for r in records:
        by_problem[(r["family"], r["problem"])][r["method"]] = r
    fams = sorted({r["family"] for r in records})
    for fam in fams:
        probs = [v for (f, _), v in by_problem.items() if f == fam]
        methods = sorted({m for p in probs for m in p})
        ours = [m for m in methods if method_group(m) == "optitraj"]
        for m in ours:
            for base_group in ("TOPP-RA", "Ruckig"):
                bases = [b for b in methods if method_group(b) == base_group]
                for b in bases:
                    d, s, cm, cb = [], [], [], []
                    for p in probs:
                        if m in p and b in p and p[m]["duration_s"] and p[b]["duration_s"]:
                            d.append(p[m]["duration_s"] / p[b]["duration_s"])
                            s.append(p[m]["solve_time_s"] / max(p[b]["solve_time_s"], 1e-12))
                            cm.append(bool(p[m]["certified"]))
                            cb.append(bool(p[b]["certified"]))
                    if d:
                        rows.append({"family": fam, "method": m, "baseline": b, "problems": len(d),
                                     "median_duration_ratio": median_finite(d), "median_solve_time_ratio": median_finite(s),
                                     "certified_pct": 100.0 * sum(cm) / len(cm),
                                     "baseline_certified_pct": 100.0 * sum(cb) / len(cb)})
    return rows


def machine_info() -> dict[str, str]:
    pk = {}
    for name in ("optitraj", "numpy", "scipy", "casadi", "cvxpy", "clarabel", "toppra", "ruckig"):
        try:
            pk[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pk[name] = "–"
    import os

    return {"python": platform.python_version(), "platform": platform.platform(),
            "cpu": platform.processor() or platform.machine(), "cores": str(os.cpu_count()),
            **pk}


#: plain column names of the report's tables (key -> what a reader sees)
LABELS = {
    "method": "optitraj method", "baseline": "baseline (the 1.0)", "problems": "problems",
    "median_duration_ratio": "duration ratio (< 1: optitraj shorter)",
    "median_solve_time_ratio": "solve-time ratio (< 1: optitraj faster)",
    "certified_pct": "optitraj certified %", "baseline_certified_pct": "baseline certified %",
}
FAMILY_LABELS = {
    "method": "method", "problems": "problems", "certified_pct": "certified %",
    "median_duration_ratio": "duration / shortest on the problem (1 = shortest)",
    "median_solve_ms": "solve time [ms]", "worst_ratio": "worst peak/limit (> 1: a limit exceeded)",
    "median_kappa_jerk": "κ_jerk [u/s^2.5] (lower: smoother)",
    "median_path_deviation": "max distance from the straight chords between waypoints [u]",
}


def _table_md(rows: list[dict], cols: list[str], labels: dict[str, str] | None = None) -> list[str]:
    names = [(labels or {}).get(c, c) for c in cols]
    lines = ["| " + " | ".join(names) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join(_f(r.get(c)) for c in cols) + " |")
    return lines


def caption(image: str) -> str:
    """What a figure of the report shows, in one sentence."""
    if image == "duration_ratio_vs_size.png":
        return ("Median duration relative to the shortest motion on each problem, by problem size "
                "(joints or waypoints), one line per method.")
    if image == "solve_time_s_vs_size.png":
        return "Median solve time [s] by problem size, one line per method (log scale)."
    if image == "jerk_vs_time.png":
        return ("Time against smoothness: each point is one problem and method; left is shorter, "
                "lower is smoother (κ_jerk in (joint unit)/s^2.5).")
    if image.startswith("example_"):
        fam = image[len("example_"):-len(".png")]
        return (f"The first problem of the {fam} family solved by every method: position and "
                "velocity of its first coordinate against time.")
    return image


def report_markdown(suite_name: str, records, notes, images: dict[str, bytes], quick: bool) -> str:
    lines = [f"# optitraj benchmark: {suite_name}{' (quick)' if quick else ''}", "",
             f"{len({(r['family'], r['problem']) for r in records})} problems, {len(records)} runs. "
             "Every method's output is certified by the same independent check (exact where the "
             "structure allows, otherwise sampled at the stated resolution). Solve times are medians "
             "of repeats measured in one process with the methods interleaved.", ""]
    hl = headline(records)
    if hl:
        lines += ["## Headline: optitraj vs the baselines (medians per family)", "",
                  "Each ratio is optitraj's value divided by the baseline's on the same problem "
                  "(median over the problems): below 1, optitraj's motion is shorter or its solve "
                  "faster. The certified columns say how many of those results passed the same "
                  "independent check: a ratio against an uncertified baseline compares with a "
                  "motion that breaks its limits.", ""]
        lines += _table_md(hl, ["family", "method", "baseline", "problems", "median_duration_ratio",
                                "median_solve_time_ratio", "certified_pct", "baseline_certified_pct"],
                           LABELS)
        lines.append("")
    for fam, rows in family_summary(records).items():
        lines += [f"## {fam}", ""]
        lines += _table_md(rows, ["method", "problems", "certified_pct", "median_duration_ratio",
                                  "median_solve_ms", "worst_ratio", "median_kappa_jerk",
                                  "median_path_deviation"], FAMILY_LABELS)
        lines.append("")
    lines += ["Notes: the worst peak/limit is the largest ratio the certificate found (1 = a limit "
              "is touched; > 1 = exceeded). In the family tables the duration is relative to the "
              "shortest motion any method returned on that problem, certified or not. "
              "κ_jerk = sqrt((1/n) Σ_i ∫ j_i(t)² dt) in (joint unit)/s^2.5. Ruckig is chained "
              "state-to-state through intermediate waypoints with rest at each (the community "
              "version has no intermediate waypoints). TOPP-RA has no jerk limit and enforces "
              "limits only at its grid points. Where a point-to-point case gives no jerk limit, "
              "the Ruckig baseline uses the optimized polynomial's own peak jerk; computing that "
              "reference is not part of Ruckig's solve time (it is recorded apart, as "
              "`reference_s`), so Ruckig's solve time is its own `calculate()` and conversion.", ""]
    for n in notes:
        lines.append(f"- {n}")
    if notes:
        lines.append("")  # Why: without it the next line continues the last list item
    for name in images:
        lines += [f"![{name}]({name})", "", f"*{caption(name)}*", ""]
    lines += ["## Machine", ""] + [f"- {k}: {v}" for k, v in machine_info().items()]
    return "\n".join(lines) + "\n"


def report_html(markdown_text: str, images: dict[str, bytes]) -> str:
    """Self-contained HTML of the report's Markdown: CommonMark plus tables (markdown-it-py),
    images embedded as PNG data URIs, page layout from the Jinja2 template ``report.html.j2``.

    Raw HTML in the Markdown is escaped, not passed through (notes may quote user input).
    """
    md = MarkdownIt("commonmark", {"html": False}).enable("table")
    tokens = md.parse(markdown_text)
    title = next((tokens[i + 1].content for i, t in enumerate(tokens)
                  if t.type == "heading_open" and t.tag == "h1"), "optitraj benchmark")
    for tok in tokens:
        for child in tok.children or ():
            src = child.attrGet("src") if child.type == "image" else None
            if src in images:
                child.attrSet("src", "data:image/png;base64,"
                              + base64.b64encode(images[src]).decode("ascii"))
    body = md.renderer.render(tokens, md.options, {})
    template = resources.files(__package__).joinpath("report.html.j2").read_text(encoding="utf-8")
    env = jinja2.Environment(autoescape=True, keep_trailing_newline=True)
    return env.from_string(template).render(title=title, body=body)
