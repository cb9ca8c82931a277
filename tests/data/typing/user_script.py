"""A user's script of the public API: tests/test_typing.py type-checks it with mypy --strict and runs it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt

import gridnav
from gridnav.viz import animate_search, plot_plan, plot_world_plan, save_figure


def cells(out: Path) -> float:
    grid: gridnav.Grid = gridnav.load_map(gridnav.examples.path("arena.map"), resolution=0.5)
    scenarios: list[gridnav.Scenario] = gridnav.load_scenarios(gridnav.examples.path("arena.map.scen"))
    planner = gridnav.Planner(grid, heuristic="octile", neighborhood=8, corner_cutting="never")
    setup: float = planner.setup_s
    total = 0.0
    for s in scenarios[:5]:
        result: gridnav.PlanResult = planner.plan(s.start, s.goal, trace=True)
        status: gridnav.PlanStatus = result.status
        path: npt.NDArray[np.int64] = result.path
        if result and status is gridnav.PlanStatus.FOUND:
            total += result.length + result.cost + result.time_s + result.setup_s
        trace: gridnav.SearchTrace | None = result.trace
        assert trace is not None and path.shape[1] == 2
    one = gridnav.plan(grid, (0, 0), (9, 9), algorithm="dijkstra", max_expansions=100, time_limit_s=1.0)
    x, y = grid.cell_to_world(1, 1)
    xs, ys = grid.cell_to_world(np.array([1, 2]), np.array([3, 4]))
    row, col = grid.world_to_cell(x, y)
    save_figure(plot_plan(grid, one, crop="path", title="arena"), out / "plan.svg")
    frames: int = animate_search(grid, planner.plan((3, 3), (40, 45), trace=True), out / "search.gif")
    try:
        gridnav.plan(grid, (0, 0), (100, 100))
    except gridnav.OutOfBoundsError as err:
        print(err)
    return total + setup + x + y + float(xs.sum() + ys.sum()) + row + col + frames


def metres(out: Path) -> float:
    robot = gridnav.WorldPlanner(gridnav.examples.path("turtlebot3_world/map.yaml"), robot_radius_m=0.2)
    route: gridnav.WorldPlan = robot.plan((-2.0, -0.5), (1.5, 0.5), simplify=True, goal_tolerance_m=0.3)
    waypoints: npt.NDArray[np.float64] = route.waypoints
    save_figure(plot_world_plan(route, crop="known"), out / "route.png")
    again = gridnav.plan_world(route.map, (-2.0, -0.5), (1.5, 0.5), robot_radius_m=0.2)
    inflated: gridnav.Grid = gridnav.inflate(route.map, 0.2)
    return route.length_m + again.length_m + float(waypoints.sum()) + inflated.free_count


def main() -> None:
    print(cells(Path(".")) + metres(Path(".")), gridnav.examples.names())


if __name__ == "__main__":
    main()
