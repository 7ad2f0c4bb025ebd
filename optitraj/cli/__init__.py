"""Command-line interface: parse options -> one library call -> print. No logic of its own.

Exit codes: 0 every case solved and certified; 1 some case infeasible/failed/not certified;
2 invalid input or unusable output folder (message names the field; nothing is written);
3 ``batch`` stopped because worker processes kept dying (records so far kept; ``--resume``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.markup import escape
from rich.text import Text

from .common import (  # noqa: F401  (console, err_console, _print_notes: used by tests)
    CSV_RATE_HELP,
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_INVALID,
    EXIT_OK,
    EXIT_WORKERS_LOST,
    OVERWRITE_HELP,
    _check_out,
    _load_warning,
    _positive,
    _print_notes,
    _print_replaced,
    _select,
    _user_error,
    app,
    command,
    console,
    err_console,
)


@app.callback()
def _main(verbose: Annotated[int, typer.Option("--verbose", "-v", count=True, show_default=False,
                                              help="Log progress to stderr (-v info, -vv debug).")] = 0) -> None:
    """optitraj: trajectory optimization from the literature, verified exactly."""
    from ..report.console import output_width

    console.width, err_console.width = output_width(sys.stdout), output_width(sys.stderr)
    if verbose:
        import logging

        logging.basicConfig(level=logging.DEBUG if verbose > 1 else logging.INFO,
                            format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)


def _solve_one(spec: Path, out: Optional[Path], case, planner, no_plots: bool,
               overwrite: bool = False, checked: bool = False, time_limit: float | None = None,
               csv_rate: float | None = None):
    """Solve one spec file; returns (results, spec) or raises typer.Exit(2) on bad input."""
    from ..errors import UserError
    from ..report.writers import write_results
    from ..solving import solve_case

    s, cases = _select(spec, case)
    if time_limit is not None:
        cases = [c.model_copy(update={"time_limit_s": time_limit}) for c in cases]
    if out is not None and not checked:
        _check_out(out, spec, cases, case, overwrite, no_plots)
    results = []
    if len(cases) > 1:
        from rich.progress import Progress

        with Progress(console=err_console, transient=True) as progress:
            task = progress.add_task(escape(f"solving {s.name}"), total=len(cases))
            for c in cases:
                progress.update(task, description=escape(f"solving {s.name}: {c.name}"))
                results.append(solve_case(c, planner))
                progress.advance(task)
    else:
        results = [solve_case(c, planner) for c in cases]
    from ..report.console import baselines_table, results_table

    console.print(results_table(results, f"{s.name} ({spec})", width=console.width))
    base = baselines_table(results, width=console.width)
    if base is not None:
        console.print(base)
    _print_notes(results)
    if out is not None:
        papers = {c.name: dict(c.paper) for c in s.cases if getattr(c, "paper", None)}
        try:
            path = write_results(results, out, str(spec), plots=not no_plots, overwrite=overwrite,
                                 merge=bool(case), case_order=s.case_names, papers=papers,
                                 reproduction=s.reproduction, title=s.name, csv_rate=csv_rate)
        except UserError as exc:
            _user_error(exc)
        console.print(f"wrote {path}/result.json, CSV, {'' if no_plots else 'plots and '}"
                      "summary.md", highlight=False)
        _print_replaced(path)
    elif not checked:
        console.print("no files written; use -o DIR to write result.json, CSV, plots and "
                      "summary.md", highlight=False)
    return results, s


@command(short_help="Solve a spec (or a folder of specs); table, result.json, CSV, PNG.")
def solve(
    spec: Annotated[Path, typer.Argument(metavar="SPEC", show_default=False, help="YAML problem spec, or a folder of specs.")],
    out: Annotated[Optional[Path], typer.Option("-o", "--out", metavar="DIR", help="Output folder; without it nothing is written.")] = None,
    case: Annotated[Optional[list[str]], typer.Option("--case", "-c", metavar="NAME", help="Only this case (repeat for more), merged into an earlier result in DIR.")] = None,
    planner: Annotated[Optional[str], typer.Option(metavar="NAME", help="Planner name (default: per kind; see optitraj list).")] = None,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Skip PNG plots.")] = False,
    time_limit: Annotated[Optional[float], typer.Option("--time-limit", callback=_positive, metavar="SECONDS", help="Wall-clock limit of each case's iterative solver (sets time_limit_s).")] = None,
    overwrite: Annotated[bool, typer.Option("--overwrite", help=OVERWRITE_HELP)] = False,
    csv_rate: Annotated[Optional[float], typer.Option("--csv-rate", callback=_positive, metavar="HZ", help=CSV_RATE_HELP)] = None,
) -> None:
    """Solve every case of SPEC, print a table, write result.json / CSV / PNG / summary.md.

    With a folder, every *.yaml in it is solved into DIR/<spec name>/ and DIR/summary.md
    indexes them (saying which specs this run wrote). DIR keeps every file optitraj did not
    write (README, "Output folders"). Exit 0 if every case is solved and certified, 1
    otherwise, 2 on bad input or an unusable DIR (found before solving).
    """
    from ..spec.bundled import resolve_spec

    spec = resolve_spec(spec)
    if planner is not None:
        from ..planners import load_planners

        PLANNERS = load_planners()

        if planner not in PLANNERS:
            _user_error(ValueError(f"--planner: unknown planner {planner!r} "
                                   f"(known: {', '.join(sorted(PLANNERS))})"))
    if spec.is_dir():
        from ..errors import UserError
        from ..report.writers import FolderIndex
        from ..spec.loader import load_spec

        files = sorted(spec.glob("*.yaml"))
        if not files:
            _user_error(ValueError(f"{spec}: no *.yaml specs in this folder"))
        bad = []
        for f in files:  # validate everything first: nothing is written if any spec is bad
            try:
                load_spec(f)
            except UserError as exc:
                bad.append(str(exc))
        if bad:
            _user_error(ValueError("\n".join(bad)))
        index = None
        if out is not None:  # every output folder is checked before the first solve
            index = FolderIndex(out, [f.stem for f in files], overwrite)
            try:
                index.check()
            except UserError as exc:
                _user_error(exc)
            for f in files:
                _check_out(out / f.stem, f, _select(f, case)[1], case, overwrite, no_plots)
            index.start()
        all_ok = True
        for f in files:
            results, s = _solve_one(f, None if out is None else out / f.stem, case, planner,
                                    no_plots, overwrite, checked=True, time_limit=time_limit,
                                    csv_rate=csv_rate)
            all_ok &= all(r.as_expected for r in results)
            if index is not None:
                index.done(f.stem, s.name, results)
        console.print(f"wrote {out}/summary.md" if out is not None else
                      "no files written; use -o DIR to write the results", highlight=False)
        raise typer.Exit(EXIT_OK if all_ok else EXIT_FAILED)
    results, _ = _solve_one(spec, out, case, planner, no_plots, overwrite, time_limit=time_limit,
                            csv_rate=csv_rate)
    raise typer.Exit(EXIT_OK if all(r.as_expected for r in results) else EXIT_FAILED)


@command(short_help="Many independent solves (a sweep over spec fields), local or Dask.")
def batch(
    spec: Annotated[Path, typer.Argument(metavar="SPEC", show_default=False, help="YAML problem spec.")],
    out: Annotated[Path, typer.Option("-o", "--out", metavar="DIR", help="Output folder (records/ streamed there).")],
    sweep: Annotated[Optional[list[str]], typer.Option("--sweep", "-s", metavar="FIELD=VALUES", help="A field inside each case and its values: start:stop:num, log:start:stop:num or a,b,c (e.g. jerk_weight=log:0.001:1:8, limits.velocity=0.5,1); repeat for a product.")] = None,
    case: Annotated[Optional[list[str]], typer.Option("--case", "-c", metavar="NAME", help="Only this case (repeat for more).")] = None,
    planner: Annotated[Optional[str], typer.Option(metavar="NAME", help="Planner name (default: per kind).")] = None,
    workers: Annotated[int, typer.Option("--workers", "-w", min=1, metavar="N", help="Local worker processes.")] = 1,
    scheduler: Annotated[Optional[str], typer.Option(metavar="ADDRESS", help="Dask scheduler address tcp://HOST:PORT.")] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Skip solves whose record exists.")] = False,
    overwrite: Annotated[bool, typer.Option("--overwrite", help=OVERWRITE_HELP)] = False,
) -> None:
    """Run many independent solves (a sweep over spec fields) locally or on Dask.

    Every task is validated before anything runs; each finished solve is written at once to
    DIR/records/<key>.json; DIR/batch.csv, batch.md (and batch.png for one swept field) at the
    end. Exit 3 if worker processes died more often than the pool restarts them: the records
    so far are kept and the printed command (with --resume) continues the batch.
    """
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from ..batch import BATCH_FILES, Sweep, build_tasks, resume_command, run_batch, write_summary
    from ..errors import UserError
    from ..execute import WorkersLost, make_executor
    from ..report.outdir import check_output_dir, claim

    try:
        sweeps = [Sweep.parse(x) for x in sweep or []]
        tasks = build_tasks(spec, sweeps, case, planner)
        check_output_dir(out, "batch", overwrite, BATCH_FILES)
    except UserError as exc:
        _user_error(exc)
    try:
        executor = make_executor(workers, scheduler)
    except (RuntimeError, OSError, TimeoutError) as exc:
        _user_error(ValueError(f"--scheduler: cannot connect ({exc})"))
    try:
        claim(out, "batch", overwrite, list(BATCH_FILES), {"spec": str(spec)})
    except UserError as exc:
        executor.close()
        _user_error(exc)
    counts = {"ok": 0, "bad": 0}
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=err_console) as progress:
        bar = progress.add_task(escape(f"{spec.stem} on {executor.name} ({getattr(executor, 'workers', 1)} workers)"),
                                total=len(tasks))

        def on_record(rec):
            counts["ok" if rec.get("certified") else "bad"] += 1
            progress.advance(bar)

        try:
            records = run_batch(tasks, out, executor, resume=resume, on_record=on_record)
        except WorkersLost as exc:
            records = None
            lost = exc
        except KeyboardInterrupt:
            records, lost = None, "interrupted (Ctrl-C)"
        finally:
            executor.close()
    if records is None:
        n = counts["ok"] + counts["bad"]
        err_console.print(f"error: batch stopped: {lost}. {n} of {len(tasks)} records are in "
                          f"{out}/records/; continue with:", highlight=False, markup=False,
                          soft_wrap=True)
        cmd = resume_command(spec, out, sweep, case, planner, workers, scheduler)
        err_console.print(f"  {cmd}", highlight=False, markup=False, soft_wrap=True)
        raise typer.Exit(EXIT_INTERRUPTED if isinstance(lost, str) else EXIT_WORKERS_LOST)
    write_summary(records, out, str(spec))
    console.print(f"{len(records)} solves: {counts['ok']} certified, {counts['bad']} not; "
                  f"wrote {out}/records/, batch.csv, batch.md", highlight=False)
    raise typer.Exit(EXIT_OK if counts["bad"] == 0 else EXIT_FAILED)


@command(short_help="Every method and baseline on the same problems; report.md, .html.")
def bench(
    suite: Annotated[Path, typer.Argument(metavar="SUITE", help="Suite YAML.")] = Path("benchmarks/suite.yaml"),
    out: Annotated[Path, typer.Option("-o", "--out", metavar="DIR", help="Output folder.")] = Path("results/bench"),
    quick: Annotated[bool, typer.Option("--quick", help="Small subset (README main job, CI).")] = False,
    workers: Annotated[int, typer.Option("--workers", "-w", min=1, metavar="N", help="Local worker processes.")] = 1,
    scheduler: Annotated[Optional[str], typer.Option(metavar="ADDRESS", help="Dask scheduler address tcp://HOST:PORT.")] = None,
    overwrite: Annotated[bool, typer.Option("--overwrite", help=OVERWRITE_HELP)] = False,
    doc: Annotated[Optional[Path], typer.Option("--doc", metavar="FILE", help="Also write the benchmarks page here (e.g. docs/benchmarks.md).")] = None,
) -> None:
    """Every applicable method on the same problems; results.csv, report.md, report.html."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from ..bench.doc import benchmarks_page, check_page_path, page_command, write_page
    from ..bench.run import run_suite, suite_problems
    from ..bench.suite import load_suite
    from ..bench.writer import BENCH_FILES, write_bench
    from ..errors import UserError
    from ..execute import make_executor
    from ..report.outdir import check_output_dir

    try:
        s = load_suite(suite)
        check_output_dir(out, "bench", overwrite, BENCH_FILES)
        if doc is not None:
            check_page_path(doc)
    except (UserError, FileNotFoundError) as exc:
        _user_error(exc)
    if quick:
        s = s.quick_version()
    root = Path.cwd()
    try:
        n_problems = len(suite_problems(s, root)[0])
    except (OSError, KeyError) as exc:
        _user_error(ValueError(f"{suite}: {exc}"))
    try:
        executor = make_executor(workers, scheduler)
    except (RuntimeError, OSError, TimeoutError) as exc:
        _user_error(ValueError(f"--scheduler: cannot connect ({exc})"))
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=err_console) as progress:
        bar = progress.add_task(escape(f"bench {s.name}{' --quick' if quick else ''}"), total=n_problems)
        try:
            records, notes = run_suite(s, root, executor, on_done=lambda _r: progress.advance(bar))
        finally:
            executor.close()
    try:
        path = write_bench(s, records, notes, out, quick, root, overwrite=overwrite)
    except UserError as exc:
        _user_error(exc)
    from ..bench.report import headline
    from ..report.console import headline_table

    console.print(headline_table(headline(records), len(records)))
    for n in notes:
        console.print(f"  {n}", highlight=False)
    console.print(f"wrote {path}/results.csv, report.md, report.html", highlight=False)
    if doc is not None:
        page = benchmarks_page(records, notes, page_command(suite, out, quick, doc), quick, root)
        console.print(f"wrote {write_page(doc, page)}", highlight=False)


