"""The ``gridnav`` command line: thin commands over the library.

Exit codes: 0 a path was found (or the command succeeded), 3 the plan ended
without a path (status NO_PATH, START_BLOCKED, GOAL_BLOCKED or LIMIT_REACHED),
2 bad input (one line on stderr, no traceback, no output file left behind),
1 an unexpected internal error.

One module per command (``plan.py``, ``info.py``, ``paper.py``, ``examples.py``, ...), each
adding itself to the :func:`cli` group of ``_group.py`` (the group and the exit codes, which the
commands import: this module imports the commands, so they never import it back);
``_params.py`` holds the shared parameter types and the planning options generated from
:data:`gridnav.options.OPTIONS`.
"""

from __future__ import annotations

import sys
import warnings

import click

from ..errors import GridnavError, GridnavWarning
from ._group import EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_NO_PATH, EXIT_OK, cli

__all__ = ["main", "cli", "EXIT_OK", "EXIT_INTERNAL", "EXIT_BAD_INPUT", "EXIT_NO_PATH"]


def main(argv: list[str] | None = None) -> None:
    """Console entry point: user errors become one line on stderr and exit code 2.

    SIGTERM and SIGHUP end the command the way Ctrl-C does, so an output file
    being written is given up (no temporary file left behind).

    Warnings (a :class:`gridnav.GridnavWarning` such as an engine falling back
    to another) are one line each on stderr too, ``gridnav: warning: ...``.
    """
    restore = _exit_on_signals()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default", GridnavWarning)
            warnings.showwarning = _one_line_warning
            _main(argv)
    finally:
        restore()


def _exit_on_signals():
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    names = [n for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n)]
    previous = {}

    def leave(signum, frame):
        raise SystemExit(128 + signum)

    for name in names:
        number = getattr(signal, name)
        if signal.getsignal(number) is signal.SIG_IGN:  # e.g. SIGHUP under nohup: keep ignoring it
            continue
        previous[number] = signal.signal(number, leave)

    def restore():
        for number, handler in previous.items():
            signal.signal(number, handler)

    return restore


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    from ..examples import cli_text

    text = cli_text(" ".join(str(message).split()))
    prefix = "" if issubclass(category, GridnavWarning) else f"{category.__name__}: "
    click.echo(f"gridnav: warning: {prefix}{text}", err=True)


def _main(argv: list[str] | None) -> None:
    try:
        code = cli.main(args=argv, prog_name="gridnav", standalone_mode=False)
    except click.exceptions.Abort as err:
        if isinstance(err.__cause__, KeyboardInterrupt):  # click turns Ctrl-C into Abort
            click.echo("gridnav: interrupted", err=True)
            sys.exit(130)
        _error("aborted")
    except click.exceptions.NoArgsIsHelpError as err:  # a bare `gridnav`: help is the answer
        click.echo(err.format_message())
        sys.exit(EXIT_OK)
    except click.exceptions.UsageError as err:
        _error(f"{err.format_message()} (see 'gridnav {_command(argv)}--help')")
    except click.exceptions.ClickException as err:
        _error(err.format_message())
    except GridnavError as err:
        _error(str(err))
    except OSError as err:
        where = f"{err.filename}: " if getattr(err, "filename", None) else ""
        _error(f"{where}{err.strerror or err}")
    except KeyboardInterrupt:
        click.echo("gridnav: interrupted", err=True)
        sys.exit(130)
    sys.exit(code if isinstance(code, int) else EXIT_OK)


def _error(message: str) -> None:
    """The one line of a user error, and exit code 2. A shipped example's file is named as the user
    typed it, ``example:NAME`` (the library's messages name the file)."""
    from ..examples import cli_text

    click.echo(f"gridnav: error: {cli_text(message)}", err=True)
    sys.exit(EXIT_BAD_INPUT)


def _command(argv: list[str] | None) -> str:
    args = sys.argv[1:] if argv is None else argv
    return f"{args[0]} " if args and args[0] in cli.commands else ""


# The commands register themselves on the group when imported.
from . import bench, examples, field, info, paper, plan, replan, view  # noqa: E402,F401
