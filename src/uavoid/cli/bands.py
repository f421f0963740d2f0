"""``uavoid bands FILE``: DAIDALUS's horizontal direction bands along a DAIDALUS encounter.

For every record time of a ``.daa`` or ``.xyz`` file (or the one ``--time``
names) the ownship's direction bands (:func:`uavoid.conflict.bands.direction_bands`)
under DAIDALUS's ``DO_365B_no_SUM`` configuration or the one ``--config``
names: which tracks, turned onto at the configuration's turn rate, lead to a
corrective (``MID``) or warning (``NEAR``) conflict, and, where none is clear,
the ``RECOVERY`` tracks and the time they regain well clear by. Printed as one
line per record (the ranges that are not ``NONE``), or with ``--csv`` one row
per range, courses in degrees clockwise from north as DAIDALUS prints them;
``--plot`` draws them over time with the ownship's track.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from uavoid.cli import output_path, write_output
from uavoid.cli.conflicts import file_alerters, format_number
from uavoid.conflict.bands import BAND_REGIONS, DirectionBands, check_config, direction_bands
from uavoid.conflict.do365 import DO_365B_NO_SUM, DaidalusConfig
from uavoid.errors import InputError
from uavoid.io.daa import read_daa
from uavoid.io.daa_config import read_daidalus_config
from uavoid.units import DEG, parse_quantity

__all__ = ["COLUMNS", "band_rows", "encounter_bands", "register", "run"]

COLUMNS = (
    ("Time", "[s]"),
    ("Ownship Track", "[deg]"),
    ("Low", "[deg]"),
    ("High", "[deg]"),
    ("Region", "[none]"),
    ("Time to Recovery", "[s]"),
)
"""Names and units of ``uavoid bands --csv``'s columns."""


def encounter_bands(
    enc: Any, config: DaidalusConfig = DO_365B_NO_SUM, *, at: float | None = None
) -> list[tuple[float, DirectionBands]]:
    """The direction bands at each record time of an encounter read (a DaaEncounter).

    Parameters
    ----------
    enc : DaaEncounter
    config : DaidalusConfig
    at : float, optional
        Only the record at this time (s, the file's clock).

    Returns
    -------
    list of (float, DirectionBands)
        Record time and its bands, in time order.

    Raises
    ------
    InputError
        Naming ``--time`` when no record is at ``at``; as
        :func:`~uavoid.conflict.bands.direction_bands` for the states.
    """
    own, traffic = enc.traffic_rows()
    alerter = file_alerters(enc, own, traffic, config)
    steps = range(enc.n_steps)
    if at is not None:
        hits = np.flatnonzero(np.isclose(enc.time, at, rtol=0.0, atol=1e-6))
        if hits.size == 0:
            raise InputError(
                f"no record at this time (the file's run from {enc.time[0]:g} to "
                f"{enc.time[-1]:g} s)",
                field="--time",
                value=at,
            )
        steps = range(int(hits[0]), int(hits[0]) + 1)
    out = []
    for step in steps:
        o = int(enc.ownship[step])
        mine = enc.step[traffic] == step
        rows = traffic[mine]
        try:
            bands = direction_bands(
                enc.position[o], enc.velocity[o], enc.position[rows], enc.velocity[rows],
                config, alerters=alerter[mine],
            )  # fmt: skip
        except InputError as exc:
            raise InputError(exc.message, field=exc.field, source=enc.source,
                             line=int(enc.line[o])) from None  # fmt: skip
        out.append((float(enc.time[step]), bands))
    return out


def _degrees(angle: float) -> str:
    return format_number(math.degrees(angle))


def band_rows(results: Sequence[tuple[float, DirectionBands]]) -> list[list[str]]:
    """``--csv``'s rows: one per range of each time, :data:`COLUMNS`."""
    rows = []
    for time, b in results:
        recovery = "" if math.isnan(b.recovery_time) else format_number(b.recovery_time)
        for lo, hi, region in zip(b.low.tolist(), b.high.tolist(), b.region.tolist(),
                                  strict=True):  # fmt: skip
            rows.append([format_number(time), _degrees(b.course), _degrees(lo), _degrees(hi),
                         BAND_REGIONS[region], recovery])  # fmt: skip
    return rows


def _line(time: float, b: DirectionBands) -> str:
    ranges = [
        f"{math.degrees(lo):.0f}-{math.degrees(hi):.0f} {BAND_REGIONS[r]}"
        for lo, hi, r in zip(b.low.tolist(), b.high.tolist(), b.region.tolist(), strict=True)
        if r != 0
    ]
    text = f"{time:8.2f}  {math.degrees(b.course):6.1f}  " + (", ".join(ranges) or "none")
    if b.recovery_time == -math.inf:
        text += "  (no recovery)"
    elif not math.isnan(b.recovery_time):
        text += f"  (well clear again in {b.recovery_time:.1f} s)"
    return text


