"""``gridnav info``: what a map file holds, or which engines run here and what loading them costs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import click
import numpy as np

from ._group import EXIT_OK, cli
from ._params import MAP, Integer, check_suffix, load_grid, map_inputs, map_options, reserve_outputs


@cli.command("info")
@click.argument("map_path", metavar="MAP", type=MAP, required=False)
@click.option("--json", "as_json", is_flag=True, help="Print the facts as one JSON object.")
@map_options
@click.option("--topic", default=None, help="A ROS bag's map topic: show that map (its last message).")
@click.option("--message", type=Integer(), default=None,
              help="With a ROS bag: the map message at this position of the topic (0 first, -1 last).")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Draw the map to FILE (.png, .svg, .pdf, .jpg), in metres where it has a resolution; a ROS bag: "
                   "its map (/map or --topic), /search grid and paths.")
@click.option("--engine", is_flag=True,
              help="Instead of a map: the engines available here and the one-time cost of loading each kernel.")
def info_command(map_path: Path | None, as_json: bool, unknown: str | None, resolution: float | None,
                 origin: tuple | None, topic: str | None, message: int | None, plot: Path | None, engine: bool) -> int:
    """Show a map's size, resolution, origin and free/occupied/unknown cell counts.

    MAP is a map file or example:NAME ('gridnav examples' lists them). For a
    ROS bag (.mcap, .db3, .bag or a rosbag2 folder) without --topic: list its
    topics, with the size, resolution and origin of each map topic. With
    --engine (and no MAP): the engines, numba's version and cache folder, and
    how long each compiled kernel takes to load in a fresh process.
    """
    bag_options = {name: value for name, value in (("topic", topic), ("index", message)) if value is not None}
    files: dict[str, Any] = {}
    if engine:
        if map_path is not None:
            raise click.UsageError("--engine describes the engines, not a map; give either MAP or --engine")
        if plot is not None or bag_options:
            raise click.UsageError("--plot, --topic and --message describe a ROS bag, not the engines")
        if unknown is not None or resolution is not None or origin is not None:
            raise click.UsageError("--unknown, --resolution and --origin say how a map is read; --engine reads none")
        facts = _engine_facts()
    elif map_path is None:
        raise click.UsageError("Missing argument 'MAP' (or --engine)")
    else:
        from ..io.bagfiles import is_bag

        if plot is not None:
            from ..viz import FIGURE_FORMATS

            files = reserve_outputs({"--plot": plot}, map_inputs(map_path))
            check_suffix(plot, tuple(FIGURE_FORMATS), "--plot")
        if is_bag(map_path) and not bag_options:
            if resolution is not None or origin is not None:
                raise click.UsageError("a bag's maps set their own resolution and origin; do not give --resolution "
                                       "or --origin for it")
            if unknown is not None:
                raise click.UsageError("--unknown says how one map's unknown cells plan, and a bag's topic list shows "
                                       "no map; give --topic T to read that map with it")
            facts = _bag_facts(map_path)
        else:
            grid = load_grid(map_path, unknown, resolution, origin, **bag_options)
            facts = _map_facts(map_path, grid, unknown, bag_options)
    if "topics" in facts:
        _echo_bag(facts, as_json)
    else:
        _echo_facts(facts, as_json)
    if plot is not None:
        from ..io.bagfiles import is_bag
        from ..viz import plot_bag, plot_map, save_figure

        figure = plot_bag(map_path, topic=topic) if is_bag(map_path) else plot_map(grid)
        save_figure(figure, files["--plot"])
        if not as_json:
            click.echo(f"wrote       {plot}")
    return EXIT_OK


def _echo_facts(facts: dict[str, Any], as_json: bool) -> None:
    if as_json:
        click.echo(json.dumps(facts))
        return
    for key, value in facts.items():
        if value is None:
            continue
        if isinstance(value, dict):  # one line per entry, the values in one column however long the names
            width = max(19, *(len(f"{key} {name}") for name in value))
            for name, line in value.items():
                click.echo(f"{key + ' ' + name:<{width}} {line}")
            continue
        if key == "unknown_plans_as":
            continue
        if key in ("known_m", "free_m"):  # [x_min, y_min, x_max, y_max]
            value = f"x {value[0]:g} to {value[2]:g}, y {value[1]:g} to {value[3]:g} (metres, map frame)"
        if key == "unknown" and "unknown_plans_as" in facts:
            value = f"{value} (planned as {facts['unknown_plans_as']})"
        if key == "blocked" and facts.get("unknown_plans_as") == "blocked":
            value = f"{value} (as planned: occupied + unknown)"
        elif key == "blocked" and "occupied" in facts:
            value = f"{value} (as planned: occupied; unknown cells plan as free)"
        click.echo(f"{key:<11} {value}")


def _bag_facts(path: Path) -> dict[str, Any]:
    from ..io.rosbag import describe_bag

    return {"path": str(path), "topics": describe_bag(path)}


def _echo_bag(facts: dict[str, Any], as_json: bool) -> None:
    if as_json:
        click.echo(json.dumps(facts))
        return
    topics = facts["topics"]
    click.echo(f"{'path':<11} {facts['path']}")
    width = max([len(t["topic"]) for t in topics] + [5])
    for t in topics:
        line = f"{'topic':<11} {t['topic']:<{width}}  {t['type']}  {t['messages']} message{'s' if t['messages'] != 1 else ''}"
        if "width" in t:
            line += (f"  {t['width']}x{t['height']} cells  {t['resolution']:g} m/cell"
                     f"  origin {t['origin'][0]:g},{t['origin'][1]:g}")
        click.echo(line)


def _map_facts(map_path: Path, grid, unknown: str | None, bag_options: dict[str, Any]) -> dict[str, Any]:
    facts: dict[str, Any] = {"path": str(map_path), "rows": grid.rows, "cols": grid.cols, "free": grid.free_count}
    if grid.unknown is not None:
        # A map that knows unknown cells: occupied and unknown apart, and how the unknown ones plan.
        facts["occupied"] = int((grid.blocked & ~grid.unknown).sum())
        facts["unknown"] = int(grid.unknown.sum())
        facts["unknown_plans_as"] = unknown or "blocked"
    else:
        facts["unknown"] = None
    facts["blocked"] = int(grid.blocked.sum())
    facts["resolution"] = grid.resolution
    facts["origin"] = None if grid.origin is None else list(grid.origin)
    if grid.resolution is not None:
        facts["width_m"] = round(grid.cols * grid.resolution, 9)
        facts["height_m"] = round(grid.rows * grid.resolution, 9)
        # Where the map is known and free, in map-frame metres: [x_min, y_min, x_max, y_max] of those cells' squares.
        known = np.ones(grid.shape, dtype=bool) if grid.unknown is None else ~grid.unknown
        facts["known_m"] = _bounds_m(grid, known)
        facts["free_m"] = _bounds_m(grid, ~grid.blocked)
    facts.update(bag_options)  # which message of a bag: topic, index
    return facts


def _bounds_m(grid, cells) -> list[float] | None:
    """``[x_min, y_min, x_max, y_max]`` in metres of the squares of the ``cells`` (a mask), None if there are none."""
    rows, cols = np.nonzero(cells)
    if not len(rows):
        return None
    half = grid.resolution / 2
    x0, y1 = grid.cell_to_world(int(rows.min()), int(cols.min()))
    x1, y0 = grid.cell_to_world(int(rows.max()), int(cols.max()))
    return [round(float(v), 9) for v in (x0 - half, y0 - half, x1 + half, y1 + half)]


def _engine_facts() -> dict[str, Any]:
    import numpy as np

    from ..backends import available_backends, numba_available
    from ..grid import Grid
    from ..planner import Planner
    from ..registry import ALGORITHMS

    import sys
    import time

    began = time.perf_counter()
    fresh = "numba" not in sys.modules
    facts: dict[str, Any] = {"backends": ", ".join(available_backends())}
    if not numba_available():
        facts["numba"] = "not importable: every algorithm runs on the python reference engine"
        return facts
    import numba

    imported = f", imported in {(time.perf_counter() - began) * 1e3:.1f} ms" if fresh else ""
    disabled = " (NUMBA_DISABLE_JIT is set: the kernels run as Python)" if numba.config.DISABLE_JIT else ""
    facts["numba"] = f"{numba.__version__}{imported}{disabled}"
    from ..errors import InvalidRequestError

    from ..kinematic.vehicle import Vehicle

    tiny = Grid(np.zeros((1, 1), dtype=bool))
    # A pose search needs a map in metres and a vehicle: any will do to load its kernel.
    tiny_poses = (Grid(np.zeros((1, 1), dtype=bool), resolution=1.0), {"vehicle": Vehicle(radius=0.1)})
    load: dict[str, str] = {}
    folders: set[str] = set()
    for name, spec in ALGORITHMS.items():
        if spec.kernel is None:
            load[name] = "no compiled kernel (runs on the python reference engine)"
            continue
        try:
            grid, options = tiny_poses if "poses" in spec.spaces else (tiny, {})
            planner = Planner(grid, algorithm=name, backend="numba", **options)
        except InvalidRequestError as err:
            load[name] = f"not loaded: {err}"
            continue
        if planner.setup_s:
            load[name] = f"{planner.setup_s * 1e3:.1f} ms ({planner.setup_detail})"
        else:
            load[name] = "0.0 ms (its kernel was already loaded for an algorithm above)"
        from .._kernels.driver import compiled_functions

        folders.update(str(Path(d.stats.cache_path)) for d in compiled_functions(type(planner._impl).entry_points)
                       if d.stats.cache_path)
    facts["load"] = load
    facts["cache"] = ", ".join(sorted(folders)) or None
    return facts
