"""``gridnav field``: a distance field over a whole map, saved as NumPy array or heat map."""

from __future__ import annotations

import io
import json
from pathlib import Path

import click
import numpy as np

from ..options import OPTIONS
from ..fields import DEFAULT_DIRECTION, FIELD_DIRECTIONS
from ._group import EXIT_OK, cli
from ._params import CELL, MAP, Number, ValueChoice, map_inputs, reserve_outputs

OUT_SUFFIXES = (".npy", ".png")


@cli.command("field")
@click.argument("map_path", metavar="MAP", type=MAP)
@click.option("--source", "sources", type=CELL, multiple=True, required=True,
              help="A source cell as ROW,COL; repeat for several (the field is the cost to the nearest).")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), required=True,
              help="Write the field to FILE.npy (float64, inf = out of reach) or FILE.png (a heat map).")
@click.option("--direction", type=click.Choice(list(FIELD_DIRECTIONS)), default=DEFAULT_DIRECTION, show_default=True,
              help="Cost from each cell to the sources, or from the sources to each cell (they differ on cost maps).")
@click.option("--max-cost", type=Number(min=0), default=None,
              help="Leave cells farther than this out of reach (and stop the search there).")
@click.option(OPTIONS["neighborhood"].flag, "neighborhood", type=ValueChoice(OPTIONS["neighborhood"].choices),
              default=OPTIONS["neighborhood"].default, show_default=True, help=OPTIONS["neighborhood"].help)
@click.option(OPTIONS["corner_cutting"].flag, "corner_cutting",
              type=ValueChoice(OPTIONS["corner_cutting"].choices), default=OPTIONS["corner_cutting"].default,
              show_default=True, help=OPTIONS["corner_cutting"].help)
@click.option(OPTIONS["backend"].flag, "backend", type=ValueChoice(OPTIONS["backend"].choices),
              default=OPTIONS["backend"].default, show_default=True, help=OPTIONS["backend"].help)
@click.option("--unknown", type=click.Choice(["blocked", "free"]), default=None,
              help="How unknown cells of a ROS map or image count [default: blocked]; a Moving AI map or an "
                   "ASCII grid has none and refuses it.")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as one JSON object.")
def field_command(map_path: Path, sources, out: Path, direction, max_cost, neighborhood, corner_cutting, backend,
                  unknown, as_json) -> int:
    """Compute the least cost between every cell of MAP and the nearest --source, and write it to --out.

    MAP is a map file or example:NAME, a map shipped with gridnav ('gridnav examples' lists them).
    """
    from ..fields import distance_field
    from ..io import load_map

    if out.suffix.lower() not in OUT_SUFFIXES:
        raise click.BadParameter(f"{str(out)!r} must end in {' or '.join(OUT_SUFFIXES)}", param_hint="--out")
    files = reserve_outputs({"--out": out}, map_inputs(map_path))  # never the map, a device or a link's target
    grid = load_map(map_path) if unknown is None else load_map(map_path, unknown=unknown)
    field = distance_field(grid, sources[0] if len(sources) == 1 else list(sources), neighborhood=neighborhood, corner_cutting=corner_cutting,
                           max_cost=max_cost, direction=direction, backend=backend)
    finite = np.isfinite(field)
    summary = {
        "map": str(map_path), "sources": [list(s) for s in sources], "direction": direction,
        "reached": int(finite.sum()), "free": grid.free_count,
        "max_cost": float(field[finite].max()), "out": str(out),
    }
    if out.suffix.lower() == ".npy":
        buffer = io.BytesIO()
        np.save(buffer, field)
        files["--out"].commit(buffer.getvalue())
    else:
        from ..viz import _source_name, plot_field, save_figure

        title = f"{_source_name(grid)}: {direction.replace('_', ' ')}, {neighborhood} neighbours: {summary['reached']} cells reached"
        save_figure(plot_field(grid, field, sources=sources, title=title), files["--out"])
    if as_json:
        click.echo(json.dumps(summary))
    else:
        click.echo(f"reached     {summary['reached']} of {summary['free']} free cells")
        click.echo(f"max cost    {summary['max_cost']:.6g}")
        click.echo(f"wrote       {out}")
    return EXIT_OK
