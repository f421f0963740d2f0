"""TCAS II's advisory thresholds as a volume of alert: DAIDALUS's TCAS3D detector.

TCAS II (and DAIDALUS's ``TCAS3D.conf``, which models it) raises an advisory
against an intruder when, at the thresholds of the ownship's *sensitivity
level* (SL, by its altitude):

- horizontally, the range is within DMOD, or the aircraft close with a
  modified tau ``(DMOD^2 - r^2) / (r r')`` within TAU;
- vertically, the altitude difference is within ZTHR, or they close to
  co-altitude within TCOA;
- with the HMD filter (the resolution advisories'), the straight projection
  still passes within HMD ahead.

A :class:`TcasVolume` holds one such table: the SLs' upper altitude bounds and
each SL's TAU, TCOA, DMOD, ZTHR and HMD. :data:`TCAS_II_TA` and
:data:`TCAS_II_RA` are TCAS II's traffic- and resolution-advisory tables, as
``TCAS3D.conf`` gives them. :func:`tcas_violation` is the test at the current
states, :func:`time_to_tcas` the time at which the straight projections first
meet it within a lookahead, the sensitivity level following the ownship's
projected altitude. Both are vectorised over records, SI, and take the
intruder-minus-ownship position and velocity with the ownship's altitude (and
vertical speed); every test is symmetric in the sign of the relative state, so
DAIDALUS's ownship-minus-intruder gives the same.

The definitions are those of DAIDALUS v2's ``TCAS3D``, ``TCAS2D`` and
``TCASTable`` (NASA, open source), written here as the intersection of the
intervals each condition holds on. DAIDALUS compares the two velocities and
the vertical speeds to 13 significant digits; these comparisons are exact, so
the two may differ where one of them sits within a rounding of equality.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.conflict.cpa import _scalar
from uavoid.errors import InputError
from uavoid.units import FT, NMI

__all__ = ["TCAS_II_RA", "TCAS_II_TA", "TcasVolume", "tcas_violation", "time_to_tcas"]

_FIELDS = ("tau", "tcoa", "dmod", "zthr", "hmd")


@dataclass(frozen=True)
class TcasVolume:
    """A TCAS table: DAIDALUS's TCAS3D detector of one alert level, SI.

    Sensitivity level ``i`` (1-based) holds at altitudes up to ``levels[i-1]``
    (above ``levels[i-2]``); the last, ``len(levels) + 1``, above them all.

    Attributes
    ----------
    levels : tuple of float
        Upper altitude bound of each sensitivity level but the last, m,
        increasing.
    tau, tcoa : tuple of float
        Modified-tau and time-to-co-altitude thresholds of each level, s
        (``len(levels) + 1`` of each).
    dmod, zthr, hmd : tuple of float
        Distance, vertical and horizontal-miss-distance thresholds of each level, m.
    hmd_filter : bool
        Whether the projection must pass within HMD (TCAS II's resolution
        advisories).
    """

    levels: tuple[float, ...]
    tau: tuple[float, ...]
    tcoa: tuple[float, ...]
    dmod: tuple[float, ...]
    zthr: tuple[float, ...]
    hmd: tuple[float, ...]
    hmd_filter: bool = False

    def __post_init__(self) -> None:
        levels = np.asarray(self.levels, dtype=float)
        if levels.ndim != 1 or not np.all(np.isfinite(levels)) or np.any(np.diff(levels) <= 0.0):
            raise InputError(
                "expected finite, increasing altitudes", field="levels", value=self.levels
            )
        object.__setattr__(self, "levels", tuple(levels.tolist()))
        for name in _FIELDS:
            values = np.asarray(getattr(self, name), dtype=float)
            if values.shape != (levels.size + 1,):
                raise InputError(
                    f"expected {levels.size + 1} values, one per sensitivity level",
                    field=name,
                    value=getattr(self, name),
                )
            if not (np.all(np.isfinite(values)) and np.all(values >= 0.0)):
                raise InputError("must be finite and >= 0", field=name, value=getattr(self, name))
            object.__setattr__(self, name, tuple(values.tolist()))
        if not isinstance(self.hmd_filter, bool):
            raise InputError("expected True or False", field="hmd_filter", value=self.hmd_filter)

    def sensitivity_level(self, altitude: ArrayLike) -> NDArray[np.intp]:
        """The 1-based sensitivity level of each altitude (m).

        Examples
        --------
        >>> TCAS_II_RA.sensitivity_level([0.0, 500.0 * FT, 5000.0 * FT, 50000.0 * FT]).tolist()
        [1, 2, 4, 8]
        """
        return np.searchsorted(np.asarray(self.levels), np.asarray(altitude, dtype=float)) + 1

    @property
    def dthr(self) -> float:
        """m: the largest DMOD (a scale for plots; DAIDALUS prints no TAUMOD for TCAS)."""
        return max(self.dmod)

    @property
    def tthr(self) -> float:
        """s: the largest TAU."""
        return max(self.tau)

    @property
    def sum(self) -> bool:
        """False: DAIDALUS's TCAS3D is not widened by the sensor uncertainty."""
        return False


