"""The layout rules of docs/architecture.md, checked on the code's own imports (AST, every
import statement, including those inside functions): no import circle inside optitraj/, imports
go down the layers, methods never import baselines or the report layer, matplotlib only in the
report layer, no module over 450 lines; the method families are the folders of
optitraj/methods/ (derived from the tree), and a family imports another only where its
``__init__.py`` declares it (``USES``). The checks take a package root, so
tests/test_add_a_family.py runs them on a temporary copy with a toy family added."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "optitraj"
MAX_LINES = 450

# lower number = lower layer; a module may import its own layer or lower ones
LAYERS = [
    ("optitraj.cli", 5),
    ("optitraj.bench", 4), ("optitraj.batch", 4), ("optitraj.execute", 4),
    ("optitraj.report", 3),  # writers, figures, console: used by bench and batch, never the reverse
    ("optitraj.solving", 2), ("optitraj.comparison", 2), ("optitraj.many", 2),
    ("optitraj.methods", 1), ("optitraj.baselines", 1),
    ("optitraj", 0),  # the core: status, errors, trajectory, verify, metrics, certification,
                      # planners (interface + registry), curves, robots, spec, control
]
# same-layer packages that must not know each other
APART = [("optitraj.methods", "optitraj.baselines"), ("optitraj.baselines", "optitraj.methods")]


def _modules(pkg: Path = PKG) -> dict[str, Path]:
    out = {}
    for p in sorted(pkg.rglob("*.py")):
        parts = list(p.relative_to(pkg.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


MODULES = _modules()


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def layer(name: str) -> int:
    return next(n for prefix, n in LAYERS if _within(name, prefix))


def imports_of(name: str, path: Path, modules: dict[str, Path] = MODULES) -> set[str]:
    """Modules of optitraj that ``name`` imports (resolved; ``from pkg import mod`` -> pkg.mod)."""
    tree = ast.parse(path.read_text())
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if _within(a.name, "optitraj")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not _within(mod, "optitraj"):
                continue
            for a in node.names:
                sub = f"{mod}.{a.name}"
                out.add(sub if sub in modules else mod)
    out.discard(name)
    return {m for m in out if m in modules}


def import_graph(modules: dict[str, Path]) -> dict[str, set[str]]:
    return {m: imports_of(m, p, modules) for m, p in modules.items()}


GRAPH = import_graph(MODULES)


# ---- method families: the folders of optitraj/methods/, and what each declares it uses

def families(pkg: Path = PKG) -> list[str]:
    """The method families: every package folder of ``optitraj/methods/``."""
    return sorted(p.name for p in (pkg / "methods").iterdir()
                  if p.is_dir() and (p / "__init__.py").exists())


def family_of(name: str) -> str | None:
    parts = name.split(".")
    return parts[2] if len(parts) > 2 and parts[:2] == ["optitraj", "methods"] else None


def declared_uses(pkg: Path, family: str) -> set[str]:
    """The families ``family`` declares it builds on: ``USES = ("a", ...)`` in its
    ``__init__.py`` (read from the source, not imported)."""
    tree = ast.parse((pkg / "methods" / family / "__init__.py").read_text())
    for node in tree.body:
        targets = (node.targets if isinstance(node, ast.Assign) else
                   [node.target] if isinstance(node, ast.AnnAssign) else [])
        if any(isinstance(t, ast.Name) and t.id == "USES" for t in targets):
            return set(ast.literal_eval(node.value))
    return set()


#: cross-family imports not declared yet, each with its reason (none left: waypoints now takes
#: PoseSpec from the core, optitraj/spec/pose.py). A new entry needs a reason and an owner.
PENDING: dict[tuple[str, str], str] = {}


def undeclared_cross_family(graph: dict[str, set[str]], pkg: Path = PKG) -> list[str]:
    """``a -> b`` for every import from one family into another that ``a``'s family does not
    declare (``USES``) and that is not :data:`PENDING`."""
    uses = {f: declared_uses(pkg, f) for f in families(pkg)}
    bad = []
    for a, deps in sorted(graph.items()):
        fa = family_of(a)
        for b in sorted(deps):
            fb = family_of(b)
            if fa and fb and fa != fb and fb not in uses.get(fa, ()) and (fa, fb) not in PENDING:
                bad.append(f"{a} -> {b}")
    return bad


def _cycles(graph) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_checker_sees_a_circle_and_an_upward_import():
    # the checker itself can fail: a made-up graph with a circle, and a real upward edge
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == [["a", "b", "c"]]
    assert layer("optitraj.methods.min_time.cases") > layer("optitraj.verify")
    assert "optitraj.planners" in GRAPH["optitraj.methods.min_time.base"]
    assert "optitraj.methods.min_time.fastpath" in GRAPH["optitraj.methods.min_time.cases"]


def test_no_import_circle_inside_optitraj():
    assert _cycles(GRAPH) == []


def test_imports_go_down_the_layers():
    bad = [f"{a} -> {b}" for a, deps in GRAPH.items() for b in sorted(deps) if layer(b) > layer(a)]
    assert bad == []


@pytest.mark.parametrize("src, dst", APART)
def test_methods_and_baselines_do_not_import_each_other(src, dst):
    bad = [f"{a} -> {b}" for a, deps in GRAPH.items() if _within(a, src)
           for b in deps if _within(b, dst)]
    assert bad == []


def test_matplotlib_only_in_the_report_layer():
    bad = []
    for name, path in MODULES.items():
        if _within(name, "optitraj.report"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            bad += [f"{name}: {n}" for n in names if n.split(".")[0] == "matplotlib"]
    assert bad == []


def test_no_module_over_450_lines():
    long = {n: len(p.read_text().splitlines()) for n, p in MODULES.items()}
    assert {n: k for n, k in long.items() if k > MAX_LINES} == {}


def test_one_folder_per_method_family():
    # derived from the tree: a family is a folder with an __init__.py, nothing else lists them
    fams = families()
    assert {"bezier", "min_time", "path_timing"} <= set(fams)  # (a sanity check of the walk)
    assert not (PKG / "formulations").exists() and not (PKG / "fastpath").exists()
    for f in fams:  # each family registers at least one planner, in its own folder
        sources = [p.read_text() for p in (PKG / "methods" / f).rglob("*.py")]
        assert any("@planner(" in src for src in sources), f


def test_a_family_imports_another_only_where_it_declares_it():
    assert undeclared_cross_family(GRAPH) == []


def test_declared_uses_name_families_and_are_used():
    fams = families()
    for f in fams:
        for g in declared_uses(PKG, f):
            assert g in fams, f"{f} declares USES {g!r}: not a family"
            used = any(family_of(a) == f and any(family_of(b) == g for b in deps)
                       for a, deps in GRAPH.items())
            assert used, f"{f} declares USES {g!r} but imports nothing from it"
    for (f, g), why in PENDING.items():  # a pending exception that no longer applies goes
        assert any(family_of(a) == f and any(family_of(b) == g for b in deps)
                   for a, deps in GRAPH.items()), f"PENDING {(f, g)} ({why}) is gone: delete it"


def test_the_family_checker_sees_an_undeclared_import():
    graph = {"optitraj.methods.mixing.planner": {"optitraj.methods.min_time.cases"},
             "optitraj.methods.bezier.planner": {"optitraj.methods.scara.sync"}}
    assert undeclared_cross_family(graph) == ["optitraj.methods.bezier.planner -> "
                                              "optitraj.methods.scara.sync"]


def test_case_models_live_in_their_family_cases_module():
    # a family is one folder: its case models in methods/<family>/cases.py (the planner
    # modules re-export the moved ones, so the old import paths keep working)
    from optitraj.methods.interpolation.cartesian import CartesianCase, PoseSpec
    from optitraj.methods.interpolation.joint import WaypointsCase
    from optitraj.methods.scara.nostop import MultipointNoStopCase
    from optitraj.methods.scara.sync import MultipointStopCase, SyncMinTimeCase
    from optitraj.methods.scara.tracking import TrackingCase
    from optitraj.methods.waypoints.planner import WaypointsMinTimeCase
    from optitraj.planners import load_planners
    from optitraj.spec.loader import CASE_MODELS

    load_planners()
    moved = (CartesianCase, WaypointsCase, MultipointNoStopCase, MultipointStopCase,
             SyncMinTimeCase, TrackingCase, WaypointsMinTimeCase)
    assert all(CASE_MODELS[m.model_fields["kind"].default] is m for m in moved)
    assert PoseSpec.__module__ == "optitraj.spec.pose"
    from optitraj.methods.bezier.compliance import ComplianceCase
    from optitraj.methods.min_time.fixed import FixedTimeCase, OvershootSweepCase

    assert all(m.__module__.endswith(".cases")
               for m in (ComplianceCase, FixedTimeCase, OvershootSweepCase))
    # every family, every registered case kind (the core's own models aside)
    bad = {k: m.__module__ for k, m in CASE_MODELS.items()
           if m.__module__.startswith("optitraj.methods.")
           and m.__module__.rpartition(".")[2] != "cases"}
    assert bad == {}
