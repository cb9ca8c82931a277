"""The compiled JPS and JPS+ against the published optimal lengths of the Moving AI scenarios.

The published optimal lengths assume sqrt(2) diagonals and no corner cutting,
the only rule jump point search plans under; each scenario's tolerance is the
precision its file states (about 1e-9 for an optimum printed as an integer).
The suite runs every 10th scenario of every file and the last (longest) one;
``make test-movingai`` (``GRIDNAV_MOVINGAI=all``) runs all 22,294 of them. The readable references run a sample of the same
scenarios in ``test_jps.py``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from gridnav import Planner, load_map, load_scenarios

from conftest import MOVINGAI_ALL, MOVINGAI_STRIDE, movingai_sample, published_tolerance, require_shared_data
from test_jps import check_moves

EXPECTED_SCENARIOS = 22294


@pytest.mark.slow
@pytest.mark.parametrize("algorithm", ["jps", "jps_plus"])
def test_jump_point_search_meets_the_published_optimal_lengths(algorithm):
    checked = total = 0
    for scen in sorted(require_shared_data("movingai").glob("*.scen")):
        scenarios = load_scenarios(scen)
        total += len(scenarios)
        grid = load_map(scen.parent / Path(scenarios[0].map_name).name)
        planner = Planner(grid, algorithm=algorithm, heuristic="octile", backend="numba")
        for s in movingai_sample(scenarios):
            result = planner.plan(s.start, s.goal)
            where = f"{scen.name} line {s.line}: {s.start} -> {s.goal}"
            assert result.found, where
            assert abs(result.length - s.optimal_length) <= published_tolerance(s), (where, result.length, s.optimal_length)
            assert abs(result.cost - result.length) <= 1e-9 * max(1.0, result.length), where
            check_moves(grid.blocked, result.path, s.start, s.goal)
            points = result.extras["jump_points"]
            assert tuple(points[0]) == s.start and tuple(points[-1]) == s.goal and len(points) <= result.expanded
            checked += 1
    assert total == EXPECTED_SCENARIOS
    assert checked == EXPECTED_SCENARIOS if MOVINGAI_ALL else checked >= EXPECTED_SCENARIOS // MOVINGAI_STRIDE