_LEVELS = tuple(ft * FT for ft in (0.0, 1000.0, 2350.0, 5000.0, 10000.0, 20000.0, 42000.0))
_TA_DMOD = tuple(nmi * NMI for nmi in (0.0, 0.30, 0.33, 0.48, 0.75, 1.0, 1.3, 1.3))
_TA_TAU = (0.0, 20.0, 25.0, 30.0, 40.0, 45.0, 48.0, 48.0)
_RA_TAU = (0.0, 0.0, 15.0, 20.0, 25.0, 30.0, 35.0, 35.0)

TCAS_II_TA = TcasVolume(
    levels=_LEVELS,
    tau=_TA_TAU,
    tcoa=_TA_TAU,
    dmod=_TA_DMOD,
    zthr=tuple(ft * FT for ft in (0.0, 850.0, 850.0, 850.0, 850.0, 850.0, 850.0, 1200.0)),
    hmd=_TA_DMOD,
)
"""TCAS II's traffic-advisory table (``TCAS3D.conf``'s level 1): SL 2 to 8 below 1000,
2350, 5000, 10000, 20000 and 42000 ft and above; TAU 20 to 48 s, DMOD 0.30 to 1.3 nmi,
ZTHR 850 ft (1200 ft in SL 8), no HMD filter."""

TCAS_II_RA = TcasVolume(
    levels=_LEVELS,
    tau=_RA_TAU,
    tcoa=_RA_TAU,
    dmod=tuple(nmi * NMI for nmi in (0.0, 0.0, 0.2, 0.35, 0.55, 0.8, 1.1, 1.1)),
    zthr=tuple(ft * FT for ft in (0.0, 0.0, 600.0, 600.0, 600.0, 600.0, 700.0, 800.0)),
    hmd=tuple(ft * FT for ft in (0.0, 0.0, 1215.0, 2126.0, 3342.0, 4861.0, 6683.0, 6683.0)),
    hmd_filter=True,
)
"""TCAS II's resolution-advisory table (``TCAS3D.conf``'s level 2): none in SL 1 and 2;
TAU 15 to 35 s, DMOD 0.2 to 1.1 nmi, ZTHR 600 to 800 ft, HMD 1215 to 6683 ft, filtered."""


def _checked(
    rel_pos: ArrayLike, rel_vel: ArrayLike, volume: TcasVolume, **ownship: ArrayLike
) -> tuple[NDArray, NDArray, list[NDArray]]:
    if not isinstance(volume, TcasVolume):
        raise InputError("expected a TcasVolume", field="volume", value=volume)
    s = np.asarray(rel_pos, dtype=float)
    v = np.asarray(rel_vel, dtype=float)
    if s.shape[-1:] != (3,) or v.shape[-1:] != (3,):
        raise InputError(f"expected shape (..., 3), got {s.shape} and {v.shape}", field="rel_pos")
    own = [np.asarray(value, dtype=float) for value in ownship.values()]
    arrays = np.broadcast_arrays(s[..., 0], v[..., 0], *own)
    for name, value in (("rel_pos", s), ("rel_vel", v), *zip(ownship, own, strict=True)):
        if not np.all(np.isfinite(value)):
            raise InputError("must be finite", field=name)
    shape = arrays[0].shape
    s, v = np.broadcast_to(s, (*shape, 3)), np.broadcast_to(v, (*shape, 3))
    return s, v, [np.broadcast_to(value, shape) for value in own]


def _table(volume: TcasVolume, index: NDArray[np.intp] | int) -> list[NDArray]:
    """The thresholds (tau, tcoa, dmod, zthr, hmd) of 0-based sensitivity levels."""
    return [np.asarray(getattr(volume, name))[index] for name in _FIELDS]


