"""Adding a method family edits no list elsewhere: docs/architecture.md's walk-through, done.

A temporary copy of the package gets a toy family (``methods/toy/``: ``__init__``, ``cases``,
``planner``) and its drawer (``report/toy.py``), exactly the files the walk-through writes, and
nothing else is edited. Then, in a fresh interpreter on the copy: the spec loader knows the
kind, the planner registry finds the planner, ``solve`` certifies the motion against an
analytic oracle, and ``draw_figure`` finds the drawer; the architecture checks see the family
(derived from the tree) and no undeclared cross-family import.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import test_architecture as arch

TOY = {
    "methods/toy/__init__.py": '"""Toy family: a rest-to-rest cubic of given distance and time."""\n',
    "methods/toy/cases.py": '''"""Case model of the toy family."""

from typing import Literal

from pydantic import Field

from ...spec.common import CaseBase
from ...spec.loader import register_case


@register_case
class ToyCase(CaseBase):
    """One joint from 0 to ``distance`` in ``duration`` s, at rest at both ends."""

    kind: Literal["toy_rest"] = "toy_rest"
    distance: float = Field(description="Distance in rad.")
    duration: float = Field(gt=0, description="Motion time in s.")
''',
    "methods/toy/planner.py": '''"""Planner of the toy family: the rest-to-rest cubic in closed form."""

import numpy as np

from ...planners import Figure, Planner, PlanOutput, planner
from ...status import Status
from ...trajectory import Trajectory
from ...verify import Limits
from .cases import ToyCase


@planner("toy_cubic", default_for=("toy_rest",))
class ToyCubic(Planner):
    kinds = ("toy_rest",)
    description = "Rest-to-rest cubic (toy family of the architecture walk-through)."

    def plan(self, case: ToyCase) -> PlanOutput:
        d, T = case.distance, case.duration
        traj = Trajectory(np.array([0.0, T]), np.array([[[0.0, 0.0, 3 * d / T**2, -2 * d / T**3]]]),
                          ("q",))
        lim = Limits(velocity=np.array([1.5 * abs(d) / T * (1 + 1e-9)]))
        return PlanOutput(Status.FEASIBLE, traj, lim, objective=T,
                          conditions=[(0.0, 0, np.zeros(1)), (T, 0, np.array([d]))],
                          artifacts={"figures": {f"{case.name}_toy.png": Figure("toy_plot", {"T": T})}})
''',
    "report/toy.py": '''"""Drawer of the toy family's figure."""

from .figures import drawer


@drawer("toy_plot")
def toy_plot(path, T: float) -> None:
    path.write_text(f"toy figure, T = {T}")
''',
}

RUN = r"""
import json, sys
from pathlib import Path
import optitraj as ot
from optitraj.planners import load_planners
assert Path(ot.__file__).resolve().is_relative_to(Path(sys.argv[1]).resolve()), ot.__file__
spec = ot.parse_spec({"name": "toy", "cases": [{"name": "a", "kind": "toy_rest",
                                                 "distance": 2.0, "duration": 4.0}]})
r = ot.solve(spec)[0]
fig = r.artifacts["figures"]["a_toy.png"]
out = Path(sys.argv[1]) / "a_toy.png"
ot.draw_figure(fig, out)
print(json.dumps({"method": r.method, "certified": r.certified, "duration": r.duration_s,
                  "vpeak": float(r.verification.peaks["velocity"][0]),
                  "registered": "toy_cubic" in load_planners(), "figure": out.read_text()}))
"""


def _copy_with_toy(tmp_path: Path) -> Path:
    root = tmp_path / "pkg"
    shutil.copytree(arch.PKG, root / "optitraj",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    for rel, text in TOY.items():
        (root / "optitraj" / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / "optitraj" / rel).write_text(text)
    return root


def test_a_toy_family_is_found_everywhere_without_editing_a_list(tmp_path):
    root = _copy_with_toy(tmp_path)
    pkg = root / "optitraj"
    # the architecture checks, on the copy: the family is derived from the tree
    assert arch.families(pkg) == sorted(arch.families() + ["toy"])
    modules = arch._modules(pkg)
    graph = arch.import_graph(modules)
    toy = {m: deps for m, deps in graph.items() if arch.family_of(m) == "toy"}
    assert set(toy) == {"optitraj.methods.toy", "optitraj.methods.toy.cases",
                        "optitraj.methods.toy.planner"}
    assert arch.undeclared_cross_family(toy, pkg) == []
    assert all(arch.layer(b) <= arch.layer(a) for a, deps in toy.items() for b in deps)
    # loader, registry, solve + certificate, drawer: in a fresh interpreter on the copy
    env = {**os.environ, "PYTHONPATH": str(root), "OPTITRAJ_NO_JIT": "1"}
    out = subprocess.run([sys.executable, "-c", RUN, str(root)], env=env, cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["method"] == "toy_cubic" and got["registered"] and got["certified"]
    assert got["duration"] == 4.0
    assert abs(got["vpeak"] - 1.5 * 2.0 / 4.0) <= 1e-12  # analytic: 3 d / (2 T)
    assert got["figure"] == "toy figure, T = 4.0"
