"""Distance fields and descent against the independent oracle (scipy's csgraph on the test's own move graph)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import gridnav
from gridnav.backends import numba_available

from oracle import check_path, distances_from, distances_to

if numba_available():
    from gridnav._kernels.fields import compiled_field

BACKENDS = ["python"] + (["numba"] if numba_available() else [])


@st.composite
def field_problems(draw, max_side: int = 14):
    rows, cols = draw(st.integers(1, max_side)), draw(st.integers(1, max_side))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random((rows, cols)) < draw(st.sampled_from([0.0, 0.2, 0.35, 0.5]))
    n_sources = draw(st.integers(1, 4))
    sources = [(int(rng.integers(rows)), int(rng.integers(cols))) for _ in range(n_sources)]
    if draw(st.integers(0, 3)) > 0:
        blocked[sources[0]] = False
    assume(any(not blocked[s] for s in sources))
    cost = None
    if draw(st.booleans()):  # non-dyadic costs, so the two directions really differ
        cost = draw(st.sampled_from([0.5, 1.0])) + rng.random((rows, cols)) * draw(st.sampled_from([1.0, 4.0]))
    options = {
        "neighborhood": draw(st.sampled_from([4, 8])),
        "corner_cutting": draw(st.sampled_from(["never", "one", "always"])),
        "direction": draw(st.sampled_from(["to_sources", "from_sources"])),
    }
    return blocked, cost, sources, options


def oracle_fields(blocked, cost, sources, neighborhood, corner_cutting, direction):
    """One oracle distance array per source (inf for blocked sources)."""
    out = []
    for s in sources:
        if blocked[s]:
            out.append(np.full(blocked.shape, np.inf))
        elif direction == "to_sources":
            out.append(distances_to(blocked, s, neighborhood, corner_cutting, cost))
        else:
            out.append(distances_from(blocked, s, neighborhood, corner_cutting, cost))
    return np.array(out)


@pytest.mark.parametrize("backend", BACKENDS)
def test_fields_equal_the_oracle_minimum_over_sources(backend):
    @settings(max_examples=300)
    @given(field_problems(), st.sampled_from([None, None, 0.0, 2.5, 6.0]))
    def run(problem, max_cost):
        blocked, cost, sources, options = problem
        grid = gridnav.Grid(blocked, cost)
        per_source = oracle_fields(blocked, cost, sources, **options)
        expected = per_source.min(axis=0)
        if max_cost is not None:
            finite = expected[np.isfinite(expected)]
            assume(not np.any(np.abs(finite - max_cost) < 1e-9))  # no cell sits on the limit
            expected = np.where(expected <= max_cost, expected, np.inf)
        field, nearest = gridnav.distance_field(grid, sources, max_cost=max_cost, return_nearest=True,
                                                backend=backend, **options)
        assert field.shape == blocked.shape and field.dtype == np.float64
        assert np.array_equal(np.isinf(field), np.isinf(expected))
        reached = np.isfinite(expected)
        np.testing.assert_allclose(field[reached], expected[reached], rtol=1e-9, atol=1e-12)
        # The nearest source is one whose own distance is the field value, -1 exactly where unreachable.
        assert np.array_equal(nearest == -1, ~reached)
        rr, cc = np.nonzero(reached)
        own = per_source[nearest[rr, cc], rr, cc]
        np.testing.assert_allclose(own, field[rr, cc], rtol=1e-9, atol=1e-12)
        assert np.all(field[blocked] == np.inf)

    run()


@pytest.mark.kernel
@pytest.mark.skipif(not numba_available(), reason="numba is not installed")
def test_field_kernel_equals_the_reference_exactly():
    @settings(max_examples=200)
    @given(field_problems(), st.sampled_from([None, 3.0]), st.booleans())
    def run(problem, max_cost, as_mask):
        blocked, cost, sources, options = problem
        grid = gridnav.Grid(blocked, cost)
        if as_mask:
            sources = np.zeros(blocked.shape, dtype=bool)
            sources[tuple(np.array(problem[2]).T)] = True
        fast = gridnav.distance_field(grid, sources, max_cost=max_cost, return_nearest=True, backend="numba", **options)
        slow = gridnav.distance_field(grid, sources, max_cost=max_cost, return_nearest=True, backend="python", **options)
        assert np.array_equal(fast[0], slow[0]) and np.array_equal(fast[1], slow[1])
        # The heap kernel (for cost maps whose spread needs too many buckets) gives the same arrays.
        given = [tuple(map(int, c)) for c in np.argwhere(sources)] if as_mask else list(problem[2])
        cells = tuple(c for c in dict.fromkeys(given) if not blocked[c])
        n, rule, direction = options["neighborhood"], options["corner_cutting"], options["direction"]
        heap = compiled_field(grid, cells, n, rule, direction, max_cost, queue="heap")
        numbering = np.array([given.index(c) for c in cells] + [-1])
        assert np.array_equal(heap[0], fast[0]) and np.array_equal(numbering[heap[1]], fast[1])

    run()


@pytest.mark.kernel
@pytest.mark.skipif(not numba_available(), reason="numba is not installed")
def test_a_wide_spread_of_costs_takes_the_heap_and_stays_exact():
    from gridnav._kernels.fields import MAX_BUCKETS, bucket_ring

    rng = np.random.default_rng(9)
    blocked = rng.random((30, 30)) < 0.2
    cost = 10.0 ** rng.uniform(-3, 3, size=(30, 30))  # costs 0.001 .. 1000: far too many buckets
    grid = gridnav.Grid(blocked, cost)
    assert bucket_ring(grid, 8) is None and bucket_ring(gridnav.Grid(blocked), 8)[1] <= MAX_BUCKETS
    sources = [tuple(map(int, c)) for c in np.argwhere(~blocked)[::50]]
    fast = gridnav.distance_field(grid, sources, return_nearest=True, backend="numba")
    slow = gridnav.distance_field(grid, sources, return_nearest=True, backend="python")
    assert np.array_equal(fast[0], slow[0]) and np.array_equal(fast[1], slow[1])


@pytest.mark.kernel
@pytest.mark.skipif(not numba_available(), reason="numba is not installed")
def test_field_kernel_equals_the_reference_on_a_large_cost_map():
    """A 120x150 float-cost map with many sources: the heap grows several times, values stay identical."""
    rng = np.random.default_rng(5)
    blocked = rng.random((120, 150)) < 0.25
    cost = 1.0 + rng.random((120, 150)) * 3.0
    grid = gridnav.Grid(blocked, cost)
    sources = [tuple(map(int, c)) for c in np.argwhere(~blocked)[::997]]
    for direction in ("to_sources", "from_sources"):
        fast = gridnav.distance_field(grid, sources, direction=direction, return_nearest=True, backend="numba")
        slow = gridnav.distance_field(grid, sources, direction=direction, return_nearest=True, backend="python")
        assert np.array_equal(fast[0], slow[0]) and np.array_equal(fast[1], slow[1])


@pytest.mark.parametrize("backend", BACKENDS)
def test_descend_follows_an_optimal_legal_path(backend):
    @settings(max_examples=200)
    @given(field_problems(), st.integers(0, 2**16))
    def run(problem, pick):
        blocked, cost, sources, options = problem
        grid = gridnav.Grid(blocked, cost)
        n, rule, direction = options["neighborhood"], options["corner_cutting"], options["direction"]
        field = gridnav.distance_field(grid, sources, backend=backend, **options)
        finite = np.argwhere(np.isfinite(field))
        start = tuple(int(v) for v in finite[pick % len(finite)])
        # With the grid, and (uniform costs) from the field alone: the same legality.
        for given_grid in ([grid] if cost is not None else [grid, None]):
            path = gridnav.descend(field, start, grid=given_grid, neighborhood=n, corner_cutting=rule,
                                   direction=direction)
            end = tuple(path[-1])
            assert field[end] == 0.0 and end in {s for s in sources if not blocked[s]}
            if direction == "to_sources":
                walked = check_path(blocked, path, start, end, n, rule, cost)
            else:  # an optimal path from the source, walked backwards
                walked = check_path(blocked, path[::-1], end, start, n, rule, cost)
            assert walked == pytest.approx(field[start], rel=1e-9, abs=1e-12)

    run()


def test_the_two_directions_differ_on_a_cost_map_and_agree_without_costs():
    blocked = np.zeros((1, 4), dtype=bool)
    costly = gridnav.Grid(blocked, cost=[[1.0, 2.0, 3.0, 5.0]])
    assert gridnav.distance_field(costly, (0, 0), direction="to_sources").tolist() == [[0.0, 1.0, 3.0, 6.0]]
    assert gridnav.distance_field(costly, (0, 0), direction="from_sources").tolist() == [[0.0, 2.0, 5.0, 10.0]]
    plain = gridnav.Grid(blocked)
    assert np.array_equal(gridnav.distance_field(plain, (0, 0), direction="to_sources"),
                          gridnav.distance_field(plain, (0, 0), direction="from_sources"))


def test_from_sources_field_is_the_cost_of_every_plan_from_one_source():
    rng = np.random.default_rng(11)
    blocked = rng.random((20, 20)) < 0.25
    blocked[0, 0] = False
    cost = 1.0 + rng.random((20, 20))
    grid = gridnav.Grid(blocked, cost)
    field = gridnav.distance_field(grid, (0, 0), direction="from_sources")
    planner = gridnav.Planner(grid, algorithm="dijkstra")
    for goal in map(tuple, np.argwhere(~blocked)[::7]):
        result = planner.plan((0, 0), goal)
        assert (math.isinf(field[goal]) and not result) or result.cost == pytest.approx(field[goal], rel=1e-12)


def test_blocked_sources_are_ignored_and_all_blocked_is_an_error():
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[1, 1] = True
    grid = gridnav.Grid(blocked)
    field, nearest = gridnav.distance_field(grid, [(1, 1), (0, 0)], return_nearest=True, neighborhood=4)
    assert field[0, 0] == 0.0 and nearest[0, 0] == 1 and nearest[1, 1] == -1
    with pytest.raises(gridnav.InvalidRequestError, match=r"every source is on a blocked cell \(\(1, 1\)\)"):
        gridnav.distance_field(grid, [(1, 1)])


def test_nearest_numbers_sources_as_the_caller_does_with_duplicates_and_masks():
    grid = gridnav.Grid(np.zeros((1, 7), dtype=bool))
    _, nearest = gridnav.distance_field(grid, [(0, 0), (0, 0), (0, 6)], return_nearest=True)
    assert nearest.tolist() == [[0, 0, 0, 0, 2, 2, 2]]
    mask = np.zeros((1, 7), dtype=bool)
    mask[0, [1, 5]] = True
    _, nearest = gridnav.distance_field(grid, mask, return_nearest=True)
    assert nearest.tolist() == [[0, 0, 0, 0, 1, 1, 1]]


@pytest.mark.parametrize("kwargs, message", [
    ({"direction": "towards"}, "unknown field direction 'towards'; valid values: to_sources, from_sources"),
    ({"max_cost": -1}, r"max_cost must be a number >= 0 or None \(no limit\), got -1"),
    ({"max_cost": "5"}, "max_cost must be a number"),
    ({"neighborhood": 6}, "unknown neighborhood 6"),
    ({"corner_cutting": "sometimes"}, "unknown corner_cutting rule 'sometimes'"),
    ({"backend": "gpu"}, "unknown backend 'gpu'"),
])
def test_bad_field_options_name_the_value(kwargs, message):
    grid = gridnav.Grid(np.zeros((3, 3), dtype=bool))
    with pytest.raises(gridnav.InvalidRequestError, match=message):
        gridnav.distance_field(grid, (0, 0), **kwargs)


@pytest.mark.parametrize("sources, error, message", [
    ((5, 0), gridnav.OutOfBoundsError, r"source \(5, 0\) is outside the 3x3 grid"),
    ([(0, 0), (0, 9)], gridnav.OutOfBoundsError, r"source\[1\] \(0, 9\) is outside"),
    ([], gridnav.InvalidRequestError, "source must name at least one cell"),
    (np.zeros((2, 2), dtype=bool), gridnav.InvalidRequestError, r"source mask has shape \(2, 2\) but the grid is 3x3"),
    (np.zeros((3, 3), dtype=bool), gridnav.InvalidRequestError, "source mask holds no cell"),
    ("0,0", gridnav.InvalidRequestError, r"source must be a \(row, col\) pair of integers"),
    ([(0, 0), (1.5, 2)], gridnav.InvalidRequestError, r"source\[1\] must be a \(row, col\) pair of integers"),
])
def test_bad_sources_name_the_entry(sources, error, message):
    grid = gridnav.Grid(np.zeros((3, 3), dtype=bool))
    with pytest.raises(error, match=message):
        gridnav.distance_field(grid, sources)


def test_descend_refuses_what_is_not_a_descent():
    grid = gridnav.Grid(np.array([[0, 1, 0]], dtype=bool))
    field = gridnav.distance_field(grid, (0, 0))
    with pytest.raises(gridnav.InvalidRequestError, match=r"start \(0, 2\) has field value inf"):
        gridnav.descend(field, (0, 2))
    with pytest.raises(gridnav.InvalidRequestError, match=r"start \(0, 1\) is on a blocked cell"):
        gridnav.descend(field, (0, 1), grid=grid)
    with pytest.raises(gridnav.InvalidRequestError, match=r"local minimum 2 at \(0, 1\)"):
        gridnav.descend(np.array([[3.0, 2.0, 5.0]]), (0, 0))
    with pytest.raises(gridnav.InvalidRequestError, match="NaN or negative"):
        gridnav.descend(np.array([[0.0, np.nan]]), (0, 0))
    assert gridnav.descend(field, (0, 0)).tolist() == [[0, 0]]


def test_descend_respects_the_corner_rule_from_the_field_alone():
    # A diagonal squeeze between two blocked cells: "never" and "one" must go around, "always" cuts.
    blocked = np.array([[0, 1, 0], [1, 0, 0], [0, 0, 0]], dtype=bool)
    grid = gridnav.Grid(blocked)
    for rule in ("never", "one", "always"):
        field = gridnav.distance_field(grid, (0, 0), corner_cutting=rule)
        if rule == "always":
            assert gridnav.descend(field, (1, 1), corner_cutting=rule).tolist() == [[1, 1], [0, 0]]
        else:
            assert math.isinf(field[1, 1])  # the only way out of (0, 0) is that squeeze


# ---------------------------------------------------------------- the lazy field (Hybrid A*'s obstacle heuristic)
def bits(value) -> int:
    return int(np.array([value], dtype=np.float64).view(np.int64)[0])


@pytest.mark.kernel
@pytest.mark.skipif(not numba_available(), reason="numba is not installed")
def test_a_lazy_field_is_the_whole_field_to_the_bit_in_any_order_of_asks():
    """Every value a lazy field gives is the whole field's, bit for bit (inf where out of reach), whatever the
    cells asked, their order and repeats, the sources begun before on the same arrays, the move rules, the
    costs and the direction; and it agrees with the oracle."""
    from gridnav._kernels.fields import LazyField

    @settings(max_examples=150)
    @given(field_problems(), st.integers(0, 2**32 - 1))
    def run(problem, seed):
        blocked, cost, sources, options = problem
        grid = gridnav.Grid(blocked, cost)
        rows, cols = blocked.shape
        rng = np.random.default_rng(seed)
        lazy = LazyField.for_grid(grid, **options)
        other = lazy.on_map()  # the same map buffer, arrays of its own
        free_sources = [s for s in sources if not blocked[s]]
        for source in free_sources + free_sources[:1]:  # the first again: stamps of the others left behind
            whole = gridnav.distance_field(grid, source, **options)
            oracle = oracle_fields(blocked, cost, [source], **options)[0]
            assert np.array_equal(np.isinf(whole), np.isinf(oracle))
            np.testing.assert_allclose(whole[np.isfinite(oracle)], oracle[np.isfinite(oracle)], rtol=1e-9)
            for field in (lazy, other) if source == free_sources[0] else (lazy,):
                field.start(source)
                assert field.source == source
                n = int(rng.integers(1, 2 * rows * cols + 1))
                for r, c in zip(rng.integers(0, rows, n), rng.integers(0, cols, n)):
                    assert bits(field.value(int(r), int(c))) == bits(whole[r, c]), (source, (r, c))
                assert field.settled <= grid.free_count

    run()


@pytest.mark.kernel
@pytest.mark.skipif(not numba_available(), reason="numba is not installed")
def test_a_lazy_field_settles_only_as_far_as_it_is_asked():
    from gridnav._kernels.fields import LazyField

    grid = gridnav.Grid(np.zeros((200, 200), dtype=bool))
    field = LazyField.for_grid(grid)
    field.start((100, 100))
    assert field.value(100, 102) == 2.0
    assert field.settled <= 25  # the cells within 2 of the source, not 40,000
    near = field.settled
    assert field.value(100, 100) == 0.0 and field.settled == near  # settled already: nothing more to do
    assert field.value(0, 0) == gridnav.distance_field(grid, (100, 100))[0, 0]
    assert field.settled > 10_000


@pytest.mark.kernel
@pytest.mark.skipif(not numba_available(), reason="numba is not installed")
def test_a_lazy_field_s_heap_never_holds_more_rows_than_the_cells_it_reached():
    """Its heap is made once, one row per free cell (it cannot grow inside a search): the rows after every ask
    stay within the cells reached, asked one after another in the order they settle, so that the count is read
    after nearly every expansion, on maps where cells are often reached more cheaply again (costs)."""
    from gridnav._kernels.fields import LF_GEN, LF_SIZE, LazyField

    rng = np.random.default_rng(3)
    most = 0
    for trial in range(20):
        blocked = rng.random((25, 30)) < 0.3
        cost = None if trial % 2 else 0.5 + rng.random((25, 30)) * 8
        grid = gridnav.Grid(blocked, cost)
        source = tuple(map(int, np.argwhere(~blocked)[trial]))
        options = {"neighborhood": 8, "corner_cutting": ["never", "one", "always"][trial % 3]}
        whole = gridnav.distance_field(grid, source, **options)
        field = LazyField.for_grid(grid, **options)
        field.start(source)
        assert field._heap.shape[0] - 1 == grid.free_count
        order = np.argsort(whole, axis=None, kind="stable")
        for flat in order[np.isfinite(whole.reshape(-1)[order])]:
            r, c = divmod(int(flat), 30)
            assert field.value(r, c) == whole[r, c]
            reached = int(np.count_nonzero(field._stamp >= 2 * field._state[LF_GEN]))
            assert field._state[LF_SIZE] <= reached
            most = max(most, int(field._state[LF_SIZE]))
    assert most > 20  # fronts of many open cells, not a test of an empty heap


@pytest.mark.kernel
@pytest.mark.skipif(not numba_available(), reason="numba is not installed")
def test_a_lazy_field_clears_its_stamps_once_the_generations_run_out():
    from gridnav._kernels.fields import LF_GEN, LazyField
    from gridnav._kernels.open_list import MAX_GENERATION

    blocked = np.zeros((6, 7), dtype=bool)
    blocked[1:5, 3] = True
    grid = gridnav.Grid(blocked)
    field = LazyField.for_grid(grid)
    field.start((0, 0))
    field.value(5, 6)
    field._state[LF_GEN] = MAX_GENERATION  # the stamps of (0, 0) would read as the next generation's
    field._stamp[field._stamp > 0] = 2 * MAX_GENERATION + 1
    field.start((5, 6))
    assert field._state[LF_GEN] == 1
    whole = gridnav.distance_field(grid, (5, 6))
    assert [field.value(r, c) for r in range(6) for c in range(7)] == whole.reshape(-1).tolist()
