"""Reader of DAIDALUS encounter files (``.daa`` geodetic, ``.xyz`` Cartesian).

The format (see ``../shared/daidalus/README.md``):

- Values are separated by commas and/or white space. Blank lines and lines
  whose first non-blank character is ``#`` are ignored. ``key = value [unit]``
  parameter lines may come before the header; they are kept as text in
  :attr:`DaaEncounter.parameters` and not applied.
- The header names the columns (case-insensitive): the aircraft name (``name``,
  ``aircraft``, ``id``); position as ``lat``, ``lon``, ``alt`` (geodetic) or
  ``sx``, ``sy``, ``sz`` (east, north, up); horizontal velocity as ``vx``, ``vy``
  (east, north) or ``trk``, ``gs`` (course clockwise from north, ground speed);
  vertical speed ``vz`` or ``vs``; an optional time column. Other columns
  (``heading``, ``airspeed``, ``alerter``, ``*_std``...) are kept in
  :attr:`DaaEncounter.extras`.
- An optional units row follows the header (``[deg]``, ``[nmi]``, ``unitless``,
  ``[none]``...). Defaults: nmi for sx/sy, ft for alt/sz, deg for lat/lon/trk,
  knot for gs/vx/vy, fpm for vs/vz, s for time.
- One aircraft state per row; the rows of one time form a step and the first
  of them is the ownship. A name ``"`` repeats the previous row's name.
  Without a time column the file holds one step at t = 0.

Velocities are ground-referenced (``trk``/``gs`` or ``vx``/``vy``); the
``heading``/``airspeed`` columns of files generated with wind describe the air
velocity and are only kept as extras. Wind is not applied: the geometry of a
conflict depends on ground velocities only.

Projection of ``.daa`` files (what DAIDALUS does; it reproduces every printed
digit of its gold output for ``H1.daa``): at each step, latitude and longitude
are projected onto the plane tangent to a sphere of radius
:data:`EARTH_RADIUS` = 1852 * 60 * 180 / pi m (one nautical mile per
arc-minute) at the ownship, orthographically::

    east  = R cos(lat) sin(lon - lon0)
    north = R (sin(lat) cos(lat0) - cos(lat) sin(lat0) cos(lon - lon0))

The altitude is the "up" coordinate unchanged. The projected velocity is a
forward difference over :data:`VELOCITY_STEP` = 10 s: the aircraft is moved
``gs * 10 s`` along the great circle leaving its position on course ``trk``
(``trk = atan2(vx, vy)``, ``gs = |(vx, vy)|`` when the file gives vx/vy), both
ends are projected, and their difference is divided by 10 s. Central
differences, other steps or the unprojected velocity differ from the gold
file in the 6th-7th significant digit for an intruder 44 nmi away.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.errors import DaaFormatError, InputError, UnitError
from uavoid.scenario import MAX_LENGTH, MAX_SPEED
from uavoid.units import DIMENSIONS, FPM, FT, KT, NMI, unit_factor

__all__ = [
    "DAA_SUFFIXES",
    "EARTH_RADIUS",
    "UNCERTAINTY_COLUMNS",
    "VELOCITY_STEP",
    "DaaEncounter",
    "advance_projected",
    "format_xyz",
    "is_daa_file",
    "parse_daa",
    "project_orthographic",
    "read_daa",
    "uncertainty",
]

EARTH_RADIUS = 1852.0 * 60.0 * 180.0 / math.pi
"""Radius of DAIDALUS's spherical earth, m: one nautical mile per arc-minute."""
VELOCITY_STEP = 10.0
"""Time step of DAIDALUS's projected-velocity difference, s."""
DAA_SUFFIXES = (".daa", ".xyz")
"""File suffixes read as DAIDALUS encounter files where a scenario is asked for."""
UNCERTAINTY_COLUMNS = (
    "s_EW_std", "s_NS_std", "s_EN_std", "sz_std", "v_EW_std", "v_NS_std", "v_EN_std", "vz_std",
)  # fmt: skip
"""DAIDALUS's columns of an aircraft's sensor uncertainty, in its ``SUMData``'s order."""


