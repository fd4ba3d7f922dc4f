"""The ``lenscraft`` command. Commands live one group a file (``cli/<group>.py``), each with a
``register(app)`` that adds thin typer commands: parse, call one library function, render.
Heavy libraries (torch, matplotlib, pyarrow) are imported inside commands, so that
``lenscraft --help`` stays fast.

This module is the single error boundary (:func:`main`). Exit codes:

* 0 — done;
* 2 — a usage error (unknown command or option, a missing or malformed value: one line
  ``error: ... (try 'lenscraft CMD --help')``), or bad input (``InputError``: a file that
  is missing, a folder, binary, unreadable or unwritable, a value out of range — the
  message names the path or the field). Bare ``lenscraft`` (or a group without its
  command) prints the help on stdout and exits 2: nothing was asked;
* 1 — any other ``LensCraftError`` (a missing optional dependency, a failed run), and an
  unexpected internal error, shown as one line that says so;
* 130 — interrupted (Ctrl-C).

``lenscraft --verbose CMD ...`` re-raises instead, so that the traceback is printed. A
command that fails removes the folders named by ``--out`` that it created and left empty.

Typer 0.29 bundles its own copy of click (``typer._click``) whose exceptions are not
``click``'s; both are caught, so the boundary holds with either (pyproject pins typer).
"""

from __future__ import annotations

import importlib
import sys
import warnings
from pathlib import Path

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


def _typer_apps(root: typer.Typer):
    yield root
    for group in root.registered_groups:
        if group.typer_instance is not None:
            yield from _typer_apps(group.typer_instance)


def _apply_common_limits(root: typer.Typer) -> None:
    """The limits every command shares, set in one place before click parses anything:
    ``--seed`` is >= 0 (NumPy's generators take no negative seeds) and ``--frames`` is at
    most ``trajectory.MAX_FRAMES``. Click then refuses a bad value as a usage error."""
    import inspect

    from lenscraft.trajectory import MAX_FRAMES

    for sub in _typer_apps(root):
        for command in sub.registered_commands:
            if command.callback is None:
                continue
            for param in inspect.signature(command.callback).parameters.values():
                info = param.default
                if not hasattr(info, "param_decls"):
                    continue
                decls = info.param_decls or (f"--{param.name.replace('_', '-')}",)
                if "--seed" in decls and getattr(info, "min", None) is None:
                    info.min = 0
                if "--frames" in decls and getattr(info, "max", None) is None:
                    info.max = MAX_FRAMES


_apply_common_limits(app)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"warning: {message}", file=sys.stderr)


def _click_exceptions() -> tuple[tuple[type, ...], tuple[type, ...], tuple[type, ...],
                                 tuple[type, ...], tuple[type, ...]]:
    """(ClickException, UsageError, NoArgsIsHelpError, Exit, Abort) classes of every click
    in use: typer's bundled one and, where installed, the standalone package."""
    mods = []
    for name in ("typer._click.exceptions", "click.exceptions"):
        try:
            mods.append(importlib.import_module(name))
        except ImportError:
            continue
    exits = [typer.Exit]
    aborts = [typer.Abort]
    for m in mods:
        exits += [getattr(m, "Exit", typer.Exit)]
        aborts += [getattr(m, "Abort", typer.Abort)]

    def pick(name):
        return tuple({getattr(m, name) for m in mods if hasattr(m, name)})

    return (pick("ClickException"), pick("UsageError"), pick("NoArgsIsHelpError"),
            tuple(set(exits)), tuple(set(aborts)))


_CLICK_ERROR, _USAGE_ERROR, _NO_ARGS, _EXIT, _ABORT = _click_exceptions()


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _usage_line(err) -> str:
    """``error: <message> (try 'lenscraft CMD --help')`` for a click usage error."""
    ctx = getattr(err, "ctx", None)
    command = getattr(ctx, "command_path", None) or "lenscraft"
    message = _one_line(err.format_message())
    return f"error: {message} (try '{command} --help')"


