"""DO-365 horizontal quantities, and the vertical ones, as DAIDALUS v2 computes and prints them.

All functions are vectorised over pairs: ``rel_pos = s = p_intruder - p_own``
and ``rel_vel = v = v_intruder - v_own`` have shape ``(..., 2)`` (east, north)
in m and m/s; results have shape ``(...)``, SI.

What DAIDALUS's columns hold, checked against its own output for ``H1.daa``
(``../shared/daidalus/gold/DaidalusqAlerting-no_sum.csv``, every row to the
last printed digit):

- *Horizontal Separation*: ``|s|``.
- *Horizontal Closure Rate*: the relative horizontal speed ``|v|``. The printed
  values stay at about 800 kt through and after the closest approach, so the
  column is not the range rate ``-(s . v)/|s|`` (which goes through 0 and turns
  negative); that range rate is :func:`horizontal_closure_rate` here.
- *Projected TCPA*: ``max(0, -(s . v)/|v|^2)``, 0 when ``|v| == 0``: the gold file
  prints 0.0, not a negative time, once the aircraft diverge.
- *Projected DCPA*: the distance at that (clipped) TCPA.
- *Projected HMD*: the least distance over ``[0, lookahead]``.
- *Projected TAUMOD*: ``(DMOD^2 - |s|^2) / (s . v)`` while closing (``s . v < 0``);
  NaN here otherwise. It is negative inside DMOD; DAIDALUS prints neither
  negative nor undefined values (its cells are empty then).

and of the vertical ones (:func:`vertical_metrics`; ``sz``, ``vz`` the relative
altitude and vertical speed), checked the same way against ``H1_SUM.daa``
(``DaidalusAlerting-sum.csv``), whose intruder climbs at 0 to 25 fpm:

- *Vertical Separation*: ``|sz|``; *Vertical Closure Rate*: ``|vz|``.
- *Projected VMD*: 0 if the aircraft converge to co-altitude within the
  lookahead ``T``, ``|sz + vz T|`` if they converge later, ``|sz|`` otherwise.
- *Projected TCOA*: ``-sz / vz``, printed only when >= 0 (DAIDALUS returns
  -infinity for ``vz == 0``, so co-altitude level traffic prints none).

and of its alerting: the time to each level's volume of alert
(:func:`time_to_wcv`, a :class:`WcvVolume`; widened by the sensor uncertainty
for DAIDALUS's SUM, :mod:`uavoid.conflict.sum`; or :func:`time_to_cylinder`, a
:class:`CylinderVolume`, DAIDALUS's CD3D; or TCAS II's tables,
:mod:`uavoid.conflict.tcas`), each traffic aircraft's
:class:`Alerter`, the alert level with DAIDALUS's M of N, hysteresis and
persistence (:func:`alert_levels`, an :class:`AlertingLogic`), all of a
:class:`DaidalusConfig` (:data:`DO_365B_NO_SUM`, or one read from DAIDALUS's
``.conf`` files by :func:`uavoid.io.daa_config.read_daidalus_config`), at once
in :func:`volume_alerts`.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.conflict.cpa import _as_pairs, _scalar, closest_approach
from uavoid.conflict.sum import SumErrors, SumParameters, time_to_wcv_sum
from uavoid.conflict.tcas import TcasVolume, time_to_tcas
from uavoid.errors import InputError
from uavoid.scenario import MAX_LENGTH
from uavoid.units import DEG, FT, NMI

__all__ = [
    "ALERTING_M_OF_N",
    "ALERTING_TIMES_PHASE_I",
    "DMOD_PHASE_I",
    "DO_365B_NO_SUM",
    "DO_365_LOGIC",
    "DO_365_REGIONS",
    "DO_365_SUM_PARAMETERS",
    "DWC_NON_COOP",
    "DWC_PHASE_I",
    "DWC_PHASE_II",
    "HYSTERESIS_TIME",
    "LOOKAHEAD",
    "PERSISTENCE_TIME",
    "REGIONS",
    "TTHR_PHASE_I",
    "ZTHR_ALERTS",
    "Alerter",
    "AlertingLogic",
    "BandsParameters",
    "CylinderVolume",
    "DaidalusConfig",
    "HorizontalMetrics",
    "VerticalMetrics",
    "Volume",
    "WcvVolume",
    "alert_levels",
    "horizontal_closure_rate",
    "horizontal_metrics",
    "horizontal_separation",
    "horizontal_wcv",
    "projected_cpa",
    "projected_hmd",
    "relative_speed",
    "taumod",
    "time_to_cylinder",
    "time_to_wcv",
    "vertical_metrics",
    "volume_alerts",
]

DMOD_PHASE_I = 0.66 * NMI
"""DO-365 Phase I horizontal distance threshold DMOD (DTHR), m."""
LOOKAHEAD = 180.0
"""Lookahead time of the DO-365 DAIDALUS configurations, s."""
TTHR_PHASE_I = 35.0
"""DO-365 Phase I modified-tau threshold TTHR (DAIDALUS's DO_365A/B configurations), s."""
ZTHR_ALERTS = (700.0 * 0.3048, 450.0 * 0.3048, 450.0 * 0.3048)
"""m: the vertical thresholds ZTHR of the Phase I alert levels 1, 2, 3 (DO_365B_no_SUM)."""
ALERTING_TIMES_PHASE_I = (55.0, 55.0, 25.0)
"""s: the alerting times of the Phase I alert levels 1, 2, 3 (DO_365B_no_SUM's DWC_Phase_I)."""
ALERTING_M_OF_N = (2, 4)
"""DAIDALUS's ``alerting_m`` and ``alerting_n`` in its DO-365 configurations."""
MAX_ALERTING_N = 1000
"""The longest M-of-N window :func:`alert_levels` accepts (records)."""
HYSTERESIS_TIME = 5.0
"""DAIDALUS's ``hysteresis_time`` in its DO-365 configurations, s: a pair's alerting
starts afresh after a gap between its records longer than this."""
PERSISTENCE_TIME = 4.0
"""DAIDALUS's ``persistence_time`` in its DO-365 configurations, s: an alert does not
drop sooner than this after it was raised."""


def _check_nonnegative(
    value: ArrayLike, field: str, *, finite: bool, top: float | None = None
) -> NDArray:
    arr = np.asarray(value, dtype=float)
    ok = arr >= 0.0
    if finite:
        ok &= np.isfinite(arr)
    if not np.all(ok):
        raise InputError(
            "must be finite and >= 0" if finite else "must be >= 0", field=field, value=value
        )
    if top is not None and not np.all(arr <= top):
        raise InputError(f"must be at most {top:.0e}", field=field, value=value)
    return arr


def horizontal_separation(rel_pos: ArrayLike) -> NDArray:
    """Current horizontal distance ``|s|``, m.

    Examples
    --------
    >>> float(horizontal_separation([3.0, 4.0]))
    5.0
    """
    s = np.asarray(rel_pos, dtype=float)
    if s.ndim == 0 or s.shape[-1] != 2:
        raise InputError(f"expected shape (..., 2) (east, north), got {s.shape}", field="rel_pos")
    return _scalar(np.sqrt(s[..., 0] * s[..., 0] + s[..., 1] * s[..., 1]))


def horizontal_closure_rate(rel_pos: ArrayLike, rel_vel: ArrayLike) -> NDArray:
    """Range closure rate ``-(s . v) / |s|``, m/s: positive while closing.

    At ``|s| == 0`` it is ``-|v|`` (the range can only grow). DAIDALUS's column
    of the same name prints :func:`relative_speed` instead (see the module notes).

    Examples
    --------
    >>> float(horizontal_closure_rate([1000.0, 0.0], [-100.0, 50.0]))
    100.0
    """
    s, v = _as_pairs(rel_pos, rel_vel)
    sv = s[..., 0] * v[..., 0] + s[..., 1] * v[..., 1]
    rng = np.sqrt(s[..., 0] * s[..., 0] + s[..., 1] * s[..., 1])
    speed = np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])
    at_zero = rng == 0.0
    return _scalar(np.where(at_zero, -speed, -sv / np.where(at_zero, 1.0, rng)) + 0.0)


