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

from ..report.bench_figures import median_finite

FIELDS = ("family", "problem", "size", "method", "status", "duration_s", "duration_ratio",
          "certified", "certificate", "worst_ratio", "position_ratio", "velocity_ratio",
          "acceleration_ratio", "jerk_ratio", "kappa_jerk", "overshoot_percent",
          "chord_deviation", "compute_s", "total_s", "solve_time_s", "message")

#: what each clock includes, in one line (the report and docs/benchmarks.md print it)
CLOCKS_NOTE = ("`compute_s`: the tool's own computation (TOPP-RA: `TOPPRA(...)` + "
               "`compute_trajectory`; Ruckig: `calculate()`, summed over a chain's pieces; COPP: "
               "its solve calls; ours: the whole planner, every stage). `total_s`: from the case's "
               "inputs to the certified result (planner, conversion to the exact form, the "
               "independent check, metrics). Headline ratios: planner = ours `compute_s` / theirs "
               "`compute_s`; end to end = ours `total_s` / theirs `compute_s`.")

#: baselines shown in the family tables but not in the headline, and why
NOT_IN_HEADLINE = {"copp_path_jerk_plain": "COPP TOPP3 on the plain grid exceeds its jerk limit "
                   "next to the spline knots; the headline uses `copp_path_jerk` (a station "
                   "before each knot), which meets it"}


def method_group(name: str) -> str:
    """Which tool a planner is: ``TOPP-RA``, ``Ruckig``, ``COPP`` or ``optitraj``."""
    for prefix, group in (("ruckig", "Ruckig"), ("toppra", "TOPP-RA"), ("copp", "COPP")):
        if name.startswith(prefix):
            return group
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


def _ms(xs) -> float | None:
    m = median_finite(xs)
    return None if m is None else 1000 * m


def family_summary(records: list[dict]) -> dict[str, list[dict]]:
    """Per family and method: problems, certified %, median ratios, clocks and shape measures."""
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
                "median_compute_ms": _ms([r.get("compute_s") for r in mr]),
                "median_total_ms": _ms([r.get("total_s") for r in mr]),
                "worst_ratio": max((r.get("worst_ratio") or 0.0) for r in mr),
                "median_kappa_jerk": median_finite([r.get("kappa_jerk") for r in mr]),
                "median_chord_deviation": median_finite([r.get("chord_deviation") for r in mr]),
            })
        out[fam] = rows
    return out


def _pair_row(fam: str, m: str, b: str, probs: list[dict]) -> dict | None:
    """Medians over the problems both ``m`` and ``b`` solved with a duration."""
    d, pl, e2e, cm, cb = [], [], [], [], []
    for p in probs:
        if m in p and b in p and p[m]["duration_s"] and p[b]["duration_s"]:
            theirs = max(p[b]["compute_s"], 1e-12)
            d.append(p[m]["duration_s"] / p[b]["duration_s"])
            pl.append(p[m]["compute_s"] / theirs)
            e2e.append(p[m]["total_s"] / theirs)
            cm.append(bool(p[m]["certified"]))
            cb.append(bool(p[b]["certified"]))
    if not d:
        return None
    return {"family": fam, "method": m, "baseline": b, "problems": len(d),
            "median_duration_ratio": median_finite(d), "median_planner_ratio": median_finite(pl),
            "median_end_to_end_ratio": median_finite(e2e),
            "certified_pct": 100.0 * sum(cm) / len(cm),
            "baseline_certified_pct": 100.0 * sum(cb) / len(cb)}


