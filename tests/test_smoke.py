import math

import numpy as np
import pytest

import gridnav

ROOT2 = math.sqrt(2.0)
CORNERS = [((0, 0), (9, 9)), ((9, 9), (0, 0)), ((0, 9), (9, 0)), ((9, 0), (0, 9))]  # SE, NW, SW, NE


@pytest.mark.parametrize("backend", ["python", "numba"])
@pytest.mark.parametrize("start, goal", CORNERS)
def test_open_grid_corner_to_corner_lengths_and_costs(start, goal, backend):
    grid = gridnav.Grid(np.zeros((10, 10), dtype=bool))
    four = gridnav.plan(grid, start, goal, neighborhood=4, heuristic="manhattan", backend=backend)
    eight = gridnav.plan(grid, start, goal, neighborhood=8, heuristic="octile", backend=backend)
    assert four.length == 18.0 and four.cost == 18.0 and four.path_nodes == 19
    # nine diagonal steps of sqrt(2): the length is measured from the path, the cost summed by the search
    assert abs(eight.length - 9 * ROOT2) < 1e-12 and abs(eight.cost - 9 * ROOT2) < 1e-12
    assert eight.path_nodes == 10


@pytest.mark.parametrize("backend", ["python", "numba"])
def test_costs_multiply_the_step_lengths(backend):
    blocked = np.zeros((4, 7), dtype=bool)
    cost = np.full((4, 7), 2.5)
    grid = gridnav.Grid(blocked, cost)
    for start, goal in [((0, 0), (3, 6)), ((3, 6), (0, 0)), ((3, 0), (0, 6)), ((0, 6), (3, 0))]:
        result = gridnav.plan(grid, start, goal, backend=backend)
        # three diagonal and three straight steps, each into a cell of cost 2.5
        assert result.path_nodes == 7
        assert abs(result.cost - 2.5 * (3 * ROOT2 + 3)) < 1e-12, (start, goal)
        assert abs(result.length - (3 * ROOT2 + 3)) < 1e-12, (start, goal)
