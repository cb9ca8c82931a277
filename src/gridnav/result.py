"""The result of a plan: status, path and the metrics the paper reports.

>>> import numpy as np, gridnav
>>> result = gridnav.plan(gridnav.Grid(np.zeros((3, 3), dtype=bool)), (0, 0), (2, 1))
>>> result.status, result.path.tolist(), result.turns
(<PlanStatus.FOUND: 'FOUND'>, [[0, 0], [1, 1], [2, 1]], 1)

An engine (an algorithm's reference or kernel) answers a query with
:func:`outcome`, which makes the result object itself; the pipeline
(:mod:`gridnav.pipeline`) then attaches the search's time, the one-time setup
and the :class:`ResultContext` its planner shares among all its results. So a
query builds one object, and values derived from the path (its length when the
engine did not measure it, its turns) are computed only when they are read.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from .geometry import count_turns, path_length
from .trace import SearchTrace

__all__ = ["PlanStatus", "PlanResult", "ResultContext", "SearchTrace", "outcome", "EMPTY_PATH"]

EMPTY_PATH = np.zeros((0, 2), dtype=np.int64)
EMPTY_PATH.setflags(write=False)
_NO_EXTRAS: Mapping[str, Any] = MappingProxyType({})
_NAN = math.nan


class PlanStatus(str, enum.Enum):
    """Why a plan ended. Only ``FOUND`` is a success."""

    FOUND = "FOUND"
    NO_PATH = "NO_PATH"
    START_BLOCKED = "START_BLOCKED"
    GOAL_BLOCKED = "GOAL_BLOCKED"
    LIMIT_REACHED = "LIMIT_REACHED"

    def __str__(self) -> str:
        return self.value


_FOUND = PlanStatus.FOUND


class ResultContext:
    """What every result of one planner shares: the algorithm and engine that produced it, and its state space."""

    __slots__ = ("algorithm", "backend", "space")

    def __init__(self, algorithm: str = "", backend: str = "", space: str = "cells"):
        self.algorithm = algorithm
        self.backend = backend
        self.space = space

    def __repr__(self) -> str:
        return f"ResultContext({self.algorithm!r}, {self.backend!r}, {self.space!r})"


_NO_CONTEXT = ResultContext()


class PlanResult:
    """The outcome of one query. Truthy only when a path was found; read-only.

    Attributes
    ----------
    status : PlanStatus
    path : ndarray, shape (N, 2)
        ``(row, col)`` cells from start to goal (empty unless found); for an
        any-angle algorithm the turning points of the polyline (grid corners
        ``(i, j)`` with ``nodes="corners"``).
    length : float
        Euclidean length of the path in cells (steps 1 and sqrt(2) for king
        moves, :func:`gridnav.geometry.path_length`); ``nan`` unless found.
    cost : float
        Sum of step length x entry cost along the path (equals ``length``
        without cell costs; for ``bfs`` still the real cost of its path).
    expanded : int
        Cells taken off the open list and closed, the goal included.
    visited : int
        Distinct cells that entered the open list, the start included
        (the paper's "search nodes").
    time_s : float
        Wall time of the search, in seconds (the search alone: never the
        engine's one-time load).
    setup_s : float
        The engine's one-time load (imports; numba's cached or freshly compiled
        kernels) paid by the planner that produced this result, in seconds:
        reported on that planner's first result only (so every :func:`plan`
        call reports its own), 0 on later ones and once the engine is loaded.
    algorithm, backend : str
        What produced the result.
    trace : SearchTrace or None
        Present when the plan was asked for a trace (:mod:`gridnav.trace`).
    extras : mapping
        Algorithm-specific outputs, named in the algorithm's docs (any-angle
        planners: ``nodes``, ``"centers"`` or ``"corners"``, which the path's
        points are).
    start_index, goal_index : int or None
        With several starts (goals), the position of the one the path leaves
        from (reaches) in the list given (for a mask, in ``np.argwhere(mask)``);
        None for a single cell and when nothing was found.
    """

    __slots__ = ("_status", "_path", "_length", "_cost", "_expanded", "_visited", "_time_s", "_setup_s", "_trace",
                 "_extras", "_start_index", "_goal_index", "_context")

    def __init__(
        self,
        status: PlanStatus,
        path: np.ndarray,
        length: float,
        cost: float,
        expanded: int,
        visited: int,
        time_s: float = 0.0,
        algorithm: str = "",
        backend: str = "",
        trace: SearchTrace | None = None,
        extras: Mapping[str, Any] | None = None,
        start_index: int | None = None,
        goal_index: int | None = None,
        setup_s: float = 0.0,
    ):
        self._status = PlanStatus(status)
        self._path = path
        self._length = float(length)
        self._cost = float(cost)
        self._expanded = int(expanded)
        self._visited = int(visited)
        self._time_s = float(time_s)
        self._setup_s = float(setup_s)
        self._trace = trace
        self._extras = _NO_EXTRAS if extras is None else extras
        self._start_index = start_index
        self._goal_index = goal_index
        self._context = ResultContext(algorithm, backend) if algorithm or backend else _NO_CONTEXT

    # ------------------------------------------------------------ attributes
    @property
    def status(self) -> PlanStatus:
        return self._status

    @property
    def path(self) -> np.ndarray:
        return self._path

    @property
    def length(self) -> float:
        length = self._length
        if length is None:  # the engine left it to be measured when read
            length = self._length = path_length(self._path)
        return length

    @property
    def cost(self) -> float:
        return self._cost

    @property
    def expanded(self) -> int:
        return self._expanded

    @property
    def visited(self) -> int:
        return self._visited

    @property
    def time_s(self) -> float:
        return self._time_s

    @property
    def setup_s(self) -> float:
        return self._setup_s

    @property
    def trace(self) -> SearchTrace | None:
        return self._trace

    @property
    def extras(self) -> Mapping[str, Any]:
        return self._extras

    @property
    def start_index(self) -> int | None:
        return self._start_index

    @property
    def goal_index(self) -> int | None:
        return self._goal_index

    @property
    def algorithm(self) -> str:
        return self._context.algorithm

    @property
    def backend(self) -> str:
        return self._context.backend

    # --------------------------------------------------------------- derived
    def __bool__(self) -> bool:
        return self._status is _FOUND

    @property
    def found(self) -> bool:
        return self._status is _FOUND

    @property
    def path_nodes(self) -> int:
        """Number of points on the path, start and goal included (0 unless found)."""
        return int(len(self._path))

    @property
    def turns(self) -> int:
        """Direction changes along the path: where a path of cells or points changes direction
        (:func:`gridnav.geometry.count_turns`); along a path of poses (``extras["directions"]``), where the
        vehicle changes between forward and reverse, its cusps (its heading turns smoothly along the arcs)."""
        directions = self._extras.get("directions")
        if directions is not None:
            directions = np.asarray(directions)
            return int(np.count_nonzero(directions[1:] != directions[:-1]))
        return count_turns(self._path)

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready record of the CLI's ``--json``."""
        record: dict[str, Any] = {
            "status": self.status.value,
            "path": self.path.tolist(),
            "length": None if not self.found else float(self.length),
            "cost": None if not self.found else float(self.cost),
            "expanded": int(self.expanded),
            "visited": int(self.visited),
            "path_nodes": self.path_nodes,
            "turns": self.turns,
            "time_s": float(self.time_s),
            "setup_s": float(self.setup_s),
            "algorithm": self.algorithm,
            "backend": self.backend,
        }
        if "nodes" in self.extras:  # any-angle planners: cell centres or grid corners
            record["nodes"] = self.extras["nodes"]
        for name in ("start_index", "goal_index"):  # only for queries with several starts or goals
            if getattr(self, name) is not None:
                record[name] = getattr(self, name)
        return record

    def __repr__(self) -> str:
        if self.found:
            return (
                f"<PlanResult FOUND length={self.length:.4f} cost={self.cost:.4f} "
                f"path_nodes={self.path_nodes} expanded={self.expanded} visited={self.visited}>"
            )
        return f"<PlanResult {self.status.value} expanded={self.expanded} visited={self.visited}>"

    def __reduce__(self):  # results travel between processes (the benchmark runner)
        return (_rebuild, (self._status, self._path, self.length, self._cost, self._expanded, self._visited,
                           self._time_s, self.algorithm, self.backend, self._trace, dict(self._extras),
                           self._start_index, self._goal_index, self._setup_s))

    # ------------------------------------------------- for the pipeline only
    def _finish(self, time_s: float, setup_s: float, context: ResultContext) -> "PlanResult":
        """Attach what the pipeline measures around the engine (the result is not yet returned to anyone)."""
        self._time_s = time_s
        self._setup_s = setup_s
        self._context = context
        return self

    def _with_ends(self, start_index: int | None, goal_index: int | None) -> "PlanResult":
        self._start_index = start_index
        self._goal_index = goal_index
        return self


