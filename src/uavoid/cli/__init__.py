"""The ``uavoid`` command line: a thin layer over the library.

Each sub-command lives in its own module of this package with a
``register(subparsers)`` function that adds its parser and sets
``func`` to a callable taking the parsed arguments and returning an exit code.
Every :class:`uavoid.errors.UavoidError` is printed on one line and the
program exits with status 2; it never shows a traceback for bad input.
"""

from __future__ import annotations

import argparse
import importlib
import io
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from uavoid import __version__
from uavoid.errors import InputError, UavoidError

# sub-command modules, in the order ``uavoid --help`` lists them
_COMMANDS = ("conflicts", "bands", "scenarios", "run", "paper", "optimal", "compare")


def name_list(text: str, field: str) -> list[str]:
    """A comma-separated list of names ("paper,near-optimal"), none of them empty.

    Raises
    ------
    InputError
        Naming ``field`` when the list is empty or has an empty name.
    """
    items = [x.strip() for x in text.split(",")]
    if not items or any(not x for x in items):
        raise InputError("expected a comma-separated list of names", field=field, value=text)
    return items


def output_path(path: str, option: str) -> Path:
    """``path`` as the output file named by ``option``, checked before any work is done.

    Raises
    ------
    InputError
        Naming ``option`` and the path, when its folder does not exist or a folder
        stands where the file would be written (so a run of minutes does not end in
        that error).
    """
    p = Path(path)
    if p.is_dir():
        raise InputError("is a directory, not a file", field=option, value=path)
    if not p.parent.is_dir():
        raise InputError("no such directory", field=option, value=path)
    return p


def write_output(path: str | Path, option: str, write: Callable[[Path], object]) -> None:
    """Call ``write(Path(path))``, the writing of an output file named by ``option``.

    Raises
    ------
    InputError
        Naming ``option`` and the path, when the file cannot be written (a
        directory there, no permission).
    """
    try:
        write(Path(path))
    except OSError as err:
        message = f"cannot write: {err.strerror or err}"
        raise InputError(message, field=option, value=str(path)) from None


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"uavoid: error: {message}\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    """The full ``uavoid`` parser with every available sub-command."""
    parser = _Parser(
        prog="uavoid",
        description="Near-time-optimal collision avoidance for unmanned aircraft.",
    )
    parser.add_argument("--version", action="version", version=f"uavoid {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in _COMMANDS:
        try:
            module = importlib.import_module(f"uavoid.cli.{name}")
        except ModuleNotFoundError as err:
            if err.name == f"uavoid.cli.{name}":
                continue  # not written yet
            raise
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``uavoid`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except UavoidError as err:
        sys.stderr.write(f"uavoid {args.command}: error: {err}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("uavoid: interrupted\n")
        return 130
    except BrokenPipeError:  # (the reader went away: `uavoid run X | head`)
        # point stdout at /dev/null so the flush at exit does not raise again
        try:
            fd = sys.stdout.fileno()
        except (AttributeError, OSError, ValueError, io.UnsupportedOperation):
            fd = None  # (not a file: nothing is flushed at exit)
        if fd is not None:
            os.dup2(os.open(os.devnull, os.O_WRONLY), fd)
        return 141  # (128 + SIGPIPE, as a shell reports a command a pipe closed on)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
