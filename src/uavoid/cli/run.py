"""``uavoid run SCENARIO``: fly one scenario under one guidance law.

Prints a one-screen summary of the metrics and, on request, writes them as
JSON (``--json``), the time histories as CSV (``--csv``, the simulator's
format: a header row, a units row, then data), a figure (``--plot``: the
encounter plane beside separation and u against time), an animated GIF
(``--animate``) and the flight with its traffic as a DAIDALUS ``.xyz``
encounter file, every second (``--xyz``), for DAIDALUS's own alerting or
``uavoid conflicts``; ``--config CONF`` adds a line with the DAIDALUS alerts of
the flight so written (and of the file's own flight) under that configuration.
Quantities may carry units (``--dt "0.05 s"``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from uavoid.cli import output_path, write_output
from uavoid.errors import InputError
from uavoid.units import DEG, parse_quantity, to_unit

__all__ = ["DEFAULT_LAW", "format_summary", "register", "run"]

DEFAULT_LAW = "near-optimal"
"""The law ``uavoid run`` flies when ``--law`` is not given."""

_UNIT_LABEL = {"m": "m", "ft": "ft", "nmi": "NM"}


def register(subparsers: Any) -> None:
    """Add the ``run`` sub-command."""
    p = subparsers.add_parser(
        "run",
        help="fly one scenario under a guidance law and summarise it",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "scenario",
        metavar="SCENARIO_OR_ID",
        help=(
            "a built-in id, a random-suite encounter (random-s1-0054), a .toml file or a "
            "DAIDALUS .daa/.xyz encounter file"
        ),
    )
    p.add_argument("--law", default=DEFAULT_LAW, help=f"guidance law (default {DEFAULT_LAW})")
    p.add_argument("--dt", help='step, with a unit ("0.05 s"); default: the scenario\'s')
    p.add_argument("--plot", metavar="FILE", help="write a figure (PNG, SVG, PDF by suffix)")
    p.add_argument("--json", metavar="FILE", help="write the metrics as JSON")
    p.add_argument("--csv", metavar="FILE", help="write the time histories as CSV")
    p.add_argument("--animate", metavar="FILE.gif", help="write an animated GIF")
    p.add_argument(
        "--config",
        metavar="CONF",
        help="also judge the flight's DAIDALUS alerts under this DAIDALUS configuration "
        "(.conf), in 3-D, as DAIDALUS reads the flight written with --xyz (and the file's "
        "own flight, for a DAIDALUS file)",
    )
    p.add_argument(
        "--xyz",
        metavar="FILE.xyz",
        help="write the flight and its traffic as a DAIDALUS .xyz encounter file, every "
        "1 s (for a DAIDALUS file, with the recorded altitudes and the file's clock; else "
        "all at altitude 0), to judge with DAIDALUS or uavoid conflicts",
    )
    daa = p.add_argument_group(
        "DAIDALUS files", "for a .daa/.xyz file only (see uavoid.io.daa_scenario)"
    )
    daa.add_argument("--rp", help='protected radius, with a unit (default "0.66 nmi", DTHR)')
    daa.add_argument("--turn-rate", help='turn-rate limit, with a unit (default "3 deg/s")')
    daa.add_argument(
        "--goal-after",
        help='flight time from the ownship\'s last record to the goal (default "180 s")',
    )
    daa.add_argument(
        "--straight-tol",
        help='traffic whose records a straight line fits to this RMS flies it (default "1 m"; '
        '"none": no line by this test)',
    )
    daa.add_argument(
        "--zthr",
        help="traffic more than this above or below the ownship all flight long is left out "
        '(default "450 ft", ZTHR; "none" keeps every aircraft)',
    )
    daa.add_argument(
        "--noise-test",
        metavar="P",
        help="where the file states its position noise (s_EW_std...), traffic whose records "
        "a straight line fits within it, by a chi-square test at significance P, flies it "
        '(default 0.001; "none": no line by the stated noise)',
    )
    p.set_defaults(func=run)


def _length(value_m: float | None, unit: str) -> str:
    if value_m is None or not math.isfinite(value_m):
        return "-"
    v = float(to_unit(value_m, unit))
    return f"{v:.4g} {_UNIT_LABEL[unit]}" if unit == "nmi" else f"{v:.0f} {_UNIT_LABEL[unit]}"


def format_summary(metrics: dict[str, Any], *, unit: str, safety_radius: float, dt: float) -> str:
    """The one-screen summary of a run's metrics (lengths in ``unit``).

    Examples
    --------
    >>> m = {"scenario": "s", "law": "paper", "arrived": True, "arrival_time_s": 181.0,
    ...      "path_length_m": 18520.0, "min_separation_m": 1900.0, "min_separation_ratio": 1.04,
    ...      "time_in_violation_s": 0.0, "turn_rate_sign_changes": 3,
    ...      "turn_rate_total_variation": 0.2, "decision_time_median_us": 12.0}
    >>> print(format_summary(m, unit="m", safety_radius=1828.8, dt=0.1).splitlines()[3])
    arrival time          181.00 s
    """

    def num(key: str, fmt: str, suffix: str = "") -> str:
        v = metrics.get(key)
        return "-" if v is None else f"{format(v, fmt)}{suffix}"

    ratio = metrics.get("min_separation_ratio")
    verdict = "" if ratio is None else ("  (kept)" if ratio >= 1.0 else "  (LOST)")
    tv = metrics.get("turn_rate_total_variation")
    lines = [
        ("scenario", str(metrics["scenario"])),
        ("law", f"{metrics['law']}   (dt = {dt:g} s)"),
        ("arrived", "yes" if metrics["arrived"] else "NO"),
        ("arrival time", num("arrival_time_s", ".2f", " s") if metrics["arrived"] else "-"),
        ("path length", _length(metrics.get("path_length_m"), unit)),
        (
            "min separation",
            f"{_length(metrics.get('min_separation_m'), unit)} = "
            f"{num('min_separation_ratio', '.3f')} Rp  (Rp = {_length(safety_radius, unit)})"
            f"{verdict}",
        ),
        ("time in violation", num("time_in_violation_s", ".2f", " s")),
        ("u sign changes", num("turn_rate_sign_changes", "d")),
        ("u total variation", "-" if tv is None else f"{tv / DEG:.1f} deg/s"),
        ("decision time", num("decision_time_median_us", ".1f", " us (median per step)")),
    ]
    return "\n".join(f"{k:<21} {v}" for k, v in lines)


def _out(path: str | None, option: str) -> Path | None:
    return None if path is None else output_path(path, option)


_DAA_OPTIONS = (  # (attribute, option, dimension, parameter, "none" allowed)
    ("rp", "--rp", "length", "safety_radius", False),
    ("turn_rate", "--turn-rate", "angular_rate", "max_turn_rate", False),
    ("goal_after", "--goal-after", "time", "goal_after", False),
    ("straight_tol", "--straight-tol", "length", "straight_tol", True),
    ("zthr", "--zthr", "length", "vertical_threshold", True),
    ("noise_test", "--noise-test", "dimensionless", "noise_significance", True),
)


def _scenario(args: argparse.Namespace) -> tuple[Any, Any]:
    """The scenario to fly, and the DAIDALUS encounter it was made of (None for any other).

    A DAIDALUS file is read once, with the DAA options; any other with none.
    """
    from uavoid.errors import ScenarioError
    from uavoid.io.daa import is_daa_file, read_daa
    from uavoid.io.daa_scenario import daa_scenario
    from uavoid.io.scenario_file import load_scenario

    given = {o[1]: getattr(args, o[0]) for o in _DAA_OPTIONS if getattr(args, o[0]) is not None}
    if not is_daa_file(args.scenario):
        if given:
            option, value = next(iter(given.items()))
            raise InputError("only for a DAIDALUS .daa/.xyz file", field=option, value=value)
        return load_scenario(args.scenario), None
    parameters: dict[str, Any] = {
        key: None
        if may_be_none and given[option].strip().lower() == "none"
        else parse_quantity(given[option], dimension, field=option)
        for _, option, dimension, key, may_be_none in _DAA_OPTIONS
        if option in given
    }
    enc = read_daa(args.scenario)
    try:  # (the scenario checks the values and names the parameter: the option here)
        return daa_scenario(enc, **parameters), enc
    except ScenarioError as err:
        named = {o[3]: o[1] for o in _DAA_OPTIONS}.get(err.field or "")
        if named is None:
            raise
        raise InputError(err.message, field=named, value=given.get(named)) from None


def run(args: argparse.Namespace) -> int:
    """Run ``uavoid run``; returns the exit status."""
    from uavoid.guidance import make_law
    from uavoid.plot import Trace
    from uavoid.sim import simulate
    from uavoid.study.paper import load_builtin_laws

    dt = None if args.dt is None else parse_quantity(args.dt, "time", field="--dt")
    if dt is not None and dt <= 0:
        raise InputError("must be positive", field="--dt", value=args.dt)
    kinds = ("plot", "json", "csv", "animate", "xyz")
    outs = {k: _out(getattr(args, k), f"--{k}") for k in kinds}
    if outs["plot"] is not None:
        from uavoid.plot import figure_path

        figure_path(outs["plot"], "--plot")
    if outs["animate"] is not None and outs["animate"].suffix.lower() != ".gif":
        raise InputError("the animation is a GIF: use a .gif name", field="--animate",
                         value=args.animate)  # fmt: skip
    config = None
    if args.config is not None:
        from uavoid.io.daa_config import read_daidalus_config

        config = read_daidalus_config(args.config)
    scenario, encounter = _scenario(args)
    load_builtin_laws()
    law = make_law(args.law)
    try:
        result = simulate(scenario, law, dt=dt).single()
    except InputError as err:
        if err.field != "dt" or dt is None:
            raise
        raise InputError(err.message, field="--dt", value=args.dt) from None
    metrics = result.metrics()
    unit = scenario.display_units
    print(format_summary(metrics, unit=unit, safety_radius=scenario.safety_radius,
                         dt=result.dt))  # fmt: skip
    if encounter is not None and scenario.intruders:
        print("\n".join(_daa_lines(encounter, scenario, result)))
    if config is not None and scenario.intruders:
        print(_config_line(config, encounter, scenario, result))

    if outs["json"] is not None:
        text = json.dumps(metrics, indent=2) + "\n"
        write_output(outs["json"], "--json", lambda p: p.write_text(text))
    if outs["csv"] is not None:
        write_output(outs["csv"], "--csv", lambda p: result.to_csv(p, length_unit=unit))
    if outs["xyz"] is not None:
        from uavoid.io.daa import format_xyz
        from uavoid.io.daa_scenario import flown_states

        xyz = format_xyz(*flown_states(result, scenario, encounter))
        write_output(outs["xyz"], "--xyz", lambda p: p.write_text(xyz, encoding="utf-8"))
    if outs["plot"] is not None or outs["animate"] is not None:
        trace = Trace.from_result(result, label=args.law)
        names = [i.name for i in scenario.intruders]
        common: dict[str, Any] = {
            "safety_radius": scenario.safety_radius,
            "start": scenario.position,
            "goal": scenario.goal,
            "unit": unit,
            "intruder_names": names,
        }
        title = f"{scenario.name}: law {args.law}"
        if outs["plot"] is not None:
            _plot(outs["plot"], trace, scenario, common, title)
        if outs["animate"] is not None:
            from uavoid.plot import animate_encounter

            animate_encounter(trace, outs["animate"], title=title, **common)
    for key, path in outs.items():
        if path is not None:
            sys.stderr.write(f"wrote {path} ({key})\n")
    return 0


def _daa_lines(enc: Any, scenario: Any, result: Any) -> list[str]:
    """The summary's lines on DO-365 well clear and DAIDALUS's alerts: flown, and in the file.

    Both horizontal (co-altitude), with DTHR = Rp; the file's own (unmitigated)
    flight at its records, against the same traffic.
    """
    import numpy as np

    from uavoid.cli.conflicts import record_alerts
    from uavoid.conflict.do365 import (
        DO_365B_NO_SUM,
        TTHR_PHASE_I,
        horizontal_metrics,
        horizontal_wcv,
    )
    from uavoid.sim.well_clear import horizontal_alert_levels, horizontal_wcv_time

    seconds, _ = horizontal_wcv_time(result, scenario)
    flown = "kept" if seconds == 0.0 else f"violated for {seconds:.1f} s"
    own, traffic, rel_pos, rel_vel = enc.relative()
    kept = {i.name for i in scenario.intruders}
    mine = np.array([enc.names[a] in kept for a in enc.aircraft[traffic].tolist()], dtype=bool)
    own, traffic, rel_pos, rel_vel = own[mine], traffic[mine], rel_pos[mine], rel_vel[mine]
    rel_pos[:, 2] = rel_vel[:, 2] = 0.0  # (horizontal)
    dthr = scenario.safety_radius
    m = horizontal_metrics(rel_pos[:, :2], rel_vel[:, :2], dmod=dthr)
    times = enc.time[enc.step[traffic]]
    bad = np.unique(times[horizontal_wcv(m, dthr=dthr, tthr=TTHR_PHASE_I)])
    record = (
        f"lost at {bad.size} of {enc.time.size} records, {bad[0]:g}-{bad[-1]:g} s"
        if bad.size
        else "kept"
    )
    # DAIDALUS's alert levels, the highest over the traffic at each time (the flight's
    # times in the file's clock, as the records')
    at, levels = horizontal_alert_levels(result, scenario)
    at = at + float(enc.time[0])
    config = DO_365B_NO_SUM.overridden(dthr=dthr)  # (alerter 1, as the flight's)
    _, file_levels = record_alerts(enc, own, traffic, rel_pos, rel_vel, config, alerter=1)
    record_times, highest = _highest(times, file_levels)
    return [
        f"{'well clear':<21} {flown} (DO-365 horizontal, DTHR = Rp, TTHR {TTHR_PHASE_I:g} s); "
        f"the file's flight: {record}",
        f"{'alerts':<21} {_alerted(at, levels.max(axis=1))} (DAIDALUS's DO_365B alerting, "
        f"horizontal, DTHR = Rp, every 1 s); the file's flight: "
        f"{_alerted(record_times, highest)}",
    ]


def _config_line(config: Any, encounter: Any, scenario: Any, result: Any) -> str:
    """The summary's line on the alerts under a DAIDALUS configuration, in 3-D.

    The flight as :func:`uavoid.io.daa_scenario.flown_states` writes it (read as
    DAIDALUS would read that file), and the file's own flight at its records.
    """
    from uavoid.cli.conflicts import encounter_metrics, level_names
    from uavoid.io.daa import format_xyz, parse_daa
    from uavoid.io.daa_scenario import flown_states

    names = level_names(config)
    flown = parse_daa(format_xyz(*flown_states(result, scenario, encounter)), source="the flight")
    encounters = [flown] if encounter is None else [flown, encounter]
    judged = [_highest_of(encounter_metrics(enc, config)) for enc in encounters]
    text = [_alerted(times, levels, names) for times, levels in judged]
    line = (
        f"{'alerts, ' + config.name:<21} {text[0]} (3-D, the flight as DAIDALUS records, every 1 s)"
    )
    return line + (f"; the file's flight: {text[1]}" if len(text) > 1 else "")


def _highest_of(q: Any) -> tuple[Any, Any]:
    """Each record time's highest alert level over an encounter's traffic (its metrics)."""
    return _highest(q.enc.time[q.enc.step[q.traffic]], q.levels)


def _highest(times: Any, levels: Any) -> tuple[Any, Any]:
    """The record times, and each one's highest alert level over the traffic."""
    import numpy as np

    record_times, slot = np.unique(times, return_inverse=True)
    highest = np.zeros(record_times.size, dtype=np.int64)
    np.maximum.at(highest, slot, levels)
    return record_times, highest


def _alerted(times: Any, levels: Any, names: Any = None) -> str:
    """``highest warning (from 142 s), alerted 112-205 s``, or ``none``."""
    from uavoid.cli.conflicts import LEVEL_NAMES

    names = LEVEL_NAMES if names is None else names
    top = int(levels.max(initial=0))
    if top == 0:
        return "none"
    on = times[levels > 0]
    return (
        f"highest {names[top]} (from {times[levels == top][0]:.0f} s), "
        f"alerted {on[0]:.0f}-{on[-1]:.0f} s"
    )


def _plot(path: Path, trace: Any, scenario: Any, common: dict[str, Any], title: str) -> None:
    import numpy as np

    from uavoid.plot import plot_overview, save_figure

    accel = None
    if scenario.intruders:
        a = np.asarray(scenario.traffic.lateral_acceleration(trace.t[:, None]), dtype=float)
        if np.ptp(a, axis=0).max() > 1e-9:
            accel = (trace.t, a)
    fig = plot_overview(
        trace,
        max_turn_rate=scenario.max_turn_rate,
        intruder_acceleration=accel,
        title=title,
        **common,
    )
    save_figure(fig, path)
