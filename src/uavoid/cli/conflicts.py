"""``uavoid conflicts FILE``: DO-365 conflict quantities of a DAIDALUS encounter file.

Reads a ``.daa`` or ``.xyz`` file (:func:`uavoid.io.daa.read_daa`) and prints,
for each time and traffic aircraft, DAIDALUS's alerter (1; a file naming another
is refused) and alert level (:func:`uavoid.conflict.do365.alert_levels`), the
times to DAIDALUS's three volumes of alert (those of ``DO_365B_no_SUM.conf``,
:func:`uavoid.conflict.do365.time_to_wcv`) and the ten geometric columns of its
alerting output (horizontal and vertical separation, closure rate and miss
distance, TCPA, DCPA, TCOA, TAUMOD), under DAIDALUS's own names, order and units
(s, nmi, ft, knot, fpm) and with its number format (6 decimals, trailing zeros
dropped), so that a CSV written here lines up with DAIDALUS's. TCOA and TAUMOD
cells are empty where DAIDALUS leaves them so: negative or undefined (not
closing, level, inside DMOD). ``--plot`` draws the horizontal ones and the alert
levels (:func:`uavoid.plot.plot_conflicts`).

Quantities on the command line may carry units ("0.66nmi", "180 s"); a bare
number is SI. Defaults are those of ``DO_365B_no_SUM.conf``.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from uavoid.cli import output_path, write_output
from uavoid.conflict.do365 import (
    ALERTING_TIMES_PHASE_I,
    DO_365_LOGIC,
    LOOKAHEAD,
    MAX_ALERTING_N,
    TTHR_PHASE_I,
    ZTHR_ALERTS,
    AlertingLogic,
    horizontal_metrics,
    vertical_metrics,
    volume_alerts,
)
from uavoid.errors import InputError
from uavoid.io.daa import read_daa
from uavoid.scenario import MAX_LENGTH
from uavoid.units import FPM, FT, KT, NMI, parse_quantity

__all__ = [
    "COLUMNS",
    "conflict_rows",
    "format_number",
    "record_alerts",
    "register",
    "run",
    "write_csv",
]

COLUMNS: tuple[tuple[str, str], ...] = (
    ("Time", "[s]"),
    ("Ownship", ""),
    ("Traffic", ""),
    ("Alerter", ""),
    ("Alert Level", ""),
    ("Time to Volume of Alert(1)", "[s]"),
    ("Time to Volume of Alert(2)", "[s]"),
    ("Time to Volume of Alert(3)", "[s]"),
    ("Horizontal Separation", "[nmi]"),
    ("Vertical Separation", "[ft]"),
    ("Horizontal Closure Rate", "[knot]"),
    ("Vertical Closure Rate", "[fpm]"),
    ("Projected HMD", "[nmi]"),
    ("Projected VMD", "[ft]"),
    ("Projected TCPA", "[s]"),
    ("Projected DCPA", "[nmi]"),
    ("Projected TCOA", "[s]"),
    ("Projected TAUMOD (WCV*)", "[s]"),
)
"""DAIDALUS's names and units of the columns written, in order."""


def format_number(value: float) -> str:
    """A number as DAIDALUS prints it: 6 decimals, trailing zeros dropped, one kept.

    NaN prints empty and infinity as ``infty``.

    Examples
    --------
    >>> format_number(4.559190), format_number(0.0), format_number(180.0), format_number(-1e-9)
    ('4.55919', '0.0', '180.0', '0.0')
    """
    if math.isnan(value):
        return ""
    if math.isinf(value):
        return "infty" if value > 0 else "-infty"
    text = f"{value:.6f}".rstrip("0")
    if text.endswith("."):
        text += "0"
    return "0.0" if text == "-0.0" else text


class _Quantities(NamedTuple):
    """A file read, its ownship and traffic rows and their DO-365 quantities."""

    enc: Any  # the DaaEncounter
    own: np.ndarray
    traffic: np.ndarray
    rel_pos: np.ndarray  # (k, 2), m
    horizontal: Any  # HorizontalMetrics
    vertical: Any  # VerticalMetrics
    to_volume: np.ndarray  # (k, 3), s
    levels: np.ndarray  # (k,)


