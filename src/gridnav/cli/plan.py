"""``gridnav plan``: one query on a map, in cells or in metres."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..io.bagfiles import WRITE_SUFFIXES
from ..robot.costmap import DEFAULT_COST_SCALING
from ._group import EXIT_NO_PATH, EXIT_OK, cli
from ._params import (CELL, FOOTPRINT, MAP, POINT, POSE, POSE_TOLERANCE, Integer, Number, check_suffix, load_grid, map_inputs,
                      map_options, planning_options, reserve_outputs)

# --out formats by suffix (gridnav.io.paths), and --plot formats (gridnav.viz; .gif animates the search).
OUT_SUFFIXES = (".json", ".csv", ".yaml", ".yml")
BAG_OUT_SUFFIXES = tuple(WRITE_SUFFIXES)  # gridnav.io.rosbag, in metres only
PLOT_SUFFIXES = (".png", ".svg", ".pdf", ".jpg", ".jpeg", ".gif")
CROPS = ("known", "path")


@cli.command("plan")
@click.argument("map_path", metavar="MAP", type=MAP)
@click.option("--topic", default=None,
              help="Map topic of a ROS bag (.mcap, .db3, .bag or a rosbag2 folder); its last message is used.")
@click.option("--message", type=Integer(), default=None,
              help="With a ROS bag: the map message at this position of the topic (0 first, -1 last) [default: -1].")
@click.option("--start", type=CELL, default=None, help="Start cell as ROW,COL (with --goal).")
@click.option("--goal", type=CELL, multiple=True,
              help="Goal cell as ROW,COL (with --start); repeat for several: the path goes to the cheapest.")
@click.option("--scen", type=MAP, metavar="SCEN", default=None,
              help="Take --start and --goal from query --index of this Moving AI .scen file (x, y become ROW,COL); "
                   "example:NAME for a shipped one.")
@click.option("--index", type=Integer(min=0), default=None, help="Which query of --scen, from 0.")
@click.option("--start-xy", type=POINT, default=None, help="Start in map metres as X,Y (with --goal-xy, --robot-radius).")
@click.option("--goal-xy", type=POINT, default=None, help="Goal in map metres as X,Y.")
@click.option("--robot-radius", type=Number(min=0), default=None,
              help="Robot radius in metres: cells closer than this to a blocked cell are blocked (0 = a point); "
                   "with --start-pose, a round vehicle of this radius.")
@click.option("--start-pose", type=POSE, default=None,
              help="Start pose in map metres and radians as X,Y,YAW (yaw counter-clockwise from +x; with "
                   "--goal-pose, --turning-radius and --footprint or --robot-radius): plans a drivable pose path "
                   "(--algorithm hybrid_astar).")
@click.option("--goal-pose", type=POSE, default=None, help="Goal pose as X,Y,YAW (with --start-pose).")
@click.option("--footprint", type=FOOTPRINT, default=None,
              help="With --start-pose: the vehicle's outline as X,Y;X,Y;... corners in metres in the robot frame "
                   "(x forward, y left, the pose's point at 0,0), e.g. \"-0.2,-0.15;0.3,-0.15;0.3,0.15;-0.2,0.15\".")
@click.option("--turning-radius", type=Number(min=0, min_open=True), default=None,
              help="With --start-pose: the vehicle's minimum turning radius in metres.")
@click.option("--reverse", is_flag=True,
              help="With --start-pose: the vehicle may drive backwards (Reeds-Shepp; with --control-set, along "
                   "each primitive backwards); forward only (Dubins) without.")
@click.option("--control-set", type=MAP, metavar="FILE", default=None,
              help="With --start-pose: plan on a state lattice (--algorithm state_lattice) along the primitives of "
                   "this Nav2 control-set file (its turning radius and headings; the map's resolution must be its "
                   "grid_resolution); example:nav2_lattice/diff_0.5m_5cm.json is shipped.")
@click.option("--resample", is_flag=True,
              help="With --control-set: plan on the map resampled to the set's grid_resolution, conservatively (a "
                   "cell is blocked where any part of it was).")
@click.option("--heading-bins", type=Integer(min=1), default=None,
              help="With --start-pose: headings are binned into this many equal bins (Nav2's "
                   "angle_quantization_bins) [default: 72].")
@click.option("--goal-tolerance", type=Number(min=0), default=None,
              help="Metres: a blocked or unreachable goal moves to the nearest reachable free cell this close.")
@click.option("--pose-tolerance", type=POSE_TOLERANCE, default=None,
              help="M,RAD. With --start-pose: the path may end within M metres and RAD radians of the goal pose "
                   "(Nav2's xy and yaw goal tolerances) [default: exactly on it].")
@click.option("--start-escape", type=Number(min=0), default=None,
              help="Metres: a start inside the inflated zone moves to the nearest safe cell this close.")
@click.option("--inflation-radius", type=Number(min=0), default=None,
              help="Metres: give cells this close to walls Nav2-style costs so paths keep away.")
@click.option("--cost-scaling", type=Number(min=0), default=DEFAULT_COST_SCALING, show_default=True,
              help="Decay rate (1/m) of the inflation costs.")
@map_options
@click.option("--simplify", is_flag=True, help="Metres: fewest straight segments that keep the robot's clearance.")
@click.option("--smooth", is_flag=True,
              help="Shortcut the path (line of sight) and round its corners, keeping --clearance from obstacles; "
                   "never longer, never through a blocked or unknown cell.")
@click.option("--clearance", type=Number(min=0), default=None,
              help="With --smooth: metres (with --start-xy) or cells the smoothed path keeps from blocked and "
                   "unknown cells [default: the robot radius in metres; 0 cells].")
@click.option("--include-search", is_flag=True, help="With a bag --out: also write the searched cells as the /search grid.")
@click.option("--inflated-map", is_flag=True, help="With a bag --out: write the map inflated by the robot's radius as /map.")
@planning_options
@click.option("--json", "as_json", is_flag=True, help="Print the result as one JSON object.")
@click.option("--out", type=click.Path(dir_okay=False, allow_dash=True, path_type=Path), default=None,
              help="Also write the result to FILE, in the format its suffix names: .json, .csv (row,col cells; "
                   "x,y waypoints in metres), .yaml (nav_msgs/Path in metres), or in metres a ROS bag of /map and "
                   "/plan (.mcap, .db3 rosbag2, .bag ROS 1); - writes JSON to standard output instead of the "
                   "summary.")
@click.option("--plot", type=click.Path(dir_okay=False, allow_dash=True, path_type=Path), default=None,
              help="Draw the map, search and path to FILE: .png, .svg, .pdf or .jpg; .gif animates the search "
                   "(cells only); - writes PNG to standard output.")
@click.option("--crop", type=click.Choice(CROPS), is_flag=False, flag_value="known", default=None,
              help="With --plot: show only the known part of the map (--crop, --crop known) or the path's "
                   "neighbourhood (--crop path).")
def plan_command(map_path: Path, topic, message, start, goal, scen, index, start_xy, goal_xy, robot_radius,
                 start_pose, goal_pose, footprint, turning_radius, reverse, control_set, resample, heading_bins,
                 pose_tolerance,
                 goal_tolerance, start_escape, inflation_radius, cost_scaling, unknown, resolution, origin, simplify,
                 smooth, clearance, include_search, inflated_map, as_json, out, plot, crop, **plan_options) -> int:
    """Plan a path on MAP from --start to --goal (cells), from --start-xy to --goal-xy (metres), or a vehicle's
    drivable poses from --start-pose to --goal-pose.

    MAP is a map file or example:NAME, a map shipped with gridnav ('gridnav examples' lists them).
    """
    goal = None if not goal else goal[0] if len(goal) == 1 else list(goal)  # several --goal: the cheapest
    from ..planner import Planner

    scenario = None
    if scen is not None or index is not None:
        scenario = _scenario(scen, index, start, goal, start_xy, goal_xy)
        start, goal = scenario.start, scenario.goal
    cell_form = start is not None or goal is not None
    world_form = start_xy is not None or goal_xy is not None
    pose_form = start_pose is not None or goal_pose is not None
    if cell_form + world_form + pose_form > 1:
        raise click.UsageError("give one of --start R,C and --goal R,C (cells), --start-xy X,Y and --goal-xy X,Y "
                               "(metres) or --start-pose X,Y,YAW and --goal-pose X,Y,YAW (poses), not several")
    for a_name, a, b_name, b in (("--start", start, "--goal", goal), ("--start-xy", start_xy, "--goal-xy", goal_xy),
                                 ("--start-pose", start_pose, "--goal-pose", goal_pose)):
        if (a is None) != (b is None):
            missing, present = (a_name, b_name) if a is None else (b_name, a_name)
            raise click.UsageError(f"Missing option '{missing}' (it goes with {present})")
    if not (cell_form or world_form or pose_form):
        raise click.UsageError("Missing option '--start' and '--goal' (cells), '--start-xy' and '--goal-xy' (metres), "
                               "or '--start-pose' and '--goal-pose' (poses)")
    vehicle_options = {"--footprint": footprint, "--turning-radius": turning_radius, "--reverse": reverse or None,
                       "--control-set": control_set, "--heading-bins": heading_bins, "--pose-tolerance": pose_tolerance,
                       "--resample": resample or None}
    if not pose_form:
        given = [name for name, value in vehicle_options.items() if value is not None]
        if given:
            verb = "applies" if len(given) == 1 else "apply"
            raise click.UsageError(f"{', '.join(given)} {verb} to --start-pose/--goal-pose (a vehicle's poses)")
    # Reserved first: an output that is one of the inputs is refused as such, whatever its suffix.
    files = reserve_outputs({"--out": out, "--plot": plot}, map_inputs(map_path) + ([scen] if scen is not None else []))
    out_format = _format(out, OUT_SUFFIXES + BAG_OUT_SUFFIXES, "--out", ".json")
    bag_out = out_format in BAG_OUT_SUFFIXES
    if (include_search or inflated_map) and not bag_out:
        raise click.UsageError("--include-search and --inflated-map apply to a bag --out (.mcap, .db3, .bag)")
    bag_options = {name: value for name, value in (("topic", topic), ("index", message)) if value is not None}
    plot_format = _format(plot, PLOT_SUFFIXES, "--plot", ".png")
    if crop is not None and plot is None:
        raise click.UsageError("--crop shapes the figure of --plot FILE; give --plot too")
    if clearance is not None and not smooth:
        raise click.UsageError("--clearance applies to --smooth; add --smooth")
    robot_options = {"--robot-radius": robot_radius, "--goal-tolerance": goal_tolerance, "--start-escape": start_escape,
                     "--inflation-radius": inflation_radius, "--simplify": simplify or None}
    if pose_form:
        refused = [name for name, value in (("--goal-tolerance", goal_tolerance), ("--start-escape", start_escape),
                                            ("--simplify", simplify or None), ("--smooth", smooth or None),
                                            ("--include-search", include_search or None)) if value is not None]
        if refused:
            verb = "applies" if len(refused) == 1 else "apply"
            fix = ("; a pose search ends near its goal with --pose-tolerance M,RAD" if goal_tolerance is not None
                   else " (a pose path is drivable as it is)")
            raise click.UsageError(f"{', '.join(refused)} {verb} to cells or --start-xy/--goal-xy, not to a vehicle's "
                                   f"poses{fix}")
        if (footprint is None) == (robot_radius is None):
            raise click.UsageError("--start-pose/--goal-pose need the vehicle's shape: --footprint \"X,Y;X,Y;...\" "
                                   "or --robot-radius R (a round vehicle), one of them")
        from ..kinematic.vehicle import Vehicle

        if pose_tolerance is not None:  # a negative part is the search's typed error naming it: exit 2
            plan_options["goal_tolerance"] = pose_tolerance

        if resample and control_set is None:
            raise click.UsageError("--resample brings the map to a control set's resolution; give --control-set FILE")
        if control_set is not None:
            lattice_refused = [name for name, value in (("--turning-radius", turning_radius),
                                                        ("--heading-bins", heading_bins)) if value is not None]
            if lattice_refused:
                raise click.UsageError(f"{', '.join(lattice_refused)}: a control set carries the lattice's turning "
                                       "radius and headings; leave them out with --control-set")
            from ..lattice import load_control_set

            # A file that breaks a rule of Nav2's format is the loader's typed error naming the primitive: exit 2.
            vehicle = Vehicle(footprint=footprint, radius=robot_radius if footprint is None else None,
                              control_set=load_control_set(control_set))
            if reverse:
                plan_options["allow_reverse"] = True
        else:
            if turning_radius is None:
                raise click.UsageError("--start-pose/--goal-pose need --turning-radius R, the vehicle's tightest turn "
                                       "in metres (or --control-set FILE, a state lattice's primitives)")
            # A bad footprint (crossing edges, too few corners) is the Vehicle's typed error: one line, exit 2.
            vehicle = Vehicle(footprint=footprint, radius=robot_radius if footprint is None else None,
                              min_turning_radius=turning_radius, motion="reeds_shepp" if reverse else "dubins")
            if heading_bins is not None:
                plan_options["heading_bins"] = heading_bins
    if world_form or pose_form:
        if world_form and robot_radius is None:
            raise click.UsageError("--start-xy/--goal-xy need --robot-radius R in metres (0 for a point robot)")
        if plot_format == ".gif":
            raise click.BadParameter("an animation (.gif) shows a search in cells; use .png, .svg, .pdf or .jpg "
                                     "for a plan in metres", param_hint="--plot")
        if bag_out:
            from ..io.rosbag import _rosbags

            _rosbags()  # a missing extra fails before the map is read
        grid = load_grid(map_path, unknown, resolution, origin, **bag_options)
        if resample and grid.resolution is not None:
            grid = grid.resampled(vehicle.control_set.grid_resolution)
        if grid.resolution is None:
            ends = "--start-pose/--goal-pose (poses" if pose_form else "--start-xy/--goal-xy (metres"
            raise click.UsageError(
                f"{map_path} has no resolution, so {ends}) cannot be placed on it: a Moving AI "
                "map, ASCII grid or plain image is in cells; give --resolution M (metres per cell) and --origin X,Y "
                "(default 0,0), or plan in cells with --start R,C --goal R,C"
            )
        if pose_form:
            return _plan_poses(grid, vehicle, start_pose, goal_pose, inflation_radius, cost_scaling, inflated_map,
                               as_json, out, out_format, plot, crop, plan_options, files)
        return _plan_world(grid, start_xy, goal_xy, robot_radius, goal_tolerance, start_escape, inflation_radius,
                           cost_scaling, simplify, smooth, clearance, include_search, inflated_map, as_json, out,
                           out_format, plot, crop, plan_options, files)
    given = [name for name, value in robot_options.items() if value is not None]
    if given:
        verb = "applies" if len(given) == 1 else "apply"
        raise click.UsageError(f"{', '.join(given)} {verb} to --start-xy/--goal-xy (metres), not to cells")
    if bag_out:
        raise click.BadParameter(f"{str(out)!r}: a bag holds a plan in metres; plan with --start-xy and --goal-xy",
                                 param_hint="--out")

    grid = load_grid(map_path, unknown, resolution, origin, **bag_options)
    if scenario is not None and (scenario.height, scenario.width) != grid.shape:
        raise click.BadParameter(f"query {index} of {str(scen)!r} is for a {scenario.width}x{scenario.height} map "
                                 f"({scenario.map_name}), but {str(map_path)!r} is {grid.cols}x{grid.rows}",
                                 param_hint="--scen")
    planner = Planner(grid, **plan_options)
    result = planner.plan(start, goal, trace=plot is not None)
    record = result.to_dict()
    smoothed = None
    if smooth and result:
        from ..geometry import path_length
        from ..smoothing import shortcut, smooth_path

        o = planner.options
        pulled = shortcut(grid, result.path, nodes=o.nodes, corner_cutting=o.corner_cutting)
        smoothed = smooth_path(grid, pulled, clearance=0.0 if clearance is None else clearance, nodes=o.nodes)
        record["smoothed"] = {"path": smoothed.tolist(), "length": path_length(smoothed),
                              "clearance": 0.0 if clearance is None else clearance}
    if _is_stdout(out) or _is_stdout(plot):
        pass  # standard output carries the file instead of the summary
    elif as_json:
        click.echo(json.dumps(record))
    else:
        click.echo(_summary(result, planner))
        if smoothed is not None:
            click.echo(f"smoothed    {record['smoothed']['length']:.6g} long, {len(smoothed)} points")
        if result.goal_index is not None:
            click.echo(f"goal        {','.join(map(str, result.path[-1].tolist()))} (--goal number {result.goal_index + 1})")
    if out is not None:
        from ..io.paths import format_plan

        files["--out"].commit_text(format_plan(result, out_format, record))  # the --json object, smoothed too
        _say_wrote(out, as_json or _is_stdout(out) or _is_stdout(plot))
    if plot is not None:
        from ..viz import animate_search, plot_plan, save_figure

        o = planner.options
        if planner.spec.path_kind == "polyline":
            title = _title(grid, f"{o.algorithm}, {o.nodes}", result)
        else:
            title = _title(grid, f"{o.algorithm}, {o.effective_heuristic}, {o.neighborhood} neighbours", result)
        shown_goal = goal if not isinstance(goal, list) else tuple(result.path[-1]) if result else None
        if plot_format == ".gif":
            animate_search(grid, result, files["--plot"], title=title, start=start, goal=shown_goal, crop=crop)
        else:
            save_figure(plot_plan(grid, result, start=start, goal=shown_goal, title=title, crop=crop,
                                  smoothed=smoothed), files["--plot"])
        _say_wrote(plot, as_json or _is_stdout(out) or _is_stdout(plot))
    return EXIT_OK if result else EXIT_NO_PATH


def _say_wrote(path, quiet: bool) -> None:
    """The summary's line for a file written, as ``gridnav field`` has it; none when standard output is JSON or a file."""
    if not quiet:
        click.echo(f"wrote       {path}")


