"""``uavoid conflicts FILE``: DO-365 conflict quantities of a DAIDALUS encounter file.

Reads a ``.daa`` or ``.xyz`` file (:func:`uavoid.io.daa.read_daa`) and prints,
for each time and traffic aircraft, DAIDALUS's alerter (the file's ``alerter``
column, else 1) and alert level (:func:`uavoid.conflict.do365.alert_levels`),
the times to its alerter's volumes of alert
(:func:`uavoid.conflict.do365.volume_alerts`; those of ``DO_365B_no_SUM.conf``,
or of the DAIDALUS configuration ``--config`` names,
:func:`uavoid.io.daa_config.read_daidalus_config`) and the ten geometric columns of its
alerting output (horizontal and vertical separation, closure rate and miss
distance, TCPA, DCPA, TCOA, TAUMOD), under DAIDALUS's own names, order and units
(s, nmi, ft, knot, fpm) and with its number format (6 decimals, trailing zeros
dropped), so that a CSV written here lines up with DAIDALUS's. TCOA and TAUMOD
cells are empty where DAIDALUS leaves them so: negative or undefined (not
closing, level, inside DMOD). As in DAIDALUS's output, there is one column of
time to a volume for each alert level of the configuration's largest alerter
(three in DO-365's, one in CD3D's, two in TCAS3D's), and the TAUMOD column
only where alerter 1's corrective volume is a WCV one (not CD3D's cylinder or
TCAS3D's table; each CSV row then ends with an empty cell, as DAIDALUS's rows
end with ``", "``). ``--plot`` draws the
horizontal ones and the alert levels (:func:`uavoid.plot.plot_conflicts`).

Quantities on the command line may carry units ("0.66nmi", "180 s"); a bare
number is SI. Each option replaces the configuration's value.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Iterable, Sequence
from dataclasses import astuple
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from uavoid.cli import output_path, write_output
from uavoid.conflict.do365 import (
    DO_365B_NO_SUM,
    MAX_ALERTING_N,
    AlertingLogic,
    DaidalusConfig,
    WcvVolume,
    horizontal_metrics,
    vertical_metrics,
    volume_alerts,
)
from uavoid.conflict.sum import pair_errors
from uavoid.conflict.tcas import TcasVolume
from uavoid.errors import InputError
from uavoid.io.daa import read_daa, uncertainty
from uavoid.io.daa_config import read_daidalus_config
from uavoid.scenario import MAX_LENGTH
from uavoid.units import FPM, FT, KT, NMI, parse_quantity

__all__ = [
    "COLUMNS",
    "columns",
    "conflict_rows",
    "encounter_metrics",
    "encounter_summaries",
    "file_alerters",
    "file_errors",
    "format_number",
    "level_names",
    "record_alerts",
    "register",
    "run",
    "summary_columns",
    "summary_rows",
    "summary_totals",
    "write_csv",
]

_GEOMETRY: tuple[tuple[str, str], ...] = (
    ("Horizontal Separation", "[nmi]"),
    ("Vertical Separation", "[ft]"),
    ("Horizontal Closure Rate", "[knot]"),
    ("Vertical Closure Rate", "[fpm]"),
    ("Projected HMD", "[nmi]"),
    ("Projected VMD", "[ft]"),
    ("Projected TCPA", "[s]"),
    ("Projected DCPA", "[nmi]"),
    ("Projected TCOA", "[s]"),
)


def columns(config: DaidalusConfig = DO_365B_NO_SUM) -> tuple[tuple[str, str], ...]:
    """DAIDALUS's names and units of the columns of its alerting output, in order.

    One time to a volume for each alert level of the largest alerter; the
    TAUMOD column where alerter 1's corrective volume is a WCV one.

    Examples
    --------
    >>> from uavoid.conflict.do365 import Alerter, CylinderVolume, DaidalusConfig
    >>> cd3d = DaidalusConfig("CD3D", (Alerter("CD3D", (CylinderVolume(),), (180.0,)),),
    ...                       corrective_level=1)
    >>> [name for name, _ in columns(cd3d)][4:6], len(columns()), len(columns(cd3d))
    (['Alert Level', 'Time to Volume of Alert(1)'], 18, 15)
    """
    head = (("Time", "[s]"), ("Ownship", ""), ("Traffic", ""), ("Alerter", ""), ("Alert Level", ""))
    levels = tuple(
        (f"Time to Volume of Alert({level})", "[s]") for level in range(1, config.max_levels + 1)
    )
    tail = (("Projected TAUMOD (WCV*)", "[s]"),) if config.has_taumod else ()
    return head + levels + _GEOMETRY + tail


COLUMNS = columns()
"""The columns written for DO_365B_no_SUM (and any configuration of three-level
alerters with a WCV corrective volume): :func:`columns`."""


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
    alerter: np.ndarray  # (k,), 1-based
    to_volume: np.ndarray  # (k, levels), s
    levels: np.ndarray  # (k,)
    config: DaidalusConfig


def _metrics(path: str | Path, config: DaidalusConfig = DO_365B_NO_SUM) -> _Quantities:
    """The file read, its ownship and traffic rows, their relative positions and metrics."""
    return encounter_metrics(read_daa(path), config)


def encounter_metrics(enc: Any, config: DaidalusConfig = DO_365B_NO_SUM) -> _Quantities:
    """:func:`conflict_rows`'s quantities of an encounter read (a DaaEncounter).

    Its fields include ``traffic`` (the rows), ``levels`` (each row's alert
    level) and ``to_volume`` (its times to the volumes), row by row in file order.
    """
    own, traffic, rel_pos, rel_vel = enc.relative()
    dmod, lookahead = _thresholds(config, enc, own)[0], config.lookahead
    m = horizontal_metrics(rel_pos[:, :2], rel_vel[:, :2], dmod=dmod, lookahead=lookahead)
    z = vertical_metrics(rel_pos[:, 2], rel_vel[:, 2], lookahead=lookahead)
    alerter = file_alerters(enc, own, traffic, config)
    alerts, levels = record_alerts(enc, own, traffic, rel_pos, rel_vel, config, alerter=alerter)
    return _Quantities(enc, own, traffic, rel_pos[:, :2], m, z, alerter, alerts, levels, config)


LEVEL_NAMES = ("none", "preventive", "corrective", "warning")
"""DO-365's names of the alert levels 0 to 3."""


