"""What every command shares: the app, its consoles and exit codes, input loading that turns
user errors into exit 2, and the help texts used by several commands."""

from __future__ import annotations

from functools import partial
from pathlib import Path

import typer
from rich.console import Console
from rich.text import Text
from typer.core import TyperCommand


class _Command(TyperCommand):
    """A command whose usage line names its arguments plainly (``SPEC``, not ``{spec}``)."""

    def collect_usage_pieces(self, ctx) -> list[str]:
        return [p[1:-1] if p.startswith("{") and p.endswith("}") else p
                for p in super().collect_usage_pieces(ctx)]


# Why plain click help (rich_markup_mode=None): rich markup reads help text as markup (``:a:``
# became an emoji, ``[s]`` vanished) and its panels show a type on every flag; click's
# formatter reflows each paragraph to the terminal width (COLUMNS), up to 120 columns.
app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  rich_markup_mode=None, context_settings={"max_content_width": 120},
                  help="optitraj: trajectory optimization from the literature, verified exactly.")
command = partial(app.command, cls=_Command)
# markup/emoji off: user text (spec and case names, values, CSV columns, paths) is printed
# literally, never read as console markup; styles are given as Text objects instead. Widths
# are set per command (report.console.output_width: the terminal's, else COLUMNS, else 160).
console = Console(markup=False, emoji=False)
err_console = Console(stderr=True, markup=False, emoji=False)

EXIT_OK, EXIT_FAILED, EXIT_INVALID, EXIT_WORKERS_LOST = 0, 1, 2, 3
EXIT_INTERRUPTED = 130  # the shell's convention for a command ended by SIGINT


def _user_error(exc: Exception) -> None:
    err_console.print(Text.assemble(("error:", "bold red"), " ", str(exc)), highlight=False,
                      soft_wrap=True)
    raise typer.Exit(EXIT_INVALID)


def _print_notes(results) -> None:
    from ..report.console import notes

    for line in notes(results):
        console.print(line, highlight=False)


def _load_warning(spec: Path):
    """load_spec, printing each SpecWarning (a likely mistake in a valid spec) on stderr."""
    import warnings

    from ..errors import SpecWarning, UserError
    from ..spec.loader import load_spec

    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always", SpecWarning)
        try:
            s = load_spec(spec)
        except UserError as exc:
            _user_error(exc)
    for w in seen:
        if issubclass(w.category, SpecWarning):
            err_console.print(Text.assemble(("warning:", "bold yellow"), " ", str(w.message)),
                              highlight=False, soft_wrap=True)
    return s


def _select(spec: Path, case):
    """Load SPEC and pick the --case cases; typer.Exit(2) on bad input."""
    s = _load_warning(spec)
    if case:
        unknown = [c for c in case if c not in s.case_names]
        if unknown:
            _user_error(ValueError(f"--case: no case named {', '.join(unknown)} in {spec} "
                                   f"(cases: {', '.join(s.case_names)})"))
        return s, [c for c in s.cases if c.name in case]
    return s, list(s.cases)


def _check_out(out: Path, spec: Path, cases, case, overwrite: bool, no_plots: bool) -> None:
    """Before solving: OUT can take this result (typer.Exit(2) with one line otherwise)."""
    from ..errors import UserError
    from ..report.writers import check_solve_output

    try:
        check_solve_output(out, spec, [c.name for c in cases], merge=bool(case),
                           overwrite=overwrite, plots=not no_plots)
    except UserError as exc:
        _user_error(exc)


def _print_replaced(out: Path) -> None:
    """List the user's files that --overwrite replaced (none without it: that is refused)."""
    from ..report.outdir import replaced_files

    replaced = replaced_files(out)
    if replaced:
        console.print(Text(f"replaced {len(replaced)} file(s) optitraj had not written: "
                           f"{', '.join(replaced)}"), highlight=False, soft_wrap=True)


def _positive(value: float | None) -> float | None:
    if value is not None and not value > 0:
        raise typer.BadParameter(f"must be > 0, got {value:g}")
    return value


CSV_RATE_HELP = ("Sample each CSV uniformly at HZ (a rate a controller can play). Default: "
                 "1000 uniform steps plus every breakpoint, so some steps are shorter.")
OVERWRITE_HELP = ("Write into a non-empty folder optitraj did not write: its same-named files "
                  "are replaced, no other file is touched.")