@command(short_help="Check a spec; list every problem with its field path.")
def validate(spec: Annotated[Path, typer.Argument(metavar="SPEC", show_default=False, help="YAML problem spec.")]) -> None:
    """Check SPEC and list every problem with its field path; exit 2 if invalid."""
    from ..spec.bundled import resolve_spec

    spec = resolve_spec(spec)
    s = _load_warning(spec)
    console.print(Text(f"{spec}: valid — {len(s.cases)} case(s): {', '.join(s.case_names)}"),
                  highlight=False)
    for c in s.cases:  # a URDF robot: which limit comes from where (the result says it too)
        src = getattr(c, "limit_sources", lambda: None)()
        if src:
            where = ", ".join(f"{k} {v}" for k, v in src["limit_sources"].items())
            console.print(Text(f"  {c.name}: robot {src['robot']}, {len(src['joints'])} joints "
                               f"({', '.join(src['joints'])}); limits from: {where}"), highlight=False)


@command(short_help="Print the JSON Schema of spec files (editor completion).")
def schema(out: Annotated[Optional[Path], typer.Option("-o", "--out", metavar="FILE", help="Write to this file.")] = None) -> None:
    """Print the JSON Schema of spec files (for editor completion/validation)."""
    from ..spec.loader import json_schema

    text = json.dumps(json_schema(), indent=2)
    if out is None:
        sys.stdout.write(text + "\n")
    else:
        try:
            out.write_text(text + "\n")
        except OSError as exc:
            _user_error(ValueError(f"--out: cannot write {out} ({exc.strerror or exc})"))
        console.print(f"wrote {out}")


