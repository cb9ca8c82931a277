"""The ``gridnav`` command line: thin commands over the library.

Exit codes: 0 a path was found (or the command succeeded), 3 the plan ended
without a path (status NO_PATH, START_BLOCKED, GOAL_BLOCKED or LIMIT_REACHED),
2 bad input (one line on stderr, no traceback, no output file left behind),
1 an unexpected internal error.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import click

from .errors import GridnavError
from .heuristics import heuristic_names
from .neighborhoods import CORNER_RULES
from .options import ALGORITHMS

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
EXIT_NO_PATH = 3


class CellType(click.ParamType):
    """``R,C`` -> (row, col)."""

    name = "R,C"

    def convert(self, value: Any, param: Any, ctx: Any) -> tuple[int, int]:
        if isinstance(value, tuple):
            return value
        parts = str(value).replace(" ", "").split(",")
        try:
            if len(parts) != 2:
                raise ValueError
            return int(parts[0]), int(parts[1])
        except ValueError:
            self.fail(f"{value!r} is not a cell; write it as ROW,COL, e.g. 3,7", param, ctx)


CELL = CellType()


def _backend_names() -> list[str]:
    from .backends import BACKENDS

    return ["auto", *BACKENDS]


def _check_writable(path: Path | None, what: str) -> None:
    """Fail before planning when an output file cannot be written."""
    if path is None:
        return
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise click.BadParameter(f"directory {str(parent)!r} does not exist; create it first", param_hint=what)
    if path.is_dir():
        raise click.BadParameter(f"{str(path)!r} is a directory; give a file name", param_hint=what)


@click.group(context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(package_name="gridnav")
def cli() -> None:
    """Path planning on occupancy-grid maps (Moving AI .map, ASCII grids).

    Exit codes: 0 found, 3 no path (or start/goal blocked, limit reached),
    2 bad input, 1 internal error.
    """


@cli.command("plan")
@click.argument("map_path", metavar="MAP", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--start", type=CELL, required=True, help="Start cell as ROW,COL.")
@click.option("--goal", type=CELL, required=True, help="Goal cell as ROW,COL.")
@click.option("--algorithm", type=click.Choice(list(ALGORITHMS)), default="astar", show_default=True)
@click.option("--heuristic", type=click.Choice(heuristic_names()), default="octile", show_default=True,
              help="complex_diagonal is the paper's name for octile.")
@click.option("--neighborhood", type=click.Choice(["4", "8"]), default="8", show_default=True)
@click.option("--corner-cutting", type=click.Choice(list(CORNER_RULES)), default="never", show_default=True,
              help="When a diagonal step may pass blocked side cells.")
@click.option("--weight", type=float, default=1.0, show_default=True, help="Weighted A*: f = g + weight*h, weight >= 1.")
@click.option("--backend", type=click.Choice(_backend_names()), default="auto", show_default=True)
@click.option("--max-expansions", type=click.IntRange(min=0), default=None, help="Stop after this many expansions.")
@click.option("--time-limit", "time_limit_s", type=click.FloatRange(min=0), default=None, help="Stop after this many seconds.")
@click.option("--json", "as_json", is_flag=True, help="Print the result as one JSON object.")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None, help="Also write the JSON result to FILE.")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path), default=None, help="Draw the map, search and path to FILE.png.")
def plan_command(map_path: Path, start, goal, algorithm, heuristic, neighborhood, corner_cutting, weight, backend,
                 max_expansions, time_limit_s, as_json, out, plot) -> int:
    """Plan a path on MAP from --start to --goal."""
    from .io import load_map
    from .io.atomic import atomic_write_text
    from .planner import Planner

    _check_writable(out, "--out")
    _check_writable(plot, "--plot")
    grid = load_map(map_path)
    planner = Planner(grid, algorithm=algorithm, heuristic=heuristic, neighborhood=int(neighborhood),
                      corner_cutting=corner_cutting, weight=weight, backend=backend,
                      max_expansions=max_expansions, time_limit_s=time_limit_s)
    result = planner.plan(start, goal, trace=plot is not None)
    record = result.to_dict()
    if as_json:
        click.echo(json.dumps(record))
    else:
        click.echo(_summary(result))
    if out is not None:
        atomic_write_text(out, json.dumps(record, indent=2) + "\n")
    if plot is not None:
        from .viz import plot_plan, save_figure

        title = f"{algorithm}, {heuristic}, {neighborhood} neighbours: {result.status.value}"
        save_figure(plot_plan(grid, result, start=start, goal=goal, title=title), plot)
    return EXIT_OK if result else EXIT_NO_PATH


def _summary(result) -> str:
    lines = [f"status      {result.status.value}"]
    if result:
        lines += [f"length      {result.length:.6g}", f"cost        {result.cost:.6g}",
                  f"path_nodes  {result.path_nodes}", f"turns       {result.turns}"]
    lines += [f"expanded    {result.expanded}", f"visited     {result.visited}",
              f"time        {result.time_s * 1e3:.3f} ms ({result.backend})"]
    return "\n".join(lines)


@cli.command("info")
@click.argument("map_path", metavar="MAP", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--json", "as_json", is_flag=True, help="Print the facts as one JSON object.")
def info_command(map_path: Path, as_json: bool) -> int:
    """Show a map's size and cell counts."""
    from .io import load_map

    grid = load_map(map_path)
    facts: dict[str, Any] = {
        "path": str(map_path),
        "rows": grid.rows,
        "cols": grid.cols,
        "free": grid.free_count,
        "blocked": int(grid.blocked.sum()),
        "unknown": None if grid.unknown is None else int(grid.unknown.sum()),
        "resolution": grid.resolution,
        "origin": None if grid.origin is None else list(grid.origin),
    }
    if as_json:
        click.echo(json.dumps(facts))
    else:
        for key, value in facts.items():
            if value is not None:
                click.echo(f"{key:<11} {value}")
    return EXIT_OK


@cli.command("demo")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("demo-output"), show_default=True,
              help="Directory for the figure.")
def demo_command(out: Path) -> int:
    """Plan on a built-in 10x10 map with three heuristics; print metrics, write a PNG."""
    from .demo import run_demo

    run_demo(out, echo=click.echo)
    return EXIT_OK


def main(argv: list[str] | None = None) -> None:
    """Console entry point: user errors become one line on stderr and exit code 2."""
    try:
        code = cli.main(args=argv, prog_name="gridnav", standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("gridnav: error: aborted", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except click.exceptions.NoArgsIsHelpError as err:  # a bare `gridnav`: help is the answer
        click.echo(err.format_message())
        sys.exit(EXIT_OK)
    except click.exceptions.UsageError as err:
        click.echo(f"gridnav: error: {err.format_message()} (see 'gridnav {_command(argv)}--help')", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except click.exceptions.ClickException as err:
        click.echo(f"gridnav: error: {err.format_message()}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except GridnavError as err:
        click.echo(f"gridnav: error: {err}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except OSError as err:
        where = f"{err.filename}: " if getattr(err, "filename", None) else ""
        click.echo(f"gridnav: error: {where}{err.strerror or err}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except KeyboardInterrupt:
        click.echo("gridnav: interrupted", err=True)
        sys.exit(130)
    sys.exit(code if isinstance(code, int) else EXIT_OK)


def _command(argv: list[str] | None) -> str:
    args = sys.argv[1:] if argv is None else argv
    return f"{args[0]} " if args and args[0] in cli.commands else ""


if __name__ == "__main__":  # pragma: no cover
    main()
