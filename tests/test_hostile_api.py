"""The API against misuse: strict cells, a map that cannot change, gridnav errors only, maps too big."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gridnav
import gridnav._memory
import gridnav.io.rosbag
import gridnav.registry
import gridnav.smoothing
import gridnav.viz
from gridnav import Grid, Planner
from gridnav._kernels import engine as numba_engine
from oracle import distances_from, is_legal_walk

INTERPRETED = os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0")
GRID = Grid(np.zeros((6, 7), dtype=bool), resolution=0.5, origin=(1.0, -2.0))


# --- cells ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("cell", [{5, 2}, {0: 1, 1: 2}, b"\x01\x02", bytearray(b"\x01\x02"), "12", (1.0, 2),
                                  (True, 1), (1, np.True_), np.array([1.0, 2.0]),
                                  np.array([1, 2, 3]), iter([1, 2]), (1, 2, 3), (1,), 3, None, memoryview(b"ab")])
def test_things_that_are_not_cells_are_refused(cell):
    with pytest.raises(gridnav.InvalidRequestError, match="start must be a \\(row, col\\) pair of integers"):
        gridnav.plan(GRID, cell, (1, 1))


@pytest.mark.parametrize("cell", [(2, 5), [2, 5], (np.int64(2), np.uint8(5)), np.array([2, 5]),
                                  np.array([2, 5], dtype=np.int16), range(2, 8, 3)])
def test_sequences_of_two_integers_and_integer_arrays_are_cells(cell):
    assert gridnav.plan(GRID, cell, (0, 0)).path[0].tolist() == [2, 5]


@pytest.mark.parametrize("cells", [[(1, 2), {3, 4}], [(1, 2), b"\x03\x04"], [(1, 2), (1.0, 3)], [[1, 2], {0: 1, 1: 3}],
                                   np.array([[1.0, 2.0]]), np.array([[1, 2, 3]])])
def test_lists_of_cells_hold_only_cells(cells):
    """Several starts: each entry is held to the rules of one cell; an (N, 2) array must hold integers."""
    with pytest.raises(gridnav.InvalidRequestError, match="start"):
        gridnav.plan(GRID, cells, (1, 1))


def test_a_set_is_not_read_in_its_own_order():
    """``{5, 2}`` iterates as (2, 5): it used to start there."""
    with pytest.raises(gridnav.InvalidRequestError):
        GRID.check_cell({5, 2})


def test_huge_coordinates_are_out_of_bounds_with_a_short_message():
    with pytest.raises(gridnav.OutOfBoundsError) as info:
        gridnav.plan(GRID, (10**30, 0), (1, 1))
    assert len(str(info.value)) < 200


# --- the map cannot change under a planner ----------------------------------------------------------
@pytest.mark.parametrize("field", ["blocked", "cost", "unknown"])
def test_grid_arrays_cannot_be_made_writable(field):
    grid = Grid(np.zeros((4, 4), dtype=bool), np.ones((4, 4)), unknown=np.zeros((4, 4), dtype=bool))
    array = getattr(grid, field)
    for target in (array, array.base, np.asarray(array).base):
        if isinstance(target, np.ndarray):
            with pytest.raises(ValueError):
                target.setflags(write=True)
    with pytest.raises(ValueError):
        array[0, 0] = 1


@pytest.mark.parametrize("backend", ["numba", "python"])
def test_a_planner_never_sees_a_changed_map(backend):
    blocked = np.zeros((5, 5), dtype=bool)
    grid = Grid(blocked)
    planner = Planner(grid, backend=backend)
    blocked[:, 2] = True  # the caller's array was copied
    with pytest.raises(ValueError):
        grid.blocked.setflags(write=True)
    assert planner.plan((2, 0), (2, 4)).path_nodes == 5


# --- foreign exceptions become gridnav errors --------------------------------------------------------
def test_ragged_and_non_numeric_arrays_are_grid_errors():
    with pytest.raises(gridnav.InvalidGridError, match="rectangular 2-D array"):
        Grid([[0, 1], [0]])
    with pytest.raises(gridnav.InvalidGridError, match="cost must hold real numbers, got dtype <U1"):
        Grid(np.zeros((2, 2), dtype=bool), [["a", "b"], ["c", "d"]])
    with pytest.raises(gridnav.InvalidGridError, match="cost must be a rectangular 2-D array"):
        Grid(np.zeros((2, 2), dtype=bool), [[1, 2], [3]])
    with pytest.raises(gridnav.InvalidGridError, match="unknown must be"):
        Grid(np.zeros((2, 2), dtype=bool), unknown=[[0, 1], [0]])
    with pytest.raises(gridnav.InvalidGridError, match="origin must be a pair"):
        Grid(np.zeros((2, 2), dtype=bool), origin="ab")


def test_a_planner_of_something_else_is_a_type_error_and_a_gridnav_error():
    with pytest.raises(gridnav.InvalidRequestError) as info:
        Planner(np.zeros((3, 3), dtype=bool))
    assert isinstance(info.value, TypeError)


@pytest.mark.parametrize(("x", "y"), [(1e308, 0.0), (-1e308, 0.0), (0.0, 1e308), (10**400, 0.0), (2.0, -1e300)])
def test_points_far_off_the_map_are_out_of_bounds(x, y):
    with pytest.raises((gridnav.OutOfBoundsError, gridnav.InvalidRequestError)):
        GRID.world_to_cell(x, y)


def test_huge_radii_block_everything_near_an_obstacle():
    blocked = np.zeros((8, 8), dtype=bool)
    blocked[0, 0] = True
    grid = Grid(blocked, resolution=0.05)
    for radius in (1e154, 1e300, 1e308):
        assert gridnav.inflate(grid, radius).blocked.all()
    route = gridnav.plan_world(grid, (0.2, 0.2), (0.3, 0.3), robot_radius_m=1e154, goal_tolerance_m=1e308)
    assert route.status is gridnav.PlanStatus.START_BLOCKED


@pytest.mark.parametrize(("resolution", "origin"), [(5e-324, None), (1e-10, None), (1e10, None),
                                                    (0.05, (1e308, 1e308)), (0.05, (3e8, 0.0))])
def test_geometry_outside_the_accepted_ranges_is_refused(resolution, origin):
    with pytest.raises(gridnav.InvalidGridError, match="resolution must be|origin"):
        Grid(np.zeros((3, 3), dtype=bool), resolution=resolution, origin=origin)


# --- maps too large --------------------------------------------------------------------------------
def test_a_grid_too_large_for_memory_is_refused_with_the_bytes_it_needs():
    with pytest.raises(gridnav.MapTooLargeError, match=r"a 1000000x1000000 grid needs 2.0 TB of memory") as info:
        Grid(np.broadcast_to(False, (10**6, 10**6)))
    assert isinstance(info.value, MemoryError) and isinstance(info.value, gridnav.InvalidGridError)


@pytest.mark.parametrize("algorithm", ["astar", "theta_star", "lazy_theta_star"])
@pytest.mark.parametrize("backend", ["numba", "python"])
def test_a_workspace_too_large_for_memory_is_refused_before_planning(monkeypatch, backend, algorithm):
    grid = Grid(np.zeros((1000, 1000), dtype=bool))
    monkeypatch.setattr(gridnav._memory, "available_bytes", lambda: 5_000_000)
    if backend == "python":  # the reference allocates per query, as it goes
        assert Planner(grid, algorithm=algorithm, backend=backend).plan((0, 0), (0, 5)).found
        return
    with pytest.raises(gridnav.MapTooLargeError, match=r"workspace for the 1000x1000 grid .* needs 2[0-9.]+ MB"):
        Planner(grid, algorithm=algorithm, backend=backend)


@pytest.mark.kernel
@pytest.mark.parametrize("algorithm", list(gridnav.ALGORITHMS))
def test_int64_cell_indices_give_the_same_answers(monkeypatch, algorithm):
    """Maps of more than 2**31 - 1 padded cells keep parents, queues and heap positions as int64
    (int32 used to wrap: FOUND with a one-cell path). Forced here on small maps."""
    spec = gridnav.ALGORITHMS[algorithm]
    if spec.kernel is None:
        pytest.skip(f"{algorithm} has no compiled kernel")
    if spec.stateful:
        pytest.skip(f"{algorithm}'s kernel keeps its own arrays, not a KernelSearch workspace whose index type this forces")
    if "cells" not in spec.spaces:
        pytest.skip(f"{algorithm}'s kernel keeps a per-bin index of its own (tests/test_hybrid_astar.py forces it to int64)")
    monkeypatch.setattr(numba_engine, "INT32_CELLS", 0)
    rng = np.random.default_rng(11)
    for trial in range(12):
        blocked = rng.random((30, 40)) < 0.3
        free = np.argwhere(~blocked)
        start, goal = (tuple(map(int, free[i])) for i in rng.integers(0, len(free), 2))
        neighborhood = spec.neighborhoods[trial % len(spec.neighborhoods)]
        fast = Planner(Grid(blocked), algorithm=algorithm, neighborhood=neighborhood, backend="numba")
        assert fast._impl.workspace.parent.dtype == np.int64
        a = fast.plan(start, goal, trace=trial % 3 == 0)
        b = Planner(Grid(blocked), algorithm=algorithm, neighborhood=neighborhood, backend="python").plan(
            start, goal, trace=trial % 3 == 0)
        assert (a.status, a.path.tolist(), a.expanded, a.visited) == (b.status, b.path.tolist(), b.expanded, b.visited)
        if b.found:
            assert a.cost == b.cost
            if spec.path_kind == "cells":
                assert is_legal_walk(blocked, a.path, start, goal, neighborhood, "never")
            if algorithm == "dijkstra":
                assert a.cost == pytest.approx(distances_from(blocked, start, neighborhood, "never")[goal], rel=1e-9)


# --- anything thrown at the API is a gridnav error or a plan -----------------------------------------
EXTREMES = [1e308, -1e308, 1e154, 1e-300, 5e-324, -0.0, 2**31, 2**63, 2**64 + 1, 10**400, -(10**400), math.pi]
junk = st.one_of(
    st.sampled_from(EXTREMES), st.tuples(st.sampled_from(EXTREMES), st.sampled_from(EXTREMES)),
    st.none(), st.booleans(), st.integers(-(2**70), 2**70), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5), st.binary(max_size=5), st.sets(st.integers(-3, 9), max_size=3),
    st.dictionaries(st.integers(0, 3), st.integers(0, 3), max_size=3),
    st.lists(st.one_of(st.integers(-3, 9), st.floats(), st.text(max_size=2)), max_size=4),
    st.tuples(st.integers(-3, 9), st.integers(-3, 9)),
    st.builds(np.array, st.lists(st.floats(-3, 9), max_size=3)),
    st.sampled_from([np.zeros((2, 2)), np.ones((3, 3, 3)), np.array([["a"]]), np.array([[None]]), np.empty((0, 3)),
                     np.full((3, 3), np.nan), [[0, 1], [0]], [[True]], object()]),
    # NumPy scalars, arrays a flag has no truth for, empty arrays of cells, and 3x3 arrays NumPy would
    # convert quietly (complex, strings, bools, 0.5 as a mask).
    st.sampled_from([np.int64(2), np.uint8(1), np.int32(-1), np.True_, np.False_, np.float32(1.5), np.float16(0.5),
                     np.array([1, 2]), np.array([True]), np.empty((0, 2), dtype=np.int64), np.empty(0),
                     np.full((3, 3), 1 + 1j), np.full((3, 3), 1 + 0j), np.full((3, 3), "1"), np.full((3, 3), "no"),
                     np.ones((3, 3), dtype=bool), np.full((3, 3), 0.5), np.full((3, 3), 2), "no", "", "1_0", 0, 1]),
)
OPTION_NAMES = list(gridnav.options.OPTIONS)


@pytest.mark.parametrize("where", ["blocked", "cost", "resolution", "origin", "unknown", "start", "goal", "option",
                                   "world_start", "radius", "tolerance"])
@settings(max_examples=150)
@given(value=junk, option=st.sampled_from(OPTION_NAMES))
def test_anything_thrown_at_the_api_is_a_gridnav_error_or_a_plan(where, value, option):
    blocked = np.zeros((3, 3), dtype=bool)
    try:
        if where in ("blocked", "cost", "resolution", "origin", "unknown"):
            args = {"blocked": blocked, where: value}
            grid = Grid(**args)
            gridnav.plan(grid, (0, 0), (2, 2))
        elif where in ("start", "goal"):
            ends = {"start": (0, 0), "goal": (2, 2), where: value}
            gridnav.plan(Grid(blocked), ends["start"], ends["goal"])
        elif where == "option":
            gridnav.plan(Grid(blocked), (0, 0), (2, 2), **{option: value})
        else:
            grid = Grid(blocked, resolution=0.1)
            kwargs = {"robot_radius_m": 0.0}
            start = (0.05, 0.05)
            if where == "world_start":
                start = value
            elif where == "radius":
                kwargs["robot_radius_m"] = value
            else:
                kwargs["goal_tolerance_m"] = value
            gridnav.plan_world(grid, start, (0.25, 0.25), **kwargs)
    except gridnav.GridnavError as err:
        assert len(str(err)) < 400, str(err)  # a short line, whatever the value was
    except Exception as err:  # noqa: BLE001
        pytest.fail(f"{where}={value!r} raised {type(err).__name__}: {err}")


def _is_flag(value) -> bool:
    return isinstance(value, (bool, np.bool_))


# Each: (call, the rule for a value): a flag must be a bool, a count a whole number >= 1; "any" takes
# whatever gives an answer or a gridnav error.
THROWN = {
    "trace": (lambda v: gridnav.plan(GRID, (0, 0), (5, 6), trace=v), _is_flag),
    "return_nearest": (lambda v: gridnav.distance_field(GRID, (0, 0), return_nearest=v), _is_flag),
    "smooth": (lambda v: gridnav.plan_world(GRID, (1.25, -1.75), (3.75, -0.25), robot_radius_m=0.0, smooth=v),
               _is_flag),
    "unknown_blocked": (lambda v: gridnav.smooth_path(GRID, [(0, 0), (0, 3), (2, 3)], unknown_blocked=v), _is_flag),
    "binary": (lambda v: gridnav.plan(GRID, (0, 0), (5, 6), trace=True).trace.to_dict(binary=v), _is_flag),
    "threads": (lambda v: Planner(GRID).plan_many([((0, 0), (5, 6))], threads=v),
                lambda v: v is None or (isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v >= 1)),
    "max_cost": (lambda v: gridnav.distance_field(GRID, (0, 0), max_cost=v), None),
    "pairs": (lambda v: Planner(GRID).plan_many(v), None),
    "field": (lambda v: gridnav.descend(v, (0, 0)), None),
    "path": (lambda v: gridnav.smooth_path(GRID, v), None),
    "shortcut": (lambda v: gridnav.shortcut(GRID, v), None),
    "sensed": (lambda v: gridnav.robot.WorldReplanner(GRID, (3.75, -0.25), robot_radius_m=0.0).sense(v), None),
    "sources": (lambda v: gridnav.distance_field(GRID, v), None),
}


@pytest.mark.parametrize("where", list(THROWN))
@settings(max_examples=150)
@given(value=junk)
def test_anything_thrown_at_a_flag_count_or_array_is_refused_or_answered_by_its_rule(where, value):
    """A flag answers only for a bool and a count only for a whole number; everything else is a
    gridnav error (never a plan made from a value read by its truth), and nothing is a foreign error."""
    call, rule = THROWN[where]
    try:
        call(value)
    except gridnav.GridnavError as err:
        assert len(str(err)) < 400, str(err)
        if rule is not None:
            assert not rule(value), f"{where}={value!r} is valid but raised {err}"
    except Exception as err:  # noqa: BLE001
        pytest.fail(f"{where}={value!r} raised {type(err).__name__}: {err}")
    else:
        if rule is not None:
            assert rule(value), f"{where}={value!r} was accepted"


def test_loader_misuse_is_a_gridnav_error_of_the_old_kind(tmp_path):
    from PIL import Image

    Image.fromarray(np.full((3, 3), 255, dtype=np.uint8)).save(tmp_path / "x.png")
    with pytest.raises(gridnav.InvalidTypeError, match=r"unknown options \['bogus'\] for \.png maps") as info:
        gridnav.load_map(tmp_path / "x.png", bogus=1)
    assert isinstance(info.value, TypeError)
    for path in (3, None, b"x.map", ["x.map"]):
        with pytest.raises(gridnav.InvalidTypeError, match="must be a file path"):
            gridnav.load_map(path)
    with pytest.raises(gridnav.MapFormatError, match="null byte"):
        gridnav.load_map(str(tmp_path / "x\0.map"))
    with pytest.raises(gridnav.UnknownOptionError):
        gridnav.load_map(tmp_path / "x.png", unknown=np.array(["free"]))


# --- flags are True or False; NumPy numbers are numbers; an empty array is an empty list ---------------
def _world_planner():
    return gridnav.WorldPlanner(GRID, robot_radius_m=0.0)


def _spec_flag(value):
    from gridnav.registry import AlgorithmSpec

    return AlgorithmSpec("x", "x", reference="gridnav.search.best_first:AStar", trace=value)


def _bag_flag(tmp_path, name, value):
    route = _world_planner().plan((1.25, -1.75), (3.75, -0.25), trace=True)
    return route.to_bag(tmp_path / "plan.mcap", **{name: value})


# Every public flag, as the caller gives it: (name, call).
FLAGS = {
    "plan(trace)": ("trace", lambda v, _: gridnav.plan(GRID, (0, 0), (5, 6), trace=v)),
    "Planner.plan(trace)": ("trace", lambda v, _: Planner(GRID).plan((0, 0), (5, 6), trace=v)),
    "plan_many(trace)": ("trace", lambda v, _: Planner(GRID).plan_many([((0, 0), (5, 6))], trace=v)),
    "ReplanningPlanner.plan(trace)": ("trace", lambda v, _: gridnav.ReplanningPlanner(GRID, (5, 6)).plan((0, 0),
                                                                                                      trace=v)),
    "distance_field(return_nearest)": ("return_nearest", lambda v, _: gridnav.distance_field(GRID, (0, 0),
                                                                                               return_nearest=v)),
    "WorldPlanner.plan(simplify)": ("simplify", lambda v, _: _world_planner().plan((1.25, -1.75), (3.75, -0.25),
                                                                                   simplify=v)),
    "WorldPlanner.plan(smooth)": ("smooth", lambda v, _: _world_planner().plan((1.25, -1.75), (3.75, -0.25),
                                                                               smooth=v)),
    "WorldPlanner.plan(trace)": ("trace", lambda v, _: _world_planner().plan((1.25, -1.75), (3.75, -0.25), trace=v)),
    "plan_world(smooth)": ("smooth", lambda v, _: gridnav.plan_world(GRID, (1.25, -1.75), (3.75, -0.25),
                                                                     robot_radius_m=0.0, smooth=v)),
    "SearchTrace.to_dict(binary)": ("binary", lambda v, _: gridnav.plan(GRID, (0, 0), (5, 6), trace=True)
                                    .trace.to_dict(binary=v)),
    "SearchTrace.to_json(binary)": ("binary", lambda v, _: gridnav.plan(GRID, (0, 0), (5, 6), trace=True)
                                    .trace.to_json(binary=v)),
    "smooth_path(unknown_blocked)": ("unknown_blocked", lambda v, _: gridnav.smooth_path(GRID, [(0, 0), (0, 3), (2, 3)],
                                                                                         unknown_blocked=v)),
    "path_clearance(unknown_blocked)": ("unknown_blocked", lambda v, _: gridnav.smoothing.path_clearance(
        GRID, np.array([[0.0, 0.0], [2.0, 3.0]]), unknown_blocked=v)),
    "ReplanPolicy(on_change)": ("on_change", lambda v, _: gridnav.robot.ReplanPolicy(on_change=v)),
    "AlgorithmSpec(trace)": ("trace", lambda v, _: _spec_flag(v)),
    "register_algorithm(replace)": ("replace", lambda v, _: gridnav.registry.register_algorithm(
        gridnav.ALGORITHMS["astar"], replace=v)),
    "occupancy_grid_to_grid(costs)": ("costs", lambda v, _: gridnav.io.rosbag.occupancy_grid_to_grid(
        _occupancy_message(), costs=v)),
    "WorldPlan.to_bag(inflated)": ("inflated", lambda v, tmp: _bag_flag(tmp, "inflated", v)),
    "WorldPlan.to_bag(search)": ("search", lambda v, tmp: _bag_flag(tmp, "search", v)),
    "plot_plan(legend)": ("legend", lambda v, _: gridnav.viz.plot_plan(GRID, legend=v)),
    "plot_plan(show_search)": ("show_search", lambda v, _: gridnav.viz.plot_plan(GRID, show_search=v)),
    "plot_plan(grid_lines)": ("grid_lines", lambda v, _: gridnav.viz.plot_plan(GRID, grid_lines=v)),
    "plot_world_plan(crop_to_known)": ("crop_to_known", lambda v, _: gridnav.viz.plot_world_plan(
        _world_planner().plan((1.25, -1.75), (3.75, -0.25)), crop_to_known=v)),
    "plot_values(color_updates)": ("color_updates", lambda v, _: gridnav.viz.plot_values(
        GRID, gridnav.plan(GRID, (0, 0), (5, 6), trace=True), color_updates=v)),
    "plot_field(legend)": ("legend", lambda v, _: gridnav.viz.plot_field(GRID, gridnav.distance_field(GRID, (0, 0)),
                                                                         legend=v)),
}


def _occupancy_message():
    from types import SimpleNamespace as NS

    origin = NS(position=NS(x=0.0, y=0.0, z=0.0), orientation=NS(x=0.0, y=0.0, z=0.0, w=1.0))
    return NS(info=NS(width=3, height=1, resolution=0.1, origin=origin), data=[0, 50, 100])


@pytest.fixture
def no_figures():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    yield
    plt.close("all")


@pytest.mark.parametrize("value", ["no", "", np.array([1, 2]), np.array([True]), 1, 0, 0.0, None, [False]])
@pytest.mark.parametrize("where", list(FLAGS))
def test_a_flag_is_true_or_false_and_nothing_else(where, value, tmp_path, no_figures):
    """``trace="no"`` used to trace (a non-empty string is true), ``trace=np.array([1, 2])`` raised NumPy's
    ValueError, ``trace=None`` quietly meant False; ``grid_lines`` alone also takes None (its default)."""
    name, call = FLAGS[where]
    if value is None and name == "grid_lines":  # its documented default: decided by the map's size
        call(value, tmp_path)
        return
    with pytest.raises(gridnav.InvalidTypeError, match=f"{name} must be True or False, got "):
        call(value, tmp_path)


@pytest.mark.parametrize("where", list(FLAGS))
def test_numpy_bools_are_flags(where, tmp_path, no_figures):
    name, call = FLAGS[where]
    value = np.True_ if name not in ("search", "costs") else np.False_
    if where == "register_algorithm(replace)":
        value = np.True_  # redefines astar with itself
    call(value, tmp_path)


def test_a_numpy_true_flag_means_true():
    assert gridnav.plan(GRID, (0, 0), (5, 6), trace=np.True_).trace is not None
    assert gridnav.plan(GRID, (0, 0), (5, 6), trace=np.False_).trace is None
    field, nearest = gridnav.distance_field(GRID, (0, 0), return_nearest=np.True_)
    assert nearest.shape == GRID.shape


@pytest.mark.parametrize("threads", [np.int64(2), np.int32(1), np.uint8(3), 2])
def test_numpy_integers_are_thread_counts(threads):
    results = Planner(GRID).plan_many([((0, 0), (5, 6)), ((5, 0), (0, 6))], threads=threads)
    assert [r.path_nodes for r in results] == [7, 7]


@pytest.mark.parametrize("threads", [np.True_, True, 2.0, np.float64(2), "2", 0, np.int64(0)])
def test_threads_that_are_not_counts_are_refused(threads):
    with pytest.raises(gridnav.InvalidRequestError, match="threads must be a whole number >= 1"):
        Planner(GRID).plan_many([((0, 0), (5, 6))], threads=threads)


@pytest.mark.parametrize("pairs", [None, 3, 2.5, "ab", b"ab"])
def test_pairs_that_are_not_a_collection_of_pairs_are_a_gridnav_type_error(pairs):
    with pytest.raises(gridnav.InvalidTypeError, match="pairs must be an iterable of \\(start, goal\\) pairs"):
        Planner(GRID).plan_many(pairs)


@pytest.mark.parametrize("empty", [[], (), np.empty((0, 2), dtype=np.int64), np.empty((0,), dtype=np.int64),
                                   np.empty((0, 2)), np.empty((0, 3), dtype=np.int16)])
@pytest.mark.parametrize("end", ["start", "goal", "source"])
def test_an_empty_array_of_ends_is_refused_as_an_empty_list_is(end, empty):
    """An empty (0, 2) integer array of starts used to give START_BLOCKED (and "every source is on a
    blocked cell ()" for a field), where [] is refused."""
    with pytest.raises(gridnav.InvalidRequestError, match=f"{end} must name at least one cell, got an empty "):
        if end == "source":
            gridnav.distance_field(GRID, empty)
        else:
            gridnav.plan(GRID, **{"start": (0, 0), "goal": (5, 6), end: empty})


def test_a_max_cost_beyond_any_float_is_no_limit():
    """``max_cost=10**400`` raised Python's OverflowError."""
    unlimited = gridnav.distance_field(GRID, (0, 0))
    for value in (10**400, 10**40, np.float32(np.inf), math.inf):
        assert np.array_equal(gridnav.distance_field(GRID, (0, 0), max_cost=value), unlimited)
    for value in (math.nan, -(10**400), np.float64(-1), "5", True):
        with pytest.raises(gridnav.InvalidRequestError, match="max_cost must be a number >= 0 or None"):
            gridnav.distance_field(GRID, (0, 0), max_cost=value)


@pytest.mark.parametrize("call", [
    lambda v: gridnav.smooth_path(GRID, [(0, 0), (0, 3), (2, 3)], clearance=v),
    lambda v: gridnav.robot.ReplanPolicy(cost_rise=v),
    lambda v: gridnav.robot.ReplanPolicy(margin=v),
    lambda v: gridnav.robot.WorldReplanner(GRID, (v, 0.0), robot_radius_m=0.0),
    lambda v: gridnav.io.rosbag.occupancy_grid_to_grid(_occupancy_message(), costs=True, cost_weight=v),
    lambda v: gridnav.io.rosbag.occupancy_grid_to_grid(_occupancy_message(), occupied_thresh=v),
], ids=["smooth_path(clearance)", "ReplanPolicy(cost_rise)", "ReplanPolicy(margin)", "WorldReplanner(goal_xy)",
        "occupancy_grid_to_grid(cost_weight)", "occupancy_grid_to_grid(occupied_thresh)"])
def test_integers_beyond_any_float_are_refused_by_name_not_by_overflow(call):
    """Each raised Python's OverflowError from math.isfinite."""
    with pytest.raises(gridnav.InvalidRequestError):
        call(10**400)


@pytest.mark.parametrize("call", [
    lambda: gridnav.robot.ReplanPolicy(cost_rise=np.float32(0.25), margin=np.float16(0.5)),
    lambda: gridnav.io.rosbag.occupancy_grid_to_grid(_occupancy_message(), costs=True, cost_weight=np.float32(2)),
    lambda: gridnav.io.rosbag.occupancy_grid_to_grid(_occupancy_message(), occupied_thresh=np.float32(0.5),
                                                     free_thresh=np.float32(0.25)),
], ids=["ReplanPolicy", "cost_weight", "thresholds"])
def test_numpy_floats_are_numbers(call):
    """NumPy floats other than float64 (which is a float) used to be refused as "not a number"."""
    call()


# --- what a Grid takes: real costs, bool (or 0/1) masks ---------------------------------------------
@pytest.mark.parametrize(("cost", "message"), [
    (np.full((2, 2), 1 + 2j), r"cost must hold real numbers, got dtype complex128; give np.abs\(cost\) or cost.real"),
    (np.full((2, 2), 1 + 0j), "cost must hold real numbers, got dtype complex128"),
    ([["1", "2"], ["3", "4"]], "cost must hold real numbers, got dtype <U1"),
    (np.ones((2, 2), dtype=bool), "cost must hold real numbers, got dtype bool; a mask is not a number"),
    (np.array([[1, None], [1, 1]], dtype=object), "cost must hold real numbers, got dtype object"),
])
def test_costs_that_are_not_real_numbers_are_refused(cost, message):
    """A complex array lost its imaginary part with only NumPy's warning, strings were read as numbers
    ('1_0' as 10) and a bool mask as costs of 1."""
    with pytest.raises(gridnav.InvalidGridError, match=message):
        Grid(np.zeros((2, 2), dtype=bool), cost)


@pytest.mark.parametrize("unknown", [np.array([["no", "no"], ["no", "no"]]), [["", "x"], ["x", ""]],
                                     np.full((2, 2), 0.5), np.full((2, 2), 1 + 0j), np.full((2, 2), None)])
def test_an_unknown_mask_holds_booleans_or_0_1(unknown):
    """An array of strings used to mark every cell unknown (a non-empty string is true), 0.5 too."""
    with pytest.raises(gridnav.InvalidGridError, match="unknown must "):
        Grid(np.zeros((2, 2), dtype=bool), unknown=unknown)


def test_blocked_and_unknown_read_0_1_numbers_alike():
    grid = Grid([[0, 1], [1.0, 0.0]], unknown=[[1, 0], [0.0, 1.0]])
    assert grid.blocked.tolist() == [[False, True], [True, False]]
    assert grid.unknown.tolist() == [[True, False], [False, True]]
    with pytest.raises(gridnav.InvalidGridError, match="blocked must be a bool array"):
        Grid(np.array([["a", "b"]]))


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, 1e-101, 1e101])
def test_grid_costs_and_any_other_costs_share_one_rule(bad):
    """gridnav.grid.check_cell_costs is the rule a Grid applies to its free cells (and the one any other
    path that takes cell costs reads): the same refusal, naming the same entry."""
    from gridnav.grid import check_cell_costs

    cost = np.ones((2, 3))
    cost[1, 2] = bad
    with pytest.raises(gridnav.InvalidGridError) as by_grid:
        Grid(np.zeros((2, 3), dtype=bool), cost)
    with pytest.raises(gridnav.InvalidGridError) as by_rule:
        check_cell_costs(cost)
    assert str(by_grid.value) == str(by_rule.value) and str(by_rule.value).startswith(f"cell (1, 2) has cost {bad!r}")
    with pytest.raises(gridnav.InvalidGridError, match=r"^costs\[4\] for cell \(7, 8\) has cost"):
        check_cell_costs(np.array([1.0, 2.0, 3.0, 4.0, bad]), name="costs",
                         where=lambda i: f"costs[{i[0]}] for cell (7, 8)")
    # On a blocked cell any value is ignored: it is never entered.
    blocked = np.zeros((2, 3), dtype=bool)
    blocked[1, 2] = True
    assert Grid(blocked, cost).max_cost == 1.0


