"""The reference engine: runs the readable planners of :mod:`gridnav.search`."""

from __future__ import annotations

import time

from ..grid import Cell, Grid
from ..options import PlanOptions
from ..result import PlanResult
from .best_first import best_first_search
from .breadth_first import breadth_first_search


class PythonEngine:
    """Plans on one grid with one set of options, in pure Python."""

    name = "python"

    def __init__(self, grid: Grid, options: PlanOptions):
        self.grid = grid
        self.options = options

    def plan(self, start: Cell, goal: Cell, trace: bool = False) -> PlanResult:
        o = self.options
        began = time.perf_counter()
        if o.algorithm == "bfs":
            outcome = breadth_first_search(
                self.grid, start, goal, neighborhood=o.neighborhood, corner_cutting=o.corner_cutting,
                max_expansions=o.max_expansions, time_limit_s=o.time_limit_s, trace=trace,
            )
        else:
            outcome = best_first_search(
                self.grid, start, goal, heuristic=o.effective_heuristic, neighborhood=o.neighborhood,
                corner_cutting=o.corner_cutting, weight=o.weight, greedy=o.algorithm == "greedy",
                max_expansions=o.max_expansions, time_limit_s=o.time_limit_s, trace=trace,
            )
        return outcome.to_result(time.perf_counter() - began, o.algorithm, self.name)
