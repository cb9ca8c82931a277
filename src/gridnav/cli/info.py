"""``gridnav info``: what a map file holds."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import click

from . import EXIT_OK, cli


@cli.command("info")
@click.argument("map_path", metavar="MAP", type=click.Path(path_type=Path))
@click.option("--json", "as_json", is_flag=True, help="Print the facts as one JSON object.")
@click.option("--unknown", type=click.Choice(["blocked", "free"]), default=None,
              help="How unknown cells of a ROS map or image count [default: blocked].")
@click.option("--topic", default=None, help="A ROS bag's map topic: show that map (its last message).")
@click.option("--index", type=int, default=None, help="With a ROS bag: the map message at this position of the topic (0 first, -1 last).")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="A ROS bag: draw its map (/map or --topic), /search grid and paths to FILE.png.")
def info_command(map_path: Path, as_json: bool, unknown: str | None, topic: str | None, index: int | None,
                 plot: Path | None) -> int:
    """Show a map's size, resolution, origin and free/occupied/unknown cell counts.

    For a ROS bag (.mcap, .db3, .bag or a rosbag2 folder) without --topic: list
    its topics, with the size, resolution and origin of each map topic.
    """
    from ..io import load_map
    from ..io.rosbag import is_bag

    if plot is not None:
        from ._params import check_writable

        if not is_bag(map_path):
            raise click.BadParameter("draws a ROS bag (.mcap, .db3, .bag or a rosbag2 folder)", param_hint="--plot")
        check_writable(plot, "--plot")
    if is_bag(map_path) and topic is None and index is None:
        return _bag_info(map_path, as_json, plot)
    options = {} if unknown is None else {"unknown": unknown}
    if topic is not None:
        options["topic"] = topic
    if index is not None:
        options["index"] = index
    grid = load_map(map_path, **options)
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
    if topic is not None:
        facts["topic"] = topic
    if index is not None:
        facts["index"] = index
    if grid.unknown is not None:  # maps that know unknown cells: blocked = occupied (+ unknown when planned blocked)
        facts["occupied"] = int((grid.blocked & ~grid.unknown).sum())
    if grid.resolution is not None:
        facts["width_m"] = round(grid.cols * grid.resolution, 9)
        facts["height_m"] = round(grid.rows * grid.resolution, 9)
    if as_json:
        click.echo(json.dumps(facts))
    else:
        for key, value in facts.items():
            if value is not None:
                click.echo(f"{key:<11} {value}")
    if plot is not None:
        _plot_bag(map_path, topic, plot)
    return EXIT_OK


def _bag_info(path: Path, as_json: bool, plot: Path | None) -> int:
    from ..io.rosbag import describe_bag

    topics = describe_bag(path)
    if as_json:
        click.echo(json.dumps({"path": str(path), "topics": topics}))
    else:
        click.echo(f"{'path':<11} {path}")
        width = max([len(t["topic"]) for t in topics] + [5])
        for t in topics:
            line = f"{'topic':<11} {t['topic']:<{width}}  {t['type']}  {t['messages']} message{'s' if t['messages'] != 1 else ''}"
            if "width" in t:
                line += (f"  {t['width']}x{t['height']} cells  {t['resolution']:g} m/cell"
                         f"  origin {t['origin'][0]:g},{t['origin'][1]:g}")
            click.echo(line)
    if plot is not None:
        _plot_bag(path, None, plot)
    return EXIT_OK


def _plot_bag(path: Path, topic: str | None, plot: Path) -> None:
    from ..viz import plot_bag, save_figure

    save_figure(plot_bag(path, topic=topic), plot)