# --- more of the same: arrays of numbers hold real numbers, counts are whole, errors are gridnav's -----------
FIELD = gridnav.distance_field(GRID, (0, 0))


@pytest.mark.parametrize(("field", "message"), [
    (FIELD.astype(complex), "field must hold real numbers, got dtype complex128"),
    (FIELD.astype(str), "field must hold real numbers, got dtype <U"),
    ([[0.0, 1.0], [1.0]], "field must be a 2-D array of rows x cols"),
])
def test_descend_takes_a_field_of_real_numbers(field, message):
    """A complex field lost its imaginary part with NumPy's warning, a field of strings was read as
    numbers, a ragged one raised NumPy's ValueError."""
    with pytest.raises(gridnav.InvalidRequestError, match=message):
        gridnav.descend(field, (5, 6))


SMOOTHING = {
    "shortcut": lambda grid, path: gridnav.shortcut(grid, path),
    "smooth_path": lambda grid, path: gridnav.smooth_path(grid, path),
    "path_clearance": lambda grid, path: gridnav.smoothing.path_clearance(grid, path),
}


@pytest.mark.parametrize("call", list(SMOOTHING))
@pytest.mark.parametrize(("path", "error", "message"), [
    ([[0, 0], [1]], gridnav.InvalidRequestError, "path must be an \\(N, 2\\) array of \\(row, col\\) points"),
    ([["0", "0"], ["1", "3"], ["4", "4"]], gridnav.InvalidRequestError, "path must hold real numbers"),
    (np.zeros((3, 3)), gridnav.InvalidRequestError, "got shape \\(3, 3\\)"),
    ([0, 0, 1, 1], gridnav.InvalidRequestError, "got shape \\(4,\\)"),
    ([[0, 0], [math.nan, 3], [4, 4]], gridnav.InvalidRequestError, "path\\[1\\] \\(nan, 3\\) is not a finite point"),
    ([[0, 0], [1, 3], [40, 40]], gridnav.OutOfBoundsError, "path\\[2\\] \\(40, 40\\) is off the 6x7 map"),
    ([[0, 0], [-0.75, 3], [4, 4]], gridnav.OutOfBoundsError, "path\\[1\\]"),
])
def test_post_processing_takes_a_path_on_the_map(call, path, error, message):
    """Each of these raised NumPy's or Python's errors, or smoothed a path off the map as if the world
    beyond were free (cells off the array are no obstacles to the clearance)."""
    with pytest.raises(error, match=message):
        SMOOTHING[call](GRID, path)


