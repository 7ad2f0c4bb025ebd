"""Fuzz the spec reader with mutants of the bundled specs; count every kind of outcome.

Usage: ``.venv/bin/python benchmarks/fuzz_specs.py [N] [--seed S] [--timeout SEC] [--cli-every K]``

Each mutant starts from one of ``problems/*.yaml`` and gets 1-3 mutations, either of its
YAML text (lines deleted, duplicated, swapped or truncated; numbers replaced by huge, NaN,
negative or 310-digit values; values replaced by console markup, odd unicode, bad tags or
deep nesting; alias bombs and recursive aliases; latin-1 / UTF-16 / binary bytes) or of its
parsed tree (keys deleted or misspelt, values of the wrong type, lists resized, self-references).
Text mutants go through ``load_spec`` (a real file), tree mutants through ``parse_spec``.

Outcomes: ``valid`` (a Spec), ``rejected`` (the project's own UserError/SpecError), ``crash``
(any other exception) and ``hang`` (more than ``--timeout`` seconds, by SIGALRM). Every
``--cli-every``-th mutant also runs ``optitraj validate`` in-process and must exit 0 or 2 with
no traceback (a failure there counts as a crash). The process runs under a 3 GB address-space
limit (``--max-memory-gb``), so a memory blow-up surfaces as a MemoryError (a crash), not as a stalled machine.
The target is 0 crashes and 0 hangs. Crashing mutants are saved under ``--keep DIR``.

``--solve`` also solves every mutant that validates (its changed cases, the cheap kinds first,
``--solve-budget`` seconds per mutant, in a worker process; see ``fuzz_solve.py``) and counts
certified / user-level status / internal message / leaked warning / crash / hang; a fraction
``--numbers`` of the mutants then are near-degenerate numbers (close times, near-repeated
waypoints, values scaled by 10^+-k) that the numeric contract must catch or the planners solve.
Target: 0 of each failure. E.g. ``nice -n 19 .venv/bin/python benchmarks/fuzz_specs.py 3000 --solve``.
"""

from __future__ import annotations

import argparse
import copy
import random
import signal
import sys
import tempfile
import time
import traceback
from collections import Counter
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
import fuzz_solve  # noqa: E402, F401 - the tests reach the solving mode through this module
from fuzz_solve import FAILURES, SolveRunner, mutate_numbers, report  # noqa: E402

SPECS = sorted((ROOT / "problems").glob("*.yaml"))

HOSTILE_NUMBERS = ["1e400", "-1e400", ".nan", ".inf", "-.inf", "9" * 310, "-" + "9" * 310,
                   "1e308", "-1e308", "1e-320", "0", "-0", "-1", "0.0", "0x1F", "1_000",
                   "'1.0'", "1e-300", "5e-324", "123456789012345678901234567890", "~", "true"]
HOSTILE_STRINGS = ["'[/x]'", "'[bold]x'", "'[red]q[/red]'", "':smile:'", "'\\u202e'",
                   '"\\ud800"', '"\\x85"', "'é'", "'\U0001f600'", "''", "' '", "'a' ",
                   "'x" + "y" * 500 + "'", '"\\0"', "'\\t'", "'%s%n'", "'{0}'", "'q_[b]'"]
BAD_TAGS = ["!!int 1.5", "!!float abc", "!!bool maybe", "!!timestamp x", "!!binary ###",
            "!!python/object:os.system x", "!foo 1", "!!set {a, b}", "!!omap [a: 1]",
            "!!int " + "9" * 5000, "!!str [1]", "!!map [1]", "!!seq {a: 1}", "!!null x"]
ODD_CHARS = ["\t", "\u00a0", "\u2028", "\ufeff", "\x07", "\x85", "é", "\U0001f600", "[", "]",
             "{", "}", "&", "*", "!", "|", ">", "%", "@", "`", "'", '"', ":", "- ", "? ", "#",
             "\\", "<<: *x\n"]


