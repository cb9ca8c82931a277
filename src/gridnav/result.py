"""The result of a plan: status, path and the metrics the paper reports.

>>> import numpy as np
>>> path_length(np.array([[0, 0], [1, 1], [1, 2]])) == 1 + SQRT2
True
>>> count_turns(np.array([[0, 0], [0, 1], [0, 2], [1, 2]]))
1
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .neighborhoods import SQRT2

__all__ = ["PlanStatus", "PlanResult", "SearchTrace", "path_length", "count_turns"]


class PlanStatus(str, enum.Enum):
    """Why a plan ended. Only ``FOUND`` is a success."""

    FOUND = "FOUND"
    NO_PATH = "NO_PATH"
    START_BLOCKED = "START_BLOCKED"
    GOAL_BLOCKED = "GOAL_BLOCKED"
    LIMIT_REACHED = "LIMIT_REACHED"

    def __str__(self) -> str:
        return self.value


def path_length(path: np.ndarray) -> float:
    """Geometric length in cells: orthogonal steps count 1, diagonal steps sqrt(2)."""
    if len(path) < 2:
        return 0.0
    steps = np.abs(np.diff(np.asarray(path), axis=0))
    diagonal = int(np.count_nonzero((steps[:, 0] == 1) & (steps[:, 1] == 1)))
    orthogonal = len(steps) - diagonal
    return orthogonal + diagonal * SQRT2


def count_turns(path: np.ndarray) -> int:
    """Number of direction changes along a path of single steps."""
    if len(path) < 3:
        return 0
    steps = np.diff(np.asarray(path), axis=0)
    return int(np.count_nonzero(np.any(steps[1:] != steps[:-1], axis=1)))


@dataclass(frozen=True)
class SearchTrace:
    """What a traced search did, for the paper's Fig. 2 and for animations.

    ``order`` is the (K, 2) array of expanded cells in expansion order. ``g``,
    ``h`` and ``f`` are grid-shaped arrays of each visited cell's final values
    (NaN where never visited). ``h`` is the estimate the planner used (scaled
    by the grid's minimum cell cost) and ``f`` the open-list priority:
    ``g + weight * h`` for A* and Dijkstra, ``h`` for greedy, the step count
    for BFS. ``updates`` lists every time a cell's values
    were set, as ``(expansion, row, col, g, h, f)``: ``expansion`` is the
    number of cells expanded before the update (1 for the start's neighbours),
    so later updates overwrite earlier ones as in the paper's figure.
    """

    order: np.ndarray
    g: np.ndarray
    h: np.ndarray
    f: np.ndarray
    updates: list[tuple[int, int, int, float, float, float]] = field(default_factory=list)


@dataclass(frozen=True, eq=False)
class PlanResult:
    """The outcome of one query. Truthy only when a path was found.

    Attributes
    ----------
    status : PlanStatus
    path : ndarray of int, shape (N, 2)
        ``(row, col)`` cells from start to goal (empty unless found).
    length : float
        Geometric length in cells (steps 1 and sqrt(2)); ``nan`` unless found.
    cost : float
        Sum of step length x entry cost along the path (equals ``length``
        without cell costs; for ``bfs`` still the real cost of its path).
    expanded : int
        Cells taken off the open list and closed, the goal included.
    visited : int
        Distinct cells that entered the open list, the start included
        (the paper's "search nodes").
    time_s : float
        Wall time of the search, in seconds.
    algorithm, backend : str
        What produced the result.
    trace : SearchTrace or None
        Present when the plan was asked for a trace.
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
    info: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.status is PlanStatus.FOUND

    @property
    def found(self) -> bool:
        return self.status is PlanStatus.FOUND

    @property
    def path_nodes(self) -> int:
        """Number of cells on the path, start and goal included (0 unless found)."""
        return int(len(self.path))

    @property
    def turns(self) -> int:
        """Direction changes along the path."""
        return count_turns(self.path)

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready record of the CLI's ``--json``: the core keys, plus ``info``."""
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
            "algorithm": self.algorithm,
            "backend": self.backend,
        }
        record.update(self.info)
        return record

    def __repr__(self) -> str:
        if self.found:
            return (
                f"<PlanResult FOUND length={self.length:.4f} cost={self.cost:.4f} "
                f"path_nodes={self.path_nodes} expanded={self.expanded} visited={self.visited}>"
            )
        return f"<PlanResult {self.status.value} expanded={self.expanded} visited={self.visited}>"