@pytest.mark.parametrize("call", list(SMOOTHING))
def test_post_processing_takes_a_grid(call):
    with pytest.raises(gridnav.InvalidTypeError, match="grid must be a gridnav.Grid, got ndarray"):
        SMOOTHING[call](np.zeros((6, 7), dtype=bool), [[0, 0], [1, 1], [2, 2]])


def test_post_processing_takes_points_up_to_the_map_edge():
    """Centres lie in [-0.5, rows - 0.5]; corners in [0, rows]."""
    assert gridnav.smoothing.path_clearance(GRID, [[-0.5, -0.5], [5.5, 6.5]]) == math.inf
    corners = gridnav.plan(GRID, (0, 0), (6, 7), algorithm="theta_star", nodes="corners").path
    assert gridnav.shortcut(GRID, corners, nodes="corners").tolist() == [[0, 0], [6, 7]]
    with pytest.raises(gridnav.OutOfBoundsError, match="points of corners: rows 0..6, cols 0..7"):
        gridnav.shortcut(GRID, [[0, 0], [7, 7]], nodes="corners")


def test_plan_world_traces_and_names_an_option_it_does_not_take():
    """plan_world had no trace (WorldPlanner.plan has), and an unknown option raised Python's TypeError
    naming Planner.__init__."""
    route = gridnav.plan_world(GRID, (1.25, -1.75), (3.75, -0.25), robot_radius_m=0.0, trace=True)
    assert route.result.trace is not None and len(route.result.trace)
    for call, where in ((lambda: gridnav.plan_world(GRID, (1.25, -1.75), (3.75, -0.25), robot_radius_m=0.0,
                                                    heuristc="octile"), "WorldPlanner"),
                        (lambda: gridnav.WorldPlanner(GRID, robot_radius_m=0.0, bogus=1), "WorldPlanner"),
                        (lambda: gridnav.robot.WorldReplanner(GRID, (3.75, -0.25), robot_radius_m=0.0, bogus=2.0),
                         "WorldReplanner")):
        with pytest.raises(gridnav.InvalidTypeError, match=f"{where} takes no planning option '"):
            call()
    # A planning option its algorithm does not read is refused by the algorithm, by name.
    with pytest.raises(gridnav.InvalidRequestError, match="'dstar_lite' reads no weight option"):
        gridnav.robot.WorldReplanner(GRID, (3.75, -0.25), robot_radius_m=0.0, weight=2.0)


