"""The paper's experiments (set-ups, the sweep over random maps, the report) and the benchmark runner.

``gridnav paper`` calls :func:`run_paper`. The functions here return plain
records; figures are drawn only by :mod:`gridnav.experiments.report` through
:mod:`gridnav.viz`.
"""

from .maps import connected_random_map, corners_connected, optimal_lengths, random_map
from .report import DEFAULT_MAPS, DEFAULT_SEED, run_paper
from .setups import fig2, table1, table2
from .sweep import mean_ci, run_map, run_sweep, summarize
from .runner import BenchmarkRun, run_benchmark

__all__ = [
    "fig2", "table1", "table2", "run_map", "run_sweep", "summarize", "mean_ci", "run_paper",
    "random_map", "connected_random_map", "corners_connected", "optimal_lengths", "DEFAULT_MAPS", "DEFAULT_SEED",
    "run_benchmark", "BenchmarkRun",
]
