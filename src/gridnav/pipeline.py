"""One pipeline around every engine: statuses, timing, metrics, the result.

An implementation (an algorithm's reference or kernel, see
:mod:`gridnav.registry`) only searches: it gets a start and goal that are on
the grid and free, and returns an :class:`Outcome` (status, path, cost,
counts, optional trace). Everything else happens here, once, for all of them:
the ``START_BLOCKED`` / ``GOAL_BLOCKED`` statuses, the clock, the path's
length, and the :class:`gridnav.PlanResult`.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Protocol

import numpy as np

from .ends import Ends
from .geometry import path_length
from .grid import Cell, Grid
from .result import PlanResult, PlanStatus
from .trace import SearchTrace

__all__ = ["Outcome", "Search", "run_search", "run_search_many", "EMPTY_PATH"]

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
               *, setup_s: float = 0.0) -> PlanResult:
    """Run ``impl`` on validated, in-bounds cells; return the :class:`gridnav.PlanResult`.

    A blocked start or goal ends the query before any search (with an empty
    trace when one was asked for). ``time_s`` is the search alone; ``setup_s``
    (the engine's one-time load, paid before this call) is passed through.
    """
    began = time.perf_counter()
    blocked = grid.blocked
    if blocked[start] or blocked[goal]:
        outcome = Outcome(PlanStatus.START_BLOCKED if blocked[start] else PlanStatus.GOAL_BLOCKED,
                          trace=SearchTrace.empty(grid.shape) if trace else None)
    else:
        outcome = impl.search(start, goal, trace)
    elapsed = time.perf_counter() - began
    return to_result(outcome, elapsed, algorithm, backend, setup_s)


def to_result(outcome: Outcome, time_s: float, algorithm: str, backend: str, setup_s: float = 0.0) -> PlanResult:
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
        extras=_NO_EXTRAS if outcome.extras is None else outcome.extras, setup_s=setup_s,
    )


def run_search_many(impl: Search, grid: Grid, starts: Ends, goals: Ends, trace: bool, algorithm: str,
                    backend: str, *, setup_s: float = 0.0) -> PlanResult:
    """:func:`run_search` for several starts and goals; the result says which were used.

    Starts and goals on blocked cells are left out; the status is
    ``START_BLOCKED`` only when every start is blocked (checked first) and
    ``GOAL_BLOCKED`` only when every goal is. With one free start and one free
    goal left, ``impl.search`` runs; else ``impl.search_many`` (the algorithm
    declares ``several_ends``). ``start_index`` and ``goal_index`` of the result
    are the caller's positions of the path's ends (None for a single cell).
    """
    began = time.perf_counter()
    blocked = grid.blocked
    free_starts = tuple(c for c in starts.cells if not blocked[c])
    free_goals = tuple(c for c in goals.cells if not blocked[c])
    if not free_starts or not free_goals:
        outcome = Outcome(PlanStatus.START_BLOCKED if not free_starts else PlanStatus.GOAL_BLOCKED,
                          trace=SearchTrace.empty(grid.shape) if trace else None)
    elif len(free_starts) == 1 and len(free_goals) == 1:
        outcome = impl.search(free_starts[0], free_goals[0], trace)
    else:
        outcome = impl.search_many(free_starts, free_goals, trace)  # type: ignore[attr-defined]
    elapsed = time.perf_counter() - began
    result = to_result(outcome, elapsed, algorithm, backend, setup_s)
    if not result.found:
        return result
    first, last = (int(v) for v in result.path[0]), (int(v) for v in result.path[-1])
    return dataclasses.replace(
        result,
        start_index=None if starts.single else starts.position(starts.cells.index(tuple(first))),
        goal_index=None if goals.single else goals.position(goals.cells.index(tuple(last))),
    )