def _title(grid, what: str, result, length_m: float | None = None) -> str:
    """The figure's title: the map's name, what was planned, and the outcome with the path's length."""
    from ..viz import _source_name

    if result:
        outcome = f"length {result.length:.2f} cells" if length_m is None else f"length {length_m:.2f} m"
    else:
        outcome = result.status.value
    return f"{_source_name(grid)}: {what}\n{outcome}"


def _plan_world(grid, start_xy, goal_xy, robot_radius, goal_tolerance, start_escape, inflation_radius,
                cost_scaling, simplify, smooth, clearance, include_search, inflated_map, as_json, out, out_format, plot,
                crop, plan_options,
                files) -> int:
    from ..robot import WorldPlanner

    planner = WorldPlanner(grid, robot_radius_m=robot_radius, inflation_radius_m=inflation_radius,
                           cost_scaling_factor=cost_scaling, **plan_options)
    route = planner.plan(start_xy, goal_xy, goal_tolerance_m=goal_tolerance, start_escape_m=start_escape,
                         simplify=simplify, smooth=smooth, clearance_m=clearance, trace=include_search)
    record = route.to_dict()
    if _is_stdout(out) or _is_stdout(plot):
        if route.reason:  # standard output carries the file instead of the summary: the reason goes to stderr
            click.echo(f"{route.status.value}: {route.reason}", err=True)
    elif as_json:
        click.echo(json.dumps(record))
    else:
        click.echo(_summary(route.result, planner.planner))
        if route:
            click.echo(f"length_m    {route.length_m:.6g}")
            click.echo(f"waypoints   {len(route.waypoints)}")
        if route.start_escaped:
            click.echo(f"start moved {route.start_moved_m:.3f} m to cell {tuple(route.start_cell)}")
        if route.goal_adjusted:
            click.echo(f"goal moved  {route.goal_offset_m:.3f} m to cell {tuple(route.goal_cell)}")
        if route.reason:
            click.echo(f"reason      {route.reason}")
    if out_format in BAG_OUT_SUFFIXES:
        route.to_bag(files["--out"], inflated=inflated_map, search=include_search)
    elif out is not None:
        files["--out"].commit_text(route.to_text(out_format))
    if out is not None:
        _say_wrote(out, as_json or _is_stdout(out) or _is_stdout(plot))
    if plot is not None:
        from ..viz import plot_world_plan, save_figure

        title = _title(grid, f"robot radius {robot_radius:g} m", route.result, route.length_m)
        save_figure(plot_world_plan(route, title=title, crop=crop), files["--plot"])
        _say_wrote(plot, as_json or _is_stdout(out) or _is_stdout(plot))
    return EXIT_OK if route else EXIT_NO_PATH


