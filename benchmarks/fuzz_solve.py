"""The solving mode of ``benchmarks/fuzz_specs.py --solve``: mutants that validate are solved.

A mutant that validates is solved case by case: only the cases that differ from the bundled
spec it came from (the others are the bundled cases, solved by the test suite), the cheap
kinds first (:data:`KIND_COST`), within one time budget per mutant (IPOPT-based cases get the
rest of it as ``time_limit_s``). The solving runs in a worker process, so that a solve stuck
in compiled code is a ``hang`` (the worker is killed and restarted), not a stalled fuzz.

Each solved case ends in one outcome:

- ``certified``: the planner's answer, certified;
- ``status``: a status with a user-level message (infeasible, invalid, not certified, ...);
- ``internal_message``: a message naming a variable of the code (:data:`INTERNAL_TOKENS`);
- ``leaked_warning``: a Python warning escaping ``solve`` or any text printed to stdout or
  stderr (CasADi's C++ warnings included: file descriptors 1 and 2 are captured);
- ``crash``: an exception escaping ``solve``; ``hang``: the worker did not answer in time.

``retired`` counts the mutants after which the worker was replaced (:func:`retire_reason`:
a solve abandoned by its guard, or half its address space used). Not a failure: the case got
its answer in time; what outlives it goes with the old worker.

``captured_warning`` counts the results whose message records numerical warnings (not a
failure: they were caught and reported in the message, as the issue asks).
"""

from __future__ import annotations

import copy
import os
import random
import sys
import tempfile
import time
import traceback
import warnings
from contextlib import contextmanager
from pathlib import Path
from typing import Any

#: rough cost of solving one case of a kind (0 cheapest): cheap kinds are solved first
KIND_COST = {"waypoints": 0, "fixed_time_p2p": 0, "sync_min_time": 0, "multipoint_stop": 0,
             "overshoot_sweep": 1, "min_time_p2p": 1, "path_min_time": 1, "bezier_replan": 1,
             "waypoints_min_time": 1, "multipoint_no_stop": 2, "door_bspline": 2,
             "compliance_sim": 2, "cartesian": 3, "tracking": 3, "mixing_control": 4}
#: words of the code, never of a user's spec: a message holding one leaked from inside
INTERNAL_TOKENS = ("coeffs", "breaks", "ndarray", "Traceback", "internal error", "dtype",
                   "NoneType", "has no attribute", "out of bounds", "float64", "numpy",
                   "not subscriptable", "unsupported operand", "object is not", "Error:")
FAILURES = ("crash", "hang", "internal_message", "leaked_warning")


def mutate_numbers(data: Any, rng: random.Random) -> Any:
    """1-2 near-degenerate number mutations of a parsed spec (a deep copy).

    A number in a list becomes its neighbour nudged by a tiny relative or absolute step (close
    times, near-repeated waypoints), or any number is scaled by 10^(+-k) (durations, limits and
    distances far from the case's scale).
    """
    data = copy.deepcopy(data)
    for _ in range(rng.randint(1, 2)):
        leaves = [p for p in _number_paths(data)]
        if not leaves:
            break
        path = rng.choice(leaves)
        parent = data
        for p in path[:-1]:
            parent = parent[p]
        last, old = path[-1], parent[path[-1]]
        if isinstance(parent, list) and isinstance(last, int) and last > 0 \
                and _is_number(parent[last - 1]) and rng.random() < 0.5:
            base = float(parent[last - 1])
            step = 10.0 ** -rng.choice([3, 6, 7, 9, 12, 15, 16])
            parent[last] = base * (1 + step) if base and rng.random() < 0.5 else base + step
        else:
            parent[last] = float(old) * 10.0 ** rng.choice([-300, -100, -12, -7, -6, -3, 3, 6,
                                                            7, 12, 100, 300])
    return data


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _number_paths(obj: Any, path: tuple = ()) -> list[tuple]:
    if _is_number(obj):
        return [path]
    items = obj.items() if isinstance(obj, dict) else enumerate(obj) if isinstance(obj, list) else ()
    return [q for k, v in items for q in _number_paths(v, path + (k,))]


@contextmanager
def captured_output():
    """Redirect file descriptors 1 and 2 (C++ and Python output) to a temporary file."""
    f = tempfile.TemporaryFile()
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    os.dup2(f.fileno(), 1)
    os.dup2(f.fileno(), 2)
    try:
        yield f
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])
        f.seek(0)


