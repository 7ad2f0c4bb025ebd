"""The reference a baseline needs is declared by the baseline (``reference_planner``), not
listed in optitraj.comparison."""

from __future__ import annotations

import pytest

from optitraj.comparison import reference_planner
from optitraj.planners import load_planners
from optitraj.spec.loader import load_spec


def test_the_min_time_baselines_declare_the_fast_polynomial():
    case = next(c for c in load_spec("problems/power_cable_min_time.yaml").cases
                if c.kind == "min_time_p2p")
    planners = load_planners()
    assert reference_planner(case) == "min_time_fast"
    assert reference_planner(case, planners["ruckig"]) == "min_time_fast"
    assert reference_planner(case, planners["toppra"]) == "min_time_fast"


def test_a_kind_without_a_declaration_has_no_reference():
    case = load_spec("problems/path_min_time.yaml").cases[0]
    with pytest.raises(ValueError, match="no reference planner"):
        reference_planner(case)