@pytest.mark.parametrize(("points", "message"), [
    ([("a", "b")], "obstacles_xy must hold real numbers"),
    (np.zeros((2, 3)), "got shape \\(2, 3\\)"),
    ([1.25, -1.75, 2.25, -1.25], "got shape \\(4,\\)"),
    ([(1e308, 0.0)], "obstacles_xy\\[0\\] \\(1e\\+308, 0\\) must be finite metres within 2\\*\\*32 cells"),
    ([(1.25, -1.75), (math.nan, 0.0)], "obstacles_xy\\[1\\]"),
])
def test_sensed_points_are_pairs_of_metres_on_the_map(points, message):
    """A flat list of four numbers was read as two points, a (2, 3) array as three, a point at 1e308 m
    raised OverflowError, strings were read as numbers."""
    robot = gridnav.robot.WorldReplanner(GRID, (3.75, -0.25), robot_radius_m=0.0)
    with pytest.raises(gridnav.InvalidRequestError, match=message):
        robot.sense(points)
    assert robot.sense((1.25, -1.75)) == 1  # one pair is one point


@pytest.mark.parametrize(("call", "error", "message"), [
    (lambda r, p: gridnav.viz.animate_search(GRID, r, p, fps=0), gridnav.InvalidRequestError, "fps must be a finite"),
    (lambda r, p: gridnav.viz.animate_search(GRID, r, p, fps="8"), gridnav.InvalidRequestError, "fps must be"),
    (lambda r, p: gridnav.viz.animate_search(GRID, r, p, max_frames=1), gridnav.InvalidRequestError,
     "max_frames must be a whole number >= 2"),
    (lambda r, p: gridnav.viz.animate_search(GRID, r, p, dpi=math.inf), gridnav.InvalidRequestError, "dpi must be"),
    (lambda r, p: gridnav.viz.save_figure(gridnav.viz.plot_plan(GRID), p.with_suffix(".png"), dpi="a"),
     gridnav.InvalidRequestError, "dpi must be"),
    (lambda r, p: gridnav.viz.plot_values(GRID, gridnav.plan(GRID, (0, 0), (5, 6))), gridnav.InvalidRequestError,
     "plot_values needs a traced result"),
    (lambda r, p: gridnav.viz.animate_search(GRID, np.zeros((2, 2)), p), gridnav.InvalidTypeError,
     "animate_search draws a gridnav.PlanResult, got ndarray"),
])
def test_figure_options_are_checked_before_drawing(call, error, message, tmp_path, no_figures):
    """fps=0 raised ZeroDivisionError, fps="8" and dpi="a" TypeErrors, max_frames=1 gave two frames, and
    an untraced result a plain ValueError."""
    result = gridnav.plan(GRID, (0, 0), (5, 6), trace=True)
    with pytest.raises(error, match=message):
        call(result, tmp_path / "search.gif")
    assert not list(tmp_path.iterdir())