def relative_speed(rel_vel: ArrayLike) -> NDArray:
    """Relative horizontal speed ``|v|``, m/s (DAIDALUS's "Horizontal Closure Rate").

    Examples
    --------
    >>> float(relative_speed([-100.0, 0.0]))
    100.0
    """
    v = np.asarray(rel_vel, dtype=float)
    if v.ndim == 0 or v.shape[-1] != 2:
        raise InputError(f"expected shape (..., 2) (east, north), got {v.shape}", field="rel_vel")
    return _scalar(np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1]))


def _distance_at(s: NDArray, v: NDArray, t: NDArray) -> NDArray:
    dx = s[..., 0] + v[..., 0] * t
    dy = s[..., 1] + v[..., 1] * t
    return np.sqrt(dx * dx + dy * dy)


def projected_cpa(rel_pos: ArrayLike, rel_vel: ArrayLike) -> tuple[NDArray, NDArray]:
    """DAIDALUS's projected TCPA (clipped at 0) and DCPA.

    Returns
    -------
    tcpa : ndarray, shape (...)
        ``max(0, t_cpa)``, s; 0 when diverging or when ``|v| == 0``.
    dcpa : ndarray, shape (...)
        Distance at ``tcpa``, m (the current range when diverging).

    Examples
    --------
    >>> [float(x) for x in projected_cpa([1000.0, 30.0], [-100.0, 0.0])]
    [10.0, 30.0]
    >>> [float(x) for x in projected_cpa([1000.0, 30.0], [100.0, 0.0])]
    [0.0, 1000.4498987955369]
    """
    s, v = _as_pairs(rel_pos, rel_vel)
    t, _ = closest_approach(s, v)
    t = np.maximum(t, 0.0)
    return _scalar(np.asarray(t)), _scalar(_distance_at(s, v, t))


def projected_hmd(
    rel_pos: ArrayLike, rel_vel: ArrayLike, lookahead: ArrayLike = LOOKAHEAD
) -> NDArray:
    """Least horizontal distance over ``[0, lookahead]``, m (DAIDALUS's projected HMD).

    Examples
    --------
    >>> round(float(projected_hmd([1000.0, 30.0], [-100.0, 0.0], lookahead=5.0)), 6)  # CPA: 10 s
    500.899191
    """
    s, v = _as_pairs(rel_pos, rel_vel)
    horizon = _check_nonnegative(lookahead, "lookahead", finite=False)
    t, _ = closest_approach(s, v)
    return _scalar(_distance_at(s, v, np.clip(t, 0.0, horizon)))


def taumod(rel_pos: ArrayLike, rel_vel: ArrayLike, dmod: ArrayLike = DMOD_PHASE_I) -> NDArray:
    """Modified tau ``(DMOD^2 - |s|^2) / (s . v)``, s, while closing; NaN otherwise.

    Closing means ``s . v < 0``. The value is negative inside DMOD.

    Examples
    --------
    >>> float(taumod([1000.0, 0.0], [-100.0, 0.0], dmod=500.0))
    7.5
    >>> float(taumod([1000.0, 0.0], [100.0, 0.0], dmod=500.0))
    nan
    """
    s, v = _as_pairs(rel_pos, rel_vel)
    d = _check_nonnegative(dmod, "dmod", finite=True, top=MAX_LENGTH)  # (m: d * d)
    sv = s[..., 0] * v[..., 0] + s[..., 1] * v[..., 1]
    ss = s[..., 0] * s[..., 0] + s[..., 1] * s[..., 1]
    closing = sv < 0.0
    tau = (d * d - ss) / np.where(closing, sv, -1.0)
    return _scalar(np.where(closing, tau, np.nan))


@dataclass(frozen=True)
class HorizontalMetrics:
    """DO-365 horizontal quantities for a batch of pairs, SI, arrays of shape ``(...)``.

    Attributes
    ----------
    separation : ndarray
        ``|s|``, m.
    closure_rate : ndarray
        Range closure rate ``-(s . v)/|s|``, m/s.
    relative_speed : ndarray
        ``|v|``, m/s: what DAIDALUS prints as "Horizontal Closure Rate".
    hmd : ndarray
        Least distance over ``[0, lookahead]``, m.
    tcpa : ndarray
        Time of closest approach clipped at 0, s.
    dcpa : ndarray
        Distance at ``tcpa``, m.
    taumod : ndarray
        Modified tau, s; NaN when not closing, negative inside DMOD.
    """

    separation: NDArray
    closure_rate: NDArray
    relative_speed: NDArray
    hmd: NDArray
    tcpa: NDArray
    dcpa: NDArray
    taumod: NDArray


def horizontal_metrics(
    rel_pos: ArrayLike,
    rel_vel: ArrayLike,
    *,
    dmod: ArrayLike = DMOD_PHASE_I,
    lookahead: ArrayLike = LOOKAHEAD,
) -> HorizontalMetrics:
    """All DO-365 horizontal quantities at once.

    Parameters
    ----------
    rel_pos : array_like, shape (..., 2)
        ``p_intruder - p_own`` (east, north), m.
    rel_vel : array_like, shape (..., 2)
        ``v_intruder - v_own`` (east, north), m/s.
    dmod : float or array_like, optional
        Horizontal distance threshold of TAUMOD, m (0.66 nmi, DO-365 Phase I).
    lookahead : float or array_like, optional
        Horizon of the projected HMD, s (180 s, as in DO_365B_no_SUM.conf).

    Returns
    -------
    HorizontalMetrics

    Raises
    ------
    InputError
        For bad shapes, a negative, non-finite or (beyond
        :data:`~uavoid.scenario.MAX_LENGTH`) absurd ``dmod`` or a negative or NaN
        ``lookahead``.

    Examples
    --------
    >>> m = horizontal_metrics([10_000.0, 100.0], [-200.0, 0.0], dmod=1000.0, lookahead=30.0)
    >>> float(m.tcpa), float(m.dcpa), round(float(m.hmd), 3), float(m.taumod)
    (50.0, 100.0, 4001.25, 49.505)
    """
    s, v = _as_pairs(rel_pos, rel_vel)
    d = _check_nonnegative(dmod, "dmod", finite=True, top=MAX_LENGTH)  # (m: d * d)
    horizon = _check_nonnegative(lookahead, "lookahead", finite=False)
    sx, sy, vx, vy = s[..., 0], s[..., 1], v[..., 0], v[..., 1]
    sv = sx * vx + sy * vy
    ss = sx * sx + sy * sy
    vv = vx * vx + vy * vy
    rng = np.sqrt(ss)
    speed = np.sqrt(vv)
    t, _ = closest_approach(s, v)
    tcpa = np.maximum(t, 0.0)
    closing = sv < 0.0
    at_zero = rng == 0.0
    return HorizontalMetrics(
        separation=_scalar(rng),
        closure_rate=_scalar(np.where(at_zero, -speed, -sv / np.where(at_zero, 1.0, rng)) + 0.0),
        relative_speed=_scalar(speed),
        hmd=_scalar(_distance_at(s, v, np.clip(t, 0.0, horizon))),
        tcpa=_scalar(np.asarray(tcpa)),
        dcpa=_scalar(_distance_at(s, v, tcpa)),
        taumod=_scalar(np.where(closing, (d * d - ss) / np.where(closing, sv, -1.0), np.nan)),
    )


@dataclass(frozen=True)
class VerticalMetrics:
    """DAIDALUS's vertical quantities for a batch of pairs, SI, arrays of shape ``(...)``.

    Attributes
    ----------
    separation : ndarray
        ``|sz|``, m.
    closure_rate : ndarray
        ``|vz|``, m/s: what DAIDALUS prints as "Vertical Closure Rate" (the
        relative vertical speed, as its horizontal one).
    vmd : ndarray
        Vertical miss distance within the lookahead, m: 0 where the aircraft reach
        co-altitude within it, ``|sz + vz T|`` where they converge later, ``|sz|``
        otherwise.
    tcoa : ndarray
        Time to co-altitude ``-sz / vz``, s: negative while diverging, ``-inf``
        when ``vz == 0`` (DAIDALUS prints neither).
    """

    separation: NDArray
    closure_rate: NDArray
    vmd: NDArray
    tcoa: NDArray