def tcas_violation(
    rel_pos: ArrayLike, rel_vel: ArrayLike, own_altitude: ArrayLike, volume: TcasVolume
) -> NDArray[np.bool_]:
    """Whether the current states meet the table's thresholds: an advisory now.

    At the ownship's sensitivity level: the range within DMOD, or closing with
    modified tau within TAU; the altitude difference within ZTHR, or closing to
    co-altitude within TCOA; with the HMD filter, the straight projection still
    passing within HMD (at or after now). Every bound is inclusive, as in
    DAIDALUS's ``TCAS3D.violation``.

    Parameters
    ----------
    rel_pos, rel_vel : array_like, shape (..., 3)
        Intruder minus ownship position (m) and velocity (m/s), east, north, up.
    own_altitude : array_like, shape (...)
        The ownship's altitude, m (picks the sensitivity level).
    volume : TcasVolume

    Returns
    -------
    ndarray of bool, shape (...)

    Examples
    --------
    At 6000 ft (SL 5: TAU 25 s, DMOD 0.55 nmi, ZTHR 600 ft), head-on at 400 kt,
    300 ft below: from 3 nmi the modified tau is 26.1 s, from 2.8 nmi 24.2 s, an RA.

    >>> from uavoid.units import KT
    >>> s = [[-3.0 * NMI, 0.0, -300.0 * FT], [-2.8 * NMI, 0.0, -300.0 * FT]]
    >>> tcas_violation(s, [400.0 * KT, 0.0, 0.0], 6000.0 * FT, TCAS_II_RA).tolist()
    [False, True]
    """
    s, v, (alt,) = _checked(rel_pos, rel_vel, volume, own_altitude=own_altitude)
    tau, tcoa, dmod, zthr, hmd = _table(volume, volume.sensitivity_level(alt) - 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        plane = _plane(s, v)
        h_in, h_out = _horizontal(plane, tau, dmod)
        horizontal = (h_in <= 0.0) & (h_out >= 0.0)
        v_in, v_out = _vertical(s[..., 2], v[..., 2], tcoa, zthr)
        vertical = (v_in <= 0.0) & (v_out >= 0.0)
        ok = horizontal & vertical
        if volume.hmd_filter:
            ok &= _filter_end(plane, hmd) >= 0.0
    return np.asarray(_scalar(ok), dtype=bool)


def time_to_tcas(
    rel_pos: ArrayLike,
    rel_vel: ArrayLike,
    own_altitude: ArrayLike,
    own_vertical_speed: ArrayLike,
    volume: TcasVolume,
    *,
    lookahead: float = 180.0,
) -> NDArray:
    """Time to the table's thresholds, projected straight: DAIDALUS's TCAS3D time-in.

    The first time within ``[0, lookahead]`` at which the projected states
    meet :func:`tcas_violation`'s conditions, each sensitivity level applying
    while the ownship's projected altitude is in it; 0 when they are met now,
    ``inf`` when not within the lookahead. Each condition holds on one interval
    of time (the modified tau from the first root of
    ``r^2 + TAU r r' = DMOD^2`` until the range leaves DMOD, or its second
    root; the altitude from ``|sz| = max(ZTHR, |vz| TCOA)`` until
    ``|sz| = ZTHR`` is left; the HMD filter until the projection leaves HMD),
    and a level is met on their intersection when it has a length, as
    DAIDALUS's ``RA3D`` finds it. DAIDALUS's alerting output prints the time-in
    of that interval clipped to the lookahead, the lookahead itself where
    there is none; this returns ``inf`` there.

    Parameters
    ----------
    rel_pos, rel_vel : array_like, shape (..., 3)
        Intruder minus ownship position (m) and velocity (m/s), east, north, up.
    own_altitude, own_vertical_speed : array_like, shape (...)
        The ownship's altitude (m) and vertical speed (m/s).
    volume : TcasVolume
    lookahead : float
        s, >= 0.

    Returns
    -------
    ndarray, shape (...)
        s.

    Examples
    --------
    At 6000 ft, head-on at 400 kt from 6 nmi, 300 ft below: the RA's modified
    tau of 25 s (DMOD 0.55 nmi) is reached at 2.88 nmi, 28.1 s from now, the
    TA's 40 s (0.75 nmi) at 4.57 nmi, 12.9 s from now. At 5000 ft, the top of
    SL 4 (20 s, 0.35 nmi; 30 s, 0.48 nmi), later.

    >>> from uavoid.units import KT
    >>> s, v = [-6.0 * NMI, 0.0, -300.0 * FT], [400.0 * KT, 0.0, 0.0]
    >>> def at(feet):
    ...     times = [time_to_tcas(s, v, feet * FT, 0.0, t) for t in (TCAS_II_RA, TCAS_II_TA)]
    ...     return [round(float(t), 1) for t in times]
    >>> at(6000.0), at(5000.0)
    ([28.1, 12.9], [33.5, 23.4])
    """
    s, v, (alt, climb) = _checked(
        rel_pos, rel_vel, volume, own_altitude=own_altitude, own_vertical_speed=own_vertical_speed
    )
    if not (isinstance(lookahead, int | float) and not math.isnan(lookahead) and lookahead >= 0.0):
        raise InputError("must be >= 0", field="lookahead", value=lookahead)
    now = tcas_violation(s, v, alt, volume)
    first = volume.sensitivity_level(alt) - 1
    bounds = np.concatenate([[-np.inf], volume.levels, [np.inf]])
    entry = np.full(first.shape, np.inf)
    plane = _plane(s, v)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        level_still = climb == 0.0
        safe_climb = np.where(level_still, 1.0, climb)
        for index in range(len(volume.levels) + 1):
            # while the ownship's altitude is in this level (all along for a level flight)
            ta = (bounds[index] - alt) / safe_climb
            tb = (bounds[index + 1] - alt) / safe_climb
            w_in = np.where(level_still, np.where(first == index, 0.0, np.inf), np.fmin(ta, tb))
            w_out = np.where(
                level_still, np.where(first == index, np.inf, -np.inf), np.fmax(ta, tb)
            )
            tau, tcoa, dmod, zthr, hmd = _table(volume, index)
            h_in, h_out = _horizontal(plane, tau, dmod)
            v_in, v_out = _vertical(s[..., 2], v[..., 2], tcoa, zthr)
            start = np.maximum(np.maximum(np.maximum(w_in, 0.0), h_in), v_in)
            end = np.minimum(np.minimum(np.minimum(w_out, lookahead), h_out), v_out)
            if volume.hmd_filter:
                end = np.minimum(end, _filter_end(plane, hmd))
            entry = np.where(start < end, np.minimum(entry, start), entry)
    return _scalar(np.where(now, 0.0, entry))


def _plane(s: NDArray, v: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """``|s|^2``, ``s . v`` and ``|v|^2`` of the horizontal relative states."""
    sx, sy, vx, vy = s[..., 0], s[..., 1], v[..., 0], v[..., 1]
    return sx * sx + sy * sy, sx * vx + sy * vy, vx * vx + vy * vy


def _exit(plane: tuple[NDArray, NDArray, NDArray], r2: NDArray) -> tuple[NDArray, NDArray]:
    """When the projection leaves the circle of squared radius ``r2`` (NaN: it misses it).

    Also the circle's ``Delta`` (a quarter of the discriminant): >= 0 where it meets it.
    """
    ss, sv, vv = plane
    safe_vv = np.where(vv > 0.0, vv, 1.0)
    delta = sv * sv - vv * (ss - r2)
    return (-sv + np.sqrt(np.where(delta >= 0.0, delta, np.nan))) / safe_vv, delta


def _horizontal(
    plane: tuple[NDArray, NDArray, NDArray], tau: ArrayLike, dmod: ArrayLike
) -> tuple[NDArray, NDArray]:
    """The interval of time the horizontal condition holds on (NaN bounds: never).

    Within DMOD, or closing with ``(DMOD^2 - r^2) / (r r') <= TAU``, i.e.
    ``q(t) = r^2 + TAU r r' - DMOD^2 <= 0`` (a convex quadratic in t) before
    the closest approach: from q's first root until the range leaves DMOD (or
    q's second root, if the projection misses DMOD).
    """
    ss, sv, vv = plane
    d2 = np.asarray(dmod) ** 2
    moving = vv > 0.0
    safe_vv = np.where(moving, vv, 1.0)
    inside = ss <= d2
    d_exit, delta = _exit(plane, d2)
    b = 2.0 * sv + tau * vv
    c = ss + tau * sv - d2
    disc = b * b - 4.0 * vv * c
    root = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
    q_in, q_out = (-b - root) / (2.0 * safe_vv), (-b + root) / (2.0 * safe_vv)
    closing = moving & (sv < 0.0) & (disc >= 0.0)
    h_in = np.where(inside, -np.inf, np.where(closing, q_in, np.nan))
    out_closing = np.where(delta >= 0.0, d_exit, q_out)
    h_out = np.where(
        inside, np.where(moving, d_exit, np.inf), np.where(closing, out_closing, np.nan)
    )
    return h_in, h_out


def _vertical(
    sz: NDArray, vz: NDArray, tcoa: ArrayLike, zthr: ArrayLike
) -> tuple[NDArray, NDArray]:
    """The interval the vertical condition holds on: within ZTHR or co-altitude within TCOA."""
    still = vz == 0.0
    safe_vz = np.where(still, 1.0, vz)
    act = np.maximum(zthr, np.abs(vz) * tcoa)
    sign = np.sign(safe_vz)
    z_in = np.where(
        still, np.where(np.abs(sz) <= zthr, -np.inf, np.nan), (-sign * act - sz) / safe_vz
    )
    z_out = np.where(
        still, np.where(np.abs(sz) <= zthr, np.inf, np.nan), (sign * zthr - sz) / safe_vz
    )
    return z_in, z_out


def _filter_end(plane: tuple[NDArray, NDArray, NDArray], hmd: ArrayLike) -> NDArray:
    """Until when the projection still passes within HMD ahead (-inf: never; inf: always)."""
    ss, _, vv = plane
    h2 = np.asarray(hmd) ** 2
    h_exit, delta = _exit(plane, h2)
    passes = np.where(delta >= 0.0, h_exit, -np.inf)
    return np.where(vv > 0.0, passes, np.where(ss <= h2, np.inf, -np.inf))
