import numpy as np

import gridnav


def test_open_grid_corner_to_corner_lengths():
    grid = gridnav.Grid(np.zeros((10, 10), dtype=bool))
    four = gridnav.plan(grid, (0, 0), (9, 9), neighborhood=4, heuristic="manhattan")
    eight = gridnav.plan(grid, (0, 0), (9, 9), neighborhood=8, heuristic="octile")
    assert four.length == 18.0
    assert abs(eight.length - 9 * np.sqrt(2)) < 1e-12
