"""Small example maps shipped with gridnav, so every example runs without downloading data.

:func:`path` gives the file of an example by name; the command line takes the
same names as ``example:NAME`` wherever it takes a map (``gridnav plan
example:arena.map --start 3,3 --goal 40,45``), and ``gridnav examples`` lists
them. Beside the maps is one Nav2 control set, the motion primitives of a state
lattice (:func:`gridnav.lattice.load_control_set` reads it). The files are
third-party data, copied byte for byte; ``SOURCES.md`` beside them says where
each comes from and under which licence.

=================================== =============================================================
name                                what
=================================== =============================================================
``arena.map``                       Moving AI 49x49 game map (Dragon Age: Origins)
``arena.map.scen``                  its 160 Moving AI scenarios with published optimal lengths
``maze-32-32-2.map``                Moving AI 32x32 maze with corridors 2 cells wide
``maze-32-32-2-random-1.scen``      its 333 scenarios with published optimal lengths
``turtlebot3_world/map.yaml``       ROS map_server map of the TurtleBot3 world (0.05 m per cell)
``nav2_lattice/diff_0.5m_5cm.json`` Nav2's control set for a differential drive: 0.5 m turning
                                    radius, 0.05 m lattice, 16 headings
=================================== =============================================================

>>> import gridnav
>>> grid = gridnav.load_map(gridnav.examples.path("arena.map"))
>>> grid.shape
(49, 49)
>>> scenario = gridnav.load_scenarios(gridnav.examples.path("arena.map.scen"))[-1]
>>> result = gridnav.plan(grid, scenario.start, scenario.goal)
>>> abs(result.length - scenario.optimal_length) <= scenario.length_tolerance
True
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from ..errors import UnknownOptionError

__all__ = ["EXAMPLES", "names", "path", "describe", "cli_name", "cli_text", "CLI_PREFIX", "UnknownOptionError"]

# name (a path relative to this folder) -> what the file is.
EXAMPLES: dict[str, str] = {
    "arena.map": "Moving AI 49x49 game map (Dragon Age: Origins)",
    "arena.map.scen": "160 Moving AI scenarios on arena.map with published optimal lengths",
    "maze-32-32-2.map": "Moving AI 32x32 maze, corridors 2 cells wide",
    "maze-32-32-2-random-1.scen": "333 Moving AI scenarios on maze-32-32-2.map with published optimal lengths",
    "turtlebot3_world/map.yaml": "ROS map_server map of the TurtleBot3 world, 384x384 cells of 0.05 m (+ map.pgm)",
    "nav2_lattice/diff_0.5m_5cm.json": "Nav2 control set (state lattice): diff drive, 0.5 m turning radius, 0.05 m, "
                                       "16 headings",
}

# How the command line names an example where it takes a map file.
CLI_PREFIX = "example:"

_FOLDER = Path(__file__).resolve().parent
# The examples' files as they appear in text: the longest name first (arena.map.scen before arena.map), whole names.
_EXAMPLE_FILES = re.compile(re.escape(str(_FOLDER) + os.sep) + "("
                            + "|".join(re.escape(n) for n in sorted(EXAMPLES, key=len, reverse=True)) + r")(?![\w.-])")


def cli_name(file: str | Path) -> str:
    """How the command line names ``file``: ``example:NAME`` for a shipped example, else the path as given.

    >>> cli_name(path("arena.map")), cli_name("maps/arena.map")
    ('example:arena.map', 'maps/arena.map')
    """
    try:
        name = Path(file).resolve().relative_to(_FOLDER).as_posix()
    except (ValueError, OSError):
        return str(file)
    return CLI_PREFIX + name if name in EXAMPLES else str(file)


def cli_text(text: str) -> str:
    """``text`` with the file of every shipped example written as the command line names it, ``example:NAME``.

    The command line reads ``example:NAME`` as the file :func:`path` gives, and
    messages from the library name that file; it passes every line it prints
    about an error through here, so they say what the user typed.

    >>> cli_text(f"{path('arena.map')}:3: bad height; {path('arena.map.scen')}")
    'example:arena.map:3: bad height; example:arena.map.scen'
    """
    if str(_FOLDER) not in text:
        return text
    return _EXAMPLE_FILES.sub(lambda found: CLI_PREFIX + found.group(1), text)


def names() -> list[str]:
    """The names :func:`path` accepts, in the order of :data:`EXAMPLES`."""
    return list(EXAMPLES)


def path(name: str) -> Path:
    """The file of the example map or scenario list ``name`` (one of :func:`names`).

    Raises :class:`gridnav.UnknownOptionError` (listing the names) for any other
    name.

    >>> path("turtlebot3_world/map.yaml").name
    'map.yaml'
    >>> path("arena")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    gridnav.errors.UnknownOptionError: unknown example map 'arena'; valid values: arena.map, ...
    """
    if name not in EXAMPLES:
        raise UnknownOptionError("example map", name, EXAMPLES)
    return _FOLDER / name


def describe(name: str) -> str:
    """One line saying what the example ``name`` is."""
    path(name)  # refuses unknown names
    return EXAMPLES[name]
