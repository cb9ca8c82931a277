"""Whether an allocation can fit in memory, asked before making it.

A map of 10**12 cells should be refused with the bytes it needs, not with
NumPy's ``MemoryError`` halfway through building it (or the kernel's OOM
killer). :func:`available_bytes` reads what Linux says is available
(``MemAvailable``, and the cgroup's limit in a container); elsewhere it falls
back to the physical memory, or makes no check when neither is known.
"""

from __future__ import annotations

import os

from .errors import MapTooLargeError

__all__ = ["available_bytes", "check_fits", "format_bytes"]


def _meminfo_available() -> int | None:
    try:
        with open("/proc/meminfo", "rb") as f:
            for line in f:
                if line.startswith(b"MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _cgroup_room() -> int | None:
    for limit_file, usage_file in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                                   ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                                    "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            with open(limit_file, "rb") as f:
                limit = f.read().strip()
            if limit == b"max":
                return None
            with open(usage_file, "rb") as f:
                usage = int(f.read().strip())
            return max(int(limit) - usage, 0)
        except (OSError, ValueError):
            continue
    return None


def available_bytes() -> int | None:
    """Bytes this process can still allocate, as far as the system says; ``None`` when unknown."""
    known = [n for n in (_meminfo_available(), _cgroup_room()) if n is not None]
    if known:
        return min(known)
    try:
        return int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, OSError, ValueError):
        return None


def format_bytes(n: float) -> str:
    """``1.5 GB``-style (powers of 1000)."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1000 or unit == "PB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000
    raise AssertionError  # pragma: no cover


def check_fits(what: str, nbytes: int, fix: str) -> None:
    """Raise :class:`gridnav.MapTooLargeError` when ``nbytes`` exceed the memory available."""
    room = available_bytes()
    if room is not None and nbytes > room:
        raise MapTooLargeError(
            f"{what} needs {format_bytes(nbytes)} of memory, more than the {format_bytes(room)} available; {fix}"
        )
