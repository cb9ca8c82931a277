"""What the reference searches share: their raw outcome and the parent walk."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..grid import Cell
from ..neighborhoods import diagonal_allowed
from ..result import PlanResult, PlanStatus, SearchTrace, path_length

EMPTY_PATH = np.zeros((0, 2), dtype=np.int64)
EMPTY_PATH.setflags(write=False)


@dataclass
class Outcome:
    """A search's raw result, before timing and metrics are attached."""

    status: PlanStatus
    path: np.ndarray | None = None
    cost: float = float("nan")
    expanded: int = 0
    visited: int = 0
    trace: SearchTrace | None = None

    def to_result(self, time_s: float, algorithm: str, backend: str) -> PlanResult:
        found = self.status is PlanStatus.FOUND
        path = self.path if found and self.path is not None else EMPTY_PATH
        return PlanResult(
            status=self.status,
            path=path,
            length=path_length(path) if found else float("nan"),
            cost=float(self.cost) if found else float("nan"),
            expanded=int(self.expanded),
            visited=int(self.visited),
            time_s=time_s,
            algorithm=algorithm,
            backend=backend,
            trace=self.trace,
        )


def reconstruct(parent: dict[Cell, Cell | None], goal: Cell) -> np.ndarray:
    """Follow the parent links from the goal back to the start; return start -> goal."""
    cells = []
    node: Cell | None = goal
    while node is not None:
        cells.append(node)
        node = parent[node]
    cells.reverse()
    return np.array(cells, dtype=np.int64).reshape(-1, 2)


def legal_moves(blocked: np.ndarray, node: Cell, offsets, rule: str):
    """Yield ``(neighbour, step)`` for each move out of ``node``, in the contract's order.

    A move is legal when the neighbour is on the map and free and, for a
    diagonal step, the corner rule allows it.
    """
    rows, cols = blocked.shape
    r0, c0 = node
    for dr, dc, step in offsets:
        r, c = r0 + dr, c0 + dc
        if not (0 <= r < rows and 0 <= c < cols) or blocked[r, c]:
            continue
        if dr and dc and not diagonal_allowed(not blocked[r0 + dr, c0], not blocked[r0, c0 + dc], rule):
            continue
        yield (r, c), step