def _metrics(
    path: str | Path,
    *,
    dmod: float,
    lookahead: float,
    tthr: float = TTHR_PHASE_I,
    alerting_times: Sequence[float] = ALERTING_TIMES_PHASE_I,
    logic: AlertingLogic = DO_365_LOGIC,
) -> _Quantities:
    """The file read, its ownship and traffic rows, their relative positions and metrics."""
    enc = read_daa(path)
    own, traffic, rel_pos, rel_vel = enc.relative()
    _check_alerter(enc, traffic)
    m = horizontal_metrics(rel_pos[:, :2], rel_vel[:, :2], dmod=dmod, lookahead=lookahead)
    z = vertical_metrics(rel_pos[:, 2], rel_vel[:, 2], lookahead=lookahead)
    alerts, levels = record_alerts(
        enc, own, traffic, rel_pos, rel_vel, dthr=dmod, tthr=tthr, lookahead=lookahead,
        alerting_times=alerting_times, logic=logic,
    )  # fmt: skip
    return _Quantities(enc, own, traffic, rel_pos[:, :2], m, z, alerts, levels)


def record_alerts(
    enc: Any,
    own: np.ndarray,
    traffic: np.ndarray,
    rel_pos: np.ndarray,
    rel_vel: np.ndarray,
    *,
    dthr: float,
    tthr: float = TTHR_PHASE_I,
    lookahead: float = LOOKAHEAD,
    alerting_times: Sequence[float] = ALERTING_TIMES_PHASE_I,
    logic: AlertingLogic = DO_365_LOGIC,
) -> tuple[np.ndarray, np.ndarray]:
    """The times to the three volumes of alert (k, 3) and the alert levels of a file's records.

    ``own``, ``traffic``, ``rel_pos`` and ``rel_vel`` are rows of
    :meth:`uavoid.io.daa.DaaEncounter.relative` (a subset of them, in order), each
    pair (ownship, traffic aircraft) filtered on its own records.
    """
    pair = enc.aircraft[own] * len(enc.names) + enc.aircraft[traffic]
    times = enc.time[enc.step[traffic]]
    return volume_alerts(
        rel_pos, rel_vel, times, dthr=dthr, tthr=tthr, lookahead=lookahead,
        alerting_times=alerting_times, logic=logic, pair=pair,
    )  # fmt: skip


def _check_alerter(enc: Any, traffic: np.ndarray) -> None:
    """Refuse traffic that a file assigns to another alerter than DAIDALUS's first."""
    alerter = enc.extras.get("alerter")
    if alerter is None:
        return
    bad = np.flatnonzero(alerter[traffic] != 1.0)
    if bad.size:
        row = int(traffic[bad[0]])
        raise InputError(
            "only alerter 1 (DO_365B's DWC_Phase_I volumes) is computed",
            field="alerter",
            value=float(alerter[row]),
            source=enc.source,
            line=int(enc.line[row]),
        )


def conflict_rows(
    path: str | Path,
    *,
    dmod: float,
    lookahead: float,
    tthr: float = TTHR_PHASE_I,
    alerting_times: Sequence[float] = ALERTING_TIMES_PHASE_I,
    logic: AlertingLogic = DO_365_LOGIC,
) -> list[list[str]]:
    """The formatted rows of ``uavoid conflicts`` for one file, in file order.

    Parameters
    ----------
    path : str or Path
        A DAIDALUS ``.daa`` or ``.xyz`` file.
    dmod : float
        TAUMOD distance threshold, m.
    lookahead : float
        Lookahead of the projected HMD, s.
    tthr : float
        TAUMOD threshold of the volumes of alert, s.
    alerting_times : sequence of 3 float
        The alerting times of alert levels 1, 2, 3, s.
    logic : AlertingLogic
        The filter of each pair's records (:func:`uavoid.conflict.do365.alert_levels`).

    Returns
    -------
    list of list of str
        One row per (time, traffic aircraft), the cells of :data:`COLUMNS`.
    """
    metrics = _metrics(
        path, dmod=dmod, lookahead=lookahead, tthr=tthr, alerting_times=alerting_times,
        logic=logic,
    )  # fmt: skip
    return _rows(metrics)


