"""Planning options, declared once: names, defaults, valid values.

>>> PlanOptions(heuristic="complex_diagonal").heuristic
'octile'
>>> PlanOptions(weight=0.5)
Traceback (most recent call last):
...
gridnav.errors.InvalidRequestError: weight must be a finite number >= 1 (1 = optimal A*), got 0.5
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from .errors import InvalidRequestError, UnknownOptionError
from .heuristics import resolve_heuristic
from .neighborhoods import check_corner_rule, check_neighborhood

__all__ = ["ALGORITHMS", "PlanOptions", "DEFAULT_BACKEND"]

# Algorithm name -> what it is. ``dijkstra`` is A* with the zero heuristic;
# ``greedy`` orders the open list by h alone; ``bfs`` counts steps and ignores
# step lengths, cell costs, the heuristic and the weight.
ALGORITHMS: dict[str, str] = {
    "astar": "A*: open list ordered by f = g + w*h (optimal for w = 1 and an admissible h)",
    "dijkstra": "Dijkstra: A* with h = 0 (always optimal)",
    "greedy": "greedy best-first: open list ordered by h alone (fast, not optimal)",
    "bfs": "breadth-first search: fewest steps, step lengths and costs ignored",
}

DEFAULT_BACKEND = "auto"


def _check_limit(name: str, value: object, integer: bool) -> None:
    if value is None:
        return
    kinds = numbers.Integral if integer else numbers.Real
    if isinstance(value, bool) or not isinstance(value, kinds) or not (math.isfinite(value) and value >= 0):  # type: ignore[arg-type]
        what = "a whole number >= 0" if integer else "a number of seconds >= 0"
        raise InvalidRequestError(f"{name} must be {what} or None (no limit), got {value!r}")


@dataclass(frozen=True)
class PlanOptions:
    """Every option of a plan, validated on creation.

    ``algorithm`` one of :data:`ALGORITHMS`; ``heuristic`` a name of
    :data:`gridnav.heuristics.HEURISTICS` or an alias; ``neighborhood`` 4 or 8;
    ``corner_cutting`` ``"never"`` | ``"one"`` | ``"always"``; ``weight`` >= 1
    multiplies h (cost at most ``weight`` x optimal with an admissible,
    consistent h); ``backend`` ``"auto"`` (the fastest available) or a name of
    :data:`gridnav.backends.BACKENDS`; ``max_expansions`` and ``time_limit_s``
    stop the search with ``LIMIT_REACHED`` (``None`` = no limit).
    """

    algorithm: str = "astar"
    heuristic: str = "octile"
    neighborhood: int = 8
    corner_cutting: str = "never"
    weight: float = 1.0
    backend: str = DEFAULT_BACKEND
    max_expansions: int | None = None
    time_limit_s: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.algorithm, str) or self.algorithm not in ALGORITHMS:
            raise UnknownOptionError("algorithm", self.algorithm, ALGORITHMS)
        object.__setattr__(self, "heuristic", resolve_heuristic(self.heuristic))
        object.__setattr__(self, "neighborhood", check_neighborhood(self.neighborhood))
        check_corner_rule(self.corner_cutting)
        w = self.weight
        if isinstance(w, bool) or not isinstance(w, numbers.Real) or not (math.isfinite(w) and w >= 1):
            raise InvalidRequestError(f"weight must be a finite number >= 1 (1 = optimal A*), got {w!r}")
        object.__setattr__(self, "weight", float(w))
        from .backends import check_backend  # the registry imports this module

        check_backend(self.backend)
        _check_limit("max_expansions", self.max_expansions, integer=True)
        _check_limit("time_limit_s", self.time_limit_s, integer=False)

    @property
    def effective_heuristic(self) -> str:
        """The heuristic the algorithm really uses (``zero`` for Dijkstra and BFS)."""
        return "zero" if self.algorithm in ("dijkstra", "bfs") else self.heuristic
