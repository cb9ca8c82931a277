"""load_map gives any map metres (resolution, origin), refuses them where the file has its own, and accepts unknown."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import gridnav
from gridnav import load_map

ARENA = gridnav.examples.path("arena.map")
TB3 = gridnav.examples.path("turtlebot3_world/map.yaml")


def test_resolution_and_origin_on_a_moving_ai_map_and_an_ascii_grid(tmp_path):
    plain = load_map(ARENA)
    grid = load_map(ARENA, resolution=0.5, origin=(10, 20))
    assert np.array_equal(grid.blocked, plain.blocked) and grid.source == plain.source
    assert (grid.resolution, grid.origin) == (0.5, (10.0, 20.0))
    assert grid.cell_to_world(48, 0) == (10.25, 20.25) and grid.world_to_cell(10.0, 20.0) == (48, 0)
    (tmp_path / "g.txt").write_text("..#\n...\n")
    ascii_grid = load_map(tmp_path / "g.txt", resolution=2.0)
    assert (ascii_grid.resolution, ascii_grid.origin) == (2.0, None) and ascii_grid.cell_to_world(0, 2) == (5.0, 3.0)


def test_resolution_on_a_plain_image(tmp_path):
    Image.fromarray(np.array([[255, 0], [255, 255]], dtype=np.uint8)).save(tmp_path / "m.png")
    grid = load_map(tmp_path / "m.png", resolution=0.1, origin=(1.0, 2.0), threshold=0.5)
    assert grid.blocked.tolist() == [[False, True], [False, False]]
    assert (grid.resolution, grid.origin) == (0.1, (1.0, 2.0))


def test_a_map_server_yaml_refuses_geometry_of_its_own():
    with pytest.raises(gridnav.InvalidRequestError, match=r"sets its own resolution \(0.05 m per cell\)"):
        load_map(TB3, resolution=0.1)
    assert load_map(TB3, resolution=None).resolution == 0.05


def test_origin_needs_a_resolution_and_bad_values_name_themselves():
    with pytest.raises(gridnav.InvalidRequestError, match="origin .* needs a resolution"):
        load_map(ARENA, origin=(1, 2))
    with pytest.raises(gridnav.InvalidGridError, match=r"resolution must be a number of metres per cell in \[1e-09, 1e\+09\], got -1.0"):
        load_map(ARENA, resolution=-1.0)


def test_unknown_only_where_a_format_has_unknown_cells_and_threshold_only_by_images(tmp_path):
    ascii_map = tmp_path / "a.txt"
    ascii_map.write_text("..#\n...\n")
    for path in (ARENA, ascii_map):
        for policy in ("free", "blocked"):
            with pytest.raises(gridnav.MapFormatError, match=rf"unknown='{policy}' \(--unknown\) .* has none"):
                load_map(path, unknown=policy)
    with pytest.raises(gridnav.UnknownOptionError, match="unknown unknown policy 'maybe'"):
        load_map(ARENA, unknown="maybe")
    with pytest.raises(gridnav.MapFormatError, match="threshold applies only to images"):
        load_map(ARENA, threshold=0.3)


def test_world_planner_on_a_map_without_metres_says_how_to_give_them():
    with pytest.raises(gridnav.InvalidRequestError, match=r"arena.map has no resolution.*load_map\(path, resolution=\.\.\.\)"):
        gridnav.WorldPlanner(ARENA, robot_radius_m=0.2)
    route = gridnav.plan_world(load_map(ARENA, resolution=0.5), (2.25, 2.25), (20.25, 20.25), robot_radius_m=0.5)
    assert route and route.length_m == pytest.approx(route.result.length * 0.5)


# ---------------------------------------------------------------- resampling, against shapely's areas
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


def _squares(mask: np.ndarray, res: float, origin):
    """The closed squares (metres) of the True cells of a map_server-oriented mask (row 0 on top)."""
    import shapely
    from shapely.geometry import box

    rows = mask.shape[0]
    ox, oy = origin
    return shapely.union_all([box(ox + c * res, oy + (rows - 1 - r) * res, ox + (c + 1) * res, oy + (rows - r) * res)
                              for r, c in np.argwhere(mask)])


@settings(max_examples=30, deadline=None)
@given(blocked=st.lists(st.lists(st.booleans(), min_size=7, max_size=7), min_size=5, max_size=5),
       ratio=st.sampled_from([0.5, 1.0, 2.0, 3.0, 0.7, 1.3, 2.6, 0.35]),
       origin=st.tuples(st.floats(-3, 3), st.floats(-3, 3)), costs=st.booleans())
def test_a_resampled_map_blocks_all_it_covered_and_no_more(blocked, ratio, origin, costs):
    """The new blocked squares cover every old blocked square and everything off the old map (area left uncovered:
    none, to 1e-9 cells); each new blocked square overlaps an old blocked one or the outside by an area, each new
    free square lies on old free squares only, and its cost is the most of those it covers."""
    from shapely.geometry import box

    blocked = np.array(blocked)
    res = 0.05
    cost = np.arange(1.0, 36.0).reshape(5, 7) if costs else None
    fine = gridnav.Grid(blocked, cost, resolution=res, origin=origin, unknown=blocked & np.eye(5, 7, dtype=bool))
    coarse = fine.resampled(res * ratio)
    new = res * ratio
    assert coarse.origin == fine.origin and coarse.resolution == new
    assert coarse.rows * new >= 5 * res * (1 - 1e-9) and coarse.cols * new >= 7 * res * (1 - 1e-9)
    ox, oy = origin
    extent = box(ox, oy, ox + 7 * res, oy + 5 * res)
    old_walls = _squares(blocked, res, origin)
    new_area = box(ox, oy, ox + coarse.cols * new, oy + coarse.rows * new)
    new_walls = _squares(coarse.blocked, new, origin)
    tiny = 1e-9 * res * res * 35
    assert old_walls.difference(new_walls).area <= tiny
    assert new_area.difference(extent).difference(new_walls).area <= tiny
    for r, c in np.ndindex(coarse.shape):
        square = box(ox + c * new, oy + (coarse.rows - 1 - r) * new, ox + (c + 1) * new, oy + (coarse.rows - r) * new)
        wall = square.intersection(old_walls).area + square.difference(extent).area
        if coarse.blocked[r, c]:
            assert wall > tiny, (r, c)
        else:
            assert wall == 0.0 or wall <= tiny, (r, c)
            if costs:
                under = [fine.cost[i, j] for i, j in np.ndindex(fine.shape)
                         if square.intersection(box(ox + j * res, oy + (4 - i) * res, ox + (j + 1) * res,
                                                    oy + (5 - i) * res)).area > tiny]
                assert coarse.cost[r, c] == max(under)
    if ratio == 2.0:  # an exact multiple: whole 2x2 blocks, the last row and column half off the map (blocked)
        padded = np.ones((6, 8), dtype=bool)
        padded[1:, :7] = blocked  # the map's extra row is on top (row 0): the origin is the lower-left corner
        assert coarse.blocked.tolist() == padded.reshape(3, 2, 4, 2).any(axis=(1, 3)).tolist()


def test_resampling_refuses_what_it_cannot_do():
    with pytest.raises(gridnav.InvalidRequestError, match=r"resampled\(\) needs the map's own resolution"):
        gridnav.Grid(np.zeros((2, 2), dtype=bool)).resampled(0.1)
    with pytest.raises(gridnav.InvalidRequestError, match="resolution must be a number of metres per cell"):
        gridnav.Grid(np.zeros((2, 2), dtype=bool), resolution=0.05).resampled(0.0)