def is_daa_file(path: str | Path) -> bool:
    """Whether ``path`` names a DAIDALUS encounter file (by its suffix, :data:`DAA_SUFFIXES`).

    Examples
    --------
    >>> is_daa_file("H1.DAA"), is_daa_file("H0_0_120.xyz"), is_daa_file("case.toml")
    (True, True, False)
    """
    return Path(path).suffix.lower() in DAA_SUFFIXES


# canonical column -> accepted header spellings (lower case)
_ALIASES: dict[str, tuple[str, ...]] = {
    "name": ("name", "aircraft", "id"),
    "lat": ("lat", "latitude"),
    "lon": ("lon", "long", "longitude"),
    "alt": ("alt", "altitude"),
    "sx": ("sx",),
    "sy": ("sy",),
    "sz": ("sz",),
    "trk": ("trk", "track"),
    "gs": ("gs", "groundspeed"),
    "vs": ("vs", "hdot"),
    "vx": ("vx",),
    "vy": ("vy",),
    "vz": ("vz",),
    "time": ("time", "tm", "st", "clock"),
}
_CANONICAL = {alias: key for key, names in _ALIASES.items() for alias in names}
# canonical column -> (dimension, default unit)
_KIND: dict[str, tuple[str, str]] = {
    "lat": ("angle", "deg"),
    "lon": ("angle", "deg"),
    "alt": ("length", "ft"),
    "sx": ("length", "nmi"),
    "sy": ("length", "nmi"),
    "sz": ("length", "ft"),
    "trk": ("angle", "deg"),
    "gs": ("speed", "knot"),
    "vs": ("speed", "fpm"),
    "vx": ("speed", "knot"),
    "vy": ("speed", "knot"),
    "vz": ("speed", "fpm"),
    "time": ("time", "s"),
}
_NO_UNIT = ("unitless", "none", "[none]", "[unitless]", "[]", "-", "[-]")
_SPLIT = re.compile(r"[\s,]+")
_UNIT_TOKEN = re.compile(r"\[[^\]]*\]|[^\s,\[\]]+")
_PARAM = re.compile(r"^\s*([^=\s][^=]*?)\s*=\s*(.*?)\s*$")


