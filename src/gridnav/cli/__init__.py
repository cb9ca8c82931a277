"""The ``gridnav`` command line: thin commands over the library.

Exit codes: 0 a path was found (or the command succeeded), 3 the plan ended
without a path (status NO_PATH, START_BLOCKED, GOAL_BLOCKED or LIMIT_REACHED),
2 bad input (one line on stderr, no traceback, no output file left behind),
1 an unexpected internal error.

One module per command (``plan.py``, ``info.py``, ``paper.py``), each adding
itself to the :func:`cli` group; ``_params.py`` holds the shared parameter
types and the planning options generated from :data:`gridnav.options.OPTIONS`.
"""

from __future__ import annotations

import sys

import click

from ..errors import GridnavError

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
EXIT_NO_PATH = 3


@click.group(context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(package_name="gridnav")
def cli() -> None:
    """Path planning on occupancy-grid maps (Moving AI .map, ASCII grids, ROS map_server .yaml, images).

    Exit codes: 0 found, 3 no path (or start/goal blocked, limit reached),
    2 bad input, 1 internal error.
    """


def main(argv: list[str] | None = None) -> None:
    """Console entry point: user errors become one line on stderr and exit code 2."""
    try:
        code = cli.main(args=argv, prog_name="gridnav", standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("gridnav: error: aborted", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except click.exceptions.NoArgsIsHelpError as err:  # a bare `gridnav`: help is the answer
        click.echo(err.format_message())
        sys.exit(EXIT_OK)
    except click.exceptions.UsageError as err:
        click.echo(f"gridnav: error: {err.format_message()} (see 'gridnav {_command(argv)}--help')", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except click.exceptions.ClickException as err:
        click.echo(f"gridnav: error: {err.format_message()}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except GridnavError as err:
        click.echo(f"gridnav: error: {err}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except OSError as err:
        where = f"{err.filename}: " if getattr(err, "filename", None) else ""
        click.echo(f"gridnav: error: {where}{err.strerror or err}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except KeyboardInterrupt:
        click.echo("gridnav: interrupted", err=True)
        sys.exit(130)
    sys.exit(code if isinstance(code, int) else EXIT_OK)


def _command(argv: list[str] | None) -> str:
    args = sys.argv[1:] if argv is None else argv
    return f"{args[0]} " if args and args[0] in cli.commands else ""



# The commands register themselves on the group when imported.
from . import field, info, paper, plan, view  # noqa: E402,F401