def solve_one(case: Any, budget: float) -> tuple[str, str, bool]:
    """(outcome, detail, whether numerical warnings were captured) of solving one case."""
    import optitraj as ot

    fields = type(case).model_fields
    if "time_limit_s" in fields and (case.time_limit_s is None or case.time_limit_s > budget):
        case = case.model_copy(update={"time_limit_s": max(budget, 0.5)})
    with captured_output() as out, warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        try:
            r = ot.solve(case)
        except BaseException as exc:  # noqa: BLE001 - the point is to catch everything
            return "crash", "".join(traceback.format_exception(exc))[-1500:], False
    printed = out.read().decode("utf-8", "replace").strip()
    leaked = [w for w in seen if not issubclass(w.category, (DeprecationWarning,
                                                              PendingDeprecationWarning))]
    captured = "numerical warnings while planning" in r.message
    if leaked or printed:
        what = str(leaked[0].message) if leaked else printed
        return "leaked_warning", what[:500], captured
    text = f"{r.message} {r.suggestion}"
    if any(tok in text for tok in INTERNAL_TOKENS):
        return "internal_message", f"{r.status.value}: {text[:500]}", captured
    if r.certified:
        return "certified", "", captured
    return "status", f"{r.status.value}: {text[:300]}", captured


def changed_cases(spec: Any, original: Any) -> list[Any]:
    """Cases of ``spec`` that differ from the case of the same name in ``original``."""
    before = {c.name: c for c in original.cases}
    out = [c for c in spec.cases if c.name not in before or c != before[c.name]]
    return sorted(out, key=lambda c: KIND_COST.get(c.kind, 5))


