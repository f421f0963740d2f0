"""``uavoid paper``: the paper's simulation study, written into a directory.

Runs every built-in paper scenario with each guidance law (default: every
registered law except trivial baselines such as ``goal``), fetches the
minimum-time reference of each scenario (cached on disk by the optimal
module; ``--no-optimal`` skips it), and writes into ``--out``: the figures
(``figures/``), ``summary.csv``, ``summary.json`` and ``report.md``.
Progress goes to stderr.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from uavoid.cli import name_list
from uavoid.errors import InputError
from uavoid.units import parse_quantity

__all__ = ["DEFAULT_OUT", "register", "run"]

DEFAULT_OUT = "results/paper"


def register(subparsers: Any) -> None:
    """Add the ``paper`` sub-command."""
    p = subparsers.add_parser(
        "paper",
        help="run the paper's simulation study and write its report",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--out",
        default=DEFAULT_OUT,
        metavar="DIR",
        help=f"output directory (default {DEFAULT_OUT})",
    )
    p.add_argument(
        "--laws",
        metavar="LAW,...",
        help="guidance laws (default: every registered law but the baselines)",
    )
    p.add_argument(
        "--no-optimal", action="store_true", help="do not compute the minimum-time reference"
    )
    p.add_argument("--dt", help='one step for every scenario ("0.05 s"); default: their own')
    # for tests and quick looks: a subset of the scenarios (ids or files)
    p.add_argument("--scenarios", help=argparse.SUPPRESS)
    p.set_defaults(func=run)


def _say(message: str) -> None:
    sys.stderr.write(f"uavoid paper: {message}\n")
    sys.stderr.flush()


def _command(args: argparse.Namespace) -> str:
    """The command line, rebuilt from the arguments, that the report quotes."""
    words = ["uavoid paper", "--out", args.out]
    for option in ("laws", "dt", "scenarios"):
        if getattr(args, option) is not None:
            words += [
                f"--{option}",
                repr(getattr(args, option))
                if " " in getattr(args, option)
                else getattr(args, option),
            ]
    if args.no_optimal:
        words.append("--no-optimal")
    return " ".join(words)


def run(args: argparse.Namespace) -> int:
    """Run ``uavoid paper``; returns the exit status."""
    from uavoid.study import run_study, write_study
    from uavoid.study.report import prepare_out_dir

    laws = None if args.laws is None else name_list(args.laws, "--laws")
    scenarios = None if args.scenarios is None else name_list(args.scenarios, "--scenarios")
    dt = None if args.dt is None else parse_quantity(args.dt, "time", field="--dt")
    if dt is not None and dt <= 0:
        raise InputError("must be positive", field="--dt", value=args.dt)
    prepare_out_dir(args.out)  # fail now, not after minutes of work
    study = run_study(scenarios, laws, dt=dt, optimal=not args.no_optimal, progress=_say)
    files = write_study(study, args.out, command=_command(args), progress=_say)
    _say(f"wrote {files.report}")
    _say(f"wrote {files.summary_csv} and {files.summary_json}")
    n = sum(len(v) for v in files.figures.values())
    _say(f"wrote {n} figures into {files.out_dir / 'figures'}")
    return 0