def _rows(q: _Quantities) -> list[list[str]]:
    """:func:`conflict_rows` of the file's metrics (:func:`_metrics`)."""
    enc, own, traffic, m, z = q.enc, q.own, q.traffic, q.horizontal, q.vertical
    taumod = np.where(m.taumod >= 0.0, m.taumod, np.nan)  # DAIDALUS prints none < 0
    tcoa = np.where(z.tcoa >= 0.0, z.tcoa, np.nan)  # (nor these)
    numbers = np.stack(
        [
            *q.to_volume.T,
            m.separation / NMI,
            z.separation / FT,
            m.relative_speed / KT,  # what DAIDALUS calls the horizontal closure rate
            z.closure_rate / FPM,
            m.hmd / NMI,
            z.vmd / FT,
            m.tcpa,
            m.dcpa / NMI,
            tcoa,
            taumod,
        ],
        axis=-1,
    ).tolist()
    times = enc.time[enc.step[traffic]].tolist()
    names = enc.names
    own_names = [names[i] for i in enc.aircraft[own].tolist()]
    traffic_names = [names[i] for i in enc.aircraft[traffic].tolist()]
    return [
        [format_number(t), o, x, "1", str(level), *(format_number(v) for v in row)]
        for t, o, x, level, row in zip(
            times, own_names, traffic_names, q.levels.tolist(), numbers, strict=True
        )
    ]


def write_csv(rows: Iterable[Sequence[str]], out: Any) -> None:
    """Write rows as DAIDALUS writes its CSV: a names row, a units row, then the data.

    The names row is ``" Time, Ownship, ..."``, the units row ``"[s],,, [nmi], ..."``
    and cells are separated by ``", "``.
    """
    out.write("".join(f" {name}," for name, _ in COLUMNS)[:-1] + "\n")
    units = [COLUMNS[0][1]] + [f" {unit}" if unit else "" for _, unit in COLUMNS[1:]]
    out.write(",".join(units) + "\n")
    for row in rows:
        out.write(", ".join(row) + "\n")


def _write_table(rows: list[list[str]], out: Any) -> None:
    names = [name for name, _ in COLUMNS]
    units = [unit for _, unit in COLUMNS]
    widths = [
        max(len(names[j]), len(units[j]), *(len(r[j]) for r in rows)) for j in range(len(names))
    ]
    text_columns = (1, 2)  # (the names; the rest, numbers, right-aligned)

    def line(cells: Sequence[str]) -> str:
        return "  ".join(
            c.ljust(w) if j in text_columns else c.rjust(w)
            for j, (c, w) in enumerate(zip(cells, widths, strict=True))
        ).rstrip()

    out.write(line(names) + "\n")
    out.write(line(units) + "\n")
    for row in rows:
        out.write(line(row) + "\n")


def _quantity(text: str, kind: str, option: str, top: float = math.inf) -> float:
    value = parse_quantity(text, kind, field=option)
    if value < 0.0:
        raise InputError("must be >= 0", field=option, value=text)
    if value > top:
        raise InputError(f"must be at most {top:.0e} (SI)", field=option, value=text)
    return value


def _alerting_times(text: str) -> tuple[float, ...]:
    parts = text.split(",")
    if len(parts) != len(ZTHR_ALERTS):
        raise InputError(
            f"expected {len(ZTHR_ALERTS)} times separated by commas, for alert levels 1 to 3",
            field="--alerting-times",
            value=text,
        )
    return tuple(_quantity(part, "time", "--alerting-times", 1e6) for part in parts)


def _m_of_n(text: str) -> tuple[int, int]:
    parts = [part.strip() for part in text.split(",")]
    if len(parts) != 2 or not all(part.isdecimal() for part in parts):
        raise InputError("expected two integers M,N", field="--m-of-n", value=text)
    m, n = int(parts[0]), int(parts[1])
    if not 0 <= m <= n <= MAX_ALERTING_N:
        raise InputError(f"expected 0 <= M <= N <= {MAX_ALERTING_N}", field="--m-of-n", value=text)
    return m, n


def run(args: argparse.Namespace) -> int:
    """Run ``uavoid conflicts``; returns the exit status."""
    dmod = _quantity(args.dmod, "length", "--dmod", MAX_LENGTH)
    lookahead = _quantity(args.lookahead, "time", "--lookahead")
    tthr = _quantity(args.tthr, "time", "--tthr", 1e6)
    alerting_times = _alerting_times(args.alerting_times)
    logic = AlertingLogic(
        m_of_n=_m_of_n(args.m_of_n),
        hysteresis_time=_quantity(args.hysteresis_time, "time", "--hysteresis-time"),
        persistence_time=_quantity(args.persistence_time, "time", "--persistence-time"),
    )
    if args.plot:  # (checked before the file is read)
        from uavoid.plot import figure_path

        output_path(str(figure_path(args.plot, "--plot")), "--plot")
    metrics = _metrics(
        args.file, dmod=dmod, lookahead=lookahead, tthr=tthr, alerting_times=alerting_times,
        logic=logic,
    )  # fmt: skip
    rows = _rows(metrics)
    if args.plot:
        _plot(metrics, args.file, dmod, tthr, args.plot)
    if args.csv is None:
        _write_table(rows, sys.stdout)
    elif args.csv == "-":
        write_csv(rows, sys.stdout)
    else:

        def to_file(path: Path) -> None:
            with open(path, "w", encoding="utf-8", newline="\n") as out:
                write_csv(rows, out)

        write_output(args.csv, "--csv", to_file)
        print(f"wrote {len(rows)} rows to {args.csv}")
    return 0


