"""Hybrid A* (``algorithm="hybrid_astar"``) against pathplanning 0.2.0's C++ ``hybrid_astar``, every path checked.

Run by hand (not in CI), from a ``make venv`` set-up with the bench extra (``make bench-hybrid``)::

    .venv/bin/python bench/hybrid_astar.py [--queries 10] [--backend auto|python] [--no-peer]

- **Maps.** The shipped TurtleBot3 world (``gridnav.examples``, 384 x 384 cells of 0.05 m: the
  147,456 cells of Nav2's quoted figure), Nav2's depot map from the shared data
  (``<data>/ros/nav2_depot/depot.yaml``; left out with a message when absent) and two 512 x 512
  Moving AI maps, ``AR0011SR`` and ``Aftershock``, read as 0.05 m cells (``--movingai-resolution``).
  Unknown cells are blocked (``load_map``'s default).
- **Robot.** A 0.5 x 0.3 m rectangle with the reference point (``base_link``) at its centre, as
  Nav2's footprint is given about ``base_link`` and as pathplanning places its rectangle (it takes
  a length and a width only, centred on the pose); turning radius 0.5 m; 72 heading bins;
  Reeds-Shepp (forward and reverse) and Dubins (forward only) runs.
- **Queries.** Seeded random pose pairs whose positions are 2-10 m apart; a pose counts as free
  when gridnav's ``FootprintChecker`` says free AND the independent shapely validator
  (``tests/pose_oracle.py``) clears the footprint from every blocked square and the map's edge by
  1e-6 cells. The same poses go to both planners.
- **Peer.** pathplanning (PyPI ``pathplanning``, C++ search behind ctypes), ``plan_continuous(...,
  planner="hybrid_astar")`` on an ``AckermannGridSpace`` with the same occupancy (its row 0 is the
  bottom of the map, gridnav's the top: the array is flipped, and :func:`flip_check` proves it with a
  query whose answer is known), origin and resolution in metres, the same rectangle, wheelbase
  0.3 m with the steering angle ``atan(0.3 / R)`` (its turning radius ``wheelbase / tan(steer)`` is
  R), 72 heading bins, cells of the map's resolution, goal tolerances of 1e-6 m and 1e-6 rad (so
  that it too ends on the goal pose), ``allow_reverse`` as the motion; its other settings are its
  defaults (reverse penalty 2.0, as gridnav's).
- **Limits.** Both planners get ``--max-expansions`` (default 100,000, pathplanning's default) and
  ``--time-limit`` seconds per query (default 10).
- **Timing.** Each query is timed once per planner, the two taking turns query by query, the order
  alternating; a query under 2 ms runs ``--repeats`` times back to back, the fastest counting.
  gridnav is timed through the public ``Planner.plan`` (one ``Planner`` per map and motion, after a
  warm-up), pathplanning through ``plan_continuous`` (its space built once per map, untimed).
- **Checks.** Every returned path of both planners goes through ``check_pose_path`` of
  ``tests/pose_oracle.py``: the footprint at every pose and at ten poses along each step's arc
  clear of the blocked squares and inside the map, curvature at most 1 / R, never sideways, forward
  only for Dubins, directions those of the motion, at most one cell apart, from the start to the
  goal. pathplanning lists no direction for its first pose (0) and lists a cusp's pose once; its
  paths are put in gridnav's convention first (the first direction is the second's, a cusp's pose
  listed again with the direction leaving it), which changes no pose. Path lengths (the validator's,
  along the arcs) are divided by the obstacle-free optimum (``gridnav.kinematic.curves``).

Results, with the exact command, the load average at start and end and the versions:
``bench/results/hybrid_astar.json`` and ``hybrid_astar.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
import traceback
from importlib import metadata
from pathlib import Path

import numpy as np

import gridnav
from gridnav.kinematic import curves
from gridnav.kinematic.footprint import FootprintChecker

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "tests"))
from pathplanning_peer import peer_version  # noqa: E402  (the version check every pathplanning benchmark makes)
from peers import machine  # noqa: E402  (the machine record every benchmark writes)
from pose_oracle import between, blocked_squares, body, check_pose_path  # noqa: E402  (the independent validator)

import shapely  # noqa: E402

FOOTPRINT = [(-0.25, -0.15), (0.25, -0.15), (0.25, 0.15), (-0.25, 0.15)]  # 0.5 x 0.3 m, base_link at the centre
LENGTH_M, WIDTH_M = 0.5, 0.3
RADIUS = 0.5
BINS = 72
WHEELBASE = 0.3  # the peer's bicycle model: only wheelbase / tan(steer) = RADIUS matters to its motion
GOAL_TOLERANCE = 1e-6  # the peer's goal tolerances (m, rad): it must end on the goal pose
MOVINGAI_MAPS = ("AR0011SR", "Aftershock")
MOTIONS = ("reeds_shepp", "dubins")
NAV2_CELLS = 147_456  # Nav2's quoted Hybrid-A* figure: 2-20 ms on maps of this many cells, 72 bins
NAV2_QUOTE_MS = (2.0, 20.0)
FAST = 0.002  # queries under this many seconds are repeated, the fastest counting


def vehicle(motion: str) -> gridnav.Vehicle:
    return gridnav.Vehicle(footprint=FOOTPRINT, min_turning_radius=RADIUS, motion=motion)


def default_data() -> Path:
    env = os.environ.get("GRIDNAV_DATA")
    return Path(env) if env else ROOT.parent / "shared" / "data"


def load_maps(data: Path, movingai_resolution: float):
    """``(name, grid, source)`` of each map; the depot and the Moving AI maps are skipped with a message when absent."""
    yield ("turtlebot3_world", gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml")),
           "gridnav.examples turtlebot3_world/map.yaml")
    depot = data / "ros" / "nav2_depot" / "depot.yaml"
    if depot.exists():
        yield "nav2_depot", gridnav.load_map(depot), str(depot)
    else:
        print(f"({depot} is absent: the Nav2 depot map is left out)")
    for name in MOVINGAI_MAPS:
        path = data / "movingai" / f"{name}.map"
        if not path.exists():
            print(f"({path} is absent: {name} is left out)")
            continue
        raw = gridnav.load_map(path)
        yield (name, gridnav.Grid(raw.blocked, resolution=movingai_resolution),
               f"{path} read as {movingai_resolution} m cells, origin (0, 0)")


# ---------------------------------------------------------------- the map's judges and the queries
class MapCheck:
    """The two judges of a pose on one map: gridnav's checker and the shapely validator's walls."""

    def __init__(self, grid: gridnav.Grid):
        self.grid = grid
        self.res = float(grid.resolution)
        self.origin = grid.origin if grid.origin is not None else (0.0, 0.0)
        self.walls = blocked_squares(grid.blocked, self.res, self.origin)
        shapely.prepare(self.walls)
        self.checkers = {}

    def free(self, car: gridnav.Vehicle, pose) -> bool:
        checker = self.checkers.get(car)
        if checker is None:
            checker = self.checkers[car] = FootprintChecker(self.grid, car, heading_bins=BINS)
        return bool(checker.pose_free(*pose)) and self.walls.distance(body(car, pose)) > 1e-6 * self.res

    def validate(self, car, poses, directions, start, goal, tolerance=None):
        """``(None, length)`` when the validator passes the path, else ``(the failed check, None)``."""
        try:
            return None, check_pose_path(self.grid, car, poses, directions, start, goal, tolerance, walls=self.walls)
        except AssertionError as error:
            line = traceback.extract_tb(error.__traceback__)[-1].line
            return f"{line} {error.args!r}" if error.args else line, None


    def intrusion(self, car, poses) -> float:
        """How deep (metres) the footprint reaches into the blocked squares at worst, at the poses and ten
        between each two (the validator's poses): the largest inward offset of the body that still meets them."""
        worst = 0.0
        for i in range(len(poses) - 1):
            for k in range(11):
                shape = body(car, between(poses[i], poses[i + 1], k / 11))
                if not self.walls.intersects(shape):
                    continue
                lo, hi = worst, max(LENGTH_M, WIDTH_M)
                if not self.walls.intersects(shape.buffer(-lo)):
                    continue
                for _ in range(40):
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if self.walls.intersects(shape.buffer(-mid)) else (lo, mid)
                worst = lo
        return worst


def make_queries(check: MapCheck, car, count: int, seed: int, near: float, far: float, tries: int = 200_000):
    """``count`` pairs of poses free by both judges, their positions ``near``-``far`` m apart (seeded)."""
    grid, res = check.grid, check.res
    rng = np.random.default_rng(seed)
    cells = np.argwhere(~grid.blocked)
    ox, oy = check.origin

    def pose():
        r, c = cells[rng.integers(len(cells))]
        return (float(ox + (c + rng.random()) * res), float(oy + (grid.rows - 1 - r + rng.random()) * res),
                float(rng.uniform(-math.pi, math.pi)))

    out = []
    for _ in range(tries):
        if len(out) == count:
            break
        a, b = pose(), pose()
        if not near <= math.dist(a[:2], b[:2]) <= far:
            continue
        if check.free(car, a) and check.free(car, b):
            out.append((a, b))
    return out


# ---------------------------------------------------------------- the two planners
class Ours:
    name = "gridnav"

    def __init__(self, grid, car, backend, max_expansions, time_limit):
        self.planner = gridnav.Planner(grid, algorithm="hybrid_astar", vehicle=car, heading_bins=BINS,
                                       backend=backend, max_expansions=max_expansions, time_limit_s=time_limit)
        self.backend = None

    def plan(self, start, goal) -> dict:
        result = self.planner.plan(start, goal)
        self.backend = result.backend
        out = {"status": result.status.value, "found": bool(result.found), "expanded": int(result.expanded)}
        if result.found:
            out["poses"], out["directions"] = np.asarray(result.path), np.asarray(result.extras["directions"])
        return out


class Peer:
    name = "pathplanning"

    def __init__(self, grid, car, max_expansions, time_limit):
        from pathplanning import HybridAStarParams
        from pathplanning.spaces.ackermann_grid import AckermannGridSpace

        res = float(grid.resolution)
        # pathplanning reads occupancy[row, col] with row 0 at the map's bottom (y from the origin up):
        # gridnav's row 0 is the top, so the rows are flipped (flip_check proves the orientation).
        self.space = AckermannGridSpace(np.flipud(grid.blocked), resolution=res,
                                        origin=grid.origin if grid.origin is not None else (0.0, 0.0),
                                        wheelbase=WHEELBASE, max_steering_angle=math.atan(WHEELBASE / RADIUS),
                                        footprint_length=LENGTH_M, footprint_width=WIDTH_M)
        self.params = HybridAStarParams(max_expansions=max_expansions, time_budget_s=time_limit,
                                        xy_resolution=res, heading_bins=BINS, goal_xy_tolerance=GOAL_TOLERANCE,
                                        goal_yaw_tolerance=GOAL_TOLERANCE, allow_reverse=car.reverses)

    def plan(self, start, goal) -> dict:
        from pathplanning import plan_continuous
        from pathplanning.core.contracts import ContinuousProblem, GoalState

        problem = ContinuousProblem(space=self.space, start=np.array(start), goal=GoalState(np.array(goal)))
        try:
            result = plan_continuous(problem, planner="hybrid_astar", params=self.params)
        except Exception as error:  # a refused query is a failure of the peer's, recorded with its reason
            return {"status": f"error: {type(error).__name__}: {error}", "found": False, "expanded": 0}
        out = {"status": result.stop_reason.name, "found": bool(result.success), "expanded": int(result.iters),
               "native_search_s": float(result.stats.get("native_search_s", math.nan))}
        if result.success:
            out["poses"], out["directions"] = peer_convention(result.path, result.directions)
        return out


def peer_convention(path, directions):
    """pathplanning's path in gridnav's convention: no pose changes, a cusp's pose is listed twice.

    pathplanning gives ``directions[i]`` as the gear driven into pose ``i`` (0 for the first pose) and
    lists a cusp's pose once; gridnav's validator wants the first pose's direction to be the first
    step's and a cusp's pose again with the direction that leaves it.
    """
    path = np.asarray(path, dtype=np.float64)
    dirs = np.asarray(directions, dtype=np.int64).copy()
    if len(dirs) > 1 and dirs[0] == 0:
        dirs[0] = dirs[1]
    poses, out = [path[0]], [int(dirs[0])]
    for i in range(1, len(path)):
        if dirs[i] != out[-1]:
            poses.append(poses[-1])
            out.append(int(dirs[i]))
        poses.append(path[i])
        out.append(int(dirs[i]))
    return np.array(poses), np.array(out)


def flip_check() -> dict:
    """Prove the peer's grid orientation: a wall in gridnav's top rows must block the peer at the top of the map.

    A 2 x 3 m map of 0.05 m cells; gridnav's rows 0-19 (y from 1 to 2 m) are blocked. Flipped as the
    benchmark flips it, the peer must call (1.5, 1.5, 0) colliding and (1.5, 0.5, 0) free, and plan
    between two poses of the free lower half; unflipped, the two answers swap.
    """
    from pathplanning.spaces.ackermann_grid import AckermannGridSpace

    blocked = np.zeros((40, 60), dtype=bool)
    blocked[:20] = True
    grid = gridnav.Grid(blocked, resolution=0.05)
    car = vehicle("reeds_shepp")
    peer = Peer(grid, car, 100_000, 10.0)
    high, low = (1.5, 1.5, 0.0), (1.5, 0.5, 0.0)
    answers = {"flipped": {"(1.5, 1.5)": bool(peer.space.is_state_valid(np.array(high))),
                           "(1.5, 0.5)": bool(peer.space.is_state_valid(np.array(low)))}}
    raw = AckermannGridSpace(blocked, resolution=0.05, wheelbase=WHEELBASE,
                             max_steering_angle=math.atan(WHEELBASE / RADIUS), footprint_length=LENGTH_M,
                             footprint_width=WIDTH_M)
    answers["unflipped"] = {"(1.5, 1.5)": bool(raw.is_state_valid(np.array(high))),
                            "(1.5, 0.5)": bool(raw.is_state_valid(np.array(low)))}
    result = peer.plan((0.5, 0.5, 0.0), (2.5, 0.5, 0.0))
    answers["query (0.5, 0.5, 0) -> (2.5, 0.5, 0) in the free lower half"] = result["status"]
    top = float(result["poses"][:, 1].max()) if result["found"] else math.nan
    answers["highest y of its path"] = top
    assert answers["flipped"] == {"(1.5, 1.5)": False, "(1.5, 0.5)": True}, answers
    assert answers["unflipped"] == {"(1.5, 1.5)": True, "(1.5, 0.5)": False}, answers
    assert result["found"] and top < 1.0, answers
    return answers


# ---------------------------------------------------------------- timing and one map
def timed(fn, repeats: int):
    """``(seconds, answer)``: one run, or the fastest of ``repeats`` when the first is under 2 ms."""
    start = time.perf_counter()
    answer = fn()
    best = time.perf_counter() - start
    if best < FAST:
        for _ in range(repeats - 1):
            start = time.perf_counter()
            answer = fn()
            best = min(best, time.perf_counter() - start)
    return best, answer


def bench_map(name: str, grid, check: MapCheck, motion: str, queries, args, with_peer: bool) -> dict:
    car = vehicle(motion)
    ours = Ours(grid, car, args.backend, args.max_expansions, args.time_limit)
    contenders = [ours]
    if with_peer:
        contenders.append(Peer(grid, car, args.max_expansions, args.time_limit))
    for contender in contenders:  # warm-up: compilation and first-call costs are never timed
        contender.plan(queries[0][0], queries[0][0]) if contender is ours else contender.plan(*queries[0])
    optimum = curves.reeds_shepp_length if car.reverses else curves.dubins_length
    rows = []
    for i, (start, goal) in enumerate(queries):
        row = {"start": list(start), "goal": list(goal), "distance_m": math.dist(start[:2], goal[:2]),
               "optimum_m": float(optimum(start, goal, RADIUS))}
        order = contenders if i % 2 == 0 else contenders[::-1]
        for contender in order:
            seconds, answer = timed(lambda: contender.plan(start, goal), args.repeats)
            answer["time_s"] = seconds
            if answer.pop("found"):
                poses, directions = answer.pop("poses"), answer.pop("directions")
                answer["poses"] = int(len(poses))
                if contender is ours:
                    failure, length = check.validate(car, poses, directions, start, goal)
                else:
                    failure, length = peer_validate(check, car, poses, directions, start, goal)
                if failure is not None:
                    answer["intrusion_m"] = check.intrusion(car, poses)
                answer["returned_path"] = True
                answer["valid"] = failure is None
                answer["validator"] = failure
                answer["length_m"] = length
                answer["length_over_optimum"] = None if length is None else length / row["optimum_m"]
            else:
                answer["returned_path"] = False
                answer["valid"] = False
            row[contender.name] = answer
        rows.append(row)
        print(f"  {name} {motion} {i + 1}/{len(queries)}: "
              + ", ".join(f"{c.name} {row[c.name]['status']} {row[c.name]['time_s'] * 1e3:.1f} ms" for c in contenders),
              flush=True)
    return {"map": name, "motion": motion, "shape": list(grid.shape), "cells": int(grid.blocked.size),
            "resolution_m": float(grid.resolution), "backend": ours.backend, "queries": rows,
            "summary": summarise(rows, [c.name for c in contenders])}


def peer_validate(check: MapCheck, car, poses, directions, start, goal):
    """The validator on a peer path; its first pose may differ from the start by the rounding of its yaw wrap."""
    moved = max(abs(poses[0][0] - start[0]), abs(poses[0][1] - start[1]),
                abs(math.remainder(poses[0][2] - start[2], 2 * math.pi)))
    if moved > 1e-9:
        return f"the path starts {moved:.3g} away from the start pose", None
    return check.validate(car, poses, directions, tuple(float(v) for v in poses[0]), goal,
                          (GOAL_TOLERANCE, GOAL_TOLERANCE))


def percentile(values, q):
    return float(np.percentile(values, q)) if values else math.nan


def median(values):
    return float(statistics.median(values)) if values else math.nan


def summarise(rows, names) -> dict:
    out = {}
    for name in names:
        answers = [r[name] for r in rows]
        solved = [a for a in answers if a["returned_path"]]
        valid = [a for a in solved if a["valid"]]
        times = [a["time_s"] for a in solved]
        failing = [r for r in rows if r[name]["returned_path"] and not r[name]["valid"]]
        statuses: dict = {}
        for a in answers:
            if not a["returned_path"]:
                statuses[a["status"]] = statuses.get(a["status"], 0) + 1
        out[name] = {
            "queries": len(rows), "returned_path": len(solved), "valid": len(valid),
            "validator_failures": len(failing), "unsolved_by_status": statuses,
            "max_intrusion_m": max((r[name]["intrusion_m"] for r in failing), default=None),
            "median_time_s": median(times), "p95_time_s": percentile(times, 95),
            "median_expanded": median([a["expanded"] for a in solved]),
            "median_length_over_optimum": median([a["length_over_optimum"] for a in valid]),
            "max_length_over_optimum": max([a["length_over_optimum"] for a in valid], default=math.nan),
            "failing_example": None if not failing else {
                "start": failing[0]["start"], "goal": failing[0]["goal"], "validator": failing[0][name]["validator"],
                "intrusion_m": failing[0][name].get("intrusion_m")},
        }
    if len(names) == 2:
        ours, peer = names
        both = [r for r in rows if r[ours]["valid"] and r[peer]["valid"]]
        ratios = [r[ours]["time_s"] / r[peer]["time_s"] for r in both]
        peer_only = [r for r in rows if r[peer]["valid"] and not r[ours]["valid"]]
        peer_only_any = [r for r in rows if r[peer]["returned_path"] and not r[ours]["returned_path"]]
        ours_only = [r for r in rows if r[ours]["valid"] and not r[peer]["valid"]]
        ratio_of_medians = (median([r[ours]["time_s"] for r in both]) / median([r[peer]["time_s"] for r in both])
                            if both else math.nan)
        out["compared"] = {
            "both_valid": len(both), "median_time_ratio_ours_over_peer": median(ratios),
            "ratio_of_median_times_ours_over_peer": ratio_of_medians,
            "median_length_ratio_ours_over_peer": median(
                [r[ours]["length_m"] / r[peer]["length_m"] for r in both]),
            "peer_solves_we_do_not": len(peer_only), "peer_returns_a_path_we_do_not": len(peer_only_any),
            "we_solve_peer_does_not": len(ours_only),
            "peer_only_examples": [{"start": r["start"], "goal": r["goal"], "ours": r[ours]["status"]}
                                   for r in peer_only[:3]],
            "target_met": bool(both) and ratio_of_medians <= 1.0 and not peer_only,
        }
    return out


# ---------------------------------------------------------------- the run and its report
def run(maps, args, with_peer: bool) -> list[dict]:
    """Every map and motion: queries drawn, both planners timed and checked (the script's core)."""
    records = []
    for index, (name, grid, source) in enumerate(maps):
        check = MapCheck(grid)
        for m, motion in enumerate(args.motions):
            queries = make_queries(check, vehicle(motion), args.queries, args.seed + 1000 * index + m,
                                   args.min_distance, args.max_distance)
            if not queries:
                print(f"({name}: no pair of free poses {args.min_distance}-{args.max_distance} m apart; left out)")
                continue
            record = bench_map(name, grid, check, motion, queries, args, with_peer)
            record["source"] = source
            records.append(record)
    return records


def ms(seconds: float) -> str:
    return "-" if not math.isfinite(seconds) else f"{seconds * 1e3:.1f}"


def fmt(value, digits=3) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def markdown(meta: dict, records: list[dict]) -> str:
    load = meta["load_average_start"], meta["load_average_end"]
    v = meta["versions"]
    backends = sorted({str(r["backend"]) for r in records})
    out = [
        "# Hybrid A* against pathplanning's hybrid_astar",
        "",
        f"`{meta['command']}`",
        "",
        f"{meta['cpu']}, {meta['cpus']} CPUs (load average {load[0][0]:.2f} {load[0][1]:.2f} {load[0][2]:.2f} at "
        f"start, {load[1][0]:.2f} {load[1][1]:.2f} {load[1][2]:.2f} at end), Python {meta['python']}, "
        f"gridnav {v.get('gridnav')} (backend {', '.join(backends)}; requested `{meta['backend_requested']}`), "
        f"numba {v.get('numba')}, numpy {v.get('numpy')}, shapely {v.get('shapely')}, "
        f"pathplanning {meta['peer_version'] or 'absent: gridnav alone'}, {meta['date']}.",
        "",
        f"Robot: a 0.5 x 0.3 m rectangle, reference point (base_link) at its centre; turning radius {RADIUS} m; "
        f"{BINS} heading bins. Queries: {meta['queries']} seeded pose pairs per map and motion (seed "
        f"{meta['seed']}), positions {meta['min_distance']}-{meta['max_distance']} m apart, both poses free by "
        "gridnav's checker and the shapely validator. Limits per query: "
        f"{meta['max_expansions']} expansions, {meta['time_limit']} s. Times: wall time of one query (the fastest "
        f"of {meta['repeats']} for queries under 2 ms), the planners taking turns; median and p95 over the queries the "
        "planner returned a path for, expansions likewise (pathplanning's: its `iters`). Length: along the path, over the "
        "obstacle-free Reeds-Shepp / Dubins optimum. `valid`: paths passing tests/pose_oracle.py's validator.",
        "",
    ]
    if meta.get("flip_check"):
        out += ["Grid orientation of the peer (row 0 at the bottom; gridnav's array flipped): "
                + json.dumps(meta["flip_check"]), ""]
    out += ["| map | cells | m/cell | motion | planner | returned / valid / queries | unsolved | median ms | p95 ms "
            "| median expansions | median length / optimum | validator failures |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for rec in records:
        for name, s in rec["summary"].items():
            if name == "compared":
                continue
            unsolved = ", ".join(f"{k} {n}" for k, n in sorted(s["unsolved_by_status"].items())) or "-"
            out.append(f"| {rec['map']} | {rec['shape'][0]}x{rec['shape'][1]} | {rec['resolution_m']} | {rec['motion']} "
                       f"| {name} | {s['returned_path']} / {s['valid']} / {s['queries']} | {unsolved} "
                       f"| {ms(s['median_time_s'])} | {ms(s['p95_time_s'])} | {fmt(s['median_expanded'], 0)} "
                       f"| {fmt(s['median_length_over_optimum'])} | {s['validator_failures']} |")
    compared = [r for r in records if "compared" in r["summary"]]
    if compared:
        out += ["", "## gridnav against pathplanning on the queries both solve (validated paths)", "",
                "Target: at least as fast in the median (ratio of median times <= 1) and solving every query the "
                "peer solves.", "",
                "| map | motion | both solve | median of per-query time ratios ours/peer | ratio of median times "
                "| median length ratio ours/peer | peer solves, we do not | we solve, peer does not | target |",
                "|---|---|---|---|---|---|---|---|---|"]
        for rec in compared:
            c = rec["summary"]["compared"]
            out.append(f"| {rec['map']} | {rec['motion']} | {c['both_valid']} | {fmt(c['median_time_ratio_ours_over_peer'], 2)} "
                       f"| {fmt(c['ratio_of_median_times_ours_over_peer'], 2)} | {fmt(c['median_length_ratio_ours_over_peer'])} "
                       f"| {c['peer_solves_we_do_not']} | {c['we_solve_peer_does_not']} "
                       f"| {'met' if c['target_met'] else 'missed'} |")
        met = all(r["summary"]["compared"]["target_met"] for r in compared)
        out += ["", f"Overall: target **{'met' if met else 'missed'}** "
                f"({sum(r['summary']['compared']['target_met'] for r in compared)} of {len(compared)} map-motion runs "
                "meet it)."]
        examples = [(r, r["summary"]["pathplanning"]["failing_example"]) for r in compared
                    if r["summary"]["pathplanning"]["failing_example"]]
        out += ["", "## Peer paths the validator refuses", ""]
        if examples:
            for rec, ex in examples:
                out.append(f"- {rec['map']} {rec['motion']}: {rec['summary']['pathplanning']['validator_failures']} "
                           f"of {rec['summary']['pathplanning']['returned_path']}; e.g. start {ex['start']}, goal "
                           f"{ex['goal']}: `{ex['validator']}`; the footprint reaches "
                           f"{ex['intrusion_m'] * 1e3:.3g} mm into a blocked cell at worst (the deepest of the run's "
                           f"refused paths: {rec['summary']['pathplanning']['max_intrusion_m'] * 1e3:.3g} mm)")
        else:
            out.append("None.")
        missed = [(r, e) for r in compared for e in r["summary"]["compared"]["peer_only_examples"]]
        if missed:
            out += ["", "## Queries the peer solves that gridnav does not (first three per run)", ""]
            out += [f"- {r['map']} {r['motion']}: start {e['start']}, goal {e['goal']} (gridnav: {e['ours']})"
                    for r, e in missed]
    ours_failing = [r for r in records if r["summary"]["gridnav"]["validator_failures"]]
    if ours_failing:
        out += ["", "## gridnav paths the validator refuses", ""]
        out += [f"- {r['map']} {r['motion']}: start {r['summary']['gridnav']['failing_example']['start']}, goal "
                f"{r['summary']['gridnav']['failing_example']['goal']}: `{r['summary']['gridnav']['failing_example']['validator']}`"
                for r in ours_failing]
    nav2 = [r for r in records if r["cells"] == NAV2_CELLS]
    out += ["", "## Beside Nav2's quoted figure", "",
            f"Nav2's Smac Hybrid-A* is quoted at {NAV2_QUOTE_MS[0]:g}-{NAV2_QUOTE_MS[1]:g} ms per plan on "
            f"{NAV2_CELLS:,}-cell maps with 72 heading bins (its own machine and queries, not re-measured here). "
            f"Here, on maps of that size ({NAV2_CELLS:,} cells):", ""]
    if nav2:
        out += ["| map | motion | planner | returned / queries | median ms | p95 ms |", "|---|---|---|---|---|---|"]
        for rec in nav2:
            for name, s in rec["summary"].items():
                if name != "compared":
                    out.append(f"| {rec['map']} | {rec['motion']} | {name} | {s['returned_path']} / {s['queries']} "
                               f"| {ms(s['median_time_s'])} | {ms(s['p95_time_s'])} |")
    else:
        out.append("(no map of that size in this run)")
    return "\n".join(out) + "\n"


def parse(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--queries", type=int, default=10, help="pose pairs per map and motion (default 10)")
    parser.add_argument("--backend", choices=("auto", "python"), default="auto",
                        help="gridnav's engine: auto (the compiled kernel when there is one) or python")
    parser.add_argument("--motions", nargs="+", choices=MOTIONS, default=list(MOTIONS))
    parser.add_argument("--maps", nargs="+", default=None, help="only these maps (by name)")
    parser.add_argument("--max-expansions", type=int, default=100_000)
    parser.add_argument("--time-limit", type=float, default=10.0, help="seconds per query, both planners")
    parser.add_argument("--repeats", type=int, default=5, help="runs of a query under 2 ms (the fastest counts)")
    parser.add_argument("--min-distance", type=float, default=2.0)
    parser.add_argument("--max-distance", type=float, default=10.0)
    parser.add_argument("--movingai-resolution", type=float, default=0.05)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--no-peer", action="store_true", help="gridnav alone")
    parser.add_argument("--data", type=Path, default=default_data())
    parser.add_argument("--out", type=Path, default=HERE / "results")
    parser.add_argument("--name", default="hybrid_astar", help="results NAME.json and NAME.md")
    parser.add_argument("--from-json", type=Path, default=None,
                        help="only write NAME.md again from a results JSON of this script (no planning)")
    return parser.parse_args(argv)


def main(argv=None) -> None:
    args = parse(argv)
    if args.from_json is not None:
        saved = json.loads(args.from_json.read_text())
        text = markdown(saved["machine"], saved["records"])
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / f"{args.name}.md").write_text(text)
        print(text)
        return
    meta = machine()
    meta["command"] = " ".join([".venv/bin/python", "bench/hybrid_astar.py", *(sys.argv[1:] if argv is None else argv)])
    for pkg in ("shapely", "pathplanning"):
        try:
            meta["versions"][pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            meta["versions"][pkg] = None
    meta["peer_version"] = None if args.no_peer else peer_version()
    with_peer = meta["peer_version"] is not None
    if not with_peer and not args.no_peer:
        print("pathplanning>=0.2 is not importable (pip install -e '.[bench]'): gridnav runs alone, no peer figures")
    meta["flip_check"] = flip_check() if with_peer else None
    meta.update(backend_requested=args.backend, queries=args.queries, seed=args.seed, time_limit=args.time_limit,
                max_expansions=args.max_expansions, repeats=args.repeats, min_distance=args.min_distance,
                max_distance=args.max_distance, movingai_resolution=args.movingai_resolution)
    print(f"load average {os.getloadavg()}", flush=True)
    maps = [m for m in load_maps(args.data, args.movingai_resolution) if args.maps is None or m[0] in args.maps]
    records = run(maps, args, with_peer)
    meta["load_average_end"] = list(os.getloadavg())
    print(f"load average {meta['load_average_end']}")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"{args.name}.json").write_text(json.dumps({"machine": meta, "records": records}, indent=1) + "\n")
    text = markdown(meta, records)
    (args.out / f"{args.name}.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