def test_numpy_numbers_are_figure_options(tmp_path, no_figures):
    result = gridnav.plan(GRID, (0, 0), (5, 6), trace=True)
    frames = gridnav.viz.animate_search(GRID, result, tmp_path / "s.gif", fps=np.float32(4), max_frames=np.int64(3),
                                        dpi=np.int16(40))
    assert frames == 3


@pytest.mark.parametrize("damage", [
    lambda d: d.pop("kind"), lambda d: d.__setitem__("g", "x"), lambda d: d.__setitem__("shape", [1]),
    lambda d: d.__setitem__("cell", [[1, 2, 3]]), lambda d: d.__setitem__("shape", None),
    lambda d: d.__setitem__("f", [1.0]),
])
@pytest.mark.parametrize("binary", [False, True])
def test_a_damaged_trace_record_is_a_gridnav_error(damage, binary):
    """KeyError, NumPy's ValueError, TypeError, binascii.Error; now one error saying which column."""
    record = gridnav.plan(GRID, (0, 0), (5, 6), trace=True).trace.to_dict(binary=binary)
    damage(record)
    with pytest.raises(gridnav.InvalidRequestError, match="not a gridnav trace: its '"):
        gridnav.SearchTrace.from_dict(record)


@pytest.mark.parametrize("text", ["{", "[1]", "null", '{"format": "gridnav-trace", "binary": "yes"}'])
def test_a_trace_text_that_is_not_one_is_a_gridnav_error(text):
    with pytest.raises(gridnav.InvalidRequestError):
        gridnav.SearchTrace.from_json(text)