def level_names(config: DaidalusConfig) -> tuple[str, ...]:
    """Names of the alert levels 0, 1, ...: DO-365's for alerters of three WCV levels.

    Otherwise ``"none"``, ``"level 1"``, ... (CD3D's one level, TCAS's TA and RA).

    Examples
    --------
    >>> level_names(DO_365B_NO_SUM)
    ('none', 'preventive', 'corrective', 'warning')
    """
    do365 = config.max_levels == 3 and all(
        isinstance(v, WcvVolume) for a in config.alerters for v in a.volumes
    )
    return (
        LEVEL_NAMES if do365 else ("none", *(f"level {i}" for i in range(1, config.max_levels + 1)))
    )


def _thresholds(config: DaidalusConfig, enc: Any, own: np.ndarray) -> tuple[float, float]:
    """DTHR (TAUMOD's DMOD) and TTHR of alerter 1's corrective volume, for TAUMOD and plots.

    A TCAS table's DMOD and TAU at the ownship's first sensitivity level.
    """
    volume = config.corrective_volume
    if isinstance(volume, TcasVolume) and own.size:
        level = int(volume.sensitivity_level(enc.position[own[0], 2])) - 1
        return volume.dmod[level], volume.tau[level]
    return volume.dthr, volume.tthr


def _pair_ids(enc: Any, own: np.ndarray, traffic: np.ndarray) -> np.ndarray:
    """An id of each row's aircraft pair (ownship, traffic aircraft)."""
    return enc.aircraft[own] * len(enc.names) + enc.aircraft[traffic]


