"""Mutation testing of the core and I/O modules: does the suite notice a changed behaviour?

Each mutant is ONE small change to one module (an operator swapped, a comparison flipped, a
constant changed, a return value replaced, a statement deleted), applied to a copy of the
repository; the tests aimed at that module run against it. A mutant is *killed* when they
fail (or time out), *survived* when they pass. The kill rate per module is reported.

Usage (not part of CI: minutes per module)::

    python scripts/mutation.py                      # every module, every mutant
    python scripts/mutation.py --sample 40          # a seeded random sample per module
    python scripts/mutation.py -m optitraj/verify.py --list   # show the mutants only

Why a small self-written mutator rather than mutmut/cosmic-ray: it needs no configuration of
the package layout, runs each module's mutants against an explicit list of test files (the
module -> tests map below) with a per-mutant timeout, and has no state outside a temp copy.
Mutants that unparse to the original source are dropped (no-ops); equivalent mutants that
are not syntactic no-ops remain and count as survivors (the rate is a lower bound).
Strings and docstrings are not mutated (messages are checked by the golden tests instead).
"""

from __future__ import annotations

import argparse
import ast
import copy
import hashlib
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# module -> the tests aimed at it (pytest arguments; "-k" expressions allowed)
TARGETS: dict[str, list[str]] = {
    "optitraj/verify.py": ["tests/test_verify.py", "tests/test_exact_certificate.py",
                           "tests/test_certify.py",
                           "tests/test_certify_files.py::test_finite_difference_note_names_only_checked_quantities"],
    "optitraj/certification.py": ["tests/test_certify.py", "tests/test_certify_files.py",
                                  "tests/test_cli.py", "tests/test_hostile_input.py",
                                  "tests/test_waypoints_min_time.py", "-k",
                                  "certif or ruckig or toppra"],
    "optitraj/trajectory.py": ["tests/test_trajectory.py", "tests/test_certify.py",
                               "tests/test_exact_certificate.py", "tests/test_units.py"],
    "optitraj/trajectory_io.py": ["tests/test_trajectory.py", "tests/test_certify.py",
                                  "tests/test_certify_files.py", "tests/test_hostile_input.py",
                                  "tests/test_units.py", "-k", "csv or certify or json or units"],
    # (the process-pool and Dask tests take ~40 s and exercise the executors, not batch.py)
    # (+ the output-safety test of run_batch's clean-up of a killed run's temp files)
    "optitraj/batch.py": ["tests/test_batch.py",
                          "tests/test_output_safety.py::test_batch_removes_only_temp_files_of_dead_runs",
                          "-k", "not dask and not killed and not local_pool"],
    "optitraj/report/writers.py": ["tests/test_cli.py", "tests/test_cli_paths.py",
                                   "tests/test_output_safety.py", "tests/test_user_messages.py",
                                   "-k", "not kill and not interrupt"],
    "optitraj/spec/loader.py": ["tests/test_spec_errors.py", "tests/test_spec_loader.py",
                                "tests/test_cli_paths.py", "tests/test_hostile_input.py",
                                "tests/test_cli.py", "-k", "not entry_point"],
    # the jerk law's LP-step re-solve: its own tests (Jacobians, agreement with the NLP re-solve)
    "optitraj/methods/path_timing/jerk_lp.py": ["tests/test_path_jerk_lp.py"],
    # the LP steps' compiled rows (session 9): checked against CasADi's function of the same rows
    "optitraj/methods/path_timing/jerk_lp_rows.py": ["tests/test_path_jerk_lp.py", "-k", "compiled_rows"],
}

_SWAP_BIN = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult,
             ast.FloorDiv: ast.Div, ast.Pow: ast.Mult, ast.Mod: ast.FloorDiv,
             ast.BitAnd: ast.BitOr, ast.BitOr: ast.BitAnd}
_SWAP_CMP = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt,
             ast.Eq: ast.NotEq, ast.NotEq: ast.Eq, ast.Is: ast.IsNot, ast.IsNot: ast.Is,
             ast.In: ast.NotIn, ast.NotIn: ast.In}