def _bomb(rng: random.Random) -> str:
    width, levels = rng.randint(2, 10), rng.randint(3, 9)
    out = f"b0: &b0 [{', '.join(['x'] * width)}]\n"
    for i in range(1, levels):
        out += f"b{i}: &b{i} [{', '.join([f'*b{i - 1}'] * width)}]\n"
    return out + f"cases: [*b{levels - 1}]\n"


def _merge_bomb(rng: random.Random) -> str:
    width, levels = rng.randint(2, 10), rng.randint(3, 9)
    out = "m0: &m0 {a: 1, b: 2}\n"
    for i in range(1, levels):
        out += f"m{i}: &m{i} {{<<: [{', '.join([f'*m{i - 1}'] * width)}]}}\n"
    return out + f"cases: [*m{levels - 1}]\n"


def _value_span(line: str) -> tuple[int, int] | None:
    """Start/end of the value after ``key:`` or ``- `` on a YAML line, if any."""
    i = line.find(": ")
    if i >= 0 and not line.lstrip().startswith("#"):
        return i + 2, len(line)
    s = line.lstrip()
    if s.startswith("- "):
        j = len(line) - len(s) + 2
        return j, len(line)
    return None


def mutate_text(text: str, rng: random.Random) -> bytes:
    """1-3 random text mutations of a YAML spec; returns the file's bytes."""
    lines = text.split("\n")
    for _ in range(rng.randint(1, 3)):
        op = rng.randrange(14)
        k = rng.randrange(len(lines)) if lines else 0
        if op == 0 and lines:
            del lines[k]
        elif op == 1 and lines:
            lines.insert(k, lines[rng.randrange(len(lines))])
        elif op == 2 and len(lines) > 1:
            j = rng.randrange(len(lines))
            lines[k], lines[j] = lines[j], lines[k]
        elif op in (3, 4):  # a number -> a hostile number
            cand = [i for i, ln in enumerate(lines) if any(c.isdigit() for c in ln)]
            if cand:
                i = rng.choice(cand)
                ln = lines[i]
                digits = [m for m in range(len(ln)) if ln[m].isdigit() and (m == 0 or not ln[m - 1].isalnum())]
                if digits:
                    s = rng.choice(digits)
                    e = s
                    while e < len(ln) and (ln[e].isalnum() or ln[e] in ".-+"):
                        e += 1
                    lines[i] = ln[:s] + rng.choice(HOSTILE_NUMBERS) + ln[e:]
        elif op in (5, 6):  # a value -> hostile string, bad tag, or wrapped in deep nesting
            span = _value_span(lines[k]) if lines else None
            if span:
                s, e = span
                v = lines[k][s:e]
                r = rng.random()
                if r < 0.4:
                    v = rng.choice(HOSTILE_STRINGS)
                elif r < 0.7:
                    v = rng.choice(BAD_TAGS)
                else:
                    n = rng.choice([2, 10, 63, 64, 65, 100, 300, 1000])
                    v = "[" * n + v + "]" * n
                lines[k] = lines[k][:s] + v
        elif op == 7:
            c = rng.choice(ODD_CHARS)
            if lines:
                p = rng.randint(0, len(lines[k]))
                lines[k] = lines[k][:p] + c + lines[k][p:]
        elif op == 8:  # alias tricks
            r = rng.random()
            if r < 0.3:
                lines.append(_bomb(rng))
            elif r < 0.5:
                lines.append(_merge_bomb(rng))
            elif r < 0.7:
                lines = [ln for ln in lines if not ln.startswith("cases:")] + ["cases: &c [*c]"]
            elif r < 0.85:
                lines.append("x: &a {b: *a}")
            else:
                lines.insert(k, "  <<: *undefined")
        elif op == 9:  # indentation
            if lines:
                lines[k] = rng.choice(["", " ", "  ", "\t", "    "]) + lines[k].lstrip()
        elif op == 10:  # truncate
            cut = rng.randint(0, len("\n".join(lines)))
            lines = "\n".join(lines)[:cut].split("\n")
        elif op == 11:  # rename a key
            span = _value_span(lines[k]) if lines else None
            if span and ":" in lines[k]:
                i = lines[k].index(":")
                key = lines[k][:i]
                lines[k] = key + rng.choice(["x", "_", "[0]", " [/x]", "s"]) + lines[k][i:]
        elif op == 12:  # deep nesting of mappings
            n = rng.choice([30, 70, 200, 500])
            lines.append("deep:\n" + "".join(" " * (i + 1) + "a:\n" for i in range(n)) + " " * (n + 1) + "1")
        elif op == 13:  # a multi-document or empty file
            lines = rng.choice([lines + ["---", "name: second"], [""], ["---"], ["[]"], ["null"]])
    out = "\n".join(lines)
    r = rng.random()
    if r < 0.03:
        return out.encode("latin-1", "replace")
    if r < 0.05:
        return out.encode("utf-16")
    if r < 0.06:
        return out.encode("utf-8", "surrogatepass")[: rng.randint(0, 200)] + bytes(rng.randrange(256) for _ in range(50))
    if r < 0.08:
        return b"\xef\xbb\xbf" + out.encode("utf-8", "surrogatepass")
    return out.encode("utf-8", "surrogatepass")