def vertical_metrics(
    rel_z: ArrayLike, rel_vz: ArrayLike, *, lookahead: ArrayLike = LOOKAHEAD
) -> VerticalMetrics:
    """DAIDALUS's vertical quantities: separation, closure rate, VMD and TCOA.

    ``rel_z = z_intruder - z_own`` (m) and ``rel_vz`` (m/s), straight projections
    as DAIDALUS's ``ConflictData`` and ``Vertical.vmd`` compute them (for
    ``H1_SUM.daa``, whose intruder climbs at 0 to 25 fpm, every row equals
    DAIDALUS's own output to its last printed digit).

    Raises
    ------
    InputError
        For values that are not finite, or a negative or NaN ``lookahead``.

    Examples
    --------
    >>> m = vertical_metrics(-33.0 * 0.3048, 6.25 * 0.3048 / 60.0)  # 33 ft below, 6.25 fpm up
    >>> round(float(m.vmd) / 0.3048, 6), round(float(m.tcoa), 6)
    (14.25, 316.8)
    """
    sz = np.asarray(rel_z, dtype=float)
    vz = np.asarray(rel_vz, dtype=float)
    for field, arr, given in (("rel_z", sz, rel_z), ("rel_vz", vz, rel_vz)):
        if not np.all(np.isfinite(arr)):
            raise InputError("must be finite", field=field, value=given)
    sz, vz = np.broadcast_arrays(sz, vz)
    horizon = _check_nonnegative(lookahead, "lookahead", finite=False)
    moving = vz != 0.0
    tcoa = np.where(moving, -sz / np.where(moving, vz, 1.0), -np.inf)
    converging = sz * vz < 0.0
    vmd = np.where(
        converging, np.where(tcoa <= horizon, 0.0, np.abs(sz + horizon * vz)), np.abs(sz)
    )
    return VerticalMetrics(
        separation=_scalar(np.abs(sz)),
        closure_rate=_scalar(np.abs(vz)),
        vmd=_scalar(vmd),
        tcoa=_scalar(tcoa + 0.0),
    )


def horizontal_wcv(metrics: HorizontalMetrics, *, dthr: float, tthr: float) -> NDArray[np.bool_]:
    """DO-365's horizontal well-clear violation, pair by pair.

    Inside DTHR, or closing with ``0 <= TAUMOD <= TTHR`` and the distance at the
    closest approach (DCPA) within DTHR (TAUMOD taken with ``dmod = dthr``). The
    vertical criterion is not applied: for co-altitude traffic this is DAIDALUS's
    violation, the times its "Time to Volume of Alert" is 0 (``H1.daa``, every
    row).

    Examples
    --------
    >>> m = horizontal_metrics([[5000.0, 0.0], [9000.0, 0.0]], [[-200.0, 0.0], [-200.0, 0.0]])
    >>> horizontal_wcv(m, dthr=1222.0, tthr=35.0).tolist()
    [True, False]
    """
    tau = metrics.taumod
    closing = np.isfinite(tau) & (tau >= 0.0) & (tau <= tthr)
    return np.asarray((metrics.separation <= dthr) | (closing & (metrics.dcpa <= dthr)), dtype=bool)


def _states(rel_pos: ArrayLike, rel_vel: ArrayLike) -> tuple[NDArray, NDArray]:
    """Relative positions and velocities of shape (..., 3), finite; an error naming ``rel_pos``."""
    s = np.asarray(rel_pos, dtype=float)
    v = np.asarray(rel_vel, dtype=float)
    if s.shape[-1:] != (3,) or v.shape[-1:] != (3,):
        raise InputError(f"expected shape (..., 3), got {s.shape} and {v.shape}", field="rel_pos")
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(v))):
        raise InputError("must be finite", field="rel_pos")
    return s, v


def time_to_wcv(
    rel_pos: ArrayLike,
    rel_vel: ArrayLike,
    *,
    dthr: float = DMOD_PHASE_I,
    zthr: float,
    tthr: float = TTHR_PHASE_I,
    lookahead: float = LOOKAHEAD,
    tcoa: float = 0.0,
) -> NDArray:
    """Time to a well-clear violation, projected straight: DAIDALUS's "Time to Volume of Alert".

    The WCV_TAUMOD volume: horizontally, DCPA <= DTHR and either the range
    within DTHR or closing with ``0 <= TAUMOD <= TTHR`` (with DMOD = DTHR), which
    along the projection holds from the first root of
    ``|s(t)|^2 + TTHR s(t).v = DTHR^2`` (or of ``|s(t)| = DTHR``) until the range
    leaves DTHR; vertically ``|sz(t)| <= ZTHR`` or co-altitude within TCOA
    (DAIDALUS's WCV_TCOA: entered at ``|sz| = max(ZTHR, |vz| TCOA)``, left at
    ``|sz| = ZTHR``; TCOA is 0 in its DO-365 configurations, 20 s in its
    buffered ones). The time is that of entering both, 0 inside, ``inf`` if not
    within the lookahead. For ``H1.daa`` (co-altitude) every row equals
    DAIDALUS's own output for its three alert levels to the last printed digit.

    Parameters
    ----------
    rel_pos, rel_vel : array_like, shape (..., 3)
        Intruder minus ownship position (m) and velocity (m/s), east, north, up.
    dthr, zthr, tthr : float
        Distance (m), vertical (m) and modified-tau (s) thresholds.
    lookahead : float
        s.
    tcoa : float
        Time-to-co-altitude threshold, s.

    Returns
    -------
    ndarray, shape (...)
        s.

    Examples
    --------
    Head-on at 100 m/s from 10 km: TAUMOD reaches 35 s at 3,766 m, 62.3 s from now

    >>> t = time_to_wcv([10000.0, 0.0, 0.0], [-100.0, 0.0, 0.0], dthr=1000.0, zthr=100.0)
    >>> round(float(t), 3)
    62.344
    """
    s, v = _states(rel_pos, rel_vel)
    thresholds = (("dthr", dthr), ("zthr", zthr), ("tthr", tthr), ("tcoa", tcoa))
    for field, value in (*thresholds, ("lookahead", lookahead)):
        _check_nonnegative(value, field, finite=field != "lookahead")
    # (speeds of 1e-300 m/s divide to infinite times, as they should: no warning)
    with np.errstate(over="ignore"):
        return _time_to_wcv(s, v, dthr, zthr, tthr, tcoa, lookahead)


def _time_to_wcv(
    s: NDArray, v: NDArray, dthr: float, zthr: float, tthr: float, tcoa: float, lookahead: float
) -> NDArray:
    """:func:`time_to_wcv` of checked arrays."""
    h_z_in, end = _wcv_interval(s, v, dthr, zthr, tthr, tcoa)
    with np.errstate(invalid="ignore"):
        start = np.maximum(h_z_in, 0.0)
        ok = (start <= end) & (start <= lookahead)
    return _scalar(np.where(ok, start, np.inf))