@dataclass(frozen=True)
class DaaEncounter:
    """A recorded encounter: aircraft states at a sequence of times (struct of arrays).

    ``n`` rows (one aircraft state each), ``m`` steps (times). Positions and
    velocities are east, north, up in m and m/s; for ``.daa`` files in the
    tangent plane of the ownship of the row's step (so the ownship sits at
    east = north = 0), for ``.xyz`` files as written.

    Attributes
    ----------
    source : str or None
        The file read, if any.
    geodetic : bool
        True for lat/lon files (``.daa``), False for sx/sy/sz files (``.xyz``).
    names : tuple of str
        Aircraft names in order of first appearance.
    time : ndarray, shape (m,)
        Time of each step, s, strictly increasing.
    ownship : ndarray of int, shape (m,)
        Row index of the ownship at each step (the step's first row).
    step : ndarray of int, shape (n,)
        Step index of each row.
    aircraft : ndarray of int, shape (n,)
        Index into ``names`` of each row.
    position : ndarray, shape (n, 3)
        East, north, up, m.
    velocity : ndarray, shape (n, 3)
        East, north, up, m/s (projected, for ``.daa``).
    local_velocity : ndarray, shape (n, 3)
        The velocity as written (east, north, up at the aircraft), m/s.
    latitude, longitude : ndarray, shape (n,), or None
        Geodetic position, rad (``.daa`` only).
    line : ndarray of int, shape (n,)
        1-based line number of each row in the source.
    extras : mapping of str to ndarray, shape (n,)
        Other numeric columns by header name, SI when their unit has a
        dimension, as written otherwise.
    units : mapping of str to str
        The units row as written, by header name (empty without one).
    parameters : mapping of str to str
        ``key = value [unit]`` lines, the right-hand side as written.
    """

    source: str | None
    geodetic: bool
    names: tuple[str, ...]
    time: NDArray[np.float64]
    ownship: NDArray[np.intp]
    step: NDArray[np.intp]
    aircraft: NDArray[np.intp]
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    local_velocity: NDArray[np.float64]
    latitude: NDArray[np.float64] | None
    longitude: NDArray[np.float64] | None
    line: NDArray[np.intp]
    extras: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    units: Mapping[str, str] = field(default_factory=dict)
    parameters: Mapping[str, str] = field(default_factory=dict)

    @property
    def n_rows(self) -> int:
        """Number of aircraft states."""
        return int(self.step.shape[0])

    @property
    def n_steps(self) -> int:
        """Number of times."""
        return int(self.time.shape[0])

    def traffic_rows(self) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """Every (ownship row, traffic row) pair, in file order.

        Returns
        -------
        own, traffic : ndarray of int, shape (k,)
            Row indices; ``own[i]`` is the ownship row of ``traffic[i]``'s step.
        """
        rows = np.arange(self.n_rows)
        traffic = rows[rows != self.ownship[self.step]]
        return self.ownship[self.step[traffic]], traffic

    def relative(self) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray, NDArray]:
        """Traffic relative to the ownship at every step.

        Returns
        -------
        own, traffic : ndarray of int, shape (k,)
            Row indices, as :meth:`traffic_rows`.
        rel_pos, rel_vel : ndarray, shape (k, 3)
            ``traffic - ownship`` position (m) and velocity (m/s), east, north, up.
        """
        own, traffic = self.traffic_rows()
        rel_pos = self.position[traffic] - self.position[own]
        rel_vel = self.velocity[traffic] - self.velocity[own]
        return own, traffic, rel_pos, rel_vel


def project_orthographic(
    lat: NDArray, lon: NDArray, lat0: NDArray, lon0: NDArray, radius: float = EARTH_RADIUS
) -> tuple[NDArray, NDArray]:
    """Orthographic projection onto the plane tangent to a sphere at ``(lat0, lon0)``.

    Parameters
    ----------
    lat, lon : ndarray
        Points, rad.
    lat0, lon0 : ndarray
        Tangent points, rad, broadcast against the points.
    radius : float
        Sphere radius, m.

    Returns
    -------
    east, north : ndarray
        Coordinates in the tangent plane, m.

    Examples
    --------
    One degree (60 nmi of arc) north of the tangent point:

    >>> e, n = project_orthographic(np.radians(1.0), 0.0, 0.0, 0.0)
    >>> round(float(e), 9), round(float(n), 3)
    (0.0, 111114.359)
    """
    dlon = lon - lon0
    cos_lat = np.cos(lat)
    east = radius * cos_lat * np.sin(dlon)
    north = radius * (np.sin(lat) * np.cos(lat0) - cos_lat * np.sin(lat0) * np.cos(dlon))
    return east, north


def _great_circle_destination(
    lat: NDArray, lon: NDArray, course: NDArray, distance: NDArray, radius: float = EARTH_RADIUS
) -> tuple[NDArray, NDArray]:
    """End of a great-circle path of ``distance`` m leaving ``(lat, lon)`` on ``course`` (rad)."""
    delta = distance / radius
    sin_lat, cos_lat = np.sin(lat), np.cos(lat)
    sin_d, cos_d = np.sin(delta), np.cos(delta)
    lat2 = np.arcsin(np.clip(sin_lat * cos_d + cos_lat * sin_d * np.cos(course), -1.0, 1.0))
    lon2 = lon + np.arctan2(np.sin(course) * sin_d * cos_lat, cos_d - sin_lat * np.sin(lat2))
    return lat2, lon2