def _write_csv(rows: list[list[str]], out: TextIO) -> None:
    out.write(", ".join(name for name, _ in COLUMNS) + "\n")
    out.write(", ".join(unit for _, unit in COLUMNS) + "\n")
    for row in rows:
        out.write(", ".join(row) + "\n")


def _config(args: argparse.Namespace) -> DaidalusConfig:
    config = DO_365B_NO_SUM if args.config is None else read_daidalus_config(args.config)
    bands = config.bands
    if args.turn_rate is not None:
        rate = parse_quantity(args.turn_rate, "angular_rate", field="--turn-rate")
        if not 0.0 <= rate <= 180.0 * DEG:
            raise InputError("expected 0 to 180 deg/s", field="--turn-rate", value=args.turn_rate)
        bands = replace(bands, turn_rate=rate, bank_angle=0.0)
    lookahead = config.lookahead
    if args.lookahead is not None:
        lookahead = parse_quantity(args.lookahead, "time", field="--lookahead")
        if not 0.0 < lookahead <= 1e6:
            raise InputError("expected more than 0 s, at most 1e6 s", field="--lookahead",
                             value=args.lookahead)  # fmt: skip
    try:
        check_config(config)
    except InputError as exc:
        raise InputError(exc.message, field="--config", value=args.config) from None
    return replace(config, bands=bands, lookahead=lookahead)


def run(args: argparse.Namespace) -> int:
    """Run ``uavoid bands``; returns the exit status."""
    config = _config(args)
    at = None if args.time is None else parse_quantity(args.time, "time", field="--time")
    if args.plot:
        from uavoid.plot import figure_path

        output_path(str(figure_path(args.plot, "--plot")), "--plot")
    enc = read_daa(args.file)
    results = encounter_bands(enc, config, at=at)
    if args.plot:
        from uavoid.plot import save_figure
        from uavoid.plot.bands import plot_direction_bands

        fig = plot_direction_bands(
            [t for t, _ in results], [b for _, b in results],
            title=f"{Path(args.file).name}: DAIDALUS direction bands ({config.name}, turn rate "
            f"{math.degrees(config.bands.turn_rate):g} deg/s)",
        )  # fmt: skip
        save_figure(fig, args.plot)
    if args.csv is None:
        print(f"{'time s':>8}  {'track':>6}  bands (deg clockwise from north)")
        for time, b in results:
            print(_line(time, b))
    elif args.csv == "-":
        _write_csv(band_rows(results), sys.stdout)
    else:
        rows = band_rows(results)

        def to_file(path: Path) -> None:
            with open(path, "w", encoding="utf-8", newline="\n") as out:
                _write_csv(rows, out)

        write_output(args.csv, "--csv", to_file)
        print(f"wrote {len(rows)} rows to {args.csv}")
    return 0


def register(subparsers: Any) -> None:
    """Add the ``bands`` sub-command to the ``uavoid`` parser."""
    parser = subparsers.add_parser(
        "bands",
        help="DAIDALUS's horizontal direction bands along a .daa/.xyz file",
        description=(
            "For each record time of a DAIDALUS .daa or .xyz encounter file, the ownship's "
            "horizontal direction bands as DAIDALUS computes them: each track, turned onto "
            "at the configuration's turn rate (instantaneously with none), is NONE (clear), "
            "MID (corrective), NEAR (warning) or, where no track is clear, RECOVERY. "
            "Courses in degrees clockwise from north. Not modelled: the bands' hysteresis "
            "and persistence, early alerting, SUM's and TCAS II's volumes (refused), wind."
        ),
    )
    parser.add_argument("file", help="a DAIDALUS .daa (lat/lon) or .xyz (sx/sy/sz) file")
    parser.add_argument(
        "--config",
        metavar="CONF",
        help="a DAIDALUS configuration (.conf): its alerters, lookahead and bands parameters "
        "(default: DO_365B_no_SUM's, built in)",
    )
    parser.add_argument(
        "--time",
        metavar="T",
        help="only the record at this time of the file's clock (bare number: s)",
    )
    parser.add_argument(
        "--turn-rate",
        metavar="RATE",
        help="the ownship's turn rate onto each track, with a unit (default: the "
        "configuration's, 3deg/s in DO-365's; 0: instantaneous bands; bare number: rad/s)",
    )
    parser.add_argument(
        "--lookahead",
        help="lookahead time (default: the configuration's, 180s; bare number: s)",
    )
    parser.add_argument(
        "--csv",
        metavar="OUT",
        help="write one row per range (time, ownship track, low, high, region, time to "
        "recovery) as CSV to OUT instead of printing a line per record; '-' writes it "
        "to stdout",
    )
    parser.add_argument(
        "--plot",
        metavar="FILE",
        help="also draw the bands over time with the ownship's track (PNG, SVG, PDF by suffix)",
    )
    parser.set_defaults(func=run)
