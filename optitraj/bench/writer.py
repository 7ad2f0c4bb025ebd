"""Write a benchmark run's outputs: staged, then moved into place (see report.outdir)."""

from __future__ import annotations

import logging
from pathlib import Path

from ..report.bench_figures import bench_plots
from ..report.outdir import Staging
from .report import report_html, report_markdown, write_csv, write_parquet
from .run import suite_problems


def _examples(suite, root: Path) -> dict:
    """First problem of each family, solved by every applicable method (for the overlay plot)."""
    from ..planners import load_planners
    from ..solving import solve_case
    from ..spec.loader import parse_spec

    problems, _ = suite_problems(suite, root)
    seen, out = set(), {}
    for p in problems:
        if p.family in seen or p.size == 0:
            continue
        seen.add(p.family)
        case = parse_spec({"name": "example", "cases": [p.case]}).cases[0]
        names = p.methods or sorted(n for n, pl in load_planners().items() if case.kind in pl.kinds)
        trajs = {}
        for n in names:
            r = solve_case(case, n)
            if r.trajectory is not None:
                trajs[n] = r.trajectory
        out[p.family] = trajs
    return out


BENCH_FILES = ("results.csv", "report.md", "report.html")


def write_bench(suite, records, notes, out_dir, quick: bool, root: Path,
                overwrite: bool = False) -> Path:
    """results.csv (+ .parquet), plots, report.md and report.html into ``out_dir``.

    Only files an earlier bench run wrote there are replaced (``overwrite``: also same-named
    files of a folder optitraj did not write); every other file is kept.
    """
    with Staging(out_dir, "bench", overwrite) as st:
        tmp = st.path
        write_csv(records, tmp / "results.csv")
        if not write_parquet(records, tmp / "results.parquet"):
            # Why a log line and not a note in the report: it is about this installation, not
            # about the results (the test extra, which `make demo` installs, brings pyarrow)
            logging.getLogger("optitraj").warning("results.parquet not written: pyarrow is not "
                                                  "installed (pip install 'optitraj[parquet]')")
        images = bench_plots(records, _examples(suite, root))
        for name, data in images.items():
            (tmp / name).write_bytes(data)
        md = report_markdown(suite.name, records, notes, images, quick)
        (tmp / "report.md").write_text(md)
        (tmp / "report.html").write_text(report_html(md, images))
        st.commit({"suite": suite.name, "quick": quick})
    return st.out