def _plan_poses(grid, vehicle, start_pose, goal_pose, inflation_radius, cost_scaling, inflated_map, as_json, out,
                out_format, plot, crop, plan_options, files) -> int:
    from ..robot import WorldPlanner

    planner = WorldPlanner(grid, vehicle=vehicle, inflation_radius_m=inflation_radius, cost_scaling_factor=cost_scaling,
                           **plan_options)
    route = planner.plan(start_pose, goal_pose)
    record = route.to_dict()
    if _is_stdout(out) or _is_stdout(plot):
        pass  # standard output carries the file instead of the summary
    elif as_json:
        click.echo(json.dumps(record))
    else:
        click.echo(_summary(route.result, planner.planner, turns=False))
        if route:
            reverse = int((route.directions < 0).sum())
            cusps = int((route.directions[1:] != route.directions[:-1]).sum())
            click.echo(f"length_m    {route.length_m:.6g}")
            click.echo(f"poses       {len(route.poses)} ({reverse} in reverse, {cusps} change{'' if cusps == 1 else 's'} of direction)")
        if route.reason:
            click.echo(f"reason      {route.reason}")
    if out_format in BAG_OUT_SUFFIXES:
        route.to_bag(files["--out"], inflated=inflated_map)
    elif out is not None:
        files["--out"].commit_text(route.to_text(out_format))
    if plot is not None:
        from ..viz import plot_world_plan, save_figure

        options = planner.planner.options
        if vehicle.control_set is not None:
            cs = vehicle.control_set
            motion = "forward and reverse" if options.allow_reverse else "forward only"
            what = f"{cs.motion_model} control set, turning radius {cs.turning_radius:g} m, {motion}"
        else:
            motion = "forward and reverse" if vehicle.reverses else "forward only"
            what = f"turning radius {vehicle.min_turning_radius:g} m, {motion}"
        title = _title(grid, f"{options.algorithm}, {what}", route.result, route.length_m)
        save_figure(plot_world_plan(route, title=title, crop=crop), files["--plot"])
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


def _format(path, suffixes, what: str, default: str) -> str | None:
    """The format an output is written in: its suffix, or ``default`` for standard output, a device or a FIFO."""
    if path is None:
        return None
    if _is_stdout(path) or (not path.suffix and path.exists() and not path.is_file() and not path.is_dir()):
        return default  # no suffix names a format there: JSON (PNG for a figure)
    return check_suffix(path, suffixes, what)


def _is_stdout(path) -> bool:
    return path is not None and str(path) == "-"


def _summary(result, planner, turns: bool = True) -> str:
    lines = [f"status      {result.status.value}"]
    if result:
        lines += [f"length      {result.length:.6g}", f"cost        {result.cost:.6g}",
                  f"path_nodes  {result.path_nodes}"] + ([f"turns       {result.turns}"] if turns else [])
    lines += [f"expanded    {result.expanded}", f"visited     {result.visited}",
              f"time        {result.time_s * 1e3:.3f} ms (the search, {result.backend} engine)"]
    if planner.setup_s > 0:
        lines.append(f"setup       {planner.setup_s * 1e3:.3f} ms (once per process: {planner.setup_detail}; "
                     "not part of time)")
    return "\n".join(lines)