def _wcv_interval(
    s: NDArray, v: NDArray, dthr: float, zthr: float, tthr: float, tcoa: float
) -> tuple[NDArray, NDArray]:
    """The closed interval of times (from now, unbounded) in the WCV volume, NaN if none.

    The straight projection is in the volume exactly from the first time to the
    second (when the first is not after it; either may be infinite, the first
    negative): the interval :func:`time_to_wcv` clips to ``[0, lookahead]``.
    """
    s, v = np.broadcast_arrays(s, v)
    sx, sy, sz = s[..., 0], s[..., 1], s[..., 2]
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    ss, sv, vv = sx * sx + sy * sy, sx * vx + sy * vy, vx * vx + vy * vy
    d2 = dthr * dthr
    moving = vv > 0.0
    safe_vv = np.where(moving, vv, 1.0)

    def first_root(b: NDArray, c: NDArray) -> tuple[NDArray, NDArray]:
        # the smaller root of vv t^2 + b t + c (and its larger), NaN without a real one
        disc = b * b - 4.0 * vv * c
        root = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
        return (-b - root) / (2.0 * safe_vv), (-b + root) / (2.0 * safe_vv)

    # horizontally, with DCPA <= DTHR (else never): from the first time TAUMOD <= TTHR
    # (the range within DTHR comes later, the tau root lying before the closest
    # approach) until the range leaves DTHR; a pair not moving apart stays as it is
    r_in, r_out = first_root(2.0 * sv, ss - d2)
    t_in, _ = first_root(2.0 * sv + tthr * vv, ss + tthr * sv - d2)
    near = ss - sv * sv / safe_vv <= d2
    h_in = np.where(
        moving, np.where(near, np.fmin(t_in, r_in), np.nan), np.where(ss <= d2, 0.0, np.nan)
    )
    h_out = np.where(moving, r_out, np.where(ss <= d2, np.inf, np.nan))
    # vertically: |sz + vz t| <= ZTHR, or (closing) co-altitude within TCOA
    still = vz == 0.0
    safe_vz = np.where(still, 1.0, vz)
    za, zb = (-zthr - sz) / safe_vz, (zthr - sz) / safe_vz
    z_in = np.where(still, np.where(np.abs(sz) <= zthr, -np.inf, np.nan), np.minimum(za, zb))
    if tcoa > 0.0:
        z_in = np.where(still, z_in, np.minimum(z_in, -sz / safe_vz - tcoa))
    z_out = np.where(still, np.where(np.abs(sz) <= zthr, np.inf, np.nan), np.maximum(za, zb))
    return np.maximum(h_in, z_in), np.minimum(h_out, z_out)


def time_to_cylinder(
    rel_pos: ArrayLike,
    rel_vel: ArrayLike,
    *,
    d: float,
    h: float,
    lookahead: float = LOOKAHEAD,
) -> NDArray:
    """Time to a cylinder's violation, projected straight: DAIDALUS's CD3D detector.

    The cylinder is violated while ``|s_h(t)| < d`` and ``|sz(t)| < h`` (strictly,
    as DAIDALUS's ``CD3D.LoS``), so a projection that only grazes its side, top
    or bottom never enters it. The time is that of entering it (0 inside), or
    ``inf`` if it is not entered before the lookahead ends.

    DAIDALUS's ``CD3D.detection`` gives the same interval. Its comparisons of
    the two velocities, of the vertical speeds and of the range with ``d`` are
    to 13 significant digits (its ``almost_equals``), these are exact: the
    results differ only where one of those sits within a rounding of equality.
    Its alerting output prints the time-in of that interval clipped to the
    lookahead (``lookahead + 1`` where there is no conflict, the lookahead where
    the cylinder is entered after it); this returns ``inf`` for both, as
    DAIDALUS's own ``timeToCorrectiveVolume`` does.

    Parameters
    ----------
    rel_pos, rel_vel : array_like, shape (..., 3)
        Intruder minus ownship position (m) and velocity (m/s), east, north, up.
    d, h : float
        Horizontal and vertical thresholds, m.
    lookahead : float
        s.

    Returns
    -------
    ndarray, shape (...)
        s.

    Examples
    --------
    Head-on at 100 m/s from 10 km, 300 m above: the 1 km circle is entered at
    90 s. Descending at 2.5 m/s, the aircraft are within 100 m vertically from
    80 s to 160 s, so the cylinder is entered at 90 s; descending at 5 m/s, from
    40 s to 80 s only, so it is never entered.

    >>> s = [10000.0, 0.0, 300.0]
    >>> [float(time_to_cylinder(s, [-100.0, 0.0, -vz], d=1000.0, h=100.0)) for vz in (2.5, 5.0)]
    [90.0, inf]
    """
    s, v = _states(rel_pos, rel_vel)
    for field, value in (("d", d), ("h", h), ("lookahead", lookahead)):
        _check_nonnegative(value, field, finite=field != "lookahead")
    with np.errstate(over="ignore", invalid="ignore"):
        return _time_to_cylinder(s, v, float(d), float(h), float(lookahead))


def _time_to_cylinder(s: NDArray, v: NDArray, d: float, h: float, lookahead: float) -> NDArray:
    """:func:`time_to_cylinder` of checked arrays."""
    h_z_in, h_z_out = _cylinder_interval(s, v, d, h)
    start = np.maximum(h_z_in, 0.0)
    end = np.minimum(h_z_out, lookahead)
    return _scalar(np.where(start < end, start, np.inf))


def _cylinder_interval(s: NDArray, v: NDArray, d: float, h: float) -> tuple[NDArray, NDArray]:
    """The open interval of times (from now, unbounded) inside the cylinder, NaN if none."""
    s, v = np.broadcast_arrays(s, v)
    sx, sy, sz = s[..., 0], s[..., 1], s[..., 2]
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    ss, sv, vv = sx * sx + sy * sy, sx * vx + sy * vy, vx * vx + vy * vy
    # horizontally the open interval of |s + v t| < d: the roots of vv t^2 + 2 sv t +
    # ss - d^2, when its discriminant (DAIDALUS's Delta, a quarter of it) is > 0
    moving = vv > 0.0
    disc = sv * sv - vv * (ss - d * d)
    root = np.sqrt(np.where(disc > 0.0, disc, np.nan))
    safe_vv = np.where(moving, vv, 1.0)
    inside = ss < d * d
    h_in = np.where(moving, (-sv - root) / safe_vv, np.where(inside, -np.inf, np.nan))
    h_out = np.where(moving, (-sv + root) / safe_vv, np.where(inside, np.inf, np.nan))
    # vertically the open interval of |sz + vz t| < h
    still = vz == 0.0
    safe_vz = np.where(still, 1.0, vz)
    za, zb = (-h - sz) / safe_vz, (h - sz) / safe_vz
    level = np.abs(sz) < h
    z_in = np.where(still, np.where(level, -np.inf, np.nan), np.minimum(za, zb))
    z_out = np.where(still, np.where(level, np.inf, np.nan), np.maximum(za, zb))
    return np.maximum(h_in, z_in), np.minimum(h_out, z_out)


@dataclass(frozen=True)
class AlertingLogic:
    """DAIDALUS's alerting hysteresis: how each pair's raw alert levels are filtered.

    The defaults are those of DAIDALUS's DO-365 configurations
    (``DO_365A/B``, with or without SUM). :func:`alert_levels` applies it.

    Attributes
    ----------
    m_of_n : (int, int)
        ``M`` and ``N`` of the M-of-N filter (DAIDALUS's ``alerting_m``,
        ``alerting_n``), ``0 <= M <= N <= 1000``; ``M = 0`` turns it off.
    hysteresis_time : float
        s, >= 0 (``inf``: never): a pair's filter starts afresh after a gap
        between its records longer than this.
    persistence_time : float
        s, >= 0: an alert does not drop sooner than this after it was raised.

    Examples
    --------
    DAIDALUS's CD3D and TCAS3D configurations filter nothing:

    >>> AlertingLogic(m_of_n=(0, 0), hysteresis_time=0.0, persistence_time=0.0).m_of_n
    (0, 0)
    >>> AlertingLogic(m_of_n=(3, 2))
    Traceback (most recent call last):
        ...
    uavoid.errors.InputError: m_of_n = (3, 2): expected 0 <= M <= N <= 1000
    """

    m_of_n: tuple[int, int] = ALERTING_M_OF_N
    hysteresis_time: float = HYSTERESIS_TIME
    persistence_time: float = PERSISTENCE_TIME

    def __post_init__(self) -> None:
        try:
            m, n = (operator.index(x) for x in self.m_of_n)
        except (TypeError, ValueError):
            raise InputError(
                "expected two integers (M, N)", field="m_of_n", value=self.m_of_n
            ) from None
        if not 0 <= m <= n <= MAX_ALERTING_N:
            raise InputError(
                f"expected 0 <= M <= N <= {MAX_ALERTING_N}", field="m_of_n", value=self.m_of_n
            )
        for name in ("hysteresis_time", "persistence_time"):
            value = getattr(self, name)
            object.__setattr__(self, name, float(_check_nonnegative(value, name, finite=False)))
        object.__setattr__(self, "m_of_n", (m, n))