def _paths(obj: Any, path: tuple = (), seen: set | None = None) -> list[tuple]:
    """Paths of the tree, at most 12 levels deep, each container once (mutants may be cyclic)."""
    seen = set() if seen is None else seen
    out = [path]
    if len(path) >= 12 or id(obj) in seen:
        return out
    if isinstance(obj, (dict, list)):
        seen.add(id(obj))
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += _paths(v, path + (k,), seen)
    elif isinstance(obj, list):
        for i, v in enumerate(obj[:50]):
            out += _paths(v, path + (i,), seen)
    return out


def _hostile_value(rng: random.Random, old: Any) -> Any:
    choices: list[Any] = [None, True, False, "str", "", [], {}, [[]], [None], 10 ** 310, -(10 ** 310),
                          float("nan"), float("inf"), -1, 0, 1e308, -1e308, 5e-324, 2 ** 63,
                          "[/x]", "[bold]", "\ud800", "\u202e", "x" * 10_000, {1: 2}, {None: 1},
                          [1.0] * 1000, {"a": {"b": {"c": 1}}}, 1.5, "1.0", b"bytes", (1, 2),
                          {1, 2}, 3 + 4j]
    deep: Any = 0
    for _ in range(rng.choice([5, 70, 500])):
        deep = [deep]
    choices.append(deep)
    if isinstance(old, list) and old:
        choices += [old[:-1], old + old[-1:], old[::-1], [old], old[0]]
    if isinstance(old, (int, float)) and not isinstance(old, bool):
        big = old * 10 ** 6 if isinstance(old, int) else old * 1e6  # an int may be past the float range
        choices += [-old, big, [old], str(old)[:400], int(old) if old == old and abs(old) < 1e300 else 0]
    return rng.choice(choices)


def mutate_tree(data: Any, rng: random.Random) -> Any:
    """1-3 random mutations of a parsed spec (a deep copy)."""
    data = copy.deepcopy(data)
    for _ in range(rng.randint(1, 3)):
        paths = _paths(data)
        path = rng.choice(paths)
        if not path:
            continue
        parent = data
        for p in path[:-1]:
            parent = parent[p]
        last = path[-1]
        op = rng.randrange(6)
        if op == 0:
            del parent[last]
        elif op in (1, 2):
            parent[last] = _hostile_value(rng, parent[last])
        elif op == 3 and isinstance(parent, dict):  # misspelt / unknown key
            parent[str(last) + rng.choice(["x", "_", "[0]", "[/x]"])] = parent.pop(last)
        elif op == 4:  # self-reference (a cycle)
            if isinstance(parent[last], (list, dict)):
                node = parent[last]
                if isinstance(node, list):
                    node.append(node)
                else:
                    node["self"] = node
        else:  # a value shared by many keys (aliases, as YAML would give)
            parent[last] = [parent[last]] * rng.choice([2, 100, 10_000])
    return data


