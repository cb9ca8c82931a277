"""Parameter types and option groups shared by the commands."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import click

from ..options import OPTIONS, Option

__all__ = ["PairType", "CELL", "POINT", "ValueChoice", "planning_options", "check_writable"]


class PairType(click.ParamType):
    """``A,B`` -> a pair of numbers, each read by ``parse`` (which raises ValueError)."""

    def __init__(self, name: str, parse: Any, what: str, example: str):
        self.name, self._parse, self._what, self._example = name, parse, what, example

    def convert(self, value: Any, param: Any, ctx: Any) -> tuple:
        if isinstance(value, tuple):
            return value
        parts = str(value).replace(" ", "").split(",")
        try:
            if len(parts) != 2:
                raise ValueError
            return self._parse(parts[0]), self._parse(parts[1])
        except ValueError:
            self.fail(f"{value!r} is not {self._what}; write it as {self._example}", param, ctx)


def _finite(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(text)
    return value


CELL = PairType("R,C", int, "a cell", "ROW,COL, e.g. 3,7")
POINT = PairType("X,Y", _finite, "a point", "X,Y in metres, e.g. -1.5,0.25")
class ValueChoice(click.Choice):
    """A choice among an option's values (numbers too), returned as the value itself."""

    def __init__(self, values):
        self.values = {str(v): v for v in values}
        super().__init__(list(self.values))

    def convert(self, value: Any, param: Any, ctx: Any) -> Any:
        return self.values[super().convert(str(value), param, ctx)]


def _click_type(option: Option) -> Any:
    if option.choices is not None:
        return ValueChoice(option.choices())
    if option.minimum is not None:
        return (click.IntRange if option.kind is int else click.FloatRange)(min=option.minimum)
    return option.kind


def planning_options(command: Any = None, *, exclude: tuple[str, ...] = ()) -> Any:
    """Add one flag per planning option of :data:`gridnav.options.OPTIONS`: its choices, default and help.

    ``@planning_options(exclude=("algorithm",))`` leaves out the named options
    (for a command that declares its own flag for them).
    """
    if command is None:
        return lambda f: planning_options(f, exclude=exclude)
    for option in reversed([o for o in OPTIONS.values() if o.name not in exclude]):
        command = click.option(
            option.flag, option.name, type=_click_type(option), default=option.default,
            show_default=option.default is not None, help=option.help,
        )(command)
    return command


def check_writable(path: Path | None, what: str) -> None:
    """Fail before planning when an output file cannot be written."""
    if path is None:
        return
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise click.BadParameter(f"directory {str(parent)!r} does not exist; create it first", param_hint=what)
    if path.is_dir():
        raise click.BadParameter(f"{str(path)!r} is a directory; give a file name", param_hint=what)
