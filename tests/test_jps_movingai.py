"""Every Moving AI scenario of the shared data is met by the compiled JPS and JPS+.

The published optimal lengths assume sqrt(2) diagonals and no corner cutting,
the only rule jump point search plans under; each scenario's tolerance is the
precision its file states. The readable references run a sample of the same
scenarios in ``test_jps.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gridnav import Planner, load_map, load_scenarios

from conftest import require_shared_data
from test_jps import check_moves

EXPECTED_SCENARIOS = 22294


@pytest.mark.slow
@pytest.mark.parametrize("algorithm", ["jps", "jps_plus"])
def test_jump_point_search_meets_every_published_optimal_length(algorithm):
    checked = 0
    for scen in sorted(require_shared_data("movingai").glob("*.scen")):
        scenarios = load_scenarios(scen)
        grid = load_map(scen.parent / Path(scenarios[0].map_name).name)
        planner = Planner(grid, algorithm=algorithm, heuristic="octile", backend="numba")
        for s in scenarios:
            result = planner.plan(s.start, s.goal)
            where = f"{scen.name} line {s.line}: {s.start} -> {s.goal}"
            assert result.found, where
            assert abs(result.length - s.optimal_length) <= s.length_tolerance, (where, result.length, s.optimal_length)
            assert abs(result.cost - result.length) <= 1e-9 * max(1.0, result.length), where
            check_moves(grid.blocked, result.path, s.start, s.goal)
            points = result.extras["jump_points"]
            assert tuple(points[0]) == s.start and tuple(points[-1]) == s.goal and len(points) <= result.expanded
            checked += 1
    assert checked == EXPECTED_SCENARIOS