class _Hang(Exception):
    pass


def _alarm(_sig, _frm):
    raise _Hang()


def _render(obj: Any) -> None:
    """Print with the CLI's console (captured); the text must encode as UTF-8."""
    from optitraj.cli import console

    with console.capture() as cap:
        console.print(obj)
    cap.get().encode("utf-8")


def run_one(kind: str, payload: Any, tmp: Path, index: int) -> tuple[str, str]:
    """Outcome of one mutant: ('valid'|'rejected'|'crash', detail)."""
    from optitraj.errors import UserError
    from optitraj.report.console import results_table
    from optitraj.spec import load_spec, parse_spec

    spec = message = None
    try:
        if kind == "text":
            f = tmp / f"m{index % 8}.yaml"
            f.write_bytes(payload)
            spec = load_spec(f)
        else:
            spec = parse_spec(payload, source="<mutant>")
        outcome = "valid"
    except UserError as exc:
        outcome, message = "rejected", str(exc)
    except _Hang:
        raise
    except BaseException as exc:  # noqa: BLE001 - the point is to catch everything
        return "crash", "".join(traceback.format_exception(exc))[-2000:]
    try:  # what the CLI would print must be printable (no markup, valid UTF-8)
        if spec is not None:
            _render(results_table([], f"{spec.name} ({spec.source})"))
            _render(", ".join(spec.case_names))
        else:
            _render(message)
    except _Hang:
        raise
    except BaseException as exc:  # noqa: BLE001
        return "crash", "printing: " + "".join(traceback.format_exception(exc))[-2000:]
    return outcome, ""


def run_cli(payload: bytes, tmp: Path) -> str:
    """'' if ``optitraj validate`` behaves (exit 0/2, no traceback), else what went wrong."""
    from typer.testing import CliRunner

    from optitraj.cli import app

    f = tmp / "cli.yaml"
    f.write_bytes(payload)
    r = CliRunner().invoke(app, ["validate", str(f)])
    if r.exit_code not in (0, 2) or "Traceback" in r.output or (
            r.exception is not None and not isinstance(r.exception, SystemExit)):
        return f"exit {r.exit_code}: {r.output[-1500:]} {r.exception!r}"
    return ""


def make_mutant(rng: random.Random, texts: dict[Path, str], trees: dict[Path, Any],
                numbers: float = 0.0) -> tuple[str, Any, Path]:
    """(kind, payload, source spec): a text or tree mutant, or with probability ``numbers`` a
    near-degenerate number mutant (``fuzz_solve.mutate_numbers``, a tree)."""
    src = rng.choice(SPECS)
    if numbers and rng.random() < numbers:
        return "tree", mutate_numbers(trees[src], rng), src
    if rng.random() < 0.6:
        return "text", mutate_text(texts[src], rng), src
    return "tree", mutate_tree(trees[src], rng), src


def _solve_valid(runner, kind: str, payload: Any, src: Path, counts: Counter,
                 failures: list[str], index: int) -> None:
    """Solve a valid mutant's changed cases (``--solve``) and count their outcomes."""
    results = runner.run(kind, payload, str(src))
    solved = [r for r in results if r[1] not in ("skipped", "retired")]
    counts["solve_mutants"] += bool(solved)
    for name, outcome, detail, captured in results:
        if outcome == "retired":  # (the worker was replaced: not a case)
            counts["solve_retired"] += 1
            continue
        counts["solve_cases"] += 1
        counts["solve_" + outcome] += 1
        counts["solve_captured"] += captured
        if outcome in FAILURES:
            line = f"--- mutant {index} ({kind}, {src.name}), case {name}: {outcome}: {detail}"
            failures.append(line)
            print(line, file=sys.stderr, flush=True)  # (as found: a long run may be cut short)




