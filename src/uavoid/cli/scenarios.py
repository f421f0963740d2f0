"""``uavoid scenarios [ID_OR_FILE] [--show]``: the built-in scenarios and scenario files.

Without an argument, lists the built-in scenarios: id, intruder kinds and a
one-line description. With a built-in id, a ``.toml`` file or a DAIDALUS
``.daa``/``.xyz`` file, reads and checks it and prints a summary in its display
units; ``--show`` prints its TOML text instead (a starting point for a scenario
of your own): a TOML file's own text, and for a DAIDALUS file the scenario
uavoid makes of it with the defaults of ``uavoid run`` (every intruder as it is
flown, which a recorded track, replayed, cannot be).
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from uavoid.angles import heading_to_course
from uavoid.errors import InputError
from uavoid.scenario import Scenario
from uavoid.units import DEG, to_unit

__all__ = ["format_list", "format_summary", "register", "run"]

_SPEED_UNIT = {"m": "m/s", "ft": "ft/s", "nmi": "kt"}


def register(subparsers: Any) -> None:
    """Add the ``scenarios`` sub-command."""
    p = subparsers.add_parser(
        "scenarios",
        help="list the built-in scenarios, or check and show one",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "scenario", nargs="?", metavar="ID_OR_FILE",
        help="a built-in id, a .toml file or a DAIDALUS .daa/.xyz file",
    )  # fmt: skip
    p.add_argument("--show", action="store_true", help="print the scenario's TOML text")
    p.set_defaults(func=run)


def _first_sentence(text: str) -> str:
    line = " ".join(text.split())
    end = line.find(". ")
    return line[: end + 1] if end >= 0 else line


def _kinds(scenario: Scenario) -> str:
    counts = Counter(i.motion.name for i in scenario.intruders)
    if not counts:
        return "none"
    return ", ".join(kind if n == 1 else f"{n} {kind}" for kind, n in counts.items())


def format_list(scenarios: list[Scenario]) -> str:
    """The table of ``uavoid scenarios``: id, intruder kinds, one-line description.

    Examples
    --------
    >>> from uavoid.io.scenario_file import load_scenario
    >>> print(format_list([load_scenario("paper-static-multi")]))  # doctest: +ELLIPSIS
    paper-static-multi  3 static  Paper case 1b: three static obstacles along the path, ...
    """
    rows = [(s.name, _kinds(s), _first_sentence(s.description)) for s in scenarios]
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    return "\n".join(f"{a:<{w0}}  {b:<{w1}}  {c}".rstrip() for a, b, c in rows)


def format_summary(scenario: Scenario) -> str:
    """A summary of one scenario in its display units.

    Examples
    --------
    >>> from uavoid.io.scenario_file import load_scenario
    >>> text = format_summary(load_scenario("paper-head-on"))
    >>> print(text.splitlines()[2])
      ownship     start (0, 0) ft, course 0 deg, 337 ft/s, max turn rate 0.1 rad/s (5.73 deg/s)
    """
    unit = scenario.display_units
    speed_unit = _SPEED_UNIT[unit]

    def length(v: float) -> str:
        return f"{float(to_unit(v, unit)):.6g}"

    def point(p: Any) -> str:
        return f"({length(p[0])}, {length(p[1])}) {unit}"

    def speed(v: float) -> str:
        return f"{float(to_unit(v, speed_unit)):.6g} {speed_unit}"

    def course(psi: float) -> str:
        return f"{float(heading_to_course(psi)) / DEG:.6g} deg"

    s = scenario
    lines = [
        s.name + (f"  ({s.source})" if s.source else ""),
        "  " + " ".join(s.description.split()) if s.description else "  (no description)",
        f"  ownship     start {point(s.position)}, course {course(s.heading)}, "
        f"{speed(s.speed)}, max turn rate {s.max_turn_rate:.6g} rad/s "
        f"({s.max_turn_rate / DEG:.3g} deg/s)",
        f"  goal        {point(s.goal)}, tolerance {length(s.goal_tolerance)} {unit}",
        f"  separation  Rp = {length(s.safety_radius)} {unit}",
        f"  simulation  dt = {s.dt:.6g} s, max time {s.max_time:.6g} s",
    ]
    if not s.intruders:
        lines.append("  intruders   none")
    for k, intruder in enumerate(s.intruders):
        model = intruder.motion
        start = model.position(0.0)[0]
        v = np.hypot(*model.velocity(0.0)[0])
        state = f"start {point(start)}"
        if v > 0.0:
            state += f", course {course(float(model.heading(0.0)[0]))}, {speed(float(v))}"
        label = "  intruders  " if k == 0 else "             "
        lines.append(f"{label} {intruder.name}: {model.name}, {state}")
    lines.append(f"  content hash {s.content_hash()[:16]}")
    return "\n".join(lines)


def _daa_toml(scenario: Scenario) -> str:
    """The TOML of a DAIDALUS file's scenario, or an error naming its first replayed track."""
    from uavoid.io.scenario_file import scenario_to_toml
    from uavoid.motion import Track

    for intruder in scenario.intruders:
        if isinstance(intruder.motion, Track):
            raise InputError(
                f"traffic {intruder.name!r} replays its records (a track), which TOML cannot "
                "hold: fly the file itself",
                field="--show",
                value=scenario.source,
            )
    head = (
        f"# the scenario uavoid makes of {scenario.source} (the defaults of uavoid run;\n"
        "# intruders as flown, every value SI)\n"
    )
    return head + scenario_to_toml(scenario)


def run(args: argparse.Namespace) -> int:
    """List the built-ins, or summarise / show one scenario."""
    from uavoid.io.daa import is_daa_file
    from uavoid.io.scenario_file import builtin_ids, load_scenario, scenario_to_toml

    if args.scenario is None:
        if args.show:
            sys.stderr.write("uavoid scenarios: --show needs a scenario id or file\n")
            return 2
        print(format_list([load_scenario(i) for i in builtin_ids()]))
        return 0
    scenario = load_scenario(args.scenario)  # reads and checks it, for --show too
    if args.show:
        if scenario.source is None:  # (a random-suite encounter: written from its values)
            sys.stdout.write(scenario_to_toml(scenario))
        elif is_daa_file(scenario.source):
            sys.stdout.write(_daa_toml(scenario))
        else:
            sys.stdout.write(Path(scenario.source).read_text(encoding="utf-8"))
        return 0
    print(format_summary(scenario))
    return 0