def record_alerts(
    enc: Any,
    own: np.ndarray,
    traffic: np.ndarray,
    rel_pos: np.ndarray,
    rel_vel: np.ndarray,
    config: DaidalusConfig = DO_365B_NO_SUM,
    *,
    alerter: Any = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """The times to the volumes of alert (k, levels) and the alert levels of a file's records.

    ``own``, ``traffic``, ``rel_pos`` and ``rel_vel`` are rows of
    :meth:`uavoid.io.daa.DaaEncounter.relative` (a subset of them, in order), each
    pair (ownship, traffic aircraft) filtered on its own records; ``alerter`` is
    each row's (:func:`file_alerters`) or one for all.
    """
    pair = _pair_ids(enc, own, traffic)
    times = enc.time[enc.step[traffic]]
    sum_volumes = any(v.sum for a in config.alerters for v in a.volumes)
    errors = file_errors(enc, own, traffic, rel_pos, config) if sum_volumes else None
    ownship = np.stack([enc.position[own, 2], enc.velocity[own, 2]], axis=-1)  # (for TCAS)
    return volume_alerts(
        rel_pos, rel_vel, times, config, alerter=alerter, errors=errors, ownship=ownship, pair=pair
    )


def file_errors(
    enc: Any, own: np.ndarray, traffic: np.ndarray, rel_pos: np.ndarray, config: DaidalusConfig
) -> np.ndarray | None:
    """Each row's pair errors (k, 4) from the file's uncertainty columns, None without any.

    :func:`uavoid.conflict.sum.pair_errors` of the ownship's and the traffic
    aircraft's standard deviations (:func:`uavoid.io.daa.uncertainty`).
    """
    std_rows = uncertainty(enc)
    if std_rows is None:
        return None
    std = std_rows.tolist()
    range_h = np.hypot(rel_pos[:, 0], rel_pos[:, 1])
    rows = [
        astuple(pair_errors(tuple(std[o]), tuple(std[t]), r, config.sum_parameters))
        for o, t, r in zip(own.tolist(), traffic.tolist(), range_h.tolist(), strict=True)
    ]
    return np.array(rows, dtype=float).reshape(-1, 4)


def file_alerters(
    enc: Any, own: np.ndarray, traffic: np.ndarray, config: DaidalusConfig
) -> np.ndarray:
    """Each row's alerter, as DAIDALUS picks it: the file's ``alerter`` column, else 1.

    The traffic aircraft's, or the ownship's with ``ownship_centric_alerting``; an
    error naming the line for an alerter that the configuration does not have
    (DAIDALUS leaves such traffic out of its output without a word).
    """
    column = enc.extras.get("alerter")
    if column is None:
        return np.ones(traffic.size, dtype=np.int64)
    rows = own if config.ownship_centric else traffic
    value = column[rows]
    bad = np.flatnonzero(~np.isin(value, np.arange(1, len(config.alerters) + 1)))
    if bad.size:
        row = int(rows[bad[0]])
        raise InputError(
            f"expected an alerter of {config.name}, 1 to {len(config.alerters)}",
            field="alerter",
            value=float(column[row]),
            source=enc.source,
            line=int(enc.line[row]),
        )
    return value.astype(np.int64)


def conflict_rows(path: str | Path, config: DaidalusConfig = DO_365B_NO_SUM) -> list[list[str]]:
    """The formatted rows of ``uavoid conflicts`` for one file, in file order.

    Parameters
    ----------
    path : str or Path
        A DAIDALUS ``.daa`` or ``.xyz`` file.
    config : DaidalusConfig
        The alerters, lookahead and alerting logic
        (:func:`uavoid.io.daa_config.read_daidalus_config`); TAUMOD's DMOD is
        :attr:`~uavoid.conflict.do365.DaidalusConfig.dmod`.

    Returns
    -------
    list of list of str
        One row per (time, traffic aircraft), the cells of :func:`columns` of
        ``config``; without its TAUMOD column each row ends with an empty cell
        (DAIDALUS's rows then end with ``", "``).
    """
    return _rows(_metrics(path, config))


def _rows(q: _Quantities) -> list[list[str]]:
    """:func:`conflict_rows` of the file's metrics (:func:`_metrics`)."""
    enc, own, traffic, m, z = q.enc, q.own, q.traffic, q.horizontal, q.vertical
    # DAIDALUS prints no TAUMOD < 0 (nor any without a WCV corrective volume)
    taumod = np.where((m.taumod >= 0.0) & q.config.has_taumod, m.taumod, np.nan)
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
    columns = (times, own_names, traffic_names, q.alerter.tolist(), q.levels.tolist(), numbers)
    return [
        [format_number(t), o, x, str(a), str(level), *(format_number(v) for v in row)]
        for t, o, x, a, level, row in zip(*columns, strict=True)
    ]


def write_csv(
    rows: Iterable[Sequence[str]], out: Any, names: Sequence[tuple[str, str]] = COLUMNS
) -> None:
    """Write rows as DAIDALUS writes its CSV: a names row, a units row, then the data.

    The names row is ``" Time, Ownship, ..."``, the units row ``"[s],,, [nmi], ..."``
    and cells are separated by ``", "``; ``names`` are the columns
    (:func:`columns` of the configuration).
    """
    out.write("".join(f" {name}," for name, _ in names)[:-1] + "\n")
    units = [names[0][1]] + [f" {unit}" if unit else "" for _, unit in names[1:]]
    out.write(",".join(units) + "\n")
    for row in rows:
        out.write(", ".join(row) + "\n")


def _write_table(
    rows: list[list[str]],
    out: Any,
    header: Sequence[tuple[str, str]],
    text_columns: tuple[int, ...] = (1, 2),
) -> None:
    names = [name for name, _ in header]
    units = [unit for _, unit in header]
    rows = [row[: len(names)] for row in rows]  # (without the empty cell of no TAUMOD)
    widths = [
        max(len(names[j]), len(units[j]), *(len(r[j]) for r in rows)) for j in range(len(names))
    ]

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


def _alerting_times(text: str, config: DaidalusConfig) -> tuple[float, ...]:
    counts = sorted({len(a.volumes) for a in config.alerters})
    if len(counts) > 1:
        raise InputError(
            f"the alerters of {config.name} have {counts[0]} to {counts[-1]} alert levels; "
            "their alerting times cannot all be replaced by one list",
            field="--alerting-times",
            value=text,
        )
    parts = text.split(",")
    if len(parts) != counts[0]:
        raise InputError(
            f"expected {counts[0]} time{'s' if counts[0] != 1 else ''} separated by commas, "
            f"one per alert level of "
            f"{config.name}'s alerters",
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


def _config(args: argparse.Namespace) -> DaidalusConfig:
    """The configuration of ``--config`` (default DO_365B_no_SUM's), the options over it."""
    config = DO_365B_NO_SUM if args.config is None else read_daidalus_config(args.config)
    logic = config.logic
    logic = AlertingLogic(
        m_of_n=logic.m_of_n if args.m_of_n is None else _m_of_n(args.m_of_n),
        hysteresis_time=(
            logic.hysteresis_time
            if args.hysteresis_time is None
            else _quantity(args.hysteresis_time, "time", "--hysteresis-time")
        ),
        persistence_time=(
            logic.persistence_time
            if args.persistence_time is None
            else _quantity(args.persistence_time, "time", "--persistence-time")
        ),
    )
    try:
        return config.overridden(
            dthr=None
            if args.dmod is None
            else _quantity(args.dmod, "length", "--dmod", MAX_LENGTH),
            tthr=None if args.tthr is None else _quantity(args.tthr, "time", "--tthr", 1e6),
            alerting_times=None
            if args.alerting_times is None
            else _alerting_times(args.alerting_times, config),
            lookahead=None
            if args.lookahead is None
            else _quantity(args.lookahead, "time", "--lookahead"),
            logic=logic,
        )
    except InputError as exc:
        option = {"dthr": "--dmod", "tthr": "--tthr"}.get(exc.field or "")
        if option is None:
            raise
        raise InputError(exc.message, field=option, value=getattr(args, option[2:])) from None


def summary_columns(config: DaidalusConfig = DO_365B_NO_SUM) -> tuple[tuple[str, str], ...]:
    """Names and units of ``uavoid conflicts --summary``'s columns, in order."""
    alerts = tuple((f"First Alert({level})", "[s]") for level in range(1, config.max_levels + 1))
    return (
        ("File", ""), ("Ownship", ""), ("Traffic", ""), ("Alerter", ""), ("Records", ""),
        ("First Time", "[s]"), ("Last Time", "[s]"), ("Highest Alert Level", ""), *alerts,
        ("First Violation", "[s]"), ("Records in Violation", ""), ("Alert Lead Time", "[s]"),
        ("Least Horizontal Separation", "[nmi]"), ("Time of Least Separation", "[s]"),
        ("Vertical Separation There", "[ft]"),
    )  # fmt: skip


def encounter_summaries(q: _Quantities) -> dict[str, np.ndarray]:
    """The alerting summary of each aircraft pair of an encounter's quantities.

    :func:`uavoid.conflict.summary.pair_summaries` of :func:`encounter_metrics`:
    "in violation" is inside alerter 1's corrective volume (its time to it 0;
    DO-365's well clear in DAIDALUS's DO-365 configurations).
    """
    from uavoid.conflict.summary import pair_summaries

    enc, config = q.enc, q.config
    corrective = q.to_volume[:, config.corrective_level - 1] == 0.0
    return pair_summaries(
        _pair_ids(enc, q.own, q.traffic), enc.time[enc.step[q.traffic]], q.levels, corrective,
        q.horizontal.separation, q.vertical.separation, max_level=config.max_levels,
        corrective_level=config.corrective_level,
    )  # fmt: skip


def summary_rows(path: str | Path, config: DaidalusConfig = DO_365B_NO_SUM) -> list[list[str]]:
    """One formatted row per aircraft pair of a file: its alerting summary.

    From :func:`encounter_summaries`. "First Alert(i)" is the first record at
    level ``i`` or above; "First Violation" the first inside the corrective
    volume, and the alert lead time that less the first corrective alert
    (negative: late). Empty cells: never.
    """
    q = _metrics(path, config)
    return _summary_rows(q, encounter_summaries(q), Path(path).name)


def _summary_rows(q: _Quantities, s: dict[str, np.ndarray], file: str) -> list[list[str]]:
    """:func:`summary_rows` of a file's quantities and summaries."""
    enc, own, traffic = q.enc, q.own, q.traffic
    rows = []
    for i, row in enumerate(s["first_record"].tolist()):
        rows.append(
            [
                file, enc.names[enc.aircraft[own[row]]],
                enc.names[enc.aircraft[traffic[row]]], str(int(q.alerter[row])),
                str(int(s["records"][i])), format_number(s["first_time"][i]),
                format_number(s["last_time"][i]), str(int(s["highest_level"][i])),
                *(format_number(v) for v in s["first_alert"][i].tolist()),
                format_number(s["first_violation"][i]), str(int(s["violation_records"][i])),
                format_number(s["alert_lead_time"][i]),
                format_number(s["least_separation"][i] / NMI),
                format_number(s["least_separation_time"][i]),
                format_number(s["vertical_separation"][i] / FT),
            ]
        )  # fmt: skip
    return rows


def summary_totals(summaries: list[dict[str, np.ndarray]]) -> str:
    """One line over the pairs of :func:`encounter_summaries` (of one or more files).

    :func:`uavoid.conflict.summary.alerting_totals`, in words.

    Examples
    --------
    >>> nan = float("nan")
    >>> s = {"first_violation": np.array([165.0, 60.0, 70.0, nan]),
    ...      "alert_lead_time": np.array([53.0, -2.0, nan, nan])}
    >>> print(summary_totals([s]))
    4 pairs, 3 in violation: alerted before 1 (lead median 53 s, least 53 s), late 1, missed 1
    """
    from uavoid.conflict.summary import alerting_totals

    t = alerting_totals(summaries)
    text = f"{t['pairs']} pair{'s' if t['pairs'] != 1 else ''}, {t['in_violation']} in violation"
    if t["in_violation"]:
        lead = ""
        if t["before"]:
            lead = f" (lead median {t['lead_median']:.0f} s, least {t['lead_least']:.0f} s)"
        text += f": alerted before {t['before']}{lead}, late {t['late']}, missed {t['missed']}"
    return text


def run(args: argparse.Namespace) -> int:
    """Run ``uavoid conflicts``; returns the exit status."""
    config = _config(args)
    files = list(args.file)
    if len(files) > 1 and not args.summary:
        raise InputError("several files are summarised only: add --summary", field="file",
                         value=" ".join(files))  # fmt: skip
    if args.plot and args.summary:
        raise InputError("draws one file's records, not a summary", field="--plot",
                         value=args.plot)  # fmt: skip
    if args.plot:  # (checked before the file is read)
        from uavoid.plot import figure_path

        output_path(str(figure_path(args.plot, "--plot")), "--plot")
    summaries = []
    if args.summary:
        rows = []
        for path in files:
            q = _metrics(path, config)
            summaries.append(encounter_summaries(q))
            rows += _summary_rows(q, summaries[-1], Path(path).name)
        header = summary_columns(config)
    else:
        metrics = _metrics(files[0], config)
        rows = _rows(metrics)
        if args.plot:
            _plot(metrics, files[0], config, args.plot)
        header = columns(config)
    if args.csv is None:  # (names left-aligned, numbers right-aligned)
        _write_table(rows, sys.stdout, header, (0, 1, 2) if args.summary else (1, 2))
        if args.summary:
            print(summary_totals(summaries))
    elif args.csv == "-":
        write_csv(rows, sys.stdout, header)
    else:

        def to_file(path: Path) -> None:
            with open(path, "w", encoding="utf-8", newline="\n") as out:
                write_csv(rows, out, header)

        write_output(args.csv, "--csv", to_file)
        print(f"wrote {len(rows)} rows to {args.csv}")
    return 0


def _plot(q: _Quantities, path: str, config: DaidalusConfig, out: str) -> None:
    from uavoid.plot import plot_conflicts, save_figure

    enc, traffic = q.enc, q.traffic
    dthr, tthr = _thresholds(config, enc, q.own)
    fig = plot_conflicts(
        enc.time[enc.step[traffic]], enc.aircraft[traffic], q.rel_pos, q.horizontal,
        names=enc.names, dthr=dthr, tthr=tthr, alert_levels=q.levels,
        level_names=level_names(config),
        title=f"{Path(path).name}: DO-365 horizontal quantities and DAIDALUS alert levels "
        f"({config.name})",
    )  # fmt: skip
    save_figure(fig, out)


def register(subparsers: Any) -> None:
    """Add the ``conflicts`` sub-command to the ``uavoid`` parser."""
    parser = subparsers.add_parser(
        "conflicts",
        help="DO-365 conflict quantities of a DAIDALUS .daa/.xyz file",
        description=(
            "For each time and traffic aircraft of a DAIDALUS .daa or .xyz encounter file, "
            "print DAIDALUS's alerter and alert level (alerting times, then M of N, "
            "hysteresis and persistence), the time to each volume of alert of its alerter, "
            "the horizontal and vertical separation and closure rate (relative speeds, as "
            "DAIDALUS), projected HMD, VMD, TCPA, DCPA, TCOA and TAUMOD under DAIDALUS's "
            "column names and units. The alerters and alerting logic are DAIDALUS's "
            "DO_365B_no_SUM configuration's, or those of --config; each option below "
            "replaces the configuration's value. With --summary, one row per file and "
            "aircraft pair instead, and a line over them all."
        ),
    )
    parser.add_argument(
        "file",
        nargs="+",
        help="a DAIDALUS .daa (lat/lon) or .xyz (sx/sy/sz) file (several, with --summary)",
    )
    parser.add_argument(
        "--summary",
        action="store_true",
        help="instead of each record, one row per file and aircraft pair: records, highest "
        "alert level, first record at each level, first in the corrective volume (loss of "
        "well clear) and records in it, the alert lead time, least horizontal separation",
    )
    parser.add_argument(
        "--config",
        metavar="CONF",
        help="a DAIDALUS configuration (.conf) whose alerters (WCV_TAUMOD volumes, "
        "WCV_TAUMOD_SUM's, widened by the file's stated sensor uncertainty, CD3D "
        "cylinders or TCAS3D's TCAS II tables), lookahead and alerting logic to apply "
        "(default: DO_365B_no_SUM's, built in)",
    )
    parser.add_argument(
        "--dmod",
        help="distance threshold DTHR of every volume (a cylinder's D) and DMOD of "
        "TAUMOD, with a unit (default: the configuration's, 0.66nmi for DWC_Phase_I; "
        "bare number: m)",
    )
    parser.add_argument(
        "--lookahead",
        help="lookahead time of the volumes and the projected HMD (default: the "
        "configuration's, 180s; bare number: s)",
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
        help="TAUMOD threshold TTHR of every WCV volume, for the times to them and the "
        "violations --plot shades (default: the configuration's, 35s for DWC_Phase_I; "
        "bare number: s)",
    )
    parser.add_argument(
        "--alerting-times",
        metavar="T1,T2,...",
        help="alerting times of alert levels 1, 2, ... of every alerter (three in "
        "DO-365's): a level is raised "
        "when its volume is entered within its time (default: the configuration's, "
        "55s,55s,25s for DWC_Phase_I; bare numbers: s)",
    )
    parser.add_argument(
        "--m-of-n",
        metavar="M,N",
        help="the alert level is the highest that at least M of the pair's last N records "
        "raise (default: the configuration's alerting_m and alerting_n, 2,4; M = 0: no "
        "filter)",
    )
    parser.add_argument(
        "--hysteresis-time",
        metavar="T",
        help="a pair's filter starts afresh after a gap between its records longer than "
        "this (default: the configuration's hysteresis_time, 5s; bare number: s)",
    )
    parser.add_argument(
        "--persistence-time",
        metavar="T",
        help="an alert does not drop sooner than this after it was raised (default: the "
        "configuration's persistence_time, 4s; bare number: s)",
    )
    parser.set_defaults(func=run)
