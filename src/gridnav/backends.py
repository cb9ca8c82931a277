"""The engines that run a search, behind one seam.

An engine factory takes a :class:`gridnav.Grid` and :class:`gridnav.PlanOptions`
and returns an object whose ``plan(start, goal, trace)`` returns a
:class:`gridnav.PlanResult`; the factory may prepare per-map state once so that
a :class:`gridnav.Planner` answers many queries cheaply. Start and goal reach
the engine already validated (in bounds, ints).

``python`` is the readable reference and the source of truth; faster engines
must give the same path, cost, ``expanded`` and ``visited`` on every problem.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol

from .errors import UnknownOptionError

if TYPE_CHECKING:
    from .grid import Cell, Grid
    from .options import PlanOptions
    from .result import PlanResult

__all__ = ["Engine", "BACKENDS", "register_backend", "check_backend", "resolve_backend", "make_engine"]


class Engine(Protocol):
    name: str

    def plan(self, start: "Cell", goal: "Cell", trace: bool = False) -> "PlanResult": ...


EngineFactory = Callable[["Grid", "PlanOptions"], Engine]

# name -> loader returning the engine factory. Loaders import lazily
# so ``import gridnav`` never pulls in a compiler.
BACKENDS: dict[str, Callable[[], EngineFactory]] = {}
_PREFERENCE: list[str] = []  # "auto" takes the first one that loads


def register_backend(name: str, loader: Callable[[], EngineFactory], *, preferred: bool = False) -> None:
    BACKENDS[name] = loader
    if preferred:
        _PREFERENCE.insert(0, name)
    else:
        _PREFERENCE.append(name)


def check_backend(name: object) -> str:
    if name == "auto" or (isinstance(name, str) and name in BACKENDS):
        return name  # type: ignore[return-value]
    raise UnknownOptionError("backend", name, ["auto", *BACKENDS])


def resolve_backend(name: str) -> str:
    """The concrete backend ``name`` stands for (``auto`` = the first preferred)."""
    check_backend(name)
    return _PREFERENCE[0] if name == "auto" else name


def make_engine(grid: "Grid", options: "PlanOptions") -> Engine:
    return BACKENDS[resolve_backend(options.backend)]()(grid, options)


def _python_loader() -> EngineFactory:
    from .search.engine import PythonEngine

    return PythonEngine


register_backend("python", _python_loader)


def _numba_loader() -> EngineFactory:
    from ._kernels.engine import NumbaEngine  # imports numba: only when a numba engine is built

    return NumbaEngine


register_backend("numba", _numba_loader, preferred=True)
