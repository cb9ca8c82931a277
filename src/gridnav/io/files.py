"""Reading a map file's bytes with errors that name the file and the fix."""

from __future__ import annotations

from pathlib import Path

from ..errors import MapFormatError

__all__ = ["MAX_FILE_BYTES", "read_bytes"]

# Largest map file read into memory, a guard against pointing at the wrong file.
MAX_FILE_BYTES = 1 << 30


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
