"""The result of a plan: status, path and the metrics the paper reports.

>>> import numpy as np, gridnav
>>> result = gridnav.plan(gridnav.Grid(np.zeros((3, 3), dtype=bool)), (0, 0), (2, 1))
>>> result.status, result.path.tolist(), result.turns
(<PlanStatus.FOUND: 'FOUND'>, [[0, 0], [1, 1], [2, 1]], 1)
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from .geometry import count_turns
from .trace import SearchTrace

__all__ = ["PlanStatus", "PlanResult", "SearchTrace"]


class PlanStatus(str, enum.Enum):
    """Why a plan ended. Only ``FOUND`` is a success."""

    FOUND = "FOUND"
    NO_PATH = "NO_PATH"
    START_BLOCKED = "START_BLOCKED"
    GOAL_BLOCKED = "GOAL_BLOCKED"
    LIMIT_REACHED = "LIMIT_REACHED"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True, eq=False)
class PlanResult:
    """The outcome of one query. Truthy only when a path was found.

    Attributes
    ----------
    status : PlanStatus
    path : ndarray, shape (N, 2)
        ``(row, col)`` cells from start to goal (empty unless found); for an
        any-angle algorithm the turning points of the polyline.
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
    extras : dict
        Algorithm-specific outputs, named in the algorithm's docs.
    start_index, goal_index : int or None
        With several starts (goals), the position of the one the path leaves
        from (reaches) in the list given (for a mask, in ``np.argwhere(mask)``);
        None for a single cell and when nothing was found.
    """

    status: PlanStatus
    path: np.ndarray
    length: float
    cost: float
    expanded: int
    visited: int
    time_s: float = 0.0
    algorithm: str = ""
    backend: str = ""
    trace: SearchTrace | None = None
    extras: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    start_index: int | None = None
    goal_index: int | None = None
    setup_s: float = 0.0

    def __bool__(self) -> bool:
        return self.status is PlanStatus.FOUND

    @property
    def found(self) -> bool:
        return self.status is PlanStatus.FOUND

    @property
    def path_nodes(self) -> int:
        """Number of points on the path, start and goal included (0 unless found)."""
        return int(len(self.path))

    @property
    def turns(self) -> int:
        """Direction changes along the path (:func:`gridnav.geometry.count_turns`)."""
        return count_turns(self.path)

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
