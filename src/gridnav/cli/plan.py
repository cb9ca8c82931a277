"""``gridnav plan``: one query on a map, in cells or in metres."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..robot.costmap import DEFAULT_COST_SCALING
from . import EXIT_NO_PATH, EXIT_OK, cli
from ._params import CELL, POINT, check_writable, planning_options

OUT_SUFFIXES = (".json", ".csv", ".yaml", ".yml")


@cli.command("plan")
@click.argument("map_path", metavar="MAP", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--start", type=CELL, default=None, help="Start cell as ROW,COL (with --goal).")
@click.option("--goal", type=CELL, multiple=True,
              help="Goal cell as ROW,COL (with --start); repeat for several: the path goes to the cheapest.")
@click.option("--scen", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Take --start and --goal from query --index of this Moving AI .scen file (x, y become ROW,COL).")
@click.option("--index", type=click.IntRange(min=0), default=None, help="Which query of --scen, from 0.")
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
@planning_options
@click.option("--json", "as_json", is_flag=True, help="Print the result as one JSON object.")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write the result to FILE: JSON; with --start-xy by suffix (.json, .csv waypoints, "
                   ".yaml nav_msgs/Path).")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path), default=None, help="Draw the map, search and path to FILE.png.")
def plan_command(map_path: Path, start, goal, scen, index, start_xy, goal_xy, robot_radius, goal_tolerance, start_escape,
                 inflation_radius, cost_scaling, unknown, simplify, as_json, out, plot, **plan_options) -> int:
    """Plan a path on MAP from --start to --goal (cells), or from --start-xy to --goal-xy (metres)."""
    goal = None if not goal else goal[0] if len(goal) == 1 else list(goal)  # several --goal: the cheapest
    from ..io import load_map
    from ..io.atomic import atomic_write_text
    from ..planner import Planner

    scenario = None
    if scen is not None or index is not None:
        scenario = _scenario(scen, index, start, goal, start_xy, goal_xy)
        start, goal = scenario.start, scenario.goal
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
    if world_form:
        if robot_radius is None:
            raise click.UsageError("--start-xy/--goal-xy need --robot-radius R in metres (0 for a point robot)")
        if out is not None and out.suffix.lower() not in OUT_SUFFIXES:
            raise click.BadParameter(f"{str(out)!r} must end in {', '.join(OUT_SUFFIXES)}", param_hint="--out")
        check_writable(out, "--out")
        check_writable(plot, "--plot")
        return _plan_world(map_path, start_xy, goal_xy, robot_radius, goal_tolerance, start_escape, inflation_radius,
                           cost_scaling, unknown, simplify, as_json, out, plot, plan_options)
    given = [name for name, value in robot_options.items() if value is not None]
    if given:
        raise click.UsageError(f"{', '.join(given)} apply to --start-xy/--goal-xy (metres), not to cells")

    check_writable(out, "--out")
    check_writable(plot, "--plot")
    grid = load_map(map_path) if unknown is None else load_map(map_path, unknown=unknown)
    if scenario is not None and (scenario.height, scenario.width) != grid.shape:
        raise click.BadParameter(f"query {index} of {str(scen)!r} is for a {scenario.width}x{scenario.height} map "
                                 f"({scenario.map_name}), but {str(map_path)!r} is {grid.cols}x{grid.rows}",
                                 param_hint="--scen")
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


def _plan_world(map_path, start_xy, goal_xy, robot_radius, goal_tolerance, start_escape, inflation_radius,
                cost_scaling, unknown, simplify, as_json, out, plot, plan_options) -> int:
    from ..robot import WorldPlanner
    from ..io.atomic import atomic_write_text

    planner = WorldPlanner(map_path, robot_radius_m=robot_radius, inflation_radius_m=inflation_radius,
                           cost_scaling_factor=cost_scaling, unknown=unknown, **plan_options)
    route = planner.plan(start_xy, goal_xy, goal_tolerance_m=goal_tolerance, start_escape_m=start_escape,
                         simplify=simplify)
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
    if out is not None:
        from ..io.paths import format_path

        atomic_write_text(out, format_path(route, out.suffix.lower()))
    if plot is not None:
        from ..viz import plot_world_plan, save_figure

        title = f"robot radius {robot_radius:g} m: {route.status.value}"
        if route:
            title += f", {route.length_m:.2f} m"
        save_figure(plot_world_plan(route, title=title), plot)
    return EXIT_OK if route else EXIT_NO_PATH


def _scenario(scen, index, start, goal, start_xy, goal_xy):
    """Query ``index`` of the scenario file ``scen`` (its cells already (row, col))."""
    from ..io import load_scenarios

    if scen is None or index is None:
        raise click.UsageError("--scen FILE and --index N go together")
    if any(v is not None for v in (start, goal, start_xy, goal_xy)):
        raise click.UsageError("--scen/--index give the start and goal; leave out --start, --goal, --start-xy, --goal-xy")
    scenarios = load_scenarios(scen)
    if index >= len(scenarios):
        raise click.BadParameter(f"{index}: {str(scen)!r} has {len(scenarios)} queries (0..{len(scenarios) - 1})",
                                 param_hint="--index")
    return scenarios[index]


def _summary(result) -> str:
    lines = [f"status      {result.status.value}"]
    if result:
        lines += [f"length      {result.length:.6g}", f"cost        {result.cost:.6g}",
                  f"path_nodes  {result.path_nodes}", f"turns       {result.turns}"]
    lines += [f"expanded    {result.expanded}", f"visited     {result.visited}",
              f"time        {result.time_s * 1e3:.3f} ms ({result.backend})"]
    return "\n".join(lines)
