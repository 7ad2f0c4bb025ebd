"""The layout rules of docs/architecture.md, checked on the code's own imports (AST, every
import statement, including those inside functions): no import circle inside optitraj/, imports
go down the layers, methods never import baselines or the report layer, matplotlib only in the
report layer, no module over 450 lines."""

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


def _modules() -> dict[str, Path]:
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        parts = list(p.relative_to(PKG.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


MODULES = _modules()


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def layer(name: str) -> int:
    return next(n for prefix, n in LAYERS if _within(name, prefix))


def imports_of(name: str, path: Path) -> set[str]:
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
                out.add(sub if sub in MODULES else mod)
    out.discard(name)
    return {m for m in out if m in MODULES}


GRAPH = {m: imports_of(m, p) for m, p in MODULES.items()}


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
    families = sorted(p.name for p in (PKG / "methods").iterdir()
                      if p.is_dir() and (p / "__init__.py").exists())
    assert families == ["bezier", "bspline", "interpolation", "min_time", "mixing", "path_timing",
                        "scara", "waypoints"]
    assert not (PKG / "formulations").exists() and not (PKG / "fastpath").exists()