@dataclass(frozen=True)
class Mutant:
    module: str
    index: int      # the index-th mutation site of the module (stable for a given source)
    kind: str
    line: int
    source: str     # the whole mutated module


def _is_docstring(node: ast.AST, parent: ast.AST | None) -> bool:
    return (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
            and isinstance(node.value.value, str))


def _annotation_nodes(tree: ast.Module) -> set[int]:
    """ids of every node inside a type annotation (never evaluated: postponed annotations)."""
    roots = []
    for node in ast.walk(tree):
        if isinstance(node, ast.AnnAssign):
            roots.append(node.annotation)
        elif isinstance(node, ast.arg) and node.annotation is not None:
            roots.append(node.annotation)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.returns is not None:
            roots.append(node.returns)
    return {id(n) for r in roots for n in ast.walk(r)}


def _sites(tree: ast.Module) -> list[tuple[ast.AST, str, object]]:
    """Every (node, kind, replacement-maker) of the module, in a deterministic order."""
    out = []
    skip = _annotation_nodes(tree)
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.BinOp) and type(node.op) in _SWAP_BIN:
            out.append((node, f"binop {type(node.op).__name__}->{_SWAP_BIN[type(node.op)].__name__}",
                        lambda n: setattr(n, "op", _SWAP_BIN[type(n.op)]())))
        elif isinstance(node, ast.AugAssign) and type(node.op) in _SWAP_BIN:
            out.append((node, f"augassign {type(node.op).__name__}",
                        lambda n: setattr(n, "op", _SWAP_BIN[type(n.op)]())))
        elif isinstance(node, ast.Compare):
            for i, op in enumerate(node.ops):
                if type(op) in _SWAP_CMP:
                    def flip(n, i=i):
                        n.ops[i] = _SWAP_CMP[type(n.ops[i])]()
                    out.append((node, f"compare {type(op).__name__}->{_SWAP_CMP[type(op)].__name__}", flip))
        elif isinstance(node, ast.BoolOp):
            out.append((node, "boolop and<->or",
                        lambda n: setattr(n, "op", ast.Or() if isinstance(n.op, ast.And) else ast.And())))
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.Not, ast.USub)):
            out.append((node, f"drop {type(node.op).__name__}", "unwrap"))
        elif isinstance(node, ast.Constant) and not isinstance(node.value, (str, bytes)):
            v = node.value
            if isinstance(v, bool):
                out.append((node, f"constant {v}->{not v}", lambda n: setattr(n, "value", not n.value)))
            elif isinstance(v, int):
                out.append((node, f"constant {v}->{v + 1}", lambda n: setattr(n, "value", n.value + 1)))
            elif isinstance(v, float):
                new = 0.0 if v != 0 else 1.0
                out.append((node, f"constant {v!r}->{new!r}", lambda n, new=new: setattr(n, "value", new)))
            elif v is None:
                continue
        elif isinstance(node, ast.Return) and node.value is not None and not (
                isinstance(node.value, ast.Constant) and node.value.value is None):
            out.append((node, "return value -> None", lambda n: setattr(n, "value", ast.Constant(None))))
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef,
                             ast.For, ast.While, ast.If, ast.With, ast.Try)):
            for field in ("body", "orelse", "finalbody"):
                body = getattr(node, field, None) or []
                for j, st in enumerate(body):
                    if isinstance(st, (ast.Expr, ast.Assign, ast.AugAssign, ast.AnnAssign, ast.Raise,
                                       ast.Return, ast.Continue, ast.Break)) and not _is_docstring(st, node):
                        def delete(n, field=field, j=j):
                            getattr(n, field)[j] = ast.Pass()
                        out.append((node, f"delete statement (line {st.lineno})", delete))
    return out


