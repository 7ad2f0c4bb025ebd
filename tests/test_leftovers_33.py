"""Issue 33, the smaller items: a typo's closest field, κ_jerk's unit in batch.md, the bench
report's wording and size plot, `optitraj list` and the bench headline at a terminal's width,
development history out of the user pages."""

import re
from pathlib import Path

import pytest
from rich.console import Console
from typer.testing import CliRunner

from optitraj.errors import SpecError
from optitraj.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]


def _issues(tmp_path, body: str) -> list[str]:
    f = tmp_path / "s.yaml"
    f.write_text("name: t\ncases:\n  - name: a\n    kind: waypoints\n    times: [0, 1]\n" + body)
    with pytest.raises(SpecError) as info:
        load_spec(f)
    return [str(i) for i in info.value.issues]


def test_a_typo_gets_the_closest_field(tmp_path):
    got = _issues(tmp_path, "    positions: [0, 1]\n    limits: {velocty: 1}\n")
    assert got == ["cases[0].limits.velocty: unknown field, did you mean `velocity`? (allowed: "
                   "position, velocity, acceleration, jerk) (line 7)"]
    got = _issues(tmp_path, "    positons: [0, 1]\n")
    assert "cases[0].positons: unknown field, did you mean `positions`? (allowed: name," in got[1]
    got = _issues(tmp_path, "    positions: [0, 1]\n    zzz: 1\n")  # nothing close: no guess
    assert got[0].startswith("cases[0].zzz: unknown field (allowed: name, ")


BATCH_MD = """# batch: s.yaml

2 solves, 1 certified.

| case | status | duration s | κ_jerk | certified |
|---|---|---|---|---|
| a | optimal | 2.5 | 3.14159 rad/s^2.5 | yes |
| b | infeasible | – | – | NO |

κ_jerk = sqrt((1/n) Σ_i ∫ j_i(t)² dt) over the n joints (paper 001 eq. 18), in (joint unit)/s^2.5; lower is smoother.
"""


def test_batch_md_gives_kappa_jerk_its_unit(tmp_path):
    from optitraj.batch import write_summary

    recs = [{"key": "a", "case": "a", "status": "optimal", "certified": True, "duration_s": 2.5,
             "params": {}, "units": ["rad", "rad"], "metrics": {"kappa_jerk": 3.14159265}},
            {"key": "b", "case": "b", "status": "infeasible", "certified": False,
             "duration_s": None, "params": {}, "units": ["rad"], "metrics": {}}]
    write_summary(recs, tmp_path, "s.yaml")
    assert (tmp_path / "batch.md").read_text() == BATCH_MD


def _bench_records() -> list[dict]:
    out = []
    for size in (2, 3):
        for m, dur, cert in (("min_time_ipopt", 1.2, True), ("min_time_fast", 1.2, True),
                             ("toppra", 1.0, False)):
            out.append({"family": "p2p", "problem": f"p{size}", "size": size, "method": m,
                        "duration_s": dur, "duration_ratio": dur / 1.0, "certified": cert,
                        "solve_time_s": 0.01, "compute_s": 0.01, "total_s": 0.02,
                        "worst_ratio": 1.0, "kappa_jerk": 2.0, "status": "optimal"})
    return out


def test_size_plot_shows_coinciding_lines_and_certified_share():
    from optitraj.report.bench_figures import size_panel
    from optitraj.report.figures import mpl

    plt = mpl()
    fig, ax = plt.subplots()
    size_panel(ax, "p2p", _bench_records(), "duration_ratio")
    lines = [ln for ln in ax.get_lines() if not ln.get_label().startswith("1.0")]
    assert len({(ln.get_marker(), ln.get_linestyle()) for ln in lines}) == 3
    assert len({tuple(ln.get_xdata()) for ln in lines}) == 3  # offset: none hides another
    fast, ipopt = (next(ln for ln in lines if ln.get_label().startswith(m))
                   for m in ("min_time_fast", "min_time_ipopt"))
    assert list(fast.get_ydata()) == list(ipopt.get_ydata())  # same values, both visible
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "toppra (0 % certified)" in labels and "min_time_fast (100 % certified)" in labels
    assert "1.0 = shortest on the problem" in labels
    plt.close(fig)


def test_bench_report_says_what_the_one_is_and_the_words_mean():
    from optitraj.bench.report import report_html, tables_markdown

    md = "\n".join(tables_markdown(_bench_records()))
    assert "The 1.0 (shortest on the problem) is `toppra` (0 % certified) on 2 of 2 problems." in md
    assert ("- *Shortest* is about the motion: the smallest duration any method returned on the "
            "problem, which is the 1.0 of the duration ratios; *faster* is about computation only "
            "(`compute_s`, `total_s`).") in md
    assert ("- `[u]` is the problem's joint unit: rad for a revolute joint, m for a prismatic one "
            "(κ_jerk in u/s^2.5).") in md
    assert "<code>toppra</code> (0 % certified)" in report_html(md, {})


def _widest(text: str) -> int:
    return max(len(ln.rstrip()) for ln in text.splitlines())


@pytest.mark.parametrize("width", [80, 120])
def test_list_fits_the_terminal_and_cuts_no_name(width):
    from optitraj.cli import app
    from optitraj.spec.bundled import bundled_dir

    r = CliRunner().invoke(app, ["list"], env={"COLUMNS": str(width)})
    assert r.exit_code == 0, r.output
    assert _widest(r.output) <= width and "…" not in r.output
    words = set(re.findall(r"[\w.]+", r.output))
    for f in sorted(bundled_dir().glob("*.yaml")):
        assert f.name in words
        assert set(load_spec(f).case_names) <= words, f.name  # wrapped between names, never cut


def test_bench_headline_fits_the_terminal():
    from optitraj.bench.report import headline
    from optitraj.report.console import headline_table

    table = headline_table(headline(_bench_records()), 6)
    for width in (80, 120, 200):
        c = Console(width=width, record=True, file=open("/dev/null", "w"))
        c.print(table)
        out = c.export_text()
        assert _widest(out) <= width and "…" not in out
        assert "min_time_fast" in out and "toppra" in out and "100 / 0 %" in out
    assert "not shown" not in out  # at 200 every column


def test_waypoints_page_is_a_user_page_and_the_history_is_in_the_dev_notes():
    user = (ROOT / "docs" / "waypoints.md").read_text()
    dev = (ROOT / "docs" / "dev" / "waypoints_history.md").read_text()
    heads = [ln for ln in user.splitlines() if ln.startswith("#")]
    assert not [h for h in heads if re.search(r"issue|tried|round", h, re.I)], heads
    assert "## Measured solve time and durations (current default)" in user
    assert user.rstrip().endswith("(dev/waypoints_history.md).")
    for moved in ("## Issue 29", "### The sequential LP", "### What was tried",
                  "## Solve time: what was tried"):
        assert moved in dev and moved not in user
    nav = (ROOT / "mkdocs.yml").read_text()
    assert re.search(r"- Development notes:\n\s+- .*: dev/waypoints_history.md", nav)
    for page in ("guide.md", "index.md"):
        assert not re.search(r"issue \d", (ROOT / "docs" / page).read_text(), re.I), page
