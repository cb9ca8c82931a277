"""Reading maps and scenarios: the format is chosen by content, then by suffix.

``load_map`` reads Moving AI ``.map`` files (recognised by their ``type``
header, whatever the suffix) and plain ``.``/``#`` ASCII grids. Other formats
register a reader in :data:`READERS` by suffix.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import InvalidRequestError, InvalidTypeError, MapFormatError
from ..grid import Grid
from .ascii import format_ascii_grid, parse_ascii_grid
from .bagfiles import BAG_SUFFIXES
from .files import read_bytes
from .movingai import MAP_SUFFIXES, Scenario, load_scenarios, parse_movingai_map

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
    options ``threshold``, ``unknown``); ROS bags, ``.mcap``/``.db3``/``.bag``
    files and rosbag2 folders (:func:`gridnav.io.rosbag.load_bag_map`, options
    ``topic``, ``index``, ``time_ns``, ``unknown``, ``occupied_thresh``,
    ``free_thresh``, ``costs``, ``cost_weight``; the ``gridnav[ros]`` extra).

    Every format takes ``resolution`` (metres per cell) and ``origin`` (world
    ``(x, y)`` of the lower-left corner, with ``resolution``), which give a map
    that has none its metres; a map_server yaml and a bag set both themselves
    and refuse them. ``unknown`` is refused by the formats that have no unknown cells (Moving AI
    maps, ASCII grids: every cell is free or blocked), where it could change nothing. Errors are
    :class:`gridnav.MapFormatError` naming the file and line or key.

    >>> import gridnav
    >>> grid = load_map(gridnav.examples.path("arena.map"), resolution=0.5, origin=(10, 20))
    >>> grid.resolution, grid.cell_to_world(48, 0)
    (0.5, (10.25, 20.25))
    """
    from .files import check_path

    path = check_path(path)
    resolution = options.pop("resolution", None)
    origin = options.pop("origin", None)
    if origin is not None and resolution is None:
        raise InvalidRequestError(f"origin {origin!r} needs a resolution (metres per cell) too; give both")
    suffix = Path(path).suffix.lower()
    reader = READERS.get(suffix)
    if reader is None and Path(path).is_dir() and (Path(path) / "metadata.yaml").is_file():
        reader = _read_bag  # a rosbag2 folder
    if reader is not None:
        names = _option_names(reader)
        if names is not None and set(options) - names:
            raise InvalidTypeError(
                f"{path}: unknown options {sorted(set(options) - names)} for {suffix} maps; "
                f"valid: {', '.join(sorted(names | {'resolution', 'origin'}))}"
            )
        grid = reader(path, **options)
    else:
        unknown = options.pop("unknown", None)
        if unknown is not None:
            from .image import check_unknown_policy

            check_unknown_policy(unknown)
            raise MapFormatError(
                f"unknown={unknown!r} (--unknown) says how a map's unknown cells plan, and this file is read as a "
                "Moving AI map or an ASCII grid, which has none (every cell is free or blocked); leave it out",
                path=path,
            )
        if options:
            from .image import IMAGE_SUFFIXES

            image_suffixes = ", ".join(s for s in sorted(READERS) if s in IMAGE_SUFFIXES)
            raise MapFormatError(
                f"{', '.join(sorted(options))} applies only to images ({image_suffixes}); this file is read as a "
                "Moving AI map or an ASCII grid",
                path=path,
            )
        data = read_bytes(path)
        if data.lstrip()[:5] == b"type " or suffix in MAP_SUFFIXES:
            grid = parse_movingai_map(data, str(path))
        else:
            grid = parse_ascii_grid(data, str(path))
    if resolution is None:
        return grid
    if grid.resolution is not None:
        raise InvalidRequestError(
            f"{path} sets its own resolution ({grid.resolution:g} m per cell) and origin; "
            "do not give resolution or origin for it"
        )
    return Grid(grid.blocked, grid.cost, resolution, origin, unknown=grid.unknown, source=grid.source)


def _option_names(reader: Callable[..., Grid]) -> set[str] | None:
    """The keyword options a reader takes; None when it takes ``**options`` and checks them itself."""
    import inspect

    parameters = list(inspect.signature(reader).parameters.values())[1:]  # after the path
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters):
        return None
    return {p.name for p in parameters if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)}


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
    # ROS bags: gridnav.io.rosbag (and rosbags) load when a bag is first read.
    for suffix in BAG_SUFFIXES:
        READERS.setdefault(suffix, _read_bag)


def _read_bag(path: str | Path, **options: Any) -> Grid:
    """The ``load_map`` entry for bags, :func:`gridnav.io.rosbag.map_reader`, whose module loads here."""
    from .rosbag import map_reader

    return map_reader(path, **options)


_register_raster_formats()
