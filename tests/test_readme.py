"""The README's Python block runs verbatim (as a user pastes it), from a fresh folder."""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import optitraj as ot

ROOT = Path(__file__).resolve().parents[1]


def _python_block() -> str:
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Python\n"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_readme_python_block_runs_verbatim(tmp_path):
    (tmp_path / "problems").symlink_to(ROOT / "problems")
    (tmp_path / "snippet.py").write_text(_python_block())
    out = subprocess.run([sys.executable, "snippet.py"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=300, env={**os.environ, "MPLBACKEND": "Agg"})
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "quintic.csv").read_text().startswith("t[s],q_theta[rad],")
    lines = out.stdout.splitlines()
    assert lines[-2] == "True"                 # the dict-built case solved and certified
    # the scipy spline's worst ratio: its peak speed over the limit 1.0, from an independent
    # oracle (a cubic's velocity is a parabola: piece ends and the acceleration's roots)
    spline = CubicSpline([0, 1, 2, 3], np.array([[0, 0], [0.4, 0.2], [0.9, 0.5], [1.0, 0.6]]))
    vel = spline.derivative()
    roots = vel.derivative().roots(extrapolate=False)  # one array per coordinate
    cand = np.concatenate([vel.x, *[np.asarray(r, float) for r in roots]])
    peak = float(np.max(np.abs(vel(cand[np.isfinite(cand)]))))
    assert float(lines[-1]) == pytest.approx(peak / 1.0, rel=1e-9)
    assert peak != pytest.approx(1.0, rel=1e-3)  # a ratio that is not 1 by accident


def test_spec_error_is_a_value_error():
    assert issubclass(ot.SpecError, ValueError)
    try:
        ot.parse_spec({"name": "x", "cases": [{"name": "c", "kind": "nope"}]})
    except ValueError as exc:
        assert "cases[0]" in str(exc)
    else:  # pragma: no cover
        raise AssertionError("no error")