@command("list", short_help="List case kinds, planners and the bundled problem specs.")
def list_(problems: Annotated[Optional[Path], typer.Option(metavar="DIR", help="Folder of specs (default: ./problems if it exists, else the bundled specs).")] = None) -> None:
    """List case kinds, planners and the bundled problem specs."""
    from ..report.console import kinds_table, specs_table

    console.print(kinds_table(width=console.width))
    if problems is None:
        from ..spec.bundled import bundled_dir

        problems = Path("problems") if Path("problems").is_dir() else bundled_dir()
    if problems.is_dir():
        console.print(specs_table(problems, width=console.width))


@command(short_help="Check a trajectory from any tool against limits (CSV or JSON).")
def certify(
    traj: Annotated[Path, typer.Argument(metavar="TRAJECTORY", show_default=False, help="A CSV (t, q_<joint>.., optional qd_, qdd_, qddd_ columns; units in brackets, e.g. q_a[deg], qd_a[deg/s], else SI), or an optitraj <case>.trajectory.json (checked exactly).")],
    limits: Annotated[Path, typer.Option("--limits", "-l", metavar="FILE", help="Limits YAML: position, velocity, acceleration, jerk, and units (rad, deg, m, mm; default SI).")],
    json_out: Annotated[Optional[Path], typer.Option("--json", metavar="FILE", help="Also write the report as JSON.")] = None,
    robot: Annotated[Optional[str], typer.Option("--robot", metavar="NAME", help="Also check joint torque on this example-robot-data robot (panda, ur5, ...).")] = None,
    urdf: Annotated[Optional[Path], typer.Option("--urdf", metavar="FILE", help="Also check joint torque on the robot of this URDF file.")] = None,
) -> None:
    """Independent limit check of a trajectory made by any tool; exit 1 if a limit is exceeded.

    A CSV is checked over its samples (derivatives it lacks are estimated by finite
    differences); a .trajectory.json written by optitraj solve is checked exactly, over
    continuous time. Values and limits are printed in SI, and in deg or mm beside SI where
    the input used them. Exit 2 on unreadable input or an unknown or inconsistent unit.
    With --robot or --urdf, joint torque (Pinocchio's inverse dynamics) is checked on samples
    against the limits file's torque, else the URDF's efforts.
    """
    from ..certification import certify_report
    from ..errors import UserError

    if json_out is not None and (json_out.is_dir() or not json_out.parent.is_dir()):
        why = "it is a folder" if json_out.is_dir() else f"{json_out.parent} is not a folder"
        _user_error(ValueError(f"--json: cannot write {json_out} ({why})"))
    if robot is not None and urdf is not None:
        _user_error(ValueError("give --robot or --urdf, not both"))
    try:
        rep = certify_report(traj, limits, robot=robot, urdf=urdf)
    except UserError as exc:
        _user_error(exc)
    except ValueError as exc:  # e.g. derivatives estimated from the samples overflow
        _user_error(ValueError(f"{traj}: {exc}"))
    from ..report.console import certify_lines

    for item in certify_lines(traj, rep):
        console.print(item, highlight=False, soft_wrap=isinstance(item, Text))
    if json_out is not None:
        try:
            json_out.write_text(json.dumps(rep.to_dict(), indent=2))
        except OSError as exc:
            _user_error(ValueError(f"--json: cannot write {json_out} ({exc.strerror or exc})"))
    raise typer.Exit(EXIT_OK if rep.verification.certified else EXIT_FAILED)


def main() -> None:
    """Console-script entry point."""
    app(prog_name="optitraj")