DO_365_LOGIC = AlertingLogic()
"""The alerting hysteresis of DAIDALUS's DO-365 configurations: 2 of 4, 5 s, 4 s."""


def alert_levels(
    times_to_volume: ArrayLike,
    times: ArrayLike,
    alerting_times: ArrayLike = ALERTING_TIMES_PHASE_I,
    logic: AlertingLogic = DO_365_LOGIC,
    *,
    pair: ArrayLike | None = None,
) -> NDArray[np.int64]:
    """DAIDALUS's alert level of each record: alerting times, M of N, hysteresis, persistence.

    A record's raw level is the highest level ``i`` (1-based) whose volume is
    entered within its alerting time,
    ``times_to_volume[:, i-1] <= alerting_times[..., i-1]``, and 0 if none is.
    Each aircraft pair's records are then filtered in time order, as DAIDALUS
    v2's alerting hysteresis does (``logic``):

    - **M of N.** The level is the highest ``L`` that at least ``M`` of the
      pair's last ``N`` raw levels reach. A pair's first record, or its first
      after a reset, counts ``M`` times, so its level is reported at once; after
      it, an alert is raised on its ``M``-th record and would drop ``N - M + 1``
      records after its last. ``M = 0`` turns the filter off (DAIDALUS's
      ``alerting_m = 0``).
    - **Hysteresis.** The filter starts afresh (a reset) at a record more than
      ``hysteresis_time`` after the pair's last one, or earlier than it. So with
      ``hysteresis_time = 0`` every record is its own raw level.
    - **Persistence.** An alert raised at time ``t0`` does not drop before
      ``t0 + persistence_time`` (it may rise); a reset ends it.
    - A record at the same time as the pair's last one repeats its level and
      is not counted.

    For DAIDALUS's own output on ``H1.daa`` (``DO_365B_no_SUM``: 55, 55 and
    25 s, 2 of 4, 5 s and 4 s, with this module's :func:`time_to_wcv`) and on
    ``H1_SUM.daa`` (``DO_365B_SUM``: 50, 50 and 25 s, applied to the times its
    gold file prints) this gives every row. Neither file can show the
    hysteresis or the persistence: their records are 1 s apart and every alert
    lasts longer than 4 s. Those two rules are taken from DAIDALUS v2's
    ``AlertingHysteresis`` and ``MofN``, checked against a record-by-record
    model of them in the tests.

    Not modelled: DAIDALUS's early alerting, which looks at its guidance bands
    within ``early_alerting_time``. No record of either gold file alerts early.

    Parameters
    ----------
    times_to_volume : array_like, shape (k, levels)
        Each record's time (s) to each level's volume (:func:`time_to_wcv`;
        ``inf`` for never, 0 inside).
    times : array_like, shape (k,)
        Each record's time, s (finite).
    alerting_times : array_like, shape (levels,) or (k, levels)
        s (finite, >= 0), of each level, for all records or record by record
        (traffic of different alerters); default DO_365B's DWC_Phase_I.
    logic : AlertingLogic
        Default DAIDALUS's DO-365 configurations'.
    pair : array_like of int, shape (k,), optional
        Which pair (ownship, traffic aircraft) each record is of; each pair is
        filtered on its own records, taken in the order given (time order).
        Default: all one pair.

    Returns
    -------
    ndarray of int64, shape (k,)
        0 (none) to ``levels``.

    Examples
    --------
    A volume entered within the alerting time at the third and fourth records,
    1 s apart: the alert comes on the fourth (2 of 4, at 3 s). M of N would drop
    it at 6 s, three records after the last; persistence holds it until 7 s.

    >>> t = [[90.0], [60.0], [50.0], [40.0]] + [[np.inf]] * 4
    >>> alert_levels(t, [0, 1, 2, 3, 4, 5, 6, 7], [55.0]).tolist()
    [0, 0, 0, 1, 1, 1, 1, 0]

    Records 10 s apart: each starts afresh, so each is its own raw level.

    >>> alert_levels(t, [0, 10, 20, 30, 40, 50, 60, 70], [55.0]).tolist()
    [0, 0, 1, 1, 0, 0, 0, 0]
    """
    tv = np.asarray(times_to_volume, dtype=float)
    if tv.ndim != 2:
        raise InputError(f"expected shape (k, levels), got {tv.shape}", field="times_to_volume")
    if np.isnan(tv).any() or (tv < 0.0).any():
        raise InputError("must be >= 0 (inf for never), not NaN", field="times_to_volume")
    k, levels = tv.shape
    if levels == 0:
        raise InputError("expected at least one level", field="times_to_volume")
    t = np.asarray(times, dtype=float)
    if t.shape != (k,):
        raise InputError(f"expected shape ({k},), got {t.shape}", field="times")
    if not np.all(np.isfinite(t)):
        raise InputError("must be finite", field="times")
    at = _check_nonnegative(alerting_times, "alerting_times", finite=True)
    if at.shape not in ((levels,), (k, levels)):
        raise InputError(
            f"expected shape ({levels},) or ({k}, {levels}), one time per level",
            field="alerting_times",
            value=alerting_times,
        )
    if not isinstance(logic, AlertingLogic):
        raise InputError("expected an AlertingLogic", field="logic", value=logic)
    m, n = logic.m_of_n
    group = np.zeros(k, dtype=np.int64) if pair is None else np.asarray(pair)
    if group.shape != (k,):
        raise InputError(f"expected shape ({k},), got {group.shape}", field="pair")
    hit = tv <= at
    raw = np.where(hit.any(axis=1), levels - np.argmax(hit[:, ::-1], axis=1), 0)
    order = np.lexsort((np.arange(k), group))  # by pair, then as given: pairs contiguous
    new_pair = np.ones(k, dtype=bool)
    new_pair[1:] = group[order][1:] != group[order][:-1]
    sorted_t = t[order]
    # a record at its pair's last time repeats that record's level (DAIDALUS answers
    # it from its last alert, without counting it)
    fed = new_pair.copy()
    fed[1:] |= sorted_t[1:] != sorted_t[:-1]
    position = np.arange(k)
    source = np.maximum.accumulate(np.where(fed, position, 0))  # the counted record it repeats
    counted = order[fed]
    level = _filtered_levels(
        raw[counted], t[counted], new_pair[fed], levels, m, n,
        logic.hysteresis_time, logic.persistence_time,
    )  # fmt: skip
    out = np.empty(k, dtype=np.int64)
    out[order] = level[np.cumsum(fed)[source] - 1]
    return out