def headline(records: list[dict]) -> list[dict]:
    """Per family and optitraj method, vs each baseline on the same problems: median duration
    ratio, planner ratio (``compute_s`` / theirs) and end-to-end ratio (``total_s`` / theirs)."""
    rows = []
    by_problem: dict[tuple, dict[str, dict]] = defaultdict(dict)
    for r in records:
        by_problem[(r["family"], r["problem"])][r["method"]] = r
    for fam in sorted({r["family"] for r in records}):
        probs = [v for (f, _), v in by_problem.items() if f == fam]
        methods = sorted({m for p in probs for m in p})
        ours = [m for m in methods if method_group(m) == "optitraj"]
        for m in ours:
            for base_group in ("TOPP-RA", "Ruckig", "COPP"):
                for b in methods:
                    if method_group(b) == base_group and b not in NOT_IN_HEADLINE:
                        row = _pair_row(fam, m, b, probs)
                        if row:
                            rows.append(row)
    return rows


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def blas_info() -> str:
    """numpy's BLAS (name and version from ``numpy.show_config``) and its thread setting."""
    import os

    import numpy as np

    try:
        deps = np.show_config(mode="dicts").get("Build Dependencies", {})
        b = deps.get("blas", {})
        name = f"{b.get('name', '?')} {b.get('version', '')}".strip()
    except (TypeError, AttributeError):  # numpy < 1.25: no dict mode
        name = "unknown (numpy.show_config has no dict mode)"
    env = [f"{k}={os.environ[k]}" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                            "MKL_NUM_THREADS") if k in os.environ]
    threads = ", ".join(env) if env else "not set (the BLAS default: one thread per core)"
    return f"{name}; threads: {threads}"


