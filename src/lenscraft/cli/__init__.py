"""The ``lenscraft`` command. Commands live one group a file (``cli/<group>.py``), each with a
``register(app)`` that adds thin typer commands: parse, call one library function, render.
This module is the single error boundary: ``InputError`` -> exit 2, other
``LensCraftError`` -> exit 1, a one-line message on stderr (``--verbose`` for tracebacks).
Heavy libraries (torch, matplotlib, pyarrow) are imported inside commands, so that
``lenscraft --help`` stays fast.
"""

from __future__ import annotations

import importlib
import sys
import warnings

import click
import typer

from lenscraft.errors import InputError, LensCraftError

app = typer.Typer(
    name="lenscraft",
    help="LensCraft: a virtual cinematographer. Describe a shot, get a camera trajectory.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

_STATE = {"verbose": False}


@app.callback()
def _root(
    verbose: bool = typer.Option(False, "--verbose", "-v", help="Show tracebacks on errors."),
) -> None:
    _STATE["verbose"] = verbose


# Each name is a module of this package with a register(app) function. A missing module
# (a part not built yet) is skipped so that the rest of the command still works.
_GROUPS = (
    "core", "shoot", "inspect", "formats", "view", "text", "dataset", "train", "evaluate",
    "serve", "addon",
)
for _name in _GROUPS:
    try:
        _mod = importlib.import_module(f"lenscraft.cli.{_name}")
    except ModuleNotFoundError as _err:
        if _err.name != f"lenscraft.cli.{_name}":
            raise
        continue
    _mod.register(app)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the app and map errors to exit codes. Returns the exit code."""
    warnings.showwarning = _show_warning
    try:
        app(args=argv, standalone_mode=False)
    except click.exceptions.Exit as err:
        return err.exit_code
    except click.exceptions.Abort:
        print("aborted", file=sys.stderr)
        return 1
    except click.ClickException as err:  # usage errors: bad option, missing argument
        err.show()
        return 2 if isinstance(err, click.UsageError) else err.exit_code
    except InputError as err:
        if _STATE["verbose"]:
            raise
        print(f"error: {err}", file=sys.stderr)
        return 2
    except LensCraftError as err:
        if _STATE["verbose"]:
            raise
        print(f"error: {err}", file=sys.stderr)
        return 1
    return 0


def run() -> None:  # console_scripts entry
    sys.exit(main())