def _filtered_levels(
    raw: NDArray,
    t: NDArray,
    new_pair: NDArray[np.bool_],
    levels: int,
    m: int,
    n: int,
    hysteresis: float,
    persistence: float,
) -> NDArray[np.int64]:
    """:func:`alert_levels`'s M of N, hysteresis and persistence over records of distinct times.

    ``raw``, ``t`` and ``new_pair`` are in pair order, then time order, each pair's
    first record marked by ``new_pair``.
    """
    k = raw.size
    if k == 0:
        return np.zeros(0, dtype=np.int64)
    step = np.diff(t, prepend=np.nan)
    with np.errstate(invalid="ignore"):
        reset = new_pair | ~(step > 0.0) | (step > hysteresis)
    position = np.arange(k)
    first = np.maximum.accumulate(np.where(reset, position, 0))  # the record last reset at
    if m == 0:
        mofn = raw.astype(np.int64)
    else:
        lo = np.maximum(position - n + 1, first)  # the window: records lo..position
        # a reset fills the window with M copies of its record's level (one of them
        # that record itself), pushed out one by one by the records after it
        seeds = np.maximum(m - 1 - (position - first), 0)
        mofn = np.zeros(k, dtype=np.int64)
        for target in range(1, levels + 1):  # how many of the window reach each level
            reach = np.concatenate([[0], np.cumsum(raw >= target)])
            count = reach[position + 1] - reach[lo] + seeds * (raw[first] >= target)
            mofn = np.where(count >= m, target, mofn)
    if persistence == 0.0:
        return mofn
    # persistence: a pass over the runs of one M-of-N level, each starting at a
    # change of level or a reset; in a run the level held can only drop, once
    out = mofn.copy()
    start = reset.copy()
    start[1:] |= mofn[1:] != mofn[:-1]
    starts = np.flatnonzero(start).tolist()
    ends = [*starts[1:], k]
    run_levels = mofn[starts].tolist()
    run_resets = reset[starts].tolist()
    run_times = t[starts].tolist()
    last, raised = -1, math.nan  # DAIDALUS's last alert and the time it was raised
    for a, b, level, fresh, t_a in zip(
        starts, ends, run_levels, run_resets, run_times, strict=True
    ):
        if fresh:
            last, raised = -1, math.nan
        if last > 0 and level < last and t_a - raised < persistence:  # (NaN: False)
            held = a + int(np.searchsorted(t[a:b] - raised, persistence, side="left"))
            out[a:held] = last
            if held < b:
                last = level
        else:
            if level > last and level > 0:
                raised = t_a
            last = level
    return out


@dataclass(frozen=True)
class WcvVolume:
    """A WCV_TAUMOD well-clear volume: the detector of one DAIDALUS alert level, SI.

    Attributes
    ----------
    dthr : float
        Distance threshold (also TAUMOD's DMOD), m.
    zthr : float
        Vertical threshold, m.
    tthr : float
        Modified-tau threshold, s.
    tcoa : float
        Time-to-co-altitude threshold, s.
    sum : bool
        DAIDALUS's WCV_TAUMOD_SUM: the volume is widened by the pair's stated
        sensor uncertainty (:mod:`uavoid.conflict.sum`).
    """

    dthr: float = DMOD_PHASE_I
    zthr: float = ZTHR_ALERTS[1]
    tthr: float = TTHR_PHASE_I
    tcoa: float = 0.0
    sum: bool = False

    def __post_init__(self) -> None:
        for name in ("dthr", "zthr", "tthr", "tcoa"):
            value = getattr(self, name)
            object.__setattr__(self, name, float(_check_nonnegative(value, name, finite=True)))
        if not isinstance(self.sum, bool):
            raise InputError("expected True or False", field="sum", value=self.sum)


@dataclass(frozen=True)
class CylinderVolume:
    """DAIDALUS's CD3D volume (ACCoRD's ``CDCylinder``): a cylinder about the ownship, SI.

    Violated while the horizontal distance is less than ``d`` and the vertical
    one less than ``h`` (:func:`time_to_cylinder`), whatever the closure: no
    modified tau, no time to co-altitude. Sensor uncertainty does not widen it
    (DAIDALUS's cylinder ignores the errors SUM passes it).

    Attributes
    ----------
    d : float
        Horizontal distance threshold (the cylinder's radius), m.
    h : float
        Vertical threshold (its half-height), m.
    """

    d: float = 5.0 * NMI
    h: float = 1000.0 * FT

    def __post_init__(self) -> None:
        for name in ("d", "h"):
            value = getattr(self, name)
            object.__setattr__(self, name, float(_check_nonnegative(value, name, finite=True)))

    @property
    def dthr(self) -> float:
        """m: ``d``, the horizontal threshold under a WCV volume's name."""
        return self.d

    @property
    def tthr(self) -> float:
        """s: 0, a cylinder has no modified-tau threshold."""
        return 0.0

    @property
    def sum(self) -> bool:
        """False: a cylinder is not widened by the sensor uncertainty."""
        return False


Volume = WcvVolume | CylinderVolume | TcasVolume
"""A volume of alert of one level: DAIDALUS's WCV_TAUMOD (or _SUM), its CD3D cylinder,
or a TCAS II table (:class:`uavoid.conflict.tcas.TcasVolume`)."""


@dataclass(frozen=True)
class Alerter:
    """A DAIDALUS alerter: the volume and the alerting time of each alert level.

    Attributes
    ----------
    name : str
        As in DAIDALUS's configuration (``DWC_Phase_I``).
    volumes : tuple of WcvVolume, CylinderVolume or TcasVolume
        Of levels 1, 2, ... (1 preventive, 2 corrective, 3 warning in DO-365).
    alerting_times : tuple of float
        s, one per level: a level is raised when its volume is entered within it.
    regions : tuple of str, or None
        DAIDALUS's bands region of each level (:data:`REGIONS`: ``NONE``,
        ``FAR``, ``MID`` or ``NEAR``; DO-365's are ``NONE``, ``MID``, ``NEAR``),
        which the direction bands need (:mod:`uavoid.conflict.bands`); None
        where not known (the alerting does not use them).
    """

    name: str
    volumes: tuple[Volume, ...]
    alerting_times: tuple[float, ...]
    regions: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        volumes = tuple(self.volumes)
        if not volumes or not all(isinstance(v, Volume) for v in volumes):
            raise InputError(
                "expected one WcvVolume, CylinderVolume or TcasVolume or more",
                field="volumes",
                value=self.volumes,
            )
        at = _check_nonnegative(self.alerting_times, "alerting_times", finite=True)
        if at.shape != (len(volumes),):
            raise InputError(
                f"expected {len(volumes)} alerting times, one per level",
                field="alerting_times",
                value=self.alerting_times,
            )
        object.__setattr__(self, "volumes", volumes)
        object.__setattr__(self, "alerting_times", tuple(at.tolist()))
        if self.regions is not None:
            regions = tuple(self.regions)
            if len(regions) != len(volumes) or not all(
                isinstance(r, str) and r in REGIONS for r in regions
            ):
                raise InputError(
                    f"expected {len(volumes)} of {', '.join(REGIONS)}, one per level",
                    field="regions",
                    value=self.regions,
                )
            object.__setattr__(self, "regions", regions)

    def level_of_region(self, region: str) -> int:
        """The first level (1-based) whose region is ``region``, 0 if none (DAIDALUS's
        ``alertLevelForRegion``)."""
        if self.regions is None:
            raise InputError(
                f"alerter {self.name} has no regions (needed for bands)", field="regions"
            )
        return self.regions.index(region) + 1 if region in self.regions else 0


REGIONS = ("NONE", "FAR", "MID", "NEAR")
"""DAIDALUS's bands regions of an alert level, least severe first."""
DO_365_REGIONS = ("NONE", "MID", "NEAR")
"""The regions of DO-365's alert levels 1, 2, 3 in DAIDALUS's configurations (a
preventive alert has no bands)."""