def machine_info() -> dict[str, str]:
    """The machine and the versions a benchmark ran with."""
    import os

    pk = {}
    for name in ("optitraj", "numpy", "scipy", "casadi", "cvxpy", "clarabel", "toppra", "ruckig",
                 "copp-py"):
        try:
            pk[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pk[name] = "–"
    return {"python": platform.python_version(), "platform": platform.platform(),
            "cpu": _cpu_model(), "cores": str(os.cpu_count()), "blas": blas_info(), **pk}


#: plain column names of the report's tables (key -> what a reader sees)
LABELS = {
    "method": "optitraj method", "baseline": "baseline (the 1.0)", "problems": "problems",
    "median_duration_ratio": "duration ratio (< 1: optitraj shorter)",
    "median_planner_ratio": "planner: compute_s / theirs (< 1: ours faster)",
    "median_end_to_end_ratio": "end to end: total_s / their compute_s",
    "certified_pct": "optitraj certified %", "baseline_certified_pct": "baseline certified %",
}
FAMILY_LABELS = {
    "method": "method", "problems": "problems", "certified_pct": "certified %",
    "median_duration_ratio": "duration / shortest on the problem (1 = shortest)",
    "median_compute_ms": "compute_s [ms]", "median_total_ms": "total_s [ms]", "worst_ratio": "worst peak/limit (> 1: a limit exceeded)",
    "median_kappa_jerk": "κ_jerk [u/s^2.5] (lower: smoother)",
    "median_chord_deviation": "max distance from the straight chords between waypoints [u]",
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
        return ("Median duration relative to the shortest motion on each problem (the grey 1.0 "
                "line, certified or not), by problem size (joints or waypoints), one line per "
                "method with its certified % (lines that coincide are offset sideways).")
    if image == "solve_time_s_vs_size.png":
        return ("Median planner wall time (`solve_time_s`, the `plan` call) [s] by problem size, "
                "one line per method (log scale).")
    if image == "jerk_vs_time.png":
        return ("Time against smoothness: each point is one problem and method; left is shorter, "
                "lower is smoother (κ_jerk in (joint unit)/s^2.5).")
    if image.startswith("example_"):
        fam = image[len("example_"):-len(".png")]
        return (f"The first problem of the {fam} family solved by every method: position and "
                "velocity of its first coordinate against time.")
    return image


HEADLINE_COLS = ["family", "method", "baseline", "problems", "median_duration_ratio",
                 "median_planner_ratio", "median_end_to_end_ratio", "certified_pct",
                 "baseline_certified_pct"]
FAMILY_COLS = ["method", "problems", "certified_pct", "median_duration_ratio", "median_compute_ms",
               "median_total_ms", "worst_ratio", "median_kappa_jerk", "median_chord_deviation"]

NOTES = ("Notes: the worst peak/limit is the largest ratio the certificate found (1 = a limit "
         "is touched; > 1 = exceeded). In the family tables the duration is relative to the "
         "shortest motion any method returned on that problem, certified or not. "
         "κ_jerk = sqrt((1/n) Σ_i ∫ j_i(t)² dt) in (joint unit)/s^2.5. Ruckig is chained "
         "state-to-state through intermediate waypoints with rest at each (the community "
         "version has no intermediate waypoints). TOPP-RA has no jerk limit and enforces "
         "limits only at its grid points. On the waypoint family the durations are vs TOPP-RA on "
         "its spline path through the same waypoints (our geometry between waypoints is free); "
         "COPP runs on that same spline path. Where a point-to-point case gives no jerk limit, "
         "the Ruckig baseline uses the optimized polynomial's own peak jerk; computing that "
         "reference is on no one's clock (recorded apart, as `reference_s`).")


#: the report's two words for "less", and its unit placeholder, one line each
READING = (
    "- *Shortest* is about the motion: the smallest duration any method returned on the problem, "
    "which is the 1.0 of the duration ratios; *faster* is about computation only (`compute_s`, "
    "`total_s`).",
    "- `[u]` is the problem's joint unit: rad for a revolute joint, m for a prismatic one "
    "(κ_jerk in u/s^2.5).",
)


def shortest_line(rows: list[dict]) -> str:
    """Which method sets the 1.0 (the shortest motion) on most of a family's problems, and how
    many of that method's results were certified (an uncertified 1.0 breaks a limit)."""
    best: dict[str, int] = defaultdict(int)
    for p in sorted({r["problem"] for r in rows}):
        rs = [r for r in rows if r["problem"] == p and r.get("duration_ratio") == 1.0]
        if rs:
            best[rs[0]["method"]] += 1
    if not best:
        return "No method returned a duration on this family."
    m = max(best, key=lambda k: best[k])
    mr = [r for r in rows if r["method"] == m]
    pct = 100.0 * sum(bool(r["certified"]) for r in mr) / len(mr)
    return (f"The 1.0 (shortest on the problem) is `{m}` ({pct:.0f} % certified) on {best[m]} of "
            f"{len({r['problem'] for r in rows})} problems.")


def tables_markdown(records: list[dict], level: str = "##") -> list[str]:
    """The headline (with what each clock includes) and one table per family, as Markdown lines."""
    lines: list[str] = []
    hl = headline(records)
    if hl:
        lines += [f"{level} Headline: optitraj vs the baselines (medians per family)", "",
                  "Each ratio is optitraj's value divided by the baseline's on the same problem "
                  "(median over the problems): below 1, optitraj's motion is shorter or its "
                  "computation faster. The certified columns say how many of those results passed "
                  "the same independent check: a ratio against an uncertified baseline compares "
                  "with a motion that breaks its limits.", "", CLOCKS_NOTE, ""]
        lines += _table_md(hl, HEADLINE_COLS, LABELS)
        lines.append("")
        shown = {r["method"] for r in records}
        lines += [f"- `{m}` is not in the headline: {why}." for m, why in NOT_IN_HEADLINE.items()
                  if m in shown]
        lines.append("")
    for fam, rows in family_summary(records).items():
        lines += [f"{level} {fam}", ""]
        lines += _table_md(rows, FAMILY_COLS, FAMILY_LABELS)
        lines += ["", shortest_line([r for r in records if r["family"] == fam]), ""]
    return lines + [*READING, "", NOTES, ""]


def report_markdown(suite_name: str, records, notes, images: dict[str, bytes], quick: bool) -> str:
    lines = [f"# optitraj benchmark: {suite_name}{' (quick)' if quick else ''}", "",
             f"{len({(r['family'], r['problem']) for r in records})} problems, {len(records)} runs. "
             "Every method's output is certified by the same independent check (exact where the "
             "structure allows, otherwise sampled at the stated resolution). Times are medians "
             "of repeats measured in one process with the methods interleaved.", ""]
    lines += tables_markdown(records)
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
