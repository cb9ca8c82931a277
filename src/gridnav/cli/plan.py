"""``gridnav plan``: one query on a map, in cells or in metres."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..robot.costmap import DEFAULT_COST_SCALING
from . import EXIT_NO_PATH, EXIT_OK, cli
from ._params import CELL, POINT, check_writable, planning_options

OUT_SUFFIXES = (".json", ".csv", ".yaml", ".yml")
BAG_OUT_SUFFIXES = (".mcap", ".db3", ".bag")


@cli.command("plan")
@click.argument("map_path", metavar="MAP", type=click.Path(path_type=Path))
@click.option("--topic", default=None,
              help="Map topic of a ROS bag (.mcap, .db3, .bag or a rosbag2 folder); its last message is used.")
@click.option("--index", type=int, default=None,
              help="With a ROS bag: the map message at this position of the topic (0 first, -1 last) [default: -1].")
@click.option("--start", type=CELL, default=None, help="Start cell as ROW,COL (with --goal).")
@click.option("--goal", type=CELL, multiple=True,
              help="Goal cell as ROW,COL (with --start); repeat for several: the path goes to the cheapest.")
@click.option("--start-xy", type=POINT, default=None, help="Start in map metres as X,Y (with --goal-xy, --robot-radius).")
@click.option("--goal-xy", type=POINT, default=None, help="Goal in map metres as X,Y.")
@click.option("--robot-radius", type=click.FloatRange(min=0), default=None,
              help="Robot radius in metres: cells closer than this to a blocked cell are blocked (0 = a point).")
@click.option("--goal-tolerance", type=click.FloatRange(min=0), default=None,
              help="Metres: a blocked or unreachable goal moves to the nearest reachable free cell this close.")
@click.option("--start-escape", type=click.FloatRange(min=0), default=None,
              help="Metres: a start inside the inflated zone moves to the nearest safe cell this close.")
@click.option("--inflation-radius", type=click.FloatRange(min=0), default=None,
              help="Metres: give cells this close to walls Nav2-style costs so paths keep away.")
@click.option("--cost-scaling", type=click.FloatRange(min=0), default=DEFAULT_COST_SCALING, show_default=True,
              help="Decay rate (1/m) of the inflation costs.")
@click.option("--unknown", type=click.Choice(["blocked", "free"]), default=None,
              help="How unknown cells of a ROS map or image plan [default: blocked].")
@click.option("--simplify", is_flag=True, help="Keep only the turns and the ends as waypoints.")
@click.option("--include-search", is_flag=True, help="With a bag --out: also write the searched cells as the /search grid.")
@click.option("--inflated-map", is_flag=True, help="With a bag --out: write the map inflated by the robot's radius as /map.")
@planning_options
@click.option("--json", "as_json", is_flag=True, help="Print the result as one JSON object.")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write the result to FILE: JSON; with --start-xy by suffix (.json, .csv waypoints, "
                   ".yaml nav_msgs/Path, or a ROS bag of /map and /plan: .mcap, .db3 rosbag2, .bag ROS 1).")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path), default=None, help="Draw the map, search and path to FILE.png.")
def plan_command(map_path: Path, topic, index, start, goal, start_xy, goal_xy, robot_radius, goal_tolerance, start_escape,
                 inflation_radius, cost_scaling, unknown, simplify, include_search, inflated_map, as_json, out, plot,
                 **plan_options) -> int:
    """Plan a path on MAP from --start to --goal (cells), or from --start-xy to --goal-xy (metres)."""
    goal = None if not goal else goal[0] if len(goal) == 1 else list(goal)  # several --goal: the cheapest
    from ..io import load_map
    from ..io.atomic import atomic_write_text
    from ..planner import Planner

    cell_form = start is not None or goal is not None
    world_form = start_xy is not None or goal_xy is not None
    if cell_form and world_form:
        raise click.UsageError("give either --start R,C and --goal R,C, or --start-xy X,Y and --goal-xy X,Y, not both")
    for a_name, a, b_name, b in (("--start", start, "--goal", goal), ("--start-xy", start_xy, "--goal-xy", goal_xy)):
        if (a is None) != (b is None):
            missing, present = (a_name, b_name) if a is None else (b_name, a_name)
            raise click.UsageError(f"Missing option '{missing}' (it goes with {present})")
    if not (cell_form or world_form):
        raise click.UsageError("Missing option '--start' and '--goal' (cells), or '--start-xy' and '--goal-xy' (metres)")
    robot_options = {"--robot-radius": robot_radius, "--goal-tolerance": goal_tolerance, "--start-escape": start_escape,
                     "--inflation-radius": inflation_radius}
    map_options = {} if unknown is None else {"unknown": unknown}
    if topic is not None:
        map_options["topic"] = topic
    if index is not None:
        map_options["index"] = index
    bag_out = out is not None and out.suffix.lower() in BAG_OUT_SUFFIXES
    if (include_search or inflated_map) and not bag_out:
        raise click.UsageError("--include-search and --inflated-map apply to a bag --out (.mcap, .db3, .bag)")
    if world_form:
        if robot_radius is None:
            raise click.UsageError("--start-xy/--goal-xy need --robot-radius R in metres (0 for a point robot)")
        if out is not None and out.suffix.lower() not in OUT_SUFFIXES + BAG_OUT_SUFFIXES:
            raise click.BadParameter(f"{str(out)!r} must end in {', '.join(OUT_SUFFIXES + BAG_OUT_SUFFIXES)}",
                                     param_hint="--out")
        check_writable(out, "--out")
        check_writable(plot, "--plot")
        if bag_out:
            from ..io.rosbag import _rosbags

            _rosbags()  # a missing extra fails before planning
        return _plan_world(map_path, map_options, start_xy, goal_xy, robot_radius, goal_tolerance, start_escape,
                           inflation_radius, cost_scaling, unknown, simplify, include_search, inflated_map, as_json,
                           out, plot, plan_options)
    given = [name for name, value in robot_options.items() if value is not None]
    if given:
        raise click.UsageError(f"{', '.join(given)} apply to --start-xy/--goal-xy (metres), not to cells")

    if bag_out:
        raise click.BadParameter(f"{str(out)!r}: a bag holds a plan in metres; plan with --start-xy and --goal-xy",
                                 param_hint="--out")
    check_writable(out, "--out")
    check_writable(plot, "--plot")
    grid = load_map(map_path, **map_options)
    planner = Planner(grid, **plan_options)
    result = planner.plan(start, goal, trace=plot is not None)
    record = result.to_dict()
    if as_json:
        click.echo(json.dumps(record))
    else:
        click.echo(_summary(result))
        if result.goal_index is not None:
            click.echo(f"goal        {','.join(map(str, result.path[-1].tolist()))} (--goal number {result.goal_index + 1})")
    if out is not None:
        atomic_write_text(out, json.dumps(record, indent=2) + "\n")
    if plot is not None:
        from ..viz import plot_plan, save_figure

        o = planner.options
        title = f"{o.algorithm}, {o.effective_heuristic}, {o.neighborhood} neighbours: {result.status.value}"
        shown_goal = goal if not isinstance(goal, list) else tuple(result.path[-1]) if result else None
        save_figure(plot_plan(grid, result, start=start, goal=shown_goal, title=title), plot)
    return EXIT_OK if result else EXIT_NO_PATH


def _plan_world(map_path, map_options, start_xy, goal_xy, robot_radius, goal_tolerance, start_escape, inflation_radius,
                cost_scaling, unknown, simplify, include_search, inflated_map, as_json, out, plot, plan_options) -> int:
    from ..io import load_map
    from ..io.atomic import atomic_write_text
    from ..io.rosbag import is_bag
    from ..robot import WorldPlanner

    source = map_path
    if "topic" in map_options or "index" in map_options or is_bag(map_path):
        source, unknown = load_map(map_path, **map_options), None  # the loader applied --unknown
    planner = WorldPlanner(source, robot_radius_m=robot_radius, inflation_radius_m=inflation_radius,
                           cost_scaling_factor=cost_scaling, unknown=unknown, **plan_options)
    route = planner.plan(start_xy, goal_xy, goal_tolerance_m=goal_tolerance, start_escape_m=start_escape,
                         simplify=simplify, trace=include_search)
    record = route.to_dict()
    if as_json:
        click.echo(json.dumps(record))
    else:
        click.echo(_summary(route.result))
        if route:
            click.echo(f"length_m    {route.length_m:.6g}")
            click.echo(f"waypoints   {len(route.waypoints)}")
        if route.start_escaped:
            click.echo(f"start moved {route.start_moved_m:.3f} m to cell {tuple(route.start_cell)}")
        if route.goal_adjusted:
            click.echo(f"goal moved  {route.goal_offset_m:.3f} m to cell {tuple(route.goal_cell)}")
        if route.reason:
            click.echo(f"reason      {route.reason}")
    if out is not None and out.suffix.lower() in BAG_OUT_SUFFIXES:
        route.to_bag(out, inflated=inflated_map, search=include_search)
    elif out is not None:
        from ..io.paths import format_path

        atomic_write_text(out, format_path(route, out.suffix.lower()))
    if plot is not None:
        from ..viz import plot_world_plan, save_figure

        title = f"robot radius {robot_radius:g} m: {route.status.value}"
        if route:
            title += f", {route.length_m:.2f} m"
        save_figure(plot_world_plan(route, title=title), plot)
    return EXIT_OK if route else EXIT_NO_PATH


def _summary(result) -> str:
    lines = [f"status      {result.status.value}"]
    if result:
        lines += [f"length      {result.length:.6g}", f"cost        {result.cost:.6g}",
                  f"path_nodes  {result.path_nodes}", f"turns       {result.turns}"]
    lines += [f"expanded    {result.expanded}", f"visited     {result.visited}",
              f"time        {result.time_s * 1e3:.3f} ms ({result.backend})"]
    return "\n".join(lines)
