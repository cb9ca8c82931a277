"""Named heuristics and the table of what each one guarantees.

A heuristic estimates the remaining distance from a cell to the goal from the
absolute row and column differences ``dr`` and ``dc``. Every engine computes
them with the same expressions, in the same order of operations, so their
values agree to the last bit. Planners multiply them by the grid's minimum cell
cost (so they stay admissible on cost maps) and by the weight ``w``.

``complex_diagonal`` is the paper's name for its formula
``(sqrt2 - 2) * min(dx, dy) + (dx + dy)``, which is the octile distance.

>>> octile(3, 5) == (SQRT2 - 2.0) * 3 + 8
True
>>> resolve_heuristic("complex_diagonal")
'octile'
>>> HEURISTICS["manhattan"].admissible[8]
False
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from .errors import UnknownOptionError
from .neighborhoods import SQRT2

__all__ = [
    "HeuristicInfo",
    "HEURISTICS",
    "ALIASES",
    "manhattan",
    "euclidean",
    "octile",
    "chebyshev",
    "zero",
    "resolve_heuristic",
    "heuristic_names",
]


def manhattan(dr: int, dc: int) -> float:
    """``dr + dc``: exact with 4 neighbours, overestimates diagonals with 8."""
    return float(dr + dc)


def euclidean(dr: int, dc: int) -> float:
    """Straight-line distance ``sqrt(dr^2 + dc^2)``."""
    return math.sqrt(float(dr * dr + dc * dc))


def octile(dr: int, dc: int) -> float:
    """Octile distance in the paper's form ``(sqrt2 - 2) * min + (dr + dc)``."""
    return (SQRT2 - 2.0) * float(min(dr, dc)) + float(dr + dc)


def chebyshev(dr: int, dc: int) -> float:
    """``max(dr, dc)``: every step counted as length 1."""
    return float(max(dr, dc))


def zero(dr: int, dc: int) -> float:
    """No estimate at all: A* becomes Dijkstra."""
    return 0.0


@dataclass(frozen=True)
class HeuristicInfo:
    """A heuristic and its guarantees under steps 1 and sqrt(2) (any corner rule).

    ``admissible[n]`` (never overestimates the cost to the goal) and
    ``consistent[n]`` (``h(u) <= c(u, v) + h(v)`` on every move) for the
    neighbourhood ``n``; ``code`` is the integer the compiled kernels use.
    """

    name: str
    function: Callable[[int, int], float]
    code: int
    admissible: dict[int, bool]
    consistent: dict[int, bool]
    note: str


HEURISTICS: dict[str, HeuristicInfo] = {
    "manhattan": HeuristicInfo(
        "manhattan", manhattan, 0, {4: True, 8: False}, {4: True, 8: False},
        "exact on an open 4-neighbour grid; with 8 neighbours a diagonal step (sqrt2) "
        "lowers it by 2, so it overestimates and A* may return longer paths",
    ),
    "euclidean": HeuristicInfo(
        "euclidean", euclidean, 1, {4: True, 8: True}, {4: True, 8: True},
        "never overestimates, but below the octile distance off the axes and diagonals, "
        "so A* searches more cells than with octile",
    ),
    "octile": HeuristicInfo(
        "octile", octile, 2, {4: True, 8: True}, {4: True, 8: True},
        "exact on an open 8-neighbour grid; the tightest admissible choice with 8 neighbours",
    ),
    "chebyshev": HeuristicInfo(
        "chebyshev", chebyshev, 3, {4: True, 8: True}, {4: True, 8: True},
        "counts a diagonal step as 1: admissible, weaker than octile",
    ),
    "zero": HeuristicInfo(
        "zero", zero, 4, {4: True, 8: True}, {4: True, 8: True},
        "no guidance: A* with it is Dijkstra's algorithm",
    ),
}

ALIASES: dict[str, str] = {"complex_diagonal": "octile"}


def heuristic_names() -> list[str]:
    """Every accepted heuristic name, aliases included."""
    return [*HEURISTICS, *ALIASES]


def resolve_heuristic(name: object) -> str:
    """Return the canonical name of a heuristic, or raise listing the valid ones."""
    if isinstance(name, str):
        name = ALIASES.get(name, name)
        if name in HEURISTICS:
            return name
    valid = [*HEURISTICS, *(f"{a} (= {t})" for a, t in ALIASES.items())]
    raise UnknownOptionError("heuristic", name, valid)
