"""Planning options, declared once: name, family, default, valid values, unit and help text.

:data:`OPTIONS` is the one table, a pure schema: it imports nothing of the
registry. :class:`PlanOptions` takes its defaults from it, validates every value
with it and remembers which options the caller gave. Options come in
*families* (:data:`FAMILIES`): an algorithm's spec (:mod:`gridnav.registry`)
names the families it reads, and an option of another family given to it is
refused by name there. :func:`gridnav.plan`, :class:`gridnav.Planner` and the
command line read their options, defaults, choices and help from this table.

>>> PlanOptions(heuristic="complex_diagonal").heuristic
'octile'
>>> DEFAULTS.corner_cutting, DEFAULTS.neighborhood
('never', 8)
>>> sorted(PlanOptions(weight=2, neighborhood=4).given)
['neighborhood', 'weight']
>>> PlanOptions(weight=0.5)
Traceback (most recent call last):
...
gridnav.errors.InvalidRequestError: weight must be a finite number >= 1 and at most 1e+06 (1 = optimal A*; for larger weights use algorithm='greedy'), got 0.5
>>> PlanOptions(heuristics="octile")
Traceback (most recent call last):
...
gridnav.errors.UnknownOptionError: unknown option 'heuristics'; valid values: algorithm, heuristic, neighborhood, corner_cutting, weight, backend, max_expansions, time_limit_s, nodes, sight_clearance, vehicle, heading_bins, goal_tolerance, allow_reverse
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._checks import is_whole, real_value
from .backends import backend_names, check_backend
from .clearance import check_clearance
from .errors import InvalidRequestError, InvalidTypeError, UnknownOptionError, shown
from .geometry import NODES
from .heuristics import heuristic_names, resolve_heuristic
from .neighborhoods import CORNER_RULES, NEIGHBORHOODS, check_corner_rule, check_neighborhood

__all__ = ["Option", "OPTIONS", "FAMILIES", "PlanOptions", "DEFAULTS", "MAX_WEIGHT", "family_options",
           "check_option_names"]

# Largest weight of weighted A*. Beyond it f is h in all but name (use algorithm="greedy"), and
# weight * h could outgrow the priority keys (gridnav.tiebreak).
MAX_WEIGHT = 1e6

# The families of options. Every algorithm reads "search"; its spec names the others it reads.
FAMILIES: dict[str, str] = {
    "search": "what runs and for how long: every algorithm reads these",
    "moves": "the move rules: neighbourhood and corner rule",
    "heuristic": "the estimate of the remaining cost",
    "weight": "weighted A*'s factor on the estimate",
    "any_angle": "where an any-angle polyline's points are, and the clearance its segments keep",
    "kinematic": "the vehicle of a pose search, its heading bins and how near the goal pose it must end",
    "lattice": "how a state lattice may drive its control set's primitives",
}

# Nav2's angle_quantization_bins defaults to 72 (5 degrees); finer than a tenth of a degree buys nothing.
# The pose search's option and gridnav.kinematic.footprint's checker read these.
DEFAULT_HEADING_BINS = 72
MAX_HEADING_BINS = 3600


def _check_weight(w: object) -> float:
    weight = real_value(w)  # an int too large for a float is inf: refused
    if weight is None or not (math.isfinite(weight) and 1 <= weight <= MAX_WEIGHT):
        raise InvalidRequestError(
            f"weight must be a finite number >= 1 and at most {MAX_WEIGHT:g} (1 = optimal A*; for larger weights use "
            f"algorithm='greedy'), got {shown(w)}"
        )
    return weight


def _limit(name: str, integer: bool) -> Callable[[object], Any]:
    def check(value: object) -> Any:
        if value is None:
            return None
        if integer:
            if is_whole(value) and value >= 0:  # type: ignore[operator]
                return int(value)  # type: ignore[call-overload]
        else:
            seconds = real_value(value)
            if seconds is not None and math.isfinite(seconds) and seconds >= 0:
                return seconds
        what = "a whole number >= 0" if integer else "a number of seconds >= 0"
        raise InvalidRequestError(f"{name} must be {what} or None (no limit), got {shown(value)}")

    return check


def _check_name(value: object) -> str:
    # Which names exist is the registry's to say (gridnav.registry.resolve); here only the type.
    if not isinstance(value, str):
        raise InvalidRequestError(f"algorithm must be the name of an algorithm (a str), got {shown(value)}")
    return value


def _check_sight_clearance(value: object) -> float:
    return check_clearance("sight_clearance", value)


def _check_nodes(value: object) -> str:
    if not isinstance(value, str) or value not in NODES:
        raise UnknownOptionError("nodes", value, NODES)
    return value


def _check_vehicle(value: object) -> Any:
    from .kinematic.vehicle import Vehicle  # loaded with gridnav (gridnav.Vehicle); here for the layering

    if value is not None and not isinstance(value, Vehicle):
        raise InvalidTypeError(
            f"vehicle must be a gridnav.Vehicle (footprint or radius, min_turning_radius, motion), got {shown(value)}"
        )
    return value


def _check_heading_bins(value: object) -> int:
    if not (is_whole(value) and 1 <= value <= MAX_HEADING_BINS):  # type: ignore[operator]
        raise InvalidRequestError(
            f"heading_bins must be a whole number from 1 to {MAX_HEADING_BINS} (Nav2's angle_quantization_bins; "
            f"its default {DEFAULT_HEADING_BINS} is 5 degrees a bin), got {shown(value)}"
        )
    return int(value)  # type: ignore[call-overload]


def _check_flag(name: str, meaning: str) -> Callable[[object], bool]:
    def check(value: object) -> bool:
        if not isinstance(value, (bool, np.bool_)):
            raise InvalidTypeError(f"{name} must be True or False ({meaning}), got {shown(value)}")
        return bool(value)

    return check


def _check_goal_tolerance(value: object) -> tuple[float, float] | None:
    if value is None:
        return None
    pair = None
    if isinstance(value, (tuple, list)) and len(value) == 2:
        pair = tuple(real_value(v) for v in value)
    if pair is None or any(v is None or not (math.isfinite(v) and v >= 0) for v in pair):
        raise InvalidRequestError(
            f"goal_tolerance must be None (end exactly at the goal pose) or a pair (metres, radians) of finite "
            f"numbers >= 0, got {shown(value)}"
        )
    return pair  # type: ignore[return-value]


@dataclass(frozen=True)
class Option:
    """One planning option: its family, default, check, and what users read about it.

    ``check`` returns the value normalised (``"complex_diagonal"`` ->
    ``"octile"``) or raises an :class:`gridnav.InvalidRequestError` naming the
    valid values. ``choices`` lists the values a user may give (for the CLI and
    the docs); otherwise ``kind`` (``int`` or ``float``) and ``minimum`` say what
    a number may be. ``unit`` is the unit of a number, ``flag`` the CLI flag.
    ``family`` is one of :data:`FAMILIES`.
    """

    name: str
    family: str
    default: Any
    check: Callable[[Any], Any]
    help: str
    flag: str
    choices: Callable[[], Sequence[Any]] | None = None
    kind: type = str
    minimum: float | None = None
    unit: str | None = None


OPTIONS: dict[str, Option] = {
    o.name: o
    for o in (
        Option("algorithm", "search", "astar", _check_name, "The search algorithm (see gridnav.ALGORITHMS).",
               "--algorithm"),
        Option("heuristic", "heuristic", "octile", resolve_heuristic,
               "Estimate of the remaining cost; complex_diagonal is the paper's name for octile.",
               "--heuristic", heuristic_names),
        Option("neighborhood", "moves", 8, check_neighborhood, "Moves to the 4 orthogonal or all 8 neighbours.",
               "--neighborhood", lambda: NEIGHBORHOODS, kind=int),
        Option("corner_cutting", "moves", "never", check_corner_rule, "When a diagonal step may pass blocked side cells.",
               "--corner-cutting", lambda: tuple(CORNER_RULES)),
        Option("weight", "weight", 1.0, _check_weight, "Weighted A*: f = g + weight*h, 1 <= weight <= 1e6.", "--weight",
               kind=float),
        Option("backend", "search", "auto", check_backend,
               "Engine: auto (compiled when available), numba, or python (the readable reference).",
               "--backend", backend_names),
        Option("max_expansions", "search", None, _limit("max_expansions", integer=True),
               "Stop after this many expansions (status LIMIT_REACHED).", "--max-expansions",
               kind=int, minimum=0, unit="expansions"),
        Option("time_limit_s", "search", None, _limit("time_limit_s", integer=False),
               "Stop after this many seconds (status LIMIT_REACHED).", "--time-limit", kind=float, minimum=0,
               unit="s"),
        Option("nodes", "any_angle", "centers", _check_nodes,
               "Where an any-angle path's points are: cell centres, or grid corners (the any-angle benchmarks' "
               "convention; start and goal are then corners, rows 0..rows and cols 0..cols).",
               "--nodes", lambda: NODES),
        Option("sight_clearance", "any_angle", 0.0, _check_sight_clearance,
               "Any-angle planners between cell centres: a straight segment is taken only when every point of it "
               "is at least this many cells from the centre of every obstacle cell (the cells an inflated grid was "
               "grown from, else the blocked cells); 0 = line of sight alone.",
               "--sight-clearance", kind=float, minimum=0, unit="cells"),
        Option("vehicle", "kinematic", None, _check_vehicle,
               "The robot of a pose search: a gridnav.Vehicle (footprint, turning radius, motion, Nav2's penalties); "
               "required by algorithm='hybrid_astar'.", "--vehicle", kind=object),
        Option("heading_bins", "kinematic", DEFAULT_HEADING_BINS, _check_heading_bins,
               "Headings of a pose search are binned into this many equal bins (Nav2's angle_quantization_bins).",
               "--heading-bins", kind=int, minimum=1, unit="bins"),
        Option("goal_tolerance", "kinematic", None, _check_goal_tolerance,
               "None: a pose path ends exactly at the goal pose; (metres, radians): it may end this near it.",
               "--goal-tolerance", kind=object),
        Option("allow_reverse", "lattice", False,
               _check_flag("allow_reverse", "whether a state lattice also drives its primitives backwards"),
               "A state lattice also drives every primitive backwards, facing the other way (Nav2's "
               "allow_reverse_expansion; reverse_penalty prices it).", "--reverse", kind=bool),
    )
}


def family_options(family: str) -> tuple[str, ...]:
    """The names of the options of one family, in table order."""
    return tuple(name for name, option in OPTIONS.items() if option.family == family)


class PlanOptions:
    """Every option of a plan, each checked against :data:`OPTIONS`; read-only.

    Options not given take their default. ``given`` is the set of names the
    caller gave: an algorithm refuses a given option of a family it does not
    read (:meth:`gridnav.registry.AlgorithmSpec.check`). Which algorithm names
    exist, and what each supports, is the registry's to check.
    """

    __slots__ = (*OPTIONS, "given")
    # For type checkers only (the values live in the slots above, one per row of OPTIONS).
    algorithm: str
    heuristic: str
    neighborhood: int
    corner_cutting: str
    weight: float
    backend: str
    max_expansions: int | None
    time_limit_s: float | None
    nodes: str
    sight_clearance: float
    vehicle: Any
    heading_bins: int
    goal_tolerance: tuple[float, float] | None
    given: frozenset[str]

    def __init__(self, **given: Any):
        for name in given:
            if name not in OPTIONS:
                raise UnknownOptionError("option", name, OPTIONS)
        set_ = object.__setattr__
        for name, option in OPTIONS.items():
            set_(self, name, option.check(given[name]) if name in given else option.default)
        set_(self, "given", frozenset(given))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"PlanOptions is read-only; use options.replace({name}=...)")

    def replace(self, **changes: Any) -> "PlanOptions":
        """These options with ``changes`` (which count as given)."""
        given = {name: getattr(self, name) for name in self.given}
        given.update(changes)
        return PlanOptions(**given)

    def _derived(self, **values: Any) -> "PlanOptions":
        """These options with ``values`` that the caller did not give (the registry's resolution)."""
        derived = PlanOptions(**{name: getattr(self, name) for name in self.given})
        for name, value in values.items():
            object.__setattr__(derived, name, OPTIONS[name].check(value))
        return derived

    @property
    def effective_heuristic(self) -> str:
        """The heuristic the search uses: ``heuristic`` (the registry sets ``zero`` for algorithms that read none)."""
        return self.heuristic

    def as_dict(self) -> dict[str, Any]:
        """The options as plain values, in :data:`OPTIONS` order."""
        return {name: getattr(self, name) for name in OPTIONS}

    def __eq__(self, other: object) -> bool:
        return isinstance(other, PlanOptions) and self.as_dict() == other.as_dict()

    def __hash__(self) -> int:
        return hash(tuple(self.as_dict().items()))

    def __reduce__(self):  # options travel to worker processes with their tasks
        return (_rebuild, ({name: getattr(self, name) for name in self.given},))

    def __repr__(self) -> str:
        return "PlanOptions(" + ", ".join(f"{k}={v!r}" for k, v in self.as_dict().items()) + ")"


def check_option_names(options: Mapping[str, Any], what: str) -> None:
    """Refuse a name that is no planning option, naming ``what`` the caller called, before anything is built.

    For code that takes ``**options`` and passes them on to a planner.

    >>> check_option_names({"heuristc": "octile"}, "WorldPlanner")
    Traceback (most recent call last):
    ...
    gridnav.errors.InvalidTypeError: WorldPlanner takes no planning option 'heuristc'; its planning options: algorithm, heuristic, neighborhood, corner_cutting, weight, backend, max_expansions, time_limit_s, nodes, sight_clearance, vehicle, heading_bins, goal_tolerance, allow_reverse
    """
    unknown = [name for name in options if name not in OPTIONS]
    if unknown:
        raise InvalidTypeError(
            f"{what} takes no planning option {shown(unknown[0])}; its planning options: {', '.join(OPTIONS)}"
        )


def _rebuild(given: dict[str, Any]) -> PlanOptions:
    return PlanOptions(**given)


def _defaults() -> PlanOptions:
    return PlanOptions()


DEFAULTS = _defaults()
"""The default of every option, as attributes (``DEFAULTS.corner_cutting``)."""
