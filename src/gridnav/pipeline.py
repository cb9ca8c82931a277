"""One pipeline around every engine: statuses, timing, metrics, the result.

An implementation (an algorithm's reference or kernel, see
:mod:`gridnav.registry`) only searches: it gets a start and goal that are on
the grid and free, and returns an :class:`Outcome` (status, path, cost,
counts, optional trace). Everything else happens here, once, for all of them:
the ``START_BLOCKED`` / ``GOAL_BLOCKED`` statuses, the clock, the path's
length, and the :class:`gridnav.PlanResult`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Protocol

import numpy as np

from .geometry import path_length
from .grid import Cell, Grid
from .result import PlanResult, PlanStatus
from .trace import SearchTrace

__all__ = ["Outcome", "Search", "run_search", "EMPTY_PATH"]

EMPTY_PATH = np.zeros((0, 2), dtype=np.int64)
EMPTY_PATH.setflags(write=False)
_NO_EXTRAS: Any = MappingProxyType({})


@dataclass
class Outcome:
    """What a search found, before timing and metrics are attached.

    ``status`` is ``FOUND``, ``NO_PATH`` or ``LIMIT_REACHED``; ``path`` the
    ``(N, 2)`` path when found (cells, or polyline points for any-angle
    algorithms); ``length`` may be given by an engine that measured the path as
    it built it (with :func:`gridnav.geometry.king_length`), else it is measured
    here. ``extras`` holds algorithm-specific outputs (e.g. jump points).
    """

    status: PlanStatus
    path: np.ndarray | None = None
    cost: float = math.nan
    expanded: int = 0
    visited: int = 0
    trace: SearchTrace | None = None
    length: float | None = None
    extras: dict[str, Any] | None = None


class Search(Protocol):
    """An algorithm's implementation, built once per grid and options."""

    def __init__(self, grid: Grid, options: Any) -> None: ...

    def search(self, start: Cell, goal: Cell, trace: bool) -> Outcome: ...


def run_search(impl: Search, grid: Grid, start: Cell, goal: Cell, trace: bool, algorithm: str, backend: str,
               blocked: np.ndarray | None = None) -> PlanResult:
    """Run ``impl`` on validated, in-bounds nodes; return the :class:`gridnav.PlanResult`.

    A blocked start or goal ends the query before any search (with an empty
    trace when one was asked for). ``blocked`` says which nodes are blocked
    (default ``grid.blocked``; for grid corners, those no free cell touches).
    """
    began = time.perf_counter()
    if blocked is None:
        blocked = grid.blocked
    if blocked[start] or blocked[goal]:
        outcome = Outcome(PlanStatus.START_BLOCKED if blocked[start] else PlanStatus.GOAL_BLOCKED,
                          trace=SearchTrace.empty(blocked.shape) if trace else None)
    else:
        outcome = impl.search(start, goal, trace)
    elapsed = time.perf_counter() - began
    return to_result(outcome, elapsed, algorithm, backend)


def to_result(outcome: Outcome, time_s: float, algorithm: str, backend: str) -> PlanResult:
    """The :class:`gridnav.PlanResult` of an outcome: metrics attached, NaN where nothing was found."""
    found = outcome.status is PlanStatus.FOUND
    if found and outcome.path is not None:
        path = outcome.path
        length = path_length(path) if outcome.length is None else float(outcome.length)
        cost = float(outcome.cost)
    else:
        path, length, cost = EMPTY_PATH, math.nan, math.nan
    return PlanResult(
        status=outcome.status, path=path, length=length, cost=cost,
        expanded=int(outcome.expanded), visited=int(outcome.visited), time_s=time_s,
        algorithm=algorithm, backend=backend, trace=outcome.trace,
        extras=_NO_EXTRAS if outcome.extras is None else outcome.extras,
    )