def _rebuild(*args: Any) -> PlanResult:
    return PlanResult(*args)


def outcome(
    status: PlanStatus,
    path: np.ndarray | None = None,
    cost: float = _NAN,
    expanded: int = 0,
    visited: int = 0,
    trace: SearchTrace | None = None,
    length: float | None = None,
    extras: Mapping[str, Any] | None = None,
) -> PlanResult:
    """What an engine returns for a query: a :class:`PlanResult` before the pipeline times it.

    ``status`` is ``FOUND``, ``NO_PATH`` or ``LIMIT_REACHED``; ``path`` the
    ``(N, 2)`` path when found (cells, or polyline points for any-angle
    algorithms); ``length`` may be given by an engine that measured the path as
    it built it (with :func:`gridnav.geometry.king_length`), else it is measured
    when read. ``extras`` holds algorithm-specific outputs (e.g. jump points).
    Nothing found: the path is empty and length and cost are NaN.
    """
    result = PlanResult.__new__(PlanResult)
    if status is _FOUND and path is not None:
        result._path = path
        result._length = None if length is None else float(length)  # type: ignore[assignment]
        result._cost = float(cost)
    else:
        result._path = EMPTY_PATH
        result._length = _NAN
        result._cost = _NAN
    result._status = status
    result._expanded = int(expanded)
    result._visited = int(visited)
    result._time_s = 0.0
    result._setup_s = 0.0
    result._trace = trace
    result._extras = _NO_EXTRAS if extras is None else extras
    result._start_index = None
    result._goal_index = None
    result._context = _NO_CONTEXT
    return result
