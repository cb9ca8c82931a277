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
from .movingai import Scenario, load_scenarios, parse_movingai_map

__all__ = ["load_map", "load_scenarios", "Scenario", "READERS", "read_bytes", "format_movingai_map", "format_ascii_grid"]

# Largest map file read into memory, a guard against pointing at the wrong file.
MAX_FILE_BYTES = 1 << 30

# suffix -> reader(path, **options) -> Grid, for formats not recognised by content.
READERS: dict[str, Callable[..., Grid]] = {}


def read_bytes(path: str | Path) -> bytes:
    """The bytes of a map file, or a :class:`MapFormatError` that names the file and the fix."""
    p = Path(path)
    try:
        size = p.stat().st_size
        if p.is_dir():
            raise MapFormatError("is a directory; give the path of a map file", path=path)
        if size > MAX_FILE_BYTES:
            raise MapFormatError(f"file is {size} bytes, larger than the {MAX_FILE_BYTES} accepted", path=path)
        return p.read_bytes()
    except FileNotFoundError:
        raise MapFormatError("no such file; check the path", path=path) from None
    except PermissionError:
        raise MapFormatError("permission denied reading the file", path=path) from None
    except OSError as err:
        raise MapFormatError(f"cannot read the file ({err.strerror or err})", path=path) from None


def load_map(path: str | Path, **options: Any) -> Grid:
    """Load an occupancy grid from a file.

    Moving AI ``.map`` files are recognised by their ``type`` header; files
    with a registered suffix go to that reader (``options`` are passed to it);
    anything else is read as an ASCII grid of ``.`` (free) and ``#`` (blocked).
    Errors are :class:`gridnav.MapFormatError` naming the file and line.
    """
    suffix = Path(path).suffix.lower()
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