def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int, nargs="?", default=1000, help="number of mutants")
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--timeout", type=float, default=10.0, help="seconds per mutant (a hang)")
    ap.add_argument("--cli-every", type=int, default=10, help="also run the CLI on every k-th text mutant")
    ap.add_argument("--keep", type=Path, default=None, help="save crashing mutants here")
    ap.add_argument("--max-memory-gb", type=float, default=3.0,
                    help="address-space limit of this process (0: none)")
    ap.add_argument("--solve", action="store_true",
                    help="also solve the changed cases of every mutant that validates")
    ap.add_argument("--solve-budget", type=float, default=20.0,
                    help="seconds of solving per mutant (--solve)")
    ap.add_argument("--numbers", type=float, default=0.5,
                    help="with --solve: fraction of near-degenerate number mutants")
    args = ap.parse_args(argv)

    import resource

    import yaml

    from optitraj.spec.loader import _ensure_registered

    if args.max_memory_gb > 0:
        lim = int(args.max_memory_gb * 1024 ** 3)
        resource.setrlimit(resource.RLIMIT_AS, (lim, resource.getrlimit(resource.RLIMIT_AS)[1]))
    _ensure_registered()
    runner = None
    if args.solve:
        runner = SolveRunner([str(p) for p in SPECS], args.solve_budget)
    texts = {p: p.read_text() for p in SPECS}
    trees = {p: yaml.safe_load(t) for p, t in texts.items()}
    rng = random.Random(args.seed)
    counts: Counter[str] = Counter()
    crashes: list[str] = []
    old_handler = signal.signal(signal.SIGALRM, _alarm)
    t0 = time.perf_counter()
    slowest = (0.0, -1)
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        for i in range(args.n):
            kind, payload, src = make_mutant(rng, texts, trees, args.numbers if args.solve else 0.0)
            t1 = time.perf_counter()
            signal.setitimer(signal.ITIMER_REAL, args.timeout)
            try:
                outcome, detail = run_one(kind, payload, tmp, i)
                if kind == "text" and args.cli_every and i % args.cli_every == 0:
                    problem = run_cli(payload, tmp)
                    if problem:
                        outcome, detail = "crash", "CLI: " + problem
            except _Hang:
                outcome, detail = "hang", f"more than {args.timeout} s"
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
            if runner is not None and outcome == "valid":
                _solve_valid(runner, kind, payload, src, counts, crashes, i)
            dt = time.perf_counter() - t1
            slowest = max(slowest, (dt, i))
            counts[outcome] += 1
            counts[kind] += 1
            if outcome in ("crash", "hang"):
                crashes.append(f"--- mutant {i} ({kind}): {detail}")
                if args.keep is not None:
                    args.keep.mkdir(parents=True, exist_ok=True)
                    ext = "yaml" if kind == "text" else "txt"
                    data = payload if kind == "text" else repr(payload)[:100_000].encode("utf-8", "replace")
                    (args.keep / f"mutant_{i}.{ext}").write_bytes(data)
            if (i + 1) % (100 if args.solve else 1000) == 0:
                print(f"  {i + 1} mutants, {time.perf_counter() - t0:.0f} s: {dict(counts)}",
                      file=sys.stderr, flush=True)
    signal.signal(signal.SIGALRM, old_handler)
    if runner is not None:
        runner.stop()
    total = time.perf_counter() - t0
    for c in crashes[:20]:
        print(c)
    print(f"mutants {args.n} (text {counts['text']}, tree {counts['tree']}; seed {args.seed}): "
          f"valid {counts['valid']}, clean rejections {counts['rejected']}, crashes {counts['crash']}, "
          f"hangs {counts['hang']} (timeout {args.timeout} s); {total:.0f} s total, "
          f"{1000 * total / max(args.n, 1):.1f} ms per mutant, slowest {slowest[0]:.2f} s (mutant {slowest[1]})")
    if runner is not None:
        print(report(counts, counts["valid"], counts["solve_mutants"], total))
        return 1 if counts["crash"] or counts["hang"] or any(counts["solve_" + f] for f in FAILURES) else 0
    return 1 if counts["crash"] or counts["hang"] else 0


if __name__ == "__main__":
    sys.exit(main())