@dataclass(frozen=True)
class BandsParameters:
    """DAIDALUS's parameters of its horizontal direction bands, SI (DO_365B_no_SUM's).

    Attributes
    ----------
    turn_rate : float
        ``turn_rate``, rad/s: the ownship turns at it onto each direction.
    bank_angle : float
        ``bank_angle``, rad: used for the turn rate where ``turn_rate`` is 0
        (``g tan(bank) / ground speed``); with both 0 the bands are instantaneous.
    step : float
        ``step_hdir``, rad: the directions' granularity.
    left, right : float
        ``left_hdir``, ``right_hdir``, rad: how far from the current track, 0 to pi.
    recovery : bool
        ``recovery_hdir``: recovery bands where the corrective region saturates.
    min_horizontal_recovery, min_vertical_recovery : float
        m: the cylinder a recovery manoeuvre keeps out of.
    recovery_stability_time : float
        s, added to the time of recovery found.
    ca_bands : bool
        ``ca_bands``: shrink the recovery cylinder by ``ca_factor`` until a
        recovery is found or it reaches the NMAC cylinder.
    ca_factor : float
        0 < ``ca_factor`` < 1.
    horizontal_nmac, vertical_nmac : float
        m: the near-mid-air-collision cylinder.
    """

    turn_rate: float = 3.0 * DEG
    bank_angle: float = 0.0
    step: float = 1.0 * DEG
    left: float = math.pi
    right: float = math.pi
    recovery: bool = True
    min_horizontal_recovery: float = 0.66 * NMI
    min_vertical_recovery: float = 450.0 * FT
    recovery_stability_time: float = 3.0
    ca_bands: bool = True
    ca_factor: float = 0.1
    horizontal_nmac: float = 500.0 * FT
    vertical_nmac: float = 100.0 * FT

    def __post_init__(self) -> None:
        for name in ("turn_rate", "bank_angle", "min_horizontal_recovery",
                     "min_vertical_recovery", "recovery_stability_time", "horizontal_nmac",
                     "vertical_nmac"):  # fmt: skip
            value = float(_check_nonnegative(getattr(self, name), name, finite=True))
            object.__setattr__(self, name, value)
        # (name, low, high, whether each end is excluded)
        for name, low, high, open_low, open_high in (
            ("step", 0.0, math.pi, True, False),
            ("left", 0.0, math.pi, False, False),
            ("right", 0.0, math.pi, False, False),
            ("ca_factor", 0.0, 1.0, True, True),
            ("bank_angle", 0.0, math.pi / 2, False, True),
        ):
            value = float(getattr(self, name))
            above = value > low if open_low else value >= low
            below = value < high if open_high else value <= high
            if not (above and below):
                brackets = (
                    ("(" if open_low else "[") + f"{low:g}, {high:g}" + (")" if open_high else "]")
                )
                raise InputError(f"expected a value in {brackets}", field=name,
                                 value=getattr(self, name))  # fmt: skip
            object.__setattr__(self, name, value)
        for name in ("recovery", "ca_bands"):
            if not isinstance(getattr(self, name), bool):
                raise InputError("expected True or False", field=name, value=getattr(self, name))


DO_365_SUM_PARAMETERS = SumParameters()
"""The z-scores of DAIDALUS's DO-365 configurations (used by their SUM volumes)."""

DWC_PHASE_I = Alerter(
    "DWC_Phase_I",
    tuple(WcvVolume(zthr=z) for z in ZTHR_ALERTS),
    ALERTING_TIMES_PHASE_I,
    DO_365_REGIONS,
)
"""DO-365 Phase I's alerter (DAIDALUS's ``DO_365B_no_SUM``): 0.66 nmi, 35 s; 700,
450 and 450 ft; 55, 55 and 25 s."""
DWC_PHASE_II = Alerter(
    "DWC_Phase_II",
    (WcvVolume(dthr=1500.0 * FT, zthr=450.0 * FT, tthr=0.0),) * 3,
    (45.0, 45.0, 45.0),
    DO_365_REGIONS,
)
"""DO-365A Phase II's alerter (terminal area): 1500 ft, TTHR 0, 450 ft; 45 s each."""
DWC_NON_COOP = Alerter(
    "DWC_Non_Coop",
    (WcvVolume(dthr=2200.0 * FT, zthr=450.0 * FT, tthr=0.0),) * 3,
    (55.0, 55.0, 25.0),
    DO_365_REGIONS,
)
"""DO-365B's alerter of non-cooperative traffic: 2200 ft, TTHR 0, 450 ft; 55, 55, 25 s."""


@dataclass(frozen=True)
class DaidalusConfig:
    """What uavoid reads of a DAIDALUS configuration: its alerters and alerting logic.

    :func:`uavoid.io.daa_config.read_daidalus_config` reads one from DAIDALUS's
    ``.conf`` file; :data:`DO_365B_NO_SUM` is DAIDALUS's ``DO_365B_no_SUM.conf``.

    Attributes
    ----------
    name : str
        For messages and headers.
    alerters : tuple of Alerter
        Alerter 1, 2, ...: the one of each traffic aircraft is the index in its
        file's ``alerter`` column (or the ownship's, with ``ownship_centric``).
    lookahead : float
        DAIDALUS's ``lookahead_time``, s.
    logic : AlertingLogic
        ``alerting_m``, ``alerting_n``, ``hysteresis_time``, ``persistence_time``.
    corrective_level : int
        Alerter 1's corrective level (the first whose region is at least
        ``corrective_region``); its DTHR is the DMOD of DAIDALUS's TAUMOD column.
    ownship_centric : bool
        DAIDALUS's ``ownship_centric_alerting``.
    sum_parameters : SumParameters
        The z-scores of the errors, for the volumes with ``sum``.
    bands : BandsParameters
        Of the horizontal direction bands (:mod:`uavoid.conflict.bands`).
    """

    name: str = "DO_365B_no_SUM"
    alerters: tuple[Alerter, ...] = (DWC_PHASE_I, DWC_PHASE_II, DWC_NON_COOP)
    lookahead: float = LOOKAHEAD
    logic: AlertingLogic = DO_365_LOGIC
    corrective_level: int = 2
    ownship_centric: bool = False
    sum_parameters: SumParameters = DO_365_SUM_PARAMETERS
    bands: BandsParameters = BandsParameters()

    def __post_init__(self) -> None:
        alerters = tuple(self.alerters)
        if not alerters or not all(isinstance(a, Alerter) for a in alerters):
            raise InputError("expected one Alerter or more", field="alerters", value=self.alerters)
        lookahead = float(_check_nonnegative(self.lookahead, "lookahead", finite=False))
        if not isinstance(self.logic, AlertingLogic):
            raise InputError("expected an AlertingLogic", field="logic", value=self.logic)
        if not isinstance(self.sum_parameters, SumParameters):
            raise InputError(
                "expected a SumParameters", field="sum_parameters", value=self.sum_parameters
            )
        if not isinstance(self.bands, BandsParameters):
            raise InputError("expected a BandsParameters", field="bands", value=self.bands)
        level = self.corrective_level
        if not (isinstance(level, int) and 1 <= level <= len(alerters[0].volumes)):
            raise InputError(
                f"expected a level of alerter 1, 1 to {len(alerters[0].volumes)}",
                field="corrective_level",
                value=level,
            )
        object.__setattr__(self, "alerters", alerters)
        object.__setattr__(self, "lookahead", lookahead)

    @property
    def max_levels(self) -> int:
        """The most alert levels of any alerter."""
        return max(len(a.volumes) for a in self.alerters)

    @property
    def corrective_volume(self) -> Volume:
        """Alerter 1's corrective level's volume."""
        return self.alerters[0].volumes[self.corrective_level - 1]

    @property
    def dmod(self) -> float:
        """m: the corrective volume's DTHR, the DMOD of DAIDALUS's TAUMOD column.

        A cylinder's ``d`` where the corrective volume is one (DAIDALUS then
        prints no TAUMOD column, :attr:`has_taumod`).
        """
        return self.corrective_volume.dthr

    @property
    def has_taumod(self) -> bool:
        """Whether DAIDALUS's alerting output has its TAUMOD column: a WCV corrective volume."""
        return isinstance(self.corrective_volume, WcvVolume)

    def overridden(
        self,
        *,
        dthr: float | None = None,
        tthr: float | None = None,
        alerting_times: Sequence[float] | None = None,
        lookahead: float | None = None,
        logic: AlertingLogic | None = None,
    ) -> DaidalusConfig:
        """The configuration with the values given replaced in every alerter and level.

        ``dthr`` is also a cylinder's ``d``. An error names ``tthr`` where a
        volume is not a WCV one (a cylinder has none, a TCAS table one per
        sensitivity level) and ``dthr`` where one is a TCAS table.

        Examples
        --------
        >>> DO_365B_NO_SUM.overridden(dthr=500.0).alerters[2].volumes[0].dthr
        500.0
        """
        kinds = {type(v) for a in self.alerters for v in a.volumes}
        if tthr is not None and kinds != {WcvVolume}:
            raise InputError(
                f"{self.name} has volumes without one TTHR (a cylinder, a TCAS table)",
                field="tthr",
                value=tthr,
            )
        if dthr is not None and TcasVolume in kinds:
            raise InputError(
                f"{self.name}'s TCAS tables have a DMOD per sensitivity level, not one DTHR",
                field="dthr",
                value=dthr,
            )
        alerters = []
        for alerter in self.alerters:
            volumes = tuple(
                replace(
                    v,
                    dthr=v.dthr if dthr is None else dthr,
                    tthr=v.tthr if tthr is None else tthr,
                )
                if isinstance(v, WcvVolume)
                else replace(v, d=v.d if dthr is None else dthr)
                if isinstance(v, CylinderVolume)
                else v
                for v in alerter.volumes
            )
            times = alerter.alerting_times if alerting_times is None else tuple(alerting_times)
            alerters.append(Alerter(alerter.name, volumes, times, alerter.regions))
        return replace(
            self,
            alerters=tuple(alerters),
            lookahead=self.lookahead if lookahead is None else lookahead,
            logic=self.logic if logic is None else logic,
        )


