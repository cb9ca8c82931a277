"""Parameter types and option groups shared by the commands."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import click

from .._checks import parse_integer, parse_number
from ..options import OPTIONS, Option
from ..registry import ALGORITHMS

__all__ = [
    "Integer", "Number", "PairType", "PointsType", "CELL", "POINT", "POSE", "FOOTPRINT", "ValueChoice", "MapArgument", "MAP", "planning_options",
    "map_options", "load_grid",
    "check_writable", "check_suffix", "map_inputs", "reserve_outputs",
]


class _Decimal:
    """Reads a value's text with the strict decimal rule (:mod:`gridnav._checks`) before click converts it.

    Click's own INT and FLOAT read with Python's ``int()`` and ``float()``, which take ``1_0`` as 10,
    non-ASCII digits, ``nan`` and ``inf``; every number of the command line, as every number of a
    map header, is plain decimal instead (spaces around it are ignored).
    """

    _parse: Any
    _what: str

    def convert(self, value: Any, param: Any, ctx: Any) -> Any:
        if isinstance(value, str):
            value = value.strip(" ")  # spaces around a value, as around the parts of a pair; none inside
            try:
                type(self)._parse(value)
            except ValueError:
                self.fail(f"{value!r} is not {self._what}", param, ctx)  # type: ignore[attr-defined]
        return super().convert(value, param, ctx)  # type: ignore[misc]


class _Integer(_Decimal, click.types.IntParamType):
    _parse = staticmethod(parse_integer)
    _what = "a whole number written in decimal digits"


class _IntegerRange(_Decimal, click.IntRange):
    _parse = staticmethod(parse_integer)
    _what = "a whole number written in decimal digits"


class _Number(_Decimal, click.types.FloatParamType):
    _parse = staticmethod(parse_number)
    _what = "a finite number written in decimal, e.g. 0.5 or 2e-3"


class _NumberRange(_Decimal, click.FloatRange):
    _parse = staticmethod(parse_number)
    _what = "a finite number written in decimal, e.g. 0.5 or 2e-3"


def Integer(min: int | None = None, max: int | None = None, **kwargs: Any) -> click.ParamType:  # noqa: N802 (a type)
    """A whole number in decimal digits (an optional sign), within ``min``/``max`` when given (click's range rules)."""
    return _Integer() if min is None and max is None else _IntegerRange(min, max, **kwargs)


def Number(min: float | None = None, max: float | None = None, **kwargs: Any) -> click.ParamType:  # noqa: N802
    """A finite number in decimal (``-1.5``, ``2e-3``), within ``min``/``max`` when given (click's range rules)."""
    return _Number() if min is None and max is None else _NumberRange(min, max, **kwargs)


class PairType(click.ParamType):
    """``A,B`` -> a pair of numbers, each read by ``parse`` (which raises ValueError); spaces around a part are
    allowed. ``count=3`` reads ``A,B,C`` (a pose) the same way."""

    def __init__(self, name: str, parse: Any, what: str, example: str, count: int = 2):
        self.name, self._parse, self._what, self._example, self._count = name, parse, what, example, count

    def convert(self, value: Any, param: Any, ctx: Any) -> tuple:
        if isinstance(value, tuple):
            return value
        parts = [part.strip(" ") for part in str(value).split(",")]
        try:
            if len(parts) != self._count:
                raise ValueError
            return tuple(self._parse(part) for part in parts)
        except ValueError:
            self.fail(f"{value!r} is not {self._what}; write it as {self._example}", param, ctx)


class PointsType(click.ParamType):
    """``X,Y;X,Y;...`` -> a tuple of points, each read as :data:`POINT` (a polygon's corners), at least ``least``."""

    name = "X,Y;X,Y;..."

    def __init__(self, what: str, example: str, least: int = 3):
        self._what, self._example, self._least = what, example, least

    def convert(self, value: Any, param: Any, ctx: Any) -> tuple:
        if isinstance(value, tuple):
            return value
        parts = [part for part in str(value).split(";")]
        if parts and not parts[-1].strip(" "):
            parts = parts[:-1]  # a trailing ';'
        points = []
        for part in parts:
            try:
                points.append(POINT.convert(part, None, None))
            except click.BadParameter:
                self.fail(f"{part.strip(' ')!r} of {value!r} is not a corner X,Y in metres; write {self._what} as "
                          f"{self._example}", param, ctx)
        if len(points) < self._least:
            self.fail(f"{value!r} has {len(points)} corners, {self._what} needs at least {self._least}; write it as "
                      f"{self._example}", param, ctx)
        return tuple(points)


CELL = PairType("R,C", parse_integer, "a cell", "ROW,COL in decimal digits, e.g. 3,7")
POINT = PairType("X,Y", parse_number, "a point", "X,Y in metres, e.g. -1.5,0.25")
POSE = PairType("X,Y,YAW", parse_number, "a pose",
                "X,Y,YAW in metres and radians counter-clockwise from +x, e.g. -1.5,0.25,3.14", count=3)
POSE_TOLERANCE = PairType("M,RAD", parse_number, "a pose tolerance",
                          "METRES,RADIANS, how near the goal pose's position and yaw, e.g. 0.1,0.2")
FOOTPRINT = PointsType("a footprint", "X,Y;X,Y;X,Y;... in metres in the robot frame (x forward, y left), e.g. "
                       "\"-0.2,-0.15;0.3,-0.15;0.3,0.15;-0.2,0.15\"")


class MapArgument(click.ParamType):
    """A map file, or ``example:NAME`` for one of the maps shipped with gridnav (:mod:`gridnav.examples`)."""

    name = "MAP"

    def convert(self, value: Any, param: Any, ctx: Any) -> Path:
        if isinstance(value, Path):
            return value
        text = str(value)
        from ..examples import CLI_PREFIX

        if not text.startswith(CLI_PREFIX):
            return Path(text)
        from ..errors import UnknownOptionError
        from ..examples import path

        try:
            return path(text[len(CLI_PREFIX):])
        except UnknownOptionError as err:
            self.fail(f"{err} ('gridnav examples' lists them)", param, ctx)


MAP = MapArgument()


class ValueChoice(click.Choice):
    """A choice among an option's values (numbers too), returned as the value itself.

    ``values`` is a callable read whenever the choices are needed, so values
    registered after the command line was built (an algorithm added by a
    plug-in) are offered too.
    """

    def __init__(self, values):
        self._values = values
        super().__init__(list(self.values))

    @property
    def values(self) -> dict[str, Any]:
        return {str(v): v for v in self._values()}

    @property
    def choices(self):  # click reads this attribute; it follows the current values
        return list(self.values)

    @choices.setter
    def choices(self, value) -> None:  # set once by click.Choice.__init__; the values callable is the truth
        pass

    def convert(self, value: Any, param: Any, ctx: Any) -> Any:
        return self.values[super().convert(str(value), param, ctx)]


def _click_type(option: Option) -> Any:
    if option.name == "algorithm":  # the registry's names, read when asked (plug-ins register later)
        return ValueChoice(lambda: tuple(ALGORITHMS))
    if option.choices is not None:
        return ValueChoice(option.choices)
    if option.kind is int:
        return Integer(min=None if option.minimum is None else int(option.minimum))
    if option.kind is float:
        return Number(min=option.minimum)
    return option.kind


def planning_options(command: Any = None, *, exclude: tuple[str, ...] = ()) -> Any:
    """Add one flag per planning option of :data:`gridnav.options.OPTIONS`: its choices, default and help.

    The command receives only the options given on the command line (an
    algorithm refuses an option it does not read, and a default is not one the
    user gave). ``@planning_options(exclude=("algorithm",))`` leaves out the
    named options (for a command that declares its own flag for them).
    """
    if command is None:
        return lambda f: planning_options(f, exclude=exclude)
    # The pose searches' families (a Vehicle, a tolerance pair, reversing along a lattice) are not flags of
    # the grid commands: `gridnav plan` reads them from its pose flags (--footprint, --reverse, ...).
    names = [o.name for o in OPTIONS.values() if o.name not in exclude and o.family not in ("kinematic", "lattice")]

    @functools.wraps(command)
    def given_only(*args: Any, **kwargs: Any) -> Any:
        for name in names:
            if kwargs.get(name) is None:
                del kwargs[name]
        return command(*args, **kwargs)

    for option in reversed([OPTIONS[name] for name in names]):
        shown_default = "" if option.default is None else f" [default: {option.default}]"
        given_only = click.option(
            option.flag, option.name, type=_click_type(option), default=None, help=option.help + shown_default,
        )(given_only)
    return given_only


def map_options(command: Any) -> Any:
    """The options that say how a map file is read: ``--unknown``, ``--resolution``, ``--origin``."""
    for decorator in reversed((
        click.option("--unknown", type=click.Choice(["blocked", "free"]), default=None,
                     help="How unknown cells of a ROS map, image or bag plan [default: blocked]; a Moving AI map "
                          "or an ASCII grid has none and refuses it."),
        click.option("--resolution", type=Number(min=0, min_open=True), default=None,
                     help="Metres per cell, for a map that has none (Moving AI, ASCII, plain image)."),
        click.option("--origin", type=POINT, default=None,
                     help="World X,Y in metres of the map's lower-left corner (with --resolution) [default: 0,0]."),
    )):
        command = decorator(command)
    return command


def load_grid(map_path: Path, unknown: str | None, resolution: float | None, origin: tuple | None,
              **reader_options: Any) -> Any:
    """The map as :func:`gridnav.load_map` reads it with the options of :func:`map_options`.

    ``reader_options`` go to the format's reader as they are (a bag's ``topic`` and ``index``).
    """
    from ..io import load_map

    if origin is not None and resolution is None:
        raise click.UsageError("--origin needs --resolution (metres per cell) too")
    options = {name: value for name, value in (("unknown", unknown), ("resolution", resolution), ("origin", origin))
               if value is not None}
    return load_map(map_path, **options, **reader_options)


def check_suffix(path: Path | None, suffixes: Any, what: str) -> str | None:
    """The lower-case suffix of an output file, refused before planning when it is not one of ``suffixes``."""
    if path is None:
        return None
    suffix = path.suffix.lower()
    if suffix not in suffixes:
        raise click.BadParameter(
            f"{str(path)!r} must end in {', '.join(suffixes)} (the suffix says which format is written)",
            param_hint=what,
        )
    return suffix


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


def output_folder(out: Path) -> Path:
    """``--out DIR`` of a command that writes several files there: created (and probed) now; the folders
    made for it are removed again when the command ends with them still empty (bad input, an interrupt).

    Call it before :func:`reserve_outputs`: the reservations in the folder are given up first.
    """
    from ..io.atomic import check_output_dir, remove_empty_dirs

    try:
        created = check_output_dir(out)
    except OSError as err:
        raise click.ClickException(
            f"cannot write to --out {str(out)!r} ({err.strerror or err}); give a writable directory"
        ) from None
    click.get_current_context().call_on_close(lambda: remove_empty_dirs(created))
    return out


def cells_of_points(grid, start, goal, start_xy, goal_xy) -> tuple[Any, Any]:
    """``--start``/``--goal`` cells, or the cells of ``--start-xy``/``--goal-xy`` metres on ``grid``.

    For commands that take either (``view``, ``replan-demo``): one form at a time, and metres only
    on a map with a resolution.
    """
    if start_xy is None and goal_xy is None:
        return start, goal
    if start is not None or goal is not None:
        raise click.UsageError("give either --start R,C and --goal R,C, or --start-xy X,Y and --goal-xy X,Y, not both")
    if grid is None or grid.resolution is None:
        raise click.UsageError("--start-xy/--goal-xy are metres, but the map has no resolution; give --resolution M "
                               "(and --origin X,Y), or use --start R,C --goal R,C")
    return (None if start_xy is None else grid.world_to_cell(*start_xy, name="start"),
            None if goal_xy is None else grid.world_to_cell(*goal_xy, name="goal"))