def solve_mutant(kind: str, payload: Any, src: str, budget: float, originals: dict[str, Any],
                 tmp: Path, started=None) -> list[tuple[str, str, str, bool]]:
    """Solve the changed cases of one mutant: [(case name, outcome, detail, captured)].

    ``started(name, diff)``, when given, is called before each solve (the worker tells the
    parent, so that a hang names its case and mutation).
    """
    from optitraj.spec import load_spec, parse_spec

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (SpecWarnings belong to the reader's fuzz)
        if kind == "text":
            f = tmp / "solve.yaml"
            f.write_bytes(payload)
            spec = load_spec(f)
        else:
            spec = parse_spec(payload, source="<mutant>")
    t_end = time.perf_counter() + budget
    out = []
    before = {c.name: c for c in originals[src].cases}
    for case in changed_cases(spec, originals[src]):
        left = t_end - time.perf_counter()
        if left <= 0:
            out.append((case.name, "skipped", "time budget spent", False))
            continue
        diff = _diff(case, before.get(case.name))
        if started is not None:
            started(case.name, diff)
        outcome, detail, captured = solve_one(case, left)
        if outcome in FAILURES:
            detail = f"[{diff}] {detail}"
        out.append((case.name, outcome, detail, captured))
    return out


def _diff(case: Any, before: Any) -> str:
    """Up to three ``field: old -> new`` differences of a case from its bundled version."""
    if before is None:
        return "a new case"
    found: list[str] = []

    def walk(a: Any, b: Any, path: str) -> None:
        if len(found) >= 3 or a == b:
            return
        if isinstance(a, dict) and isinstance(b, dict):
            for k in dict.fromkeys([*a, *b]):
                walk(a.get(k), b.get(k), f"{path}.{k}" if path else str(k))
        elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
            for i, (x, y) in enumerate(zip(a, b)):
                walk(x, y, f"{path}[{i}]")
        else:
            found.append(f"{path}: {repr(b)[:60]} -> {repr(a)[:60]}")

    walk(case.model_dump(), before.model_dump(), "")
    return "; ".join(found)


def worker(conn, spec_paths: list[str]) -> None:
    """Worker process: receive (kind, payload, src, budget), send back solve_mutant's list."""
    from optitraj.spec import load_spec

    originals = {p: load_spec(p) for p in spec_paths}
    with tempfile.TemporaryDirectory() as td:
        while True:
            msg = conn.recv()
            if msg is None:
                return
            try:
                out = solve_mutant(*msg, originals, Path(td),
                                   lambda name, diff: conn.send(("started", name, diff)))
            except BaseException as exc:  # noqa: BLE001 - a failure outside solve: a crash
                out = [("<mutant>", "crash", "".join(traceback.format_exception(exc))[-1500:],
                        False)]
            why = retire_reason()
            if why:
                out.append(("<worker>", "retired", why, False))
            conn.send(out)
            if why:
                return


def retire_reason() -> str:
    """Why the worker should be replaced after this mutant ('' if it should not).

    Why: state that outlives a mutant and belongs to no single one. A fatrop solve that
    missed its deadline keeps computing in a thread that cannot be stopped
    (optitraj.methods.path_timing.guard): left running, such threads slow every later mutant
    down into a false hang. And the caches of built programs, each bounded, add up across
    kinds (a UR5 torque-jerk path alone keeps ~1 GB): past :data:`RETIRE_VM` of the
    address-space limit, the next big program would fail to allocate in CasADi.
    """
    guard = sys.modules.get("optitraj.methods.path_timing.guard")
    if guard is not None and guard.ABANDONED:
        return f"{len(guard.ABANDONED)} solver thread(s) abandoned"
    import resource

    limit = resource.getrlimit(resource.RLIMIT_AS)[0]
    try:
        vm = next(int(ln.split()[1]) * 1024 for ln in open("/proc/self/status")
                  if ln.startswith("VmSize"))
    except (OSError, StopIteration, ValueError):
        return ""
    if 0 < limit != resource.RLIM_INFINITY and vm > RETIRE_VM * limit:
        return f"address space {vm / 2 ** 30:.2g} GB of its {limit / 2 ** 30:.2g} GB limit"
    return ""


#: fraction of the address-space limit past which the worker is replaced (``retire_reason``)
RETIRE_VM = 0.5


class SolveRunner:
    """The parent's side: one worker process, killed and restarted when it does not answer.

    Parameters
    ----------
    spec_paths : list of str
        The bundled specs the mutants come from (their cases are the reference for "changed").
    budget : float
        Seconds of solving per mutant; the worker is declared hung after ``2 * budget + 30``.
    """

    def __init__(self, spec_paths: list[str], budget: float) -> None:
        import multiprocessing

        self.ctx = multiprocessing.get_context("spawn")
        self.spec_paths, self.budget = spec_paths, budget
        self.proc = self.conn = None

    def _start(self) -> None:
        self.conn, child = self.ctx.Pipe()
        self.proc = self.ctx.Process(target=worker, args=(child, self.spec_paths), daemon=True)
        self.proc.start()

    def stop(self) -> None:
        if self.proc is not None:
            self.proc.kill()
            self.proc.join()
            self.proc = None

    def run(self, kind: str, payload: Any, src: str) -> list[tuple[str, str, str, bool]]:
        """Outcomes of the mutant's changed cases (one ``hang`` or ``crash`` entry on failure)."""
        if self.proc is None or not self.proc.is_alive():
            self._start()
        self.conn.send((kind, payload, src, self.budget))
        # (the first answer of a fresh worker includes its imports and compilation)
        wait, t_end, name = 2 * self.budget + 30, time.perf_counter() + 2 * self.budget + 30, \
            ("<mutant>", "")
        while True:
            if not self.conn.poll(max(t_end - time.perf_counter(), 0.0)):
                self.stop()
                return [(name[0], "hang", f"[{name[1]}] no answer in {wait:.0f} s", False)]
            try:
                msg = self.conn.recv()
            except (EOFError, OSError):  # (a worker killed mid-message: reset connection)
                code = self.proc.exitcode if self.proc is not None else None
                self.stop()
                return [(name[0], "crash", f"[{name[1]}] the worker died (exit code {code})",
                         False)]
            if isinstance(msg, tuple) and msg and msg[0] == "started":
                name = msg[1:]
                continue
            if msg and msg[-1][1] == "retired":  # (the worker retires itself)
                self.stop()
            return msg


def report(counts: dict, mutants: int, solved: int, seconds: float) -> str:
    """The one-line summary of a solving run."""
    keys = ("certified", "status", "internal_message", "leaked_warning", "crash", "hang",
            "skipped", "retired")
    parts = ", ".join(f"{k} {counts.get('solve_' + k, 0)}" for k in keys)
    return (f"solved mutants {solved} of {mutants} ({counts.get('solve_cases', 0)} cases: "
            f"{parts}; captured warnings {counts.get('solve_captured', 0)}); {seconds:.0f} s")