def mutants(module: str) -> list[Mutant]:
    """All non-trivial mutants of ``module`` (relative path)."""
    text = (ROOT / module).read_text()
    base = ast.parse(text)
    original = ast.unparse(base)
    n_sites = len(_sites(base))
    out, seen = [], {original}
    for k in range(n_sites):
        tree = copy.deepcopy(base)
        parents = {c: p for p in ast.walk(tree) for c in ast.iter_child_nodes(p)}
        node, kind, fix = _sites(tree)[k]
        line = getattr(node, "lineno", 0)
        if fix == "unwrap":  # replace the UnaryOp by its operand in the parent
            parent = parents[node]
            for field, value in ast.iter_fields(parent):
                if value is node:
                    setattr(parent, field, node.operand)
                elif isinstance(value, list):
                    setattr(parent, field, [node.operand if v is node else v for v in value])
        else:
            fix(node)
        if "delete statement" in kind:
            line = int(kind.rsplit(" ", 1)[1].rstrip(")"))
        try:
            src = ast.unparse(ast.fix_missing_locations(tree))
            compile(src, module, "exec")
        except (SyntaxError, ValueError, TypeError):
            continue
        if src in seen:
            continue
        seen.add(src)
        out.append(Mutant(module, k, kind, line, src))
    return out


def _copy_repo(dst: Path) -> None:
    for name in ("optitraj", "tests", "problems", "benchmarks", "docs", "README.md", "pyproject.toml"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dst / name, ignore=shutil.ignore_patterns("__pycache__", ".hypothesis"))
        elif src.exists():
            shutil.copy2(src, dst / name)


_PRELOAD = ("numpy", "scipy.interpolate", "scipy.integrate", "scipy.optimize", "casadi", "cvxpy",
            "pydantic", "matplotlib.pyplot", "typer", "rich", "hypothesis", "yaml", "toppra",
            "ruckig", "pytest")


def _preload() -> None:
    """Import the heavy third-party packages once; each forked test run then starts warm.

    Why: on a loaded machine these imports take seconds, as long as the tests themselves. The
    project's own modules are NOT imported here, so every child imports the mutated copy.
    """
    import importlib

    for name in _PRELOAD:
        try:
            importlib.import_module(name)
        except Exception:  # noqa: BLE001 - an optional package simply is not preloaded
            pass


