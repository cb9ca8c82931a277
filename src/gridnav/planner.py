"""The public planning API: :func:`plan` for one query, :class:`Planner` for many.

>>> import numpy as np
>>> from gridnav import Grid, plan
>>> blocked = np.zeros((5, 5), dtype=bool)
>>> blocked[1:4, 2] = True                      # a wall in the middle column
>>> result = plan(Grid(blocked), (2, 0), (2, 4))
>>> bool(result), result.status.value, round(result.length, 3), result.path_nodes
(True, 'FOUND', 6.828, 7)
>>> plan(Grid(blocked), (2, 0), (2, 2)).status.value
'GOAL_BLOCKED'
"""

from __future__ import annotations

from collections.abc import Sequence

from .backends import make_engine, resolve_backend
from .grid import Grid
from .options import DEFAULT_BACKEND, PlanOptions
from .result import PlanResult

__all__ = ["plan", "Planner"]


class Planner:
    """Answers many queries on one grid with one set of options.

    Options are validated once, and the engine prepares its per-map state once
    (the compiled engine reuses its workspace across queries). Parameters are
    those of :func:`plan`.

    >>> import numpy as np
    >>> planner = Planner(Grid(np.zeros((10, 10), dtype=bool)), neighborhood=4, heuristic="manhattan")
    >>> [planner.plan((0, 0), goal).length for goal in [(0, 9), (9, 9)]]
    [9.0, 18.0]
    """

    def __init__(
        self,
        grid: Grid,
        *,
        algorithm: str = "astar",
        heuristic: str = "octile",
        neighborhood: int = 8,
        corner_cutting: str = "never",
        weight: float = 1.0,
        backend: str = DEFAULT_BACKEND,
        max_expansions: int | None = None,
        time_limit_s: float | None = None,
    ):
        if not isinstance(grid, Grid):
            raise TypeError(f"grid must be a gridnav.Grid, got {type(grid).__name__}; wrap arrays with gridnav.Grid(blocked)")
        self.grid = grid
        self.options = PlanOptions(
            algorithm=algorithm, heuristic=heuristic, neighborhood=neighborhood,
            corner_cutting=corner_cutting, weight=weight, backend=backend,
            max_expansions=max_expansions, time_limit_s=time_limit_s,
        )
        self.backend = resolve_backend(backend)
        self._engine = make_engine(grid, self.options)
        self._reference = None

    def plan(self, start: Sequence[int], goal: Sequence[int], *, trace: bool = False) -> PlanResult:
        """Plan from ``start`` to ``goal`` (``(row, col)`` cells).

        Raises :class:`gridnav.OutOfBoundsError` for a cell off the grid. A start
        or goal on an obstacle, or no path, is a falsy result with a status.
        ``trace=True`` records expansion order and F, G, H per visited cell;
        engines that cannot trace hand the query to the reference engine,
        which gives the same search.
        """
        s = self.grid.check_cell(start, "start")
        g = self.grid.check_cell(goal, "goal")
        engine = self._engine
        if trace and not getattr(engine, "supports_trace", engine.name == "python"):
            if self._reference is None:
                from .search.engine import PythonEngine

                self._reference = PythonEngine(self.grid, self.options)
            engine = self._reference
        return engine.plan(s, g, trace=trace)

    def __repr__(self) -> str:
        o = self.options
        return (
            f"Planner({self.grid!r}, algorithm={o.algorithm!r}, heuristic={o.heuristic!r}, "
            f"neighborhood={o.neighborhood}, corner_cutting={o.corner_cutting!r}, weight={o.weight}, "
            f"backend={self.backend!r})"
        )


def plan(
    grid: Grid,
    start: Sequence[int],
    goal: Sequence[int],
    *,
    algorithm: str = "astar",
    heuristic: str = "octile",
    neighborhood: int = 8,
    corner_cutting: str = "never",
    weight: float = 1.0,
    backend: str = DEFAULT_BACKEND,
    max_expansions: int | None = None,
    time_limit_s: float | None = None,
    trace: bool = False,
) -> PlanResult:
    """Plan one path on ``grid`` from ``start`` to ``goal``.

    Parameters
    ----------
    grid : Grid
    start, goal : (row, col)
    algorithm : {"astar", "dijkstra", "greedy", "bfs"}
    heuristic : {"octile", "complex_diagonal", "euclidean", "manhattan", "chebyshev", "zero"}
        Scaled by the grid's minimum cell cost. ``astar`` returns an optimal
        path only with a heuristic that is admissible for the neighbourhood
        (``manhattan`` is not with 8 neighbours; see ``docs/contract.md``).
    neighborhood : {4, 8}
        Steps of length 1 (and sqrt(2) diagonally with 8).
    corner_cutting : {"never", "one", "always"}
        When a diagonal step may pass blocked side cells.
    weight : float >= 1
        Weighted A*: ``f = g + weight * h``.
    backend : str
        ``"auto"`` (fastest available), or ``"python"`` for the reference.
    max_expansions, time_limit_s : optional
        Stop with status ``LIMIT_REACHED``; ``None`` = no limit.
    trace : bool
        Record expansion order and F, G, H per visited cell.

    Returns
    -------
    PlanResult
        Truthy only when a path was found; ``status`` says why not otherwise.
    """
    planner = Planner(
        grid, algorithm=algorithm, heuristic=heuristic, neighborhood=neighborhood,
        corner_cutting=corner_cutting, weight=weight, backend=backend,
        max_expansions=max_expansions, time_limit_s=time_limit_s,
    )
    return planner.plan(start, goal, trace=trace)
