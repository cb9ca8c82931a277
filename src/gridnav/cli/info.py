"""``gridnav info``: what a map file holds, or which engines run here and what loading them costs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import click

from . import EXIT_OK, cli
from ._params import MAP, load_grid, map_options


@cli.command("info")
@click.argument("map_path", metavar="MAP", type=MAP, required=False)
@click.option("--json", "as_json", is_flag=True, help="Print the facts as one JSON object.")
@map_options
@click.option("--engine", is_flag=True,
              help="Instead of a map: the engines available here and the one-time cost of loading each kernel.")
def info_command(map_path: Path | None, as_json: bool, unknown: str | None, resolution: float | None,
                 origin: tuple | None, engine: bool) -> int:
    """Show a map's size, resolution, origin and free/occupied/unknown cell counts.

    MAP is a map file or example:NAME ('gridnav examples' lists them). With
    --engine (and no MAP): the engines, numba's version and cache folder, and
    how long each compiled kernel takes to load in a fresh process.
    """
    if engine:
        if map_path is not None:
            raise click.UsageError("--engine describes the engines, not a map; give either MAP or --engine")
        facts = _engine_facts()
    elif map_path is None:
        raise click.UsageError("Missing argument 'MAP' (or --engine)")
    else:
        facts = _map_facts(map_path, unknown, resolution, origin)
    if as_json:
        click.echo(json.dumps(facts))
        return EXIT_OK
    for key, value in facts.items():
        if value is None:
            continue
        if isinstance(value, dict):
            for name, line in value.items():
                click.echo(f"{key + ' ' + name:<19} {line}")
            continue
        if key == "unknown_plans_as":
            continue
        if key == "unknown" and "unknown_plans_as" in facts:
            value = f"{value} (planned as {facts['unknown_plans_as']})"
        if key == "blocked" and facts.get("unknown_plans_as") == "blocked":
            value = f"{value} (as planned: occupied + unknown)"
        elif key == "blocked" and "occupied" in facts:
            value = f"{value} (as planned: occupied; unknown cells plan as free)"
        click.echo(f"{key:<11} {value}")
    return EXIT_OK


def _map_facts(map_path: Path, unknown: str | None, resolution: float | None, origin: tuple | None) -> dict[str, Any]:
    grid = load_grid(map_path, unknown, resolution, origin)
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
    return facts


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

    tiny = Grid(np.zeros((1, 1), dtype=bool))
    load: dict[str, str] = {}
    folders: set[str] = set()
    for name, spec in ALGORITHMS.items():
        if spec.kernel is None:
            load[name] = "no compiled kernel (runs on the python reference engine)"
            continue
        try:
            planner = Planner(tiny, algorithm=name, backend="numba")
        except InvalidRequestError as err:
            load[name] = f"not loaded: {err}"
            continue
        if planner.setup_s:
            load[name] = f"{planner.setup_s * 1e3:.1f} ms ({planner.setup_detail})"
        else:
            load[name] = "0.0 ms (its kernel was already loaded for an algorithm above)"
        from .._kernels.engine import _dispatchers

        folders.update(str(Path(d.stats.cache_path)) for d in _dispatchers(type(planner._impl)) if d.stats.cache_path)
    facts["load"] = load
    facts["cache"] = ", ".join(sorted(folders)) or None
    return facts