def _run_tests(work: Path, args: list[str], timeout: float, fork: bool = True) -> tuple[str, float]:
    t = time.perf_counter()
    pytest_args = ["-x", "-q", "-p", "no:cacheprovider", *args]
    env = {**os.environ, "PYTHONPATH": str(work), "PYTHONDONTWRITEBYTECODE": "1"}
    if not fork:
        try:
            r = subprocess.run([sys.executable, "-m", "pytest", *pytest_args], cwd=work, env=env,
                               timeout=timeout, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            code = r.returncode
        except subprocess.TimeoutExpired:
            return "killed (timeout)", time.perf_counter() - t
    else:
        pid = os.fork()
        if pid == 0:  # child: own process group (its own subprocesses die with it on timeout)
            code = 3
            try:
                os.setsid()
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, 1)
                os.dup2(devnull, 2)
                os.environ.update(env)
                os.chdir(work)
                sys.path.insert(0, str(work))
                import pytest

                code = int(pytest.main(pytest_args))
            finally:
                os._exit(code)
        deadline = time.monotonic() + timeout
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                code = os.waitstatus_to_exitcode(status)
                break
            if time.monotonic() > deadline:
                try:
                    os.killpg(pid, 9)
                except ProcessLookupError:
                    pass
                os.waitpid(pid, 0)
                return "killed (timeout)", time.perf_counter() - t
            time.sleep(0.05)
    if code == 0:
        return "survived", time.perf_counter() - t
    return ("killed" if code == 1 else f"killed (exit {code})"), time.perf_counter() - t


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-m", "--module", action="append", help="only these modules (repeatable)")
    ap.add_argument("--sample", type=int, default=0, help="random mutants per module (0 = all)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timeout-factor", type=float, default=3.0,
                    help="per-mutant timeout = factor x the unmutated run + 20 s")
    ap.add_argument("--list", action="store_true", help="list the mutants, run nothing")
    ap.add_argument("--no-fork", action="store_true",
                    help="a fresh interpreter per mutant (slower; default forks a preloaded one)")
    ap.add_argument("--json", type=Path, default=ROOT / "results" / "mutation" / "mutation.json")
    ap.add_argument("--rerun", type=Path, metavar="JSON",
                    help="re-run only the survivors of an earlier run (same module sources), "
                         "e.g. after adding tests; the other verdicts are kept")
    args = ap.parse_args(argv)
    previous = json.loads(args.rerun.read_text()) if args.rerun else {}
    modules = args.module or (list(previous) if previous else list(TARGETS))
    fork = hasattr(os, "fork") and not args.no_fork
    if fork and not args.list:
        _preload()
    summary: dict[str, dict] = {}
    with tempfile.TemporaryDirectory(prefix="optitraj-mutation-") as tmp:
        work = Path(tmp)
        _copy_repo(work)
        for mod in modules:
            all_m = mutants(mod)
            chosen = all_m
            digest = hashlib.sha1((ROOT / mod).read_bytes()).hexdigest()
            prev = previous.get(mod)
            if prev is not None:
                if prev.get("sha1") not in (None, digest):
                    print(f"{mod}: changed since the earlier run; --rerun skipped it", flush=True)
                    continue
                again = {r["index"] for r in prev["survivors"]}
                chosen = [m for m in all_m if m.index in again]
            elif args.sample and len(all_m) > args.sample:
                chosen = sorted(random.Random(f"{args.seed}:{mod}").sample(all_m, args.sample),
                                key=lambda m: m.index)
            if args.list:
                for m in chosen:
                    print(f"{mod}:{m.line}: {m.kind}")
                print(f"{mod}: {len(chosen)} of {len(all_m)} mutants")
                continue
            target = work / mod
            original = target.read_text()
            # the unmutated module as unparsed (comments dropped) must pass: else no verdicts
            target.write_text(ast.unparse(ast.parse(original)))
            outcome, base_s = _run_tests(work, TARGETS[mod], timeout=1800, fork=fork)
            if outcome != "survived":
                target.write_text(original)
                print(f"{mod}: the unmutated tests FAIL ({outcome}); skipped", flush=True)
                summary[mod] = {"error": "tests fail on the unmutated module"}
                continue
            timeout = args.timeout_factor * base_s + 20.0
            results = []
            print(f"{mod}: {len(chosen)} of {len(all_m)} mutants, tests {base_s:.1f} s "
                  f"unmutated, timeout {timeout:.0f} s", flush=True)
            try:
                for i, m in enumerate(chosen, 1):
                    target.write_text(m.source)
                    outcome, dt = _run_tests(work, TARGETS[mod], timeout, fork=fork)
                    results.append({"line": m.line, "kind": m.kind, "index": m.index,
                                    "outcome": outcome, "seconds": round(dt, 1)})
                    mark = "." if outcome.startswith("killed") else "S"
                    print(f"  [{i}/{len(chosen)}] {mark} line {m.line}: {m.kind} ({dt:.0f} s)", flush=True)
            finally:
                target.write_text(original)
            if prev is not None:  # keep the earlier verdicts of the mutants not re-run
                redone = {r["index"] for r in results}
                results = sorted([r for r in prev["results"] if r["index"] not in redone] + results,
                                 key=lambda r: r["index"])
            killed = sum(r["outcome"].startswith("killed") for r in results)
            summary[mod] = {"mutants": len(results), "of": len(all_m), "killed": killed,
                            "kill_rate": killed / len(results) if results else None,
                            "sha1": digest, "seed": args.seed, "sample": args.sample,
                            "survivors": [r for r in results if r["outcome"] == "survived"],
                            "results": results}
    if args.list:
        return 0
    print("\nmodule                          killed / sampled (of all)   kill rate")
    for mod, s in summary.items():
        if "error" in s:
            print(f"{mod:32s} {s['error']}")
            continue
        rate = "–" if s["kill_rate"] is None else f"{100 * s['kill_rate']:.0f} %"
        print(f"{mod:32s} {s['killed']:4d} / {s['mutants']:4d} ({s['of']:4d})        {rate}")
        for r in s["survivors"]:
            print(f"    survived: line {r['line']}: {r['kind']}")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(summary, indent=1))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
