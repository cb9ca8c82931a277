"""The algorithms, declared once: what each one is, reads, supports and guarantees.

Every algorithm is one :class:`AlgorithmSpec` in :data:`ALGORITHMS`: its name,
its readable reference implementation, its compiled kernel (optional), the
state space it searches (:mod:`gridnav.spaces`), the option families it reads
(:data:`gridnav.options.FAMILIES`) and its capabilities. :func:`resolve` checks
a caller's options against the spec before anything runs (an option of a
family the algorithm does not read is refused by name), the pipeline
(:mod:`gridnav.pipeline`) runs any of them the same way, the command line
offers exactly these names, and the conformance tests check each one against
what its spec promises. Adding an algorithm means one entry here and its own
modules (a reference in :mod:`gridnav.search`, a kernel in
``gridnav._kernels``); see ``docs/design.md``.

An implementation is a class built once per grid and options, ``Impl(grid,
options)``, whose ``search(start, goal, trace)`` gets free, validated states of
its space and returns a :func:`gridnav.result.outcome`.

>>> spec, options = resolve(algorithm="dijkstra")
>>> spec.cost_bound(options), options.heuristic       # Dijkstra reads no heuristic: h = 0
(1.0, 'zero')
>>> resolve(heuristic="manhattan")[0].cost_bound(resolve(heuristic="manhattan")[1]) is None   # inadmissible with 8
True
>>> resolve(algorithm="bfs", heuristic="octile")
Traceback (most recent call last):
...
gridnav.errors.InvalidRequestError: algorithm 'bfs' reads no heuristic option (it reads: the move rules); leave heuristic out
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

from ._checks import check_flag
from .errors import InvalidRequestError, InvalidTypeError, UnknownOptionError
from .heuristics import HEURISTICS
from .neighborhoods import CORNER_RULES, NEIGHBORHOODS
from .options import FAMILIES, OPTIONS, PlanOptions
from .spaces import SPACES, Space, space_for_nodes

if TYPE_CHECKING:
    from .grid import Grid

__all__ = ["AlgorithmSpec", "ALGORITHMS", "register_algorithm", "unregister_algorithm", "resolve", "PATH_KINDS",
           "OPTIMALITY"]

PATH_KINDS = ("cells", "polyline", "poses")
# What the returned path's cost is promised to be:
#   optimal       the least cost under the move rules, always;
#   weighted      at most weight x the optimum when the heuristic is consistent for the
#                 neighbourhood, the optimum when weight = 1 and it is admissible;
#   fewest_steps  the fewest moves (not the least cost);
#   none          a legal path whenever one exists, no bound on its cost.
OPTIMALITY = ("optimal", "weighted", "fewest_steps", "none")
# The capabilities a spec declares as True or False.
_CAPABILITY_FLAGS = ("cell_costs", "trace", "kernel_trace", "stateful", "several_ends")


@dataclass(frozen=True)
class AlgorithmSpec:
    """One algorithm: its implementations, state space, options and capabilities.

    Attributes
    ----------
    name, summary : str
        The option value and a one-line description.
    reference : str
        ``"module:Class"`` of the readable reference implementation.
    kernel : str or None
        ``"module:Class"`` of the compiled implementation, if there is one.
    spaces : tuple of str
        The state spaces it searches (:data:`gridnav.spaces.SPACES`): ``"cells"``
        for every grid planner; an any-angle planner also ``"corners"``, chosen
        by its ``nodes`` option. With corners the any-angle rule of
        :func:`gridnav.geometry.vertex_line_of_sight` replaces the corner rule,
        so ``corner_cutting`` must stay ``"never"``.
    reads : tuple of str
        The option families (:data:`gridnav.options.FAMILIES`) it reads besides
        ``"search"``; an option of any other family, given, is refused by name.
    neighborhoods, corner_rules : tuples
        The values of ``neighborhood`` and ``corner_cutting`` it supports.
    cell_costs : bool
        Whether it plans on grids with a cost array.
    path_kind : "cells", "polyline" or "poses"
        A path of king moves between cell centres, an any-angle polyline, or
        ``(x, y, yaw)`` poses in metres at most one cell apart (a pose search).
    optimality : one of :data:`OPTIMALITY`
        What its path cost is promised to be (see :meth:`cost_bound`).
    trace, kernel_trace : bool
        Whether the reference, and the kernel, can record a trace.
    stateful : bool
        Whether it keeps state between queries (a replanner).
    several_ends : bool
        Whether it plans from several starts to several goals at once (its
        implementations have ``search_many(starts, goals, trace)``).
    """

    name: str
    summary: str
    reference: str
    kernel: str | None = None
    spaces: tuple[str, ...] = ("cells",)
    reads: tuple[str, ...] = ("moves", "heuristic")
    neighborhoods: tuple[int, ...] = NEIGHBORHOODS
    corner_rules: tuple[str, ...] = tuple(CORNER_RULES)
    cell_costs: bool = True
    path_kind: Literal["cells", "polyline", "poses"] = "cells"
    optimality: Literal["optimal", "weighted", "fewest_steps", "none"] = "optimal"
    trace: bool = True
    kernel_trace: bool = True
    stateful: bool = False
    several_ends: bool = False
    notes: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.path_kind, str) or self.path_kind not in PATH_KINDS:
            raise UnknownOptionError(f"{self.name}: path_kind", self.path_kind, PATH_KINDS)
        if not isinstance(self.optimality, str) or self.optimality not in OPTIMALITY:
            raise UnknownOptionError(f"{self.name}: optimality", self.optimality, OPTIMALITY)
        for name in _CAPABILITY_FLAGS:  # read by their truth everywhere: True or False only
            object.__setattr__(self, name, check_flag(getattr(self, name), f"{self.name}: {name}"))
        families = [f for f in FAMILIES if f != "search"]
        for family in self.reads:
            if family not in families:
                raise UnknownOptionError(f"{self.name}: reads", family, families)
        if len(self.spaces) > 1 and "any_angle" not in self.reads:
            raise InvalidRequestError(
                f"{self.name}: several spaces need the any_angle family's nodes option to choose one; add 'any_angle' "
                "to reads"
            )

    # --------------------------------------------------------- declarations
    @property
    def uses_heuristic(self) -> bool:
        """Whether it reads ``heuristic`` (else the registry gives it ``"zero"``)."""
        return "heuristic" in self.reads

    @property
    def uses_weight(self) -> bool:
        """Whether it reads ``weight``."""
        return "weight" in self.reads

    @property
    def nodes(self) -> tuple[str, ...]:
        """The values of the any-angle option ``nodes`` it takes (``("centers",)`` for a cell planner)."""
        return tuple(n for n in ("centers", "corners") if space_for_nodes(n) in self.spaces)

    def reads_option(self, name: str) -> bool:
        """Whether this algorithm reads the option ``name`` (every algorithm reads the "search" family)."""
        family = OPTIONS[name].family
        return family == "search" or family in self.reads

    def options_read(self, options: Mapping[str, Any]) -> dict[str, Any]:
        """The entries of ``options`` (name -> value) this algorithm reads: for settings shared by several
        algorithms (a sweep, a benchmark run), each given what it reads."""
        return {name: value for name, value in options.items() if self.reads_option(name)}

    def space_name(self, options: PlanOptions) -> str:
        """The state space a search of ``options`` runs in."""
        return space_for_nodes(options.nodes) if "any_angle" in self.reads else self.spaces[0]

    def space(self, grid: "Grid", options: PlanOptions) -> Space:
        """The :class:`gridnav.spaces.Space` of ``options`` bound to ``grid``."""
        return SPACES[self.space_name(options)](grid, options)

    # ------------------------------------------------------------- checking
    def check(self, options: PlanOptions, grid: "Grid | None" = None) -> None:
        """Raise :class:`gridnav.InvalidRequestError` if ``options`` (on ``grid``) are outside this spec."""
        for name in options.given:
            family = OPTIONS[name].family
            if not self.reads_option(name):
                readers = ", ".join(s.name for s in ALGORITHMS.values() if family in s.reads)
                hint = f"; {readers} read it" if readers and family == "any_angle" else ""
                reads = ", ".join(FAMILIES[f].split(":")[0] for f in self.reads) or "no option beyond the search's"
                raise InvalidRequestError(
                    f"algorithm {self.name!r} reads no {name} option (it reads: {reads}); leave {name} out{hint}"
                )
        if "moves" in self.reads and options.neighborhood not in self.neighborhoods:
            raise InvalidRequestError(
                f"algorithm {self.name!r} supports neighborhood {_either(self.neighborhoods)}, "
                f"got {options.neighborhood}"
            )
        if "moves" in self.reads and options.corner_cutting not in self.corner_rules:
            raise InvalidRequestError(
                f"algorithm {self.name!r} supports corner_cutting {_either(self.corner_rules, quote=True)}, "
                f"got {options.corner_cutting!r}"
            )
        if "any_angle" in self.reads and space_for_nodes(options.nodes) not in self.spaces:
            raise InvalidRequestError(
                f"algorithm {self.name!r} supports nodes {_either(self.nodes, quote=True)}, got {options.nodes!r}"
            )
        if options.nodes == "corners" and options.corner_cutting != "never":
            raise InvalidRequestError(
                f"nodes='corners' has its own any-angle rule (a path never squeezes between two blocked cells "
                f"that touch at a corner), so corner_cutting must stay 'never', got {options.corner_cutting!r}"
            )
        if options.sight_clearance > 0 and options.nodes != "centers":
            raise InvalidRequestError(
                f"sight_clearance keeps segments between cell centres clear of obstacle centres; with "
                f"nodes={options.nodes!r} leave it at 0, got {options.sight_clearance:g}"
            )
        if grid is not None and grid.cost is not None and not self.cell_costs:
            uniform = ", ".join(s.name for s in ALGORITHMS.values() if s.cell_costs)
            raise InvalidRequestError(
                f"algorithm {self.name!r} plans on uniform-cost grids only, and this grid has cell costs; "
                f"use one of {uniform}, or a grid without costs"
            )

    def supports(self, options: PlanOptions, grid: "Grid | None" = None) -> bool:
        """Whether :meth:`check` passes."""
        try:
            self.check(options, grid)
        except InvalidRequestError:
            return False
        return True

    def cost_bound(self, options: PlanOptions) -> float | None:
        """The factor ``b`` with ``cost <= b * optimum`` promised under ``options``; None for no bound.

        ``fewest_steps`` algorithms promise a step count, not a cost: None.
        """
        if self.optimality == "optimal":
            return 1.0
        if self.optimality == "weighted":
            info = HEURISTICS[options.effective_heuristic]
            n = options.neighborhood
            if options.weight == 1.0 and info.admissible[n]:
                return 1.0
            return options.weight if info.consistent[n] else None
        return None

    # -------------------------------------------------------------- loading
    def implementation(self, which: Literal["reference", "kernel"]) -> type:
        """The class named by ``reference`` or ``kernel`` (imported on first use)."""
        target = self.reference if which == "reference" else self.kernel
        if target is None:
            raise InvalidRequestError(f"algorithm {self.name!r} has no compiled kernel; use backend='python'")
        module, _, name = target.partition(":")
        return getattr(importlib.import_module(module), name)

    def __str__(self) -> str:
        return self.summary


def _either(values: tuple[Any, ...], quote: bool = False) -> str:
    shown = [repr(v) if quote else str(v) for v in values]
    return shown[0] + " only" if len(shown) == 1 else ", ".join(shown[:-1]) + " or " + shown[-1]


class _Registry(Mapping[str, AlgorithmSpec]):
    """Name -> :class:`AlgorithmSpec`, in registration order (a read-only mapping)."""

    def __init__(self) -> None:
        self._specs: dict[str, AlgorithmSpec] = {}

    def __getitem__(self, name: str) -> AlgorithmSpec:
        return self._specs[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._specs)

    def __len__(self) -> int:
        return len(self._specs)

    def __repr__(self) -> str:
        return f"ALGORITHMS({', '.join(self._specs)})"


ALGORITHMS = _Registry()
"""Every registered algorithm, by name."""


def register_algorithm(spec: AlgorithmSpec, *, replace: bool = False) -> AlgorithmSpec:
    """Add ``spec`` to :data:`ALGORITHMS` (``replace=True`` to redefine a name)."""
    replace = check_flag(replace, "replace")
    if not isinstance(spec, AlgorithmSpec):
        raise InvalidTypeError(f"register_algorithm takes a gridnav.AlgorithmSpec, got {type(spec).__name__}")
    if spec.name in ALGORITHMS._specs and not replace:
        raise InvalidRequestError(f"algorithm {spec.name!r} is already registered; pass replace=True to redefine it")
    ALGORITHMS._specs[spec.name] = spec
    return spec


def unregister_algorithm(name: str) -> None:
    """Remove an algorithm (for tests and plug-ins that registered one)."""
    del ALGORITHMS._specs[name]


def resolve(options: PlanOptions | None = None, grid: "Grid | None" = None, **given: Any) -> tuple[AlgorithmSpec, PlanOptions]:
    """The spec of the algorithm ``options`` (or the options ``given``) name, and the options it runs with.

    Raises :class:`gridnav.UnknownOptionError` for an algorithm that is not
    registered and :class:`gridnav.InvalidRequestError` for options the
    algorithm does not read or support (:meth:`AlgorithmSpec.check`, on
    ``grid`` when one is given). An algorithm that reads no heuristic runs
    with ``heuristic="zero"``, which the returned options say.
    """
    if options is None:
        options = PlanOptions(**given)
    elif given:
        raise TypeError("resolve() takes PlanOptions or options by name, not both")
    spec = ALGORITHMS._specs.get(options.algorithm)
    if spec is None:
        raise UnknownOptionError("algorithm", options.algorithm, ALGORITHMS)
    spec.check(options, grid)
    if not spec.uses_heuristic and options.heuristic != "zero":
        options = options._derived(heuristic="zero")
    return spec, options


# --------------------------------------------------------------------- the table
register_algorithm(AlgorithmSpec(
    "astar", "A*: open list ordered by f = g + w*h (optimal for w = 1 and an admissible h)",
    reference="gridnav.search.best_first:AStar", kernel="gridnav._kernels.best_first:AStarKernel",
    reads=("moves", "heuristic", "weight"), optimality="weighted", several_ends=True,
))
register_algorithm(AlgorithmSpec(
    "dijkstra", "Dijkstra: A* with h = 0 (always optimal)",
    reference="gridnav.search.best_first:Dijkstra", kernel="gridnav._kernels.best_first:DijkstraKernel",
    reads=("moves",), several_ends=True,
))
register_algorithm(AlgorithmSpec(
    "greedy", "greedy best-first: open list ordered by h alone (fast, not optimal)",
    reference="gridnav.search.best_first:Greedy", kernel="gridnav._kernels.best_first:GreedyKernel",
    optimality="none", several_ends=True,
))
register_algorithm(AlgorithmSpec(
    "bfs", "breadth-first search: fewest steps, step lengths and costs ignored",
    reference="gridnav.search.breadth_first:BreadthFirst", kernel="gridnav._kernels.breadth_first:BreadthFirstKernel",
    reads=("moves",), optimality="fewest_steps", several_ends=True,
))
register_algorithm(AlgorithmSpec(
    "bidirectional_astar",
    "bidirectional A*: forward and backward A* with a proven stopping rule (optimal with an admissible h)",
    reference="gridnav.search.bidirectional:BidirectionalAStar",
    kernel="gridnav._kernels.bidirectional:BidirectionalAStarKernel",
    optimality="weighted",
    notes="stops when the best meeting cost is at most the larger of the two open lists' minimum f; "
          "weight is ignored (always 1)",
))
register_algorithm(AlgorithmSpec(
    "jps", "jump point search: A* over jump points, 8 neighbours without corner cutting, uniform cost "
           "(optimal with an admissible h; path lengths equal A*'s)",
    reference="gridnav.search.jps:JumpPointSearch", kernel="gridnav._kernels.jps:JumpPointKernel",
    neighborhoods=(8,), corner_rules=("never",), cell_costs=False, optimality="weighted",
))
register_algorithm(AlgorithmSpec(
    "jps_plus", "JPS+: jump point search reading jump distances precomputed once per map (the same results as jps)",
    reference="gridnav.search.jps:JumpPointSearchPlus", kernel="gridnav._kernels.jps:JumpPointPlusKernel",
    neighborhoods=(8,), corner_rules=("never",), cell_costs=False, optimality="weighted",
))
register_algorithm(AlgorithmSpec(
    "theta_star", "Theta*: any-angle A* that links each node to its parent's parent in line of sight "
    "(a valid polyline, never shorter than the true shortest path, not optimal)",
    reference="gridnav.search.theta_star:ThetaStar", kernel="gridnav._kernels.theta_star:ThetaStarKernel",
    spaces=("cells", "corners"), reads=("moves", "any_angle"), neighborhoods=(8,), path_kind="polyline",
    optimality="none",
    notes="h is the Euclidean distance times the minimum cell cost; on cost grids a segment costs the integral "
          "of the cell cost along it, and the cheaper of the straight and the stepped link is kept",
))
register_algorithm(AlgorithmSpec(
    "lazy_theta_star", "Lazy Theta*: Theta* that checks line of sight when a node is expanded, not relaxed "
    "(a valid polyline, never shorter than the true shortest path, not optimal)",
    reference="gridnav.search.theta_star:LazyThetaStar", kernel="gridnav._kernels.theta_star:LazyThetaStarKernel",
    spaces=("cells", "corners"), reads=("moves", "any_angle"), neighborhoods=(8,), path_kind="polyline",
    optimality="none",
    notes="on cost grids pricing a segment walks its cells anyway, so it checks line of sight when it relaxes, "
          "as Theta* does",
))
register_algorithm(AlgorithmSpec(
    "dstar_lite", "D* Lite: searches from the goal and repairs its values when the map changes (gridnav.ReplanningPlanner)",
    reference="gridnav.search.dstar_lite:DStarLite", kernel="gridnav._kernels.dstar_lite:DStarLiteKernel",
    optimality="weighted", stateful=True,
))
register_algorithm(AlgorithmSpec(
    "hybrid_astar", "Hybrid A*: poses of a car-like vehicle (footprint, turning radius, reverse or not), "
    "binned by cell and heading, ending on an exact Reeds-Shepp or Dubins curve (drivable, not optimal)",
    reference="gridnav.kinematic.hybrid_astar:HybridAStar",
    kernel="gridnav.kinematic.hybrid_astar_kernel:HybridAStarKernel", spaces=("poses",), reads=("kinematic",),
    neighborhoods=(8,), corner_rules=("never",), path_kind="poses", optimality="none", trace=False,
    kernel_trace=False,
    notes="a trace's events are (row, col) cells and a pose search's states are (row, col, heading bin): "
          "it records none (trace=True is refused with that reason)",
))
register_algorithm(AlgorithmSpec(
    "state_lattice", "state lattice: poses of a differential, omnidirectional or car-like vehicle along a Nav2 "
    "control set's primitives (lattice headings), ending on an exact curve (drivable, not optimal)",
    reference="gridnav.kinematic.state_lattice:StateLattice", spaces=("poses",), reads=("kinematic", "lattice"),
    neighborhoods=(8,), corner_rules=("never",), path_kind="poses", optimality="none", trace=False,
    kernel_trace=False,
    notes="the vehicle carries the control set (Vehicle(control_set=...)); the start's yaw is snapped to the "
          "nearest lattice heading; trace=True is refused as for hybrid_astar; no compiled kernel yet",
))
