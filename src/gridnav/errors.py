"""The error tree of gridnav.

Every error gridnav raises on purpose derives from :class:`GridnavError`. Errors
about a request (a bad argument, an unknown option name, a cell off the grid)
also derive from :class:`ValueError`, so generic code that catches
``ValueError`` keeps working. Errors about a map or scenario file carry the
file's path and, where it is known, the line or key at fault.

A valid problem that has no solution is *not* an error: the planner returns a
falsy :class:`gridnav.PlanResult` whose ``status`` says why.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

__all__ = [
    "GridnavError",
    "InvalidRequestError",
    "UnknownOptionError",
    "OutOfBoundsError",
    "InvalidGridError",
    "MapFormatError",
    "RecordsFormatError",
    "MissingDependencyError",
    "GridnavWarning",
]


class GridnavError(Exception):
    """Root of every error gridnav raises on purpose."""


class MissingDependencyError(GridnavError, ImportError):
    """An optional dependency a feature needs is not installed; the message says how to install it."""


class GridnavWarning(UserWarning):
    """Something gridnav did differently from what was asked, and says so (e.g. a slower engine)."""


class InvalidRequestError(GridnavError, ValueError):
    """A request argument has a bad value; the message names it and the fix."""


class UnknownOptionError(InvalidRequestError):
    """An option was given a name gridnav does not know.

    >>> err = UnknownOptionError("heuristic", "manhatan", ["manhattan", "octile"])
    >>> str(err)
    "unknown heuristic 'manhatan'; valid values: manhattan, octile"
    """

    def __init__(self, option: str, value: object, valid: Iterable[object]):
        self.option = option
        self.value = value
        self.valid = tuple(valid)
        choices = ", ".join(str(v) for v in self.valid)
        super().__init__(f"unknown {option} {value!r}; valid values: {choices}")


class OutOfBoundsError(InvalidRequestError):
    """A cell or point lies outside the grid."""


class InvalidGridError(InvalidRequestError):
    """The arrays given to :class:`gridnav.Grid` do not form a valid grid."""


class MapFormatError(GridnavError, ValueError):
    """A map or scenario file is malformed.

    The message starts with the file's path and, when known, the line number
    or the key at fault, so a user can go straight to the problem.

    >>> str(MapFormatError("height must be a positive integer", path="a.map", line=2))
    'a.map:2: height must be a positive integer'
    >>> str(MapFormatError("missing key", path="m.yaml", key="resolution"))
    "m.yaml: key 'resolution': missing key"
    """

    def __init__(
        self,
        message: str,
        *,
        path: str | Path | None = None,
        line: int | None = None,
        key: str | None = None,
    ):
        self.path = None if path is None else str(path)
        self.line = line
        self.key = key
        self.reason = message
        where = ""
        if self.path is not None:
            where = self.path
            if line is not None:
                where += f":{line}"
            where += ": "
        if key is not None:
            where += f"key {key!r}: "
        super().__init__(where + message)


class RecordsFormatError(MapFormatError):
    """A benchmark run file (JSON Lines) is malformed, or cannot be resumed with the options given.

    The message starts with the file's path and line, like :class:`MapFormatError`.
    """
