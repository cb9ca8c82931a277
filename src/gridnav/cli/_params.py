"""Parameter types and option groups shared by the commands."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import click

from ..options import OPTIONS, Option

__all__ = ["PairType", "CELL", "POINT", "ValueChoice", "planning_options", "check_writable", "map_inputs",
           "reserve_outputs"]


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


def planning_options(command: Any) -> Any:
    """Add one flag per planning option of :data:`gridnav.options.OPTIONS`: its choices, default and help."""
    for option in reversed(OPTIONS.values()):
        command = click.option(
            option.flag, option.name, type=_click_type(option), default=option.default,
            show_default=option.default is not None, help=option.help,
        )(command)
    return command


def check_writable(path: Path | None, what: str) -> None:
    """Fail before planning when an output file cannot be written (see :func:`reserve_outputs`)."""
    if path is None or str(path) == "-":
        return
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise click.BadParameter(f"directory {str(parent)!r} does not exist; create it first", param_hint=what)
    if path.is_dir():
        raise click.BadParameter(f"{str(path)!r} is a directory; give a file name", param_hint=what)


def map_inputs(map_path: Path) -> list[Path]:
    """The files a command reads for a map: the map, and the image its map_server yaml names."""
    inputs = [map_path]
    if map_path.suffix.lower() in (".yaml", ".yml"):
        from ..errors import GridnavError
        from ..io.rosmap import read_map_yaml

        try:
            inputs.append(Path(read_map_yaml(map_path).image_path))
        except GridnavError:
            pass  # loading the map will say what is wrong with it
    return inputs


def reserve_outputs(outputs: dict[str, Path | None], inputs: list[Path]) -> dict[str, Any]:
    """Check and reserve each output file before the work (:class:`gridnav.io.atomic.Output`).

    Returns ``{option: Output}`` for the options given. An output that is one
    of the inputs, names the same file as another output, or cannot be written
    fails here; the reservations are given up when the command ends without
    committing them (an error, an interrupt), so no file is left behind.
    """
    from ..io.atomic import Output, check_distinct

    for what, path in outputs.items():
        check_writable(path, what)
    check_distinct(outputs.items())
    ctx = click.get_current_context()
    return {what: ctx.with_resource(Output(path, what, inputs=inputs))
            for what, path in outputs.items() if path is not None}