DO_365B_NO_SUM = DaidalusConfig()
"""DAIDALUS's ``DO_365B_no_SUM.conf``: alerters DWC_Phase_I, DWC_Phase_II and
DWC_Non_Coop, 180 s, 2 of 4, 5 s, 4 s, corrective level 2 (a test compares it with
the file read)."""


def volume_alerts(
    rel_pos: ArrayLike,
    rel_vel: ArrayLike,
    times: ArrayLike,
    config: DaidalusConfig = DO_365B_NO_SUM,
    *,
    alerter: ArrayLike = 1,
    errors: ArrayLike | None = None,
    ownship: ArrayLike | None = None,
    pair: ArrayLike | None = None,
) -> tuple[NDArray, NDArray[np.int64]]:
    """The times to the volumes of alert and the alert levels of records, as DAIDALUS.

    For each record, :func:`time_to_wcv` (or :func:`time_to_cylinder`,
    :func:`uavoid.conflict.tcas.time_to_tcas`) for each level's volume of its
    alerter (over the configuration's lookahead), then
    :func:`alert_levels` with that alerter's alerting times and the
    configuration's logic.

    Parameters
    ----------
    rel_pos, rel_vel : array_like, shape (k, 3)
        Intruder minus ownship position (m) and velocity (m/s) of each record.
    times : array_like, shape (k,)
        Each record's time, s.
    config : DaidalusConfig
        Default DAIDALUS's ``DO_365B_no_SUM``.
    alerter : array_like of int, shape () or (k,)
        Each record's alerter, 1-based into ``config.alerters``.
    errors : array_like, shape (k, 4), optional
        Each record's pair errors ``s_err, sz_err, v_err, vz_err`` (m, m, m/s,
        m/s; :func:`uavoid.conflict.sum.pair_errors`), for the volumes with
        ``sum``; without them (or where all four are 0) those are the plain
        volumes.
    ownship : array_like, shape (k, 2), optional
        Each record's ownship altitude (m) and vertical speed (m/s), which pick
        a TCAS table's sensitivity levels; needed only with one.
    pair
        As :func:`alert_levels`.

    Returns
    -------
    times : ndarray, shape (k, config.max_levels)
        s to the volume of each level; NaN beyond the levels of a record's alerter.
    levels : ndarray of int64, shape (k,)

    Examples
    --------
    Head-on at 200 m/s closing from 8 km, then from 7.8 km a second later: TAUMOD
    reaches 35 s at 7.2 km, 3.96 s away, within every alerting time. The warning
    comes at the first record (a pair's first record counts M times).

    >>> rel_pos = [[8000.0, 0.0, 0.0], [7800.0, 0.0, 0.0]]
    >>> times, levels = volume_alerts(rel_pos, [[-200.0, 0.0, 0.0]] * 2, [0.0, 1.0])
    >>> np.round(times[:, 0], 2).tolist(), levels.tolist()
    ([3.96, 2.96], [3, 3])

    As non-cooperative traffic (alerter 3: DTHR 2200 ft, TTHR 0), 36.65 s away:
    a corrective alert.

    >>> times, levels = volume_alerts(rel_pos, [[-200.0, 0.0, 0.0]] * 2, [0.0, 1.0], alerter=3)
    >>> np.round(times[:, 0], 2).tolist(), levels.tolist()
    ([36.65, 35.65], [2, 2])
    """
    if not isinstance(config, DaidalusConfig):
        raise InputError("expected a DaidalusConfig", field="config", value=config)
    s = np.asarray(rel_pos, dtype=float)
    v = np.asarray(rel_vel, dtype=float)
    if s.ndim != 2 or s.shape != v.shape:
        raise InputError(
            f"expected two arrays of shape (k, 3), got {s.shape} and {v.shape}", field="rel_pos"
        )
    k = s.shape[0]
    which = np.asarray(alerter)
    if which.dtype.kind not in "iu" or which.ndim > 1:
        raise InputError("expected integers, one per record", field="alerter", value=alerter)
    which = np.broadcast_to(which, (k,)) if which.ndim == 0 else which
    if which.shape != (k,):
        raise InputError(f"expected shape ({k},), got {which.shape}", field="alerter")
    bad = (which < 1) | (which > len(config.alerters))
    if bad.any():
        raise InputError(
            f"expected an alerter of {config.name}, 1 to {len(config.alerters)}",
            field="alerter",
            value=int(which[bad][0]),
        )
    err = np.zeros((k, 4)) if errors is None else np.asarray(errors, dtype=float)
    if err.shape != (k, 4) or not (np.all(np.isfinite(err)) and np.all(err >= 0.0)):
        raise InputError(f"expected finite errors >= 0 of shape ({k}, 4)", field="errors")
    tcas = any(isinstance(v, TcasVolume) for a in config.alerters for v in a.volumes)
    own = None if ownship is None else np.asarray(ownship, dtype=float)
    if tcas and (own is None or own.shape != (k, 2) or not np.all(np.isfinite(own))):
        raise InputError(
            f"expected the ownship's finite altitudes and vertical speeds, shape ({k}, 2), "
            f"for {config.name}'s TCAS tables",
            field="ownship",
        )
    to_volume = np.full((k, config.max_levels), np.nan)
    alerting_times = np.zeros((k, config.max_levels))  # (levels beyond: never entered)
    for index, one in enumerate(config.alerters, start=1):
        mine = np.flatnonzero(which == index)
        if mine.size == 0:
            continue
        for level, volume in enumerate(one.volumes):
            if isinstance(volume, CylinderVolume):
                to_volume[mine, level] = time_to_cylinder(
                    s[mine], v[mine], d=volume.d, h=volume.h, lookahead=config.lookahead
                )
                continue
            if isinstance(volume, TcasVolume):
                assert own is not None  # (checked above)
                to_volume[mine, level] = time_to_tcas(
                    s[mine], v[mine], own[mine, 0], own[mine, 1], volume,
                    lookahead=config.lookahead,
                )  # fmt: skip
                continue
            to_volume[mine, level] = time_to_wcv(
                s[mine], v[mine], dthr=volume.dthr, zthr=volume.zthr, tthr=volume.tthr,
                tcoa=volume.tcoa, lookahead=config.lookahead,
            )  # fmt: skip
            if volume.sum:
                _widen(to_volume[:, level], mine, s, v, err, volume, config.lookahead)
        alerting_times[mine, : len(one.alerting_times)] = one.alerting_times
    entered = np.where(np.isnan(to_volume), np.inf, to_volume)
    return to_volume, alert_levels(entered, times, alerting_times, config.logic, pair=pair)


def _widen(
    out: NDArray,
    rows: NDArray[np.intp],
    s: NDArray,
    v: NDArray,
    err: NDArray,
    volume: WcvVolume,
    lookahead: float,
) -> None:
    """The SUM volume's times (record by record) where a record states errors."""
    for row in rows[np.any(err[rows] > 0.0, axis=1)].tolist():
        out[row] = time_to_wcv_sum(
            tuple((-s[row]).tolist()), tuple((-v[row]).tolist()),  # (own minus intruder)
            dthr=volume.dthr, zthr=volume.zthr, tthr=volume.tthr, tcoa=volume.tcoa,
            lookahead=lookahead, errors=SumErrors(*err[row].tolist()),
        )  # fmt: skip