def test_algorithm_specs_and_registration_refuse_by_name():
    from gridnav.registry import AlgorithmSpec, register_algorithm

    with pytest.raises(gridnav.UnknownOptionError, match="unknown x: path_kind 'zig'; valid values: cells, polyline"):
        AlgorithmSpec("x", "x", reference="a:b", path_kind="zig")
    with pytest.raises(gridnav.InvalidTypeError, match="register_algorithm takes a gridnav.AlgorithmSpec, got str"):
        register_algorithm("astar")
    with pytest.raises(gridnav.InvalidRequestError, match="'astar' is already registered"):
        register_algorithm(gridnav.ALGORITHMS["astar"])


def test_a_benchmark_takes_numpy_integers_and_records_them_as_json(tmp_path):
    """sample=np.int64(2) and seed=np.int64(1) reached the run file's JSON header (TypeError: int64 is not
    JSON serializable); workers=np.int64(1) was refused."""
    from gridnav.experiments.benchmark import run_benchmark

    scen = gridnav.examples.path("arena.map.scen")
    run = run_benchmark([scen], out=tmp_path / "runs.jsonl", sample=np.int64(2), seed=np.int64(1),
                        workers=np.int64(1), chunk_size=np.int32(5), progress=np.False_)
    assert run.planned == 2
    header = json.loads((tmp_path / "runs.jsonl").read_text().splitlines()[0])
    assert (header["sample"], header["seed"], header["chunk_size"]) == (2, 1, 5)
    for bad in ({"progress": "no"}, {"seed": -1}, {"sample": 0}, {"workers": 2.0}):
        with pytest.raises(gridnav.InvalidRequestError):
            run_benchmark([scen], **{"sample": 1, **bad})
