"""Reading maps and scenarios: the format is chosen by content, then by suffix.

``load_map`` reads Moving AI ``.map`` files (recognised by their ``type``
header, whatever the suffix) and plain ``.``/``#`` ASCII grids. Other formats
register a reader in :data:`READERS` by suffix.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import MapFormatError
from ..grid import Grid
from .ascii import format_ascii_grid, parse_ascii_grid
from .files import read_bytes
from .movingai import Scenario, load_scenarios, parse_movingai_map

__all__ = ["load_map", "load_scenarios", "Scenario", "READERS", "read_bytes", "format_movingai_map", "format_ascii_grid"]

# suffix -> reader(path, **options) -> Grid, for formats not recognised by content.
READERS: dict[str, Callable[..., Grid]] = {}


def load_map(path: str | Path, **options: Any) -> Grid:
    """Load an occupancy grid from a file.

    Moving AI ``.map`` files are recognised by their ``type`` header; files
    with a registered suffix go to that reader (``options`` are passed to it);
    anything else is read as an ASCII grid of ``.`` (free) and ``#`` (blocked).
    Registered: ``.yaml``/``.yml`` map_server maps
    (:func:`gridnav.io.rosmap.load_ros_map`, option ``unknown="blocked"|"free"``)
    and images such as ``.png``/``.pgm`` (:func:`gridnav.io.image.load_image_map`,
    options ``threshold``, ``unknown``, ``resolution``, ``origin``); ROS bags,
    ``.mcap``/``.db3``/``.bag`` files and rosbag2 folders
    (:func:`gridnav.io.rosbag.load_bag_map`, options ``topic``, ``index``,
    ``time_ns``, ``unknown``, ``occupied_thresh``, ``free_thresh``, ``costs``,
    ``cost_weight``; the ``gridnav[ros]`` extra).
    Errors are :class:`gridnav.MapFormatError` naming the file and line or key.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in READERS and Path(path).is_dir() and (Path(path) / "metadata.yaml").is_file():
        from .rosbag import map_reader as bag_reader  # a rosbag2 folder

        return bag_reader(path, **options)
    if suffix in READERS:
        return READERS[suffix](path, **options)
    if options:
        raise MapFormatError(
            f"options {sorted(options)} apply only to formats with their own reader ({', '.join(sorted(READERS)) or 'none'})",
            path=path,
        )
    data = read_bytes(path)
    if data.lstrip()[:5] == b"type " or suffix == ".map":
        return parse_movingai_map(data, str(path))
    return parse_ascii_grid(data, str(path))


def format_movingai_map(grid: Grid) -> str:
    """The grid as a Moving AI ``.map`` text (``.`` free, ``@`` blocked)."""
    rows = "".join("".join("@" if b else "." for b in row) + "\n" for row in grid.blocked)
    return f"type octile\nheight {grid.rows}\nwidth {grid.cols}\nmap\n{rows}"


def _register_raster_formats() -> None:
    # map_server maps (.yaml + image) and plain images; Pillow and PyYAML load on first use.
    from .image import IMAGE_SUFFIXES, load_image_map
    from .rosmap import map_reader

    for suffix in (".yaml", ".yml"):
        READERS.setdefault(suffix, map_reader)
    for suffix in IMAGE_SUFFIXES:
        READERS.setdefault(suffix, load_image_map)
    # ROS bags; rosbags itself loads on first use.
    from .rosbag import BAG_SUFFIXES
    from .rosbag import map_reader as bag_reader

    for suffix in BAG_SUFFIXES:
        READERS.setdefault(suffix, bag_reader)


_register_raster_formats()
