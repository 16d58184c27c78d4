"""
cli
---

The ``ompl-improved-astar`` command. Each subcommand is a module of this
package with ``add_parser(subparsers)`` and ``run(args) -> int``.

Exit codes (stable, scripted against): 0 success (a path was found / the run
completed), 1 no path exists, 2 bad input (one line on stderr: usage errors,
bad values, unreadable or unwritable files), 130 interrupted, 141 stdout was
closed early (``... | head``).
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys

from ..errors import ImprovedAStarError

EXIT_OK = 0
EXIT_NO_PATH = 1
EXIT_BAD_INPUT = 2
#: 128 + SIGPIPE, what a shell reports for a writer whose reader closed the pipe
EXIT_BROKEN_PIPE = 141

#: subcommand name -> module (in this package) that implements it
COMMANDS = {
    "plan": "plan",
    "scenarios": "scenarios",
    "reproduce": "reproduce",
    "benchmark": "benchmark",
}


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors reported as exit code 2 on one line (like every other bad input)."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _version() -> str:
    from .. import __version__

    return __version__


def build_parser() -> argparse.ArgumentParser:
    """The ``ompl-improved-astar`` argument parser with every available subcommand."""
    parser = _Parser(
        prog="ompl-improved-astar",
        description="Improved A* (bisection, two-way pruning, cubic B-spline) on occupancy grids, in OMPL.",
    )
    parser.add_argument("-v", "--verbose", action="count", default=0, help="log more (-vv for debug)")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for module in COMMANDS.values():
        try:
            mod = importlib.import_module(f"{__name__}.{module}")
        except ModuleNotFoundError as exc:
            if exc.name == f"{__name__}.{module}":
                continue  # subcommand not part of this build
            raise
        mod.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; the exit code (see the module docstring)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    level = logging.WARNING - 10 * min(args.verbose, 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    try:
        code = args.run(args)
    except ImprovedAStarError as exc:
        print(f"ompl-improved-astar {args.command}: error: {exc}", file=sys.stderr)
        code = EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        code = 130
    except BrokenPipeError:
        # the reader of stdout went away (``... | head``): stop quietly, like other Unix tools
        code = EXIT_BROKEN_PIPE
    except MemoryError:
        print(f"ompl-improved-astar {args.command}: error: out of memory (the map or an option is too large "
              "for this machine)", file=sys.stderr)
        code = EXIT_BAD_INPUT
    except OSError as exc:  # an I/O failure on a file named on the command line
        where = f" {exc.filename!r}" if exc.filename else ""
        print(f"ompl-improved-astar {args.command}: error:{where} {exc.strerror or exc}", file=sys.stderr)
        code = EXIT_BAD_INPUT
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        code = EXIT_BROKEN_PIPE
    if code == EXIT_BROKEN_PIPE:  # nothing more can go to stdout, not even at interpreter exit
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    sys.stderr.flush()
    # OMPL's nanobind bindings print "leaked ..." reports at interpreter exit; the CLI's
    # work is done and flushed, so leave without running the interpreter's teardown.
    if "ompl" in sys.modules:
        os._exit(code)
    return code