def advance_projected(
    lat: NDArray, lon: NDArray, course: NDArray, distance: NDArray, lat0: NDArray, lon0: NDArray
) -> tuple[NDArray, NDArray]:
    """The end of a great-circle path, projected (east, north, m).

    The path is ``distance`` m long, leaving ``(lat, lon)`` (rad) on ``course``
    (rad, clockwise from north); its end is projected onto the plane tangent at
    ``(lat0, lon0)`` (:func:`project_orthographic`). DAIDALUS's projected
    velocity is this end, ``gs *`` :data:`VELOCITY_STEP` out, less the
    projected start, over :data:`VELOCITY_STEP`.
    """
    lat2, lon2 = _great_circle_destination(lat, lon, course, distance)
    return project_orthographic(lat2, lon2, lat0, lon0)


def read_daa(path: str | Path) -> DaaEncounter:
    """Read a DAIDALUS ``.daa`` or ``.xyz`` file.

    The kind of file is told by its columns (lat/lon or sx/sy), not by its name.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    DaaEncounter

    Raises
    ------
    DaaFormatError
        If the file cannot be read or is not a valid encounter file; the message
        names the file, the line, the column and the value.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        reason = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
        raise DaaFormatError(f"cannot read the file: {reason}", source=source) from None
    return parse_daa(text, source=source)


def format_xyz(
    names: Sequence[str],
    times: ArrayLike,
    position: ArrayLike,
    velocity: ArrayLike,
    extras: Mapping[str, tuple[ArrayLike, str]] | None = None,
) -> str:
    """States of aircraft as the text of a DAIDALUS ``.xyz`` encounter file.

    One row per time and aircraft, the first aircraft the ownship, in
    DAIDALUS's columns ``NAME sx sy sz vx vy vz time`` and its default units
    (nmi, ft, knot, fpm, s; east, north, up), then any ``extras``.
    :func:`read_daa` (and DAIDALUS) read it back to about a millimetre and a
    thousandth of a knot.

    Parameters
    ----------
    names : sequence of str
        The aircraft, ownship first; no white space, commas or quotes.
    times : array_like, shape (m,)
        s, finite and increasing.
    position, velocity : array_like, shape (m, len(names), 3)
        East, north, up, m and m/s, finite.
    extras : mapping of str to (array_like, str), optional
        More columns, each ``name: (values, unit)``, values of shape
        ``(m, len(names))`` in that unit (``"m"``, ``"m/s"``, ``"none"``...),
        finite: DAIDALUS's ``alerter``, its sensor uncertainties ``s_EW_std``...

    Returns
    -------
    str

    Examples
    --------
    >>> text = format_xyz(["own", "intruder"], [0.0], [[[0, 0, 0], [1852, 0, 0]]],
    ...                   [[[100, 0, 0], [-100, 0, 0]]])
    >>> print(text.splitlines()[2])
    own 0.000000000 0.000000000 0.0000 194.384449 0.000000 0.0000 0.000000
    >>> enc = parse_daa(text)
    >>> enc.position[1].round(3).tolist(), enc.velocity[1].round(3).tolist()
    ([1852.0, 0.0, 0.0], [-100.0, 0.0, 0.0])
    """
    names = list(names)
    t = np.asarray(times, dtype=float)
    p = np.asarray(position, dtype=float)
    v = np.asarray(velocity, dtype=float)
    bad = [n for n in names if not isinstance(n, str) or not n or re.search(r'[\s,"]', n)]
    if bad or len(set(names)) != len(names) or not names:
        raise InputError(
            "expected distinct names without white space, commas or quotes",
            field="names",
            value=bad[0] if bad else names,
        )
    if t.ndim != 1 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0.0):
        raise InputError("expected finite, increasing times", field="times")
    for field_name, arr in (("position", p), ("velocity", v)):
        if arr.shape != (t.size, len(names), 3) or not np.all(np.isfinite(arr)):
            raise InputError(
                f"expected finite values of shape ({t.size}, {len(names)}, 3)", field=field_name
            )
    more = []
    for column, (values, unit) in (extras or {}).items():
        arr = np.asarray(values, dtype=float)
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", column) or column.lower() in _XYZ_NAMES:
            raise InputError("expected a new column name", field="extras", value=column)
        if arr.shape != (t.size, len(names)) or not np.all(np.isfinite(arr)):
            raise InputError(f"expected finite values of shape ({t.size}, {len(names)})",
                             field=column)  # fmt: skip
        if not re.fullmatch(r"[A-Za-z0-9/^_*.]+", unit):
            raise InputError("expected a unit", field=column, value=unit)
        more.append((column, arr + 0.0, unit))
    header = " ".join(["NAME sx sy sz vx vy vz time", *(c for c, _, _ in more)])
    units = " ".join(["[none] [nmi] [nmi] [ft] [knot] [knot] [fpm] [s]",
                      *(f"[{u}]" for *_, u in more)])  # fmt: skip
    lines = [header, units]
    scaled_p = p / np.array([NMI, NMI, FT]) + 0.0  # (+ 0.0: no "-0.0")
    scaled_v = v / np.array([KT, KT, FPM]) + 0.0
    for k, time in enumerate(t.tolist()):
        for a, name in enumerate(names):
            (x, y, z), (vx, vy, vz) = scaled_p[k, a].tolist(), scaled_v[k, a].tolist()
            cells = "".join(f" {arr[k, a]:.12g}" for _, arr, _ in more)
            lines.append(
                f"{name} {x:.9f} {y:.9f} {z:.4f} {vx:.6f} {vy:.6f} {vz:.4f} {time:.6f}{cells}"
            )
    return "\n".join(lines) + "\n"


_XYZ_NAMES = ("name", "sx", "sy", "sz", "vx", "vy", "vz", "time")


def _unit_of(
    column: str, key: str | None, unit: str | None, source: str | None, line: int | None
) -> tuple[float, str]:
    """``(factor to SI, unit text)`` of one column."""
    if key is not None and key in _KIND:
        kind, default = _KIND[key]
        text = default if unit is None or unit.lower() in _NO_UNIT else unit
        try:
            return unit_factor(text, kind), text
        except UnitError as err:
            raise DaaFormatError(
                err.message, field=column, value=unit, source=source, line=line
            ) from None
    if unit is None or unit.lower() in _NO_UNIT:
        return 1.0, unit or ""
    for kind in DIMENSIONS:  # an extra column: any known dimension is converted to SI
        try:
            return unit_factor(unit, kind), unit
        except UnitError:
            continue
    raise DaaFormatError(
        f"unknown unit {unit!r}", field=column, value=unit, source=source, line=line
    )


def _fields(line: str) -> list[str]:
    return [f for f in _SPLIT.split(line.strip().strip(",")) if f]


def parse_daa(text: str, *, source: str | None = None) -> DaaEncounter:
    """Parse the text of a DAIDALUS ``.daa`` or ``.xyz`` file.

    Parameters
    ----------
    text : str
        The file's contents.
    source : str, optional
        Where the text came from, for error messages.

    Returns
    -------
    DaaEncounter

    Raises
    ------
    DaaFormatError
        For a malformed line, a missing or repeated column, an unknown unit, a
        value that is not a finite number, a negative ground speed, a latitude
        beyond +-90 deg, a coordinate or altitude beyond
        :data:`~uavoid.scenario.MAX_LENGTH` or a velocity beyond
        :data:`~uavoid.scenario.MAX_SPEED`, times going backwards, an aircraft
        twice in one step, or a file without data.

    Examples
    --------
    >>> enc = parse_daa('''NAME sx sy sz vx vy vz time
    ... [none] [m] [m] [m] [m/s] [m/s] [m/s] [s]
    ... own 0 0 100 10 0 0 0
    ... intruder 1000 0 100 -10 0 0 0
    ... ''')
    >>> enc.names, enc.n_steps, enc.position[1].tolist(), enc.velocity[1].tolist()
    (('own', 'intruder'), 1, [1000.0, 0.0, 100.0], [-10.0, 0.0, 0.0])
    """

    def error(
        message: str, *, line: int | None, column: str | None = None, value: object = None
    ) -> DaaFormatError:
        if value is None:
            return DaaFormatError(message, field=column, source=source, line=line)
        return DaaFormatError(message, field=column, value=value, source=source, line=line)

    parameters: dict[str, str] = {}
    header: list[str] | None = None
    header_line = 0
    units_row: list[str] | None = None
    units_line: int | None = None
    rows: list[list[str]] = []
    row_lines: list[int] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if header is None:
            match = _PARAM.match(stripped)
            if "=" in stripped:
                if match is None:
                    raise error("malformed parameter line (expected key = value)", line=lineno)
                parameters[match.group(1)] = match.group(2)
                continue
            header, header_line = _fields(stripped), lineno
            continue
        fields = _fields(stripped)
        if units_row is None and not rows and "[" in stripped:
            fields = _UNIT_TOKEN.findall(stripped)  # "[nmi / s]" is one unit
            units_row, units_line = fields, lineno
            if len(fields) != len(header):
                raise error(
                    f"units row has {len(fields)} entries for {len(header)} columns",
                    line=lineno,
                )
            for column, unit in zip(header, fields, strict=True):
                if (
                    not (unit.startswith("[") and unit.endswith("]"))
                    and unit.lower() not in _NO_UNIT
                ):
                    raise error(
                        "expected a unit in brackets", line=lineno, column=column, value=unit
                    )
            continue
        if len(fields) != len(header):
            raise error(
                f"expected {len(header)} values, got {len(fields)}", line=lineno, value=stripped
            )
        rows.append(fields)
        row_lines.append(lineno)

    if header is None:
        raise error("no header line (NAME lat lon alt ... or NAME sx sy sz ...)", line=None)
    # map the header to canonical columns
    index: dict[str, int] = {}
    extra_cols: list[int] = []
    for i, column in enumerate(header):
        key = _CANONICAL.get(column.lower())
        if key is None:
            extra_cols.append(i)
            continue
        if key in index:
            raise error("column given twice", line=header_line, column=column)
        index[key] = i
    geodetic = "lat" in index or "lon" in index
    cartesian = "sx" in index or "sy" in index
    if geodetic and cartesian:
        raise error("both lat/lon and sx/sy columns", line=header_line)
    required = ["name"]
    required += ["lat", "lon", "alt"] if geodetic else ["sx", "sy", "sz"]
    if "vx" in index or "vy" in index:
        required += ["vx", "vy"]
    else:
        required += ["trk", "gs"]
    missing = [key for key in required if key not in index]
    if not ("vz" in index or "vs" in index):
        missing.append("vs")
    if missing:
        names = ", ".join(_ALIASES[key][0] for key in missing)
        raise error(f"missing required column(s): {names}", line=header_line, column=missing[0])
    if "vz" in index and "vs" in index:
        raise error("both vs and vz columns", line=header_line, column=header[index["vz"]])
    if not rows:
        raise error("no aircraft states after the header", line=header_line)

    # units
    unit_text: dict[str, str] = {}
    factors: dict[int, float] = {}
    for i, column in enumerate(header):
        key = _CANONICAL.get(column.lower())
        given = units_row[i] if units_row is not None else None
        if given is not None:
            unit_text[column] = given
        if key == "name":
            continue
        factors[i], _ = _unit_of(column, key, given, source, units_line)

    # numbers: one vectorised conversion, a row-by-row pass only to locate an error
    numeric = [i for i in range(len(header)) if i != index["name"]]
    values: NDArray
    try:
        values = np.array([[row[i] for i in numeric] for row in rows], dtype=float)
        valid = bool(np.isfinite(values).all())
    except ValueError:
        valid = False
    if not valid:
        values = np.empty((len(rows), len(numeric)))
        for r, (row, lineno) in enumerate(zip(rows, row_lines, strict=True)):
            for j, i in enumerate(numeric):
                try:
                    values[r, j] = float(row[i])
                except ValueError:
                    raise error(
                        "not a number", line=lineno, column=header[i], value=row[i]
                    ) from None
                if not math.isfinite(values[r, j]):
                    raise error("must be finite", line=lineno, column=header[i], value=row[i])
    column_of = {col: j for j, col in enumerate(numeric)}

    def col(key: str) -> NDArray:
        i = index[key]
        return values[:, column_of[i]] * factors[i]

    # names, with '"' repeating the previous row's name
    names_list: list[str] = []
    name_index: dict[str, int] = {}
    aircraft = np.empty(len(rows), dtype=np.intp)
    previous: str | None = None
    for r, row in enumerate(rows):
        name = row[index["name"]]
        if name == '"':
            if previous is None:
                raise error(
                    'the first row cannot repeat a name with "',
                    line=row_lines[r],
                    column=header[index["name"]],
                    value=name,
                )
            name = previous
        previous = name
        if name not in name_index:
            name_index[name] = len(names_list)
            names_list.append(name)
        aircraft[r] = name_index[name]

    # times increase per aircraft (strictly: one state per aircraft and time)
    row_time = col("time") if "time" in index else np.zeros(len(rows))
    by_aircraft = np.lexsort((np.arange(len(rows)), aircraft))
    same = aircraft[by_aircraft[1:]] == aircraft[by_aircraft[:-1]]
    dt = row_time[by_aircraft[1:]] - row_time[by_aircraft[:-1]]
    offending = by_aircraft[1:][same & (dt <= 0.0)]
    if offending.size:
        r = int(offending.min())
        name = names_list[aircraft[r]]
        earlier = by_aircraft[np.flatnonzero(by_aircraft == r)[0] - 1]
        if row_time[r] == row_time[earlier]:
            raise error(
                f"aircraft listed twice at the same time (line {row_lines[earlier]})",
                line=row_lines[r],
                column=header[index["name"]],
                value=name,
            )
        raise error(
            f"time goes backwards for {name!r} (line {row_lines[earlier]}: "
            f"{rows[earlier][index['time']]})",
            line=row_lines[r],
            column=header[index["time"]],
            value=rows[r][index["time"]],
        )
    # steps: rows in time order (file order within a time); the first of each is the ownship
    perm = np.argsort(row_time, kind="stable")
    if np.any(perm != np.arange(len(rows))):
        values, aircraft, row_time = values[perm], aircraft[perm], row_time[perm]
        rows = [rows[i] for i in perm]
        row_lines = [row_lines[i] for i in perm]
    new_step = np.concatenate([[True], np.diff(row_time) > 0.0])
    step = np.cumsum(new_step) - 1
    ownship = np.flatnonzero(new_step).astype(np.intp)
    time = row_time[ownship]

    # (far beyond any aircraft, and far below where a square overflows: uavoid.scenario)
    for keys, top, unit in (
        (("sx", "sy", "sz", "alt"), MAX_LENGTH, "m"),
        (("vx", "vy", "vz", "gs", "vs"), MAX_SPEED, "m/s"),
    ):
        for key in keys:
            if key not in index:
                continue
            over = np.flatnonzero(np.abs(col(key)) > top)
            if over.size:
                r = int(over[0])
                raise error(
                    f"beyond {top:.0e} {unit}",
                    line=row_lines[r],
                    column=header[index[key]],
                    value=rows[r][index[key]],
                )

    # horizontal velocity as course and ground speed
    if "vx" in index:
        ve, vn = col("vx"), col("vy")
        course = np.arctan2(ve, vn)
        speed = np.sqrt(ve * ve + vn * vn)
    else:
        course, speed = col("trk"), col("gs")
        negative = np.flatnonzero(speed < 0.0)
        if negative.size:
            r = int(negative[0])
            raise error(
                "ground speed must be >= 0",
                line=row_lines[r],
                column=header[index["gs"]],
                value=rows[r][index["gs"]],
            )
        ve, vn = speed * np.sin(course), speed * np.cos(course)
    vup = col("vz") if "vz" in index else col("vs")
    local_velocity = np.stack([ve, vn, vup], axis=-1)

    latitude: NDArray | None = None
    longitude: NDArray | None = None
    if geodetic:
        lat, lon, up = col("lat"), col("lon"), col("alt")
        beyond = np.flatnonzero(np.abs(lat) > 0.5 * math.pi)
        if beyond.size:
            r = int(beyond[0])
            raise error(
                "latitude beyond +-90 deg",
                line=row_lines[r],
                column=header[index["lat"]],
                value=rows[r][index["lat"]],
            )
        lat0, lon0 = lat[ownship][step], lon[ownship][step]
        east, north = project_orthographic(lat, lon, lat0, lon0)
        east2, north2 = advance_projected(lat, lon, course, speed * VELOCITY_STEP, lat0, lon0)
        position = np.stack([east, north, up], axis=-1)
        velocity = np.stack(
            [(east2 - east) / VELOCITY_STEP, (north2 - north) / VELOCITY_STEP, vup], axis=-1
        )
        latitude, longitude = lat, lon
    else:
        position = np.stack([col("sx"), col("sy"), col("sz")], axis=-1)
        velocity = local_velocity.copy()

    extras = {header[i]: values[:, column_of[i]] * factors[i] for i in extra_cols}
    return DaaEncounter(
        source=source,
        geodetic=geodetic,
        names=tuple(names_list),
        time=time,
        ownship=ownship,
        step=step.astype(np.intp),
        aircraft=aircraft,
        position=position,
        velocity=velocity,
        local_velocity=local_velocity,
        latitude=latitude,
        longitude=longitude,
        line=np.asarray(row_lines, dtype=np.intp),
        extras=extras,
        units=unit_text,
        parameters=parameters,
    )


def uncertainty(enc: DaaEncounter) -> NDArray | None:
    """Every row's sensor uncertainty (n, 8), SI, in :data:`UNCERTAINTY_COLUMNS` order.

    The columns are matched in any case; one the file lacks is 0; None when it
    has none of them. The ``*_EN_std`` are DAIDALUS's signed square roots of the
    east-north covariance and may be negative; the others are standard deviations.

    Raises
    ------
    DaaFormatError
        Naming the column and the line, for a value that is not finite, a
        standard deviation below 0, or one beyond :data:`uavoid.scenario.MAX_LENGTH`
        m (:data:`uavoid.scenario.MAX_SPEED` m/s for a velocity's).
    """
    by_name = {key.lower(): key for key in enc.extras}
    if not any(name.lower() in by_name for name in UNCERTAINTY_COLUMNS):
        return None
    columns = []
    for name in UNCERTAINTY_COLUMNS:
        key = by_name.get(name.lower())
        if key is None:
            columns.append(np.zeros(enc.n_rows))
            continue
        values = enc.extras[key]
        what = "velocity" if name.startswith("v") else "position"
        top = MAX_SPEED if what == "velocity" else MAX_LENGTH
        for bad, problem in (
            (~np.isfinite(values), "finite"),
            (values < 0.0 if "_EN_" not in name else np.zeros(values.shape, bool), ">= 0"),
            (np.abs(values) > top, f"at most {top:.0e} (SI)"),
        ):
            rows = np.flatnonzero(bad)
            if rows.size:
                raise DaaFormatError(
                    f"a {what} uncertainty must be {problem}",
                    field=key,
                    value=float(values[rows[0]]),
                    source=enc.source,
                    line=int(enc.line[rows[0]]),
                )
        columns.append(values)
    return np.stack(columns, axis=-1)