def _plot(q: _Quantities, path: str, dthr: float, tthr: float, out: str) -> None:
    from uavoid.plot import plot_conflicts, save_figure

    enc, traffic = q.enc, q.traffic
    fig = plot_conflicts(
        enc.time[enc.step[traffic]], enc.aircraft[traffic], q.rel_pos, q.horizontal,
        names=enc.names, dthr=dthr, tthr=tthr, alert_levels=q.levels,
        title=f"{Path(path).name}: DO-365 horizontal quantities and DAIDALUS alert levels",
    )  # fmt: skip
    save_figure(fig, out)


def register(subparsers: Any) -> None:
    """Add the ``conflicts`` sub-command to the ``uavoid`` parser."""
    parser = subparsers.add_parser(
        "conflicts",
        help="DO-365 conflict quantities of a DAIDALUS .daa/.xyz file",
        description=(
            "For each time and traffic aircraft of a DAIDALUS .daa or .xyz encounter file, "
            "print DAIDALUS's alert level (alerting times, then M of N, hysteresis and "
            "persistence), the time to each "
            "DO-365 volume of alert (DO_365B_no_SUM's), the horizontal "
            "and vertical separation and closure rate (relative speeds, as DAIDALUS), "
            "projected HMD, VMD, TCPA, DCPA, TCOA and TAUMOD under DAIDALUS's column names "
            "and units."
        ),
    )
    parser.add_argument("file", help="a DAIDALUS .daa (lat/lon) or .xyz (sx/sy/sz) file")
    parser.add_argument(
        "--dmod",
        default="0.66nmi",
        help="TAUMOD distance threshold DMOD, with a unit (default: 0.66nmi; bare number: m)",
    )
    parser.add_argument(
        "--lookahead",
        default="180s",
        help="lookahead time of the projected HMD (default: 180s; bare number: s)",
    )
    parser.add_argument(
        "--csv",
        metavar="OUT",
        help="write DAIDALUS-style CSV (names row, units row, data) to OUT instead of "
        "printing a table; '-' writes it to stdout",
    )
    parser.add_argument(
        "--plot",
        metavar="FILE",
        help="also draw each traffic aircraft's relative track, quantities and alert level "
        "over time, with the horizontal well-clear violations shaded (PNG, SVG, PDF by suffix)",
    )
    parser.add_argument(
        "--tthr",
        default="35s",
        help="TAUMOD threshold TTHR of the well-clear volumes, for the times to them and "
        "the violations --plot shades (default: 35s, DO-365 Phase I; DTHR is --dmod)",
    )
    parser.add_argument(
        "--alerting-times",
        default="55s,55s,25s",
        metavar="T1,T2,T3",
        help="alerting times of alert levels 1, 2 and 3: a level is raised when its volume "
        "is entered within its time (default: 55s,55s,25s, DO_365B's DWC_Phase_I; bare "
        "numbers: s)",
    )
    parser.add_argument(
        "--m-of-n",
        default="2,4",
        metavar="M,N",
        help="the alert level is the highest that at least M of the pair's last N records "
        "raise (default: 2,4, DAIDALUS's alerting_m and alerting_n; M = 0: no filter)",
    )
    parser.add_argument(
        "--hysteresis-time",
        default="5s",
        metavar="T",
        help="a pair's filter starts afresh after a gap between its records longer than "
        "this (default: 5s, DAIDALUS's hysteresis_time; bare number: s)",
    )
    parser.add_argument(
        "--persistence-time",
        default="4s",
        metavar="T",
        help="an alert does not drop sooner than this after it was raised (default: 4s, "
        "DAIDALUS's persistence_time; bare number: s)",
    )
    parser.set_defaults(func=run)
