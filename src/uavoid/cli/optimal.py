"""``uavoid optimal SCENARIO_OR_ID``: the minimum-time optimum of one scenario.

Solves (or reads from the disk cache) the true minimum arrival time under the
guidance laws' own model (:func:`uavoid.optimal.solve_optimal`), shows progress
over the starts on stderr, prints a short summary, and optionally writes a JSON
summary and a figure of the encounter plane with the optimal path.

Exit status: 0 with a verified solution, 1 when there is none (the JSON then
has ``optimal_time_s: null``), 2 for bad input or a missing CasADi.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from uavoid.cli import output_path, write_output

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    """Add the ``optimal`` sub-command to the ``uavoid`` parser."""
    p = subparsers.add_parser(
        "optimal",
        help="minimum-time optimum of a scenario (exact or numerical, cached)",
        description=(
            "Compute the minimum arrival time of a scenario under the guidance laws' "
            "model (constant speed, |turn rate| <= C, separation >= Rp at every instant): "
            "exact for one static obstacle, by CasADi/IPOPT multiple shooting otherwise "
            "(needs uavoid[optimal]). Solutions are cached in $UAVOID_CACHE_DIR or "
            "~/.cache/uavoid/optimal."
        ),
    )
    p.add_argument("scenario", metavar="SCENARIO_OR_ID", help="a scenario file or built-in id")
    p.add_argument("--json", metavar="FILE", help="write the JSON summary to FILE ('-': stdout)")
    p.add_argument("--plot", metavar="FILE", help="draw the encounter plane with the optimum")
    p.add_argument(
        "--nodes",
        metavar="N",
        type=_positive_int,
        help="number of intervals of the numerical method (default: from the flight time)",
    )
    p.add_argument("--no-cache", action="store_true", help="neither read nor write the cache")
    p.set_defaults(func=run)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1: {value}")
    from uavoid.optimal.numerical import MAX_NODES  # (only when --nodes is given: slow)

    if value > MAX_NODES:  # (an NLP of hours, or of more memory than the machine has)
        raise argparse.ArgumentTypeError(f"must be at most {MAX_NODES:,}: {value}")
    return value


def _load(scenario: str) -> Any:
    from uavoid.io.scenario_file import load_scenario

    return load_scenario(scenario)


def run(args: argparse.Namespace) -> int:
    """Run ``uavoid optimal``; returns the exit status."""
    from uavoid.optimal.api import solve_optimal
    from uavoid.units import to_unit

    if args.plot:  # (before a solve that may take minutes)
        from uavoid.plot import figure_path

        output_path(str(figure_path(args.plot, "--plot")), "--plot")
    if args.json and args.json != "-":
        output_path(args.json, "--json")
    scenario = _load(args.scenario)
    result = solve_optimal(scenario, nodes=args.nodes, cache=not args.no_cache, progress=True)
    unit = scenario.display_units
    rp = scenario.safety_radius
    tag = " (cached)" if result.from_cache else ""
    if result.verified and result.optimal_time_s is not None:
        straight = float(np.hypot(*(scenario.goal - scenario.position))) / scenario.speed
        nodes = f", N = {result.nodes}" if result.nodes is not None else ""
        print(
            f"{scenario.name}: minimum time {result.optimal_time_s:.3f} s "
            f"({result.method}{nodes}; straight line {straight:.3f} s)"
        )
        if result.min_separation_m is not None:
            sep = result.min_separation_m
            print(
                f"  min separation {to_unit(sep, unit):.2f} {unit} "
                f"(Rp {to_unit(rp, unit):.2f} {unit}, margin {sep - rp:+.3f} m)"
            )
        print(
            f"  starts {result.starts_tried} tried, {result.starts_converged} converged, "
            f"best {result.best_start}; solve time {result.solve_time_s:.2f} s{tag}"
        )
    else:
        sys.stderr.write(f"uavoid optimal: {scenario.name}: {result.message}{tag}\n")
    if args.json:
        text = json.dumps(result.summary(), indent=2) + "\n"
        if args.json == "-":
            sys.stdout.write(text)
        else:
            write_output(args.json, "--json", lambda p: p.write_text(text, encoding="utf-8"))
    if args.plot:
        if not result.verified:
            sys.stderr.write("uavoid optimal: no solution to plot\n")
        else:
            _plot(scenario, result, Path(args.plot))
    return 0 if result.verified else 1


def _plot(scenario: Any, result: Any, path: Path) -> None:
    """The encounter plane with the optimal path (uavoid.plot)."""
    from uavoid.plot import Trace, plot_encounter, save_figure

    t, pos = result.sample(0.5, scenario.speed)
    m = len(scenario.intruders)
    intr = scenario.traffic.position(t[:, None]) if m else np.zeros((t.size, 0, 2))
    label = f"minimum time ({result.method}) {result.optimal_time_s:.2f} s"
    trace = Trace(label, t, pos, intr)
    fig = plot_encounter(
        trace,
        safety_radius=scenario.safety_radius,
        start=scenario.position,
        goal=scenario.goal,
        unit=scenario.display_units,
        intruder_names=[i.name for i in scenario.intruders],
        title=f"{scenario.name}: minimum-time path",
    )
    save_figure(fig, path)
