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