def _out_paths(argv: list[str]) -> list[Path]:
    """The paths given to ``--out`` / ``-o`` (both spellings, ``--out=X`` too)."""
    found = []
    for i, arg in enumerate(argv):
        if arg in ("--out", "-o") and i + 1 < len(argv):
            found.append(Path(argv[i + 1]))
        elif arg.startswith("--out="):
            found.append(Path(arg.split("=", 1)[1]))
    return found


def _new_folders(paths: list[Path]) -> list[Path]:
    """For each path, the outermost of it and its parents that does not exist yet."""
    out = []
    for p in paths:
        p = Path(p).absolute()
        first = None
        for q in (p, *p.parents):
            if q.exists():
                break
            first = q
        if first is not None:
            out.append(first)
    return out


def _remove_empty(created: list[Path]) -> None:
    """Remove the folders a failed command created and left empty (never any content)."""
    for top in created:
        if not top.is_dir():
            continue
        for folder in sorted((d for d in top.rglob("*") if d.is_dir()), reverse=True):
            try:
                folder.rmdir()
            except OSError:
                pass
        try:
            top.rmdir()
        except OSError:
            pass


def _undecodable(argv: list[str]) -> str | None:
    """The first existing file named in ``argv`` that is not UTF-8 text."""
    for arg in argv:
        value = arg.split("=", 1)[1] if arg.startswith("--") and "=" in arg else arg
        p = Path(value)
        try:
            if p.is_file():
                p.read_bytes()[: 1 << 20].decode("utf-8")
        except UnicodeDecodeError:
            return value
        except (OSError, ValueError):
            continue
    return None


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the app and map errors to exit codes. Returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    warnings.showwarning = _show_warning
    _STATE["verbose"] = False
    created = _new_folders(_out_paths(argv))
    code = _run(argv)
    if code != 0:
        _remove_empty(created)
    return code


def _run(argv: list[str]) -> int:
    try:
        app(args=argv, standalone_mode=False, prog_name="lenscraft")
    except _EXIT as err:
        return int(getattr(err, "exit_code", 0) or 0)
    except _NO_ARGS as err:  # bare `lenscraft`, or a group without its command
        print(err.format_message())
        return 2
    except _USAGE_ERROR as err:
        print(_usage_line(err), file=sys.stderr)
        return 2
    except _CLICK_ERROR as err:
        print(f"error: {_one_line(err.format_message())}", file=sys.stderr)
        return int(getattr(err, "exit_code", 1) or 1)
    except _ABORT + (KeyboardInterrupt,):
        print("aborted", file=sys.stderr)
        return 130
    except InputError as err:
        if _STATE["verbose"]:
            raise
        print(f"error: {_one_line(err)}", file=sys.stderr)
        return 2
    except LensCraftError as err:
        if _STATE["verbose"]:
            raise
        print(f"error: {_one_line(err)}", file=sys.stderr)
        return 1
    except OSError as err:  # a file error no library check caught: still names the path
        if _STATE["verbose"]:
            raise
        where = err.filename if err.filename is not None else "a file"
        print(f"error: cannot use {where}: {err.strerror or err}", file=sys.stderr)
        return 2
    except UnicodeDecodeError:
        if _STATE["verbose"]:
            raise
        bad = _undecodable(argv)
        what = bad if bad is not None else "a file given"
        print(f"error: {what}: not a UTF-8 text file; expected JSON or YAML text", file=sys.stderr)
        return 2
    except RecursionError:
        if _STATE["verbose"]:
            raise
        print("error: a document nested too deeply to read", file=sys.stderr)
        return 2
    except Exception as err:  # noqa: BLE001 — a bug: one line, the traceback on --verbose
        if _STATE["verbose"]:
            raise
        print(f"error: internal error ({type(err).__name__}: {_one_line(err)[:300]}); "
              "rerun with `lenscraft --verbose ...` for the traceback and report it",
              file=sys.stderr)
        return 1
    return 0


def run() -> None:  # console_scripts entry
    sys.exit(main())
