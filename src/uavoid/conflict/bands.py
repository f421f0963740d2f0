"""DAIDALUS's horizontal direction bands: which tracks lead to a conflict, and how soon.

DAIDALUS (v2, the reference implementation of DO-365's guidance) turns the
ownship, in imagination, onto every track ``step`` apart to its left and right:
it turns at the configuration's turn rate (or the rate of its bank angle) until
on the track, then flies straight; the traffic flies straight at its current
velocity. A track is in conflict (red) for an alert level when that manoeuvre
enters the level's volume. :func:`direction_bands` computes it the way DAIDALUS
does (its ``DaidalusDirBands`` and ``DaidalusIntegerBands``), each rule a fact
of its source re-derived here:

- The ``k``-th track of a side is reached after ``t_k = k step / turn_rate``.
  It is red if the ownship is in the volume at any ``t_j``, ``j <= k`` (the turn
  is checked at those instants only) or if the straight flight from ``t_k`` on
  enters it within ``[t_k, min(lookahead, T + t_k)]``, where ``T`` is the
  lookahead for an aircraft the current track conflicts with (within the level's
  alerting time) and the alerting time for the others. With no turn rate and no
  bank angle the bands are instantaneous: every track is flown straight from now.
- The conflict-free (NONE) tracks of a region (``NEAR``, ``MID``, ``FAR``) are
  those free of every aircraft's first level of that region
  (:attr:`uavoid.conflict.do365.Alerter.regions`; a level whose region is
  ``NONE``, DO-365's preventive one, has no bands). A run of conflict-free
  tracks is a band from its first to its last track; a lone track is none.
  Regions are taken most severe first, a track's colour being the most severe
  whose bands it is not in, and the ones after the first region with no
  conflict-free track at all are not computed.
- Where a region at least as severe as the corrective one has none, and
  ``recovery`` is set, the recovery bands: tracks that leave the corrective
  volumes of every aircraft of the corrective region from the earliest time
  ``B`` they can (found by bisection to within 0.5 s, plus
  ``recovery_stability_time``), staying out of the recovery cylinder
  (``min_horizontal_recovery``, ``min_vertical_recovery``) until then, the
  cylinder shrunk by ``ca_factor`` while no track does so (``ca_bands``) down to
  the NMAC cylinder, below which there is no recovery.

Ranges are courses, radians clockwise from north in ``[0, 2 pi]`` (DAIDALUS's
absolute track bands); a band across north is two ranges. Not modelled: the
bands' hysteresis and persistence, early alerting times, the terminal-area
logic, sensor uncertainty (SUM's volumes are refused) and TCAS II's tables
(refused), wind (tracks are ground tracks), and the speed, vertical-speed and
altitude bands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.conflict.do365 import (
    DO_365B_NO_SUM,
    BandsParameters,
    CylinderVolume,
    DaidalusConfig,
    Volume,
    WcvVolume,
    _cylinder_interval,
    _wcv_interval,
)
from uavoid.errors import InputError
from uavoid.units import G0

__all__ = ["BAND_REGIONS", "DirectionBands", "check_config", "direction_bands"]

BAND_REGIONS = ("NONE", "FAR", "MID", "NEAR", "RECOVERY")
"""The regions of a range, least severe first (DAIDALUS's ``BandsRegion`` order)."""

_EPS = 1e-9  # relative tolerance of DAIDALUS's "almost" comparisons of angles


@dataclass(frozen=True)
class DirectionBands:
    """The horizontal direction bands at one time.

    Attributes
    ----------
    low, high : ndarray, shape (m,)
        The ranges, courses in rad clockwise from north, ``0 <= low < high <=
        2 pi``, in order, together covering the directions searched (all of
        them with DAIDALUS's default 180 degrees each side).
    region : ndarray of int, shape (m,)
        Each range's region, an index into :data:`BAND_REGIONS`.
    course : float
        The ownship's track, rad clockwise from north.
    recovery_time : float
        s: the time by which the recovery bands regain well clear; NaN where
        none were computed, ``-inf`` where no track recovers.
    recovery_factor : int
        How many times the recovery cylinder was shrunk by ``ca_factor``.
    """

    low: NDArray[np.float64]
    high: NDArray[np.float64]
    region: NDArray[np.intp]
    course: float
    recovery_time: float = math.nan
    recovery_factor: int = 0

    def region_at(self, course: float) -> str:
        """The region of a course (rad clockwise from north); ``UNKNOWN`` outside the ranges.

        On the boundary of two ranges, as in DAIDALUS, a clear (``NONE`` or
        ``RECOVERY``) one wins, else the more severe.
        """
        c = float(course) % (2.0 * math.pi)
        if c == 0.0 and self.high.size and self.high[-1] >= 2.0 * math.pi:
            c_alt = 2.0 * math.pi  # (north is both ends of the circle)
        else:
            c_alt = c
        inside = ((self.low <= c) & (c <= self.high)) | ((self.low <= c_alt) & (c_alt <= self.high))
        if not inside.any():
            return "UNKNOWN"
        regions = self.region[inside].tolist()
        for clear in (BAND_REGIONS.index("RECOVERY"), BAND_REGIONS.index("NONE")):
            if clear in regions:
                return BAND_REGIONS[clear]
        return BAND_REGIONS[max(regions)]


_Modelled = WcvVolume | CylinderVolume
"""The volumes whose bands are computed."""


def _interval(volume: _Modelled, s: NDArray, v: NDArray) -> tuple[NDArray, NDArray, bool]:
    """The interval in the volume, and whether it is open (a cylinder's) or closed."""
    if isinstance(volume, CylinderVolume):
        return (*_cylinder_interval(s, v, volume.d, volume.h), True)
    return (*_wcv_interval(s, v, volume.dthr, volume.zthr, volume.tthr, volume.tcoa), False)


def _enters(interval: tuple[NDArray, NDArray, bool], a: NDArray, b: NDArray) -> NDArray:
    """Whether a straight projection, in a volume over ``interval`` (:func:`_interval`),
    is in it at some time of ``[a, b]``."""
    t_in, t_out, open_ = interval
    with np.errstate(invalid="ignore"):
        lo, hi = np.maximum(t_in, a), np.minimum(t_out, b)
        if open_:  # (a point window: strictly inside at it)
            return np.where(a < b, lo < hi, (t_in < a) & (a < t_out)) & (a <= b)
        return (lo <= hi) & (a <= b)


def _inside(interval: tuple[NDArray, NDArray, bool]) -> NDArray:
    """Whether the projection is in the volume now."""
    zero = np.zeros(np.shape(interval[0]))
    return _enters(interval, zero, zero)


def check_config(config: DaidalusConfig) -> None:
    """Refuse a configuration whose bands are not computed here, before any work.

    Raises
    ------
    InputError
        Naming ``regions`` for an alerter without them, ``config`` for a level
        with bands (a region other than ``NONE``) whose volume is SUM's or a
        TCAS II table.
    """
    for alerter in config.alerters:
        if alerter.regions is None:
            raise InputError(f"alerter {alerter.name} has no regions: no bands", field="regions")
        for volume, region in zip(alerter.volumes, alerter.regions, strict=True):
            if region != "NONE":
                _modelled(volume, "config")


def _modelled(volume: Volume, field: str) -> _Modelled:
    """The volume, if its bands are computed; else an error naming ``field``."""
    if isinstance(volume, CylinderVolume) or (isinstance(volume, WcvVolume) and not volume.sum):
        return volume
    kind = "SUM's" if isinstance(volume, WcvVolume) else "a TCAS II table"
    raise InputError(
        f"direction bands are computed for WCV_TAUMOD volumes and CD3D cylinders, not {kind}",
        field=field,
    )


class _Search:
    """The ownship's manoeuvres onto each direction and the traffic along them."""

    def __init__(
        self,
        own_pos: NDArray,
        own_vel: NDArray,
        traffic_pos: NDArray,
        traffic_vel: NDArray,
        params: BandsParameters,
        lookahead: float,
    ) -> None:
        gs = math.hypot(own_vel[0], own_vel[1])
        self.course = math.atan2(own_vel[0], own_vel[1]) % (2.0 * math.pi)
        rate = params.turn_rate
        if rate == 0.0 and params.bank_angle > 0.0:
            rate = G0 * math.tan(params.bank_angle) / gs
        self.instantaneous = rate == 0.0
        step = params.step
        self.step = step
        self.tstep = 0.0 if self.instantaneous else step / rate
        self.lookahead = lookahead
        # the steps to each side (DAIDALUS's maxdown / maxup), a side's last
        # direction at most pi away
        self.left, self.right = params.left, params.right
        self.max_left = self._steps(params.left, step)
        self.max_right = self._steps(params.right, step)
        # j = -max_left .. max_right: -j steps left of the track, j right
        j = np.arange(-self.max_left, self.max_right + 1)
        self.j = j
        k = np.abs(j)
        sign = np.where(j < 0, -1.0, 1.0)
        angle = self.course + j * step  # (the track flown after the turn)
        t = np.zeros(j.shape) if self.instantaneous else k * self.tstep
        vx, vy = gs * np.sin(angle), gs * np.cos(angle)
        if self.instantaneous:
            px = np.full(j.shape, own_pos[0])
            py = np.full(j.shape, own_pos[1])
        else:  # along the turn: the course c0 + sign rate t
            w = sign * rate
            px = own_pos[0] + gs * (math.cos(self.course) - np.cos(angle)) / w
            py = own_pos[1] + gs * (np.sin(angle) - math.sin(self.course)) / w
        pz = own_pos[2] + own_vel[2] * t
        own_p = np.stack([px, py, pz], axis=-1)
        own_v = np.stack([vx, vy, np.full(j.shape, own_vel[2])], axis=-1)
        self.t = t
        self.k = k
        # (traffic, direction, 3)
        self.rel_pos = traffic_pos[:, None, :] + traffic_vel[:, None, :] * t[:, None] - own_p
        self.rel_vel = traffic_vel[:, None, :] - own_v

    @staticmethod
    def _steps(limit: float, step: float) -> int:
        n = math.ceil(limit / step - _EPS)
        if n * step > math.pi * (1.0 + _EPS):
            n -= 1
        return max(n, 0)

    def green(
        self,
        aircraft: list[tuple[int, _Modelled, float]],
        b: float = 0.0,
        cylinder: CylinderVolume | None = None,
    ) -> NDArray[np.bool_]:
        """Whether each direction is free of every aircraft's volume (DAIDALUS's NONE).

        ``aircraft`` are (traffic index, volume, horizon T). With ``cylinder`` the
        recovery search's test: out of the volumes from ``B`` on and out of the
        cylinder until ``B``; for an aircraft whose horizon is shorter than ``B``,
        out of the cylinder over its horizon only.
        """
        t, lookahead = self.t, self.lookahead
        ok = np.ones(self.j.shape, dtype=bool)
        for i, own_volume, horizon in aircraft:
            s, v = self.rel_pos[i], self.rel_vel[i]
            volume, b_i, cyl = own_volume, b, cylinder
            if cylinder is not None and b > horizon:
                volume, b_i, cyl = cylinder, 0.0, None
            # (each volume's interval once, for the windows and the turn's instants)
            span = _interval(volume, s, v)
            cyl_span = None if cyl is None else _interval(cyl, s, v)
            end = np.minimum(lookahead, horizon + t)
            start = np.maximum(b_i, t)
            conflict = (t <= end) & (b_i <= end) & _enters(span, start - t, end - t)
            if cyl_span is not None:
                c_end = min(lookahead, b_i)
                conflict |= (t <= c_end) & _enters(cyl_span, np.zeros_like(t), c_end - t)
            red = conflict
            if not self.instantaneous:  # in the volume at one of the turn's instants
                ts = self.tstep
                soon = t < lookahead
                los = (
                    (self.k >= math.ceil(b_i / ts - _EPS))
                    & (self.k <= math.floor(lookahead / ts + _EPS))
                    & soon
                    & _inside(span)
                )
                if cyl_span is not None:
                    los |= (self.k <= math.floor(b_i / ts + _EPS)) & soon & _inside(cyl_span)
                red = red | _from_first(los, self.max_left)
            ok &= ~red
        return ok


def _from_first(los: NDArray[np.bool_], centre: int) -> NDArray[np.bool_]:
    """Directions at or beyond (from the track outwards) the first one with ``los``."""
    right = np.logical_or.accumulate(los[centre:])
    left = np.logical_or.accumulate(los[: centre + 1][::-1])[::-1]
    return np.concatenate([left[:-1], right])


def _segments_free(green: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """For each segment between neighbouring directions, whether a band covers it.

    A band runs from the first to the last of a run of conflict-free directions,
    so it covers exactly the segments with both ends free (a lone free direction
    is none).
    """
    return green[:-1] & green[1:]


def direction_bands(
    own_pos: ArrayLike,
    own_vel: ArrayLike,
    traffic_pos: ArrayLike,
    traffic_vel: ArrayLike,
    config: DaidalusConfig = DO_365B_NO_SUM,
    *,
    alerters: ArrayLike | None = None,
    parameters: BandsParameters | None = None,
) -> DirectionBands:
    """DAIDALUS's horizontal direction bands of the ownship at one time.

    Parameters
    ----------
    own_pos, own_vel : array_like, shape (3,)
        Ownship position (m) and velocity (m/s), east, north, up.
    traffic_pos, traffic_vel : array_like, shape (n, 3)
        Traffic positions and velocities, the same frame.
    config : DaidalusConfig
        Alerters (each level with its region), lookahead, corrective level and
        :class:`~uavoid.conflict.do365.BandsParameters`.
    alerters : array_like of int, shape (n,), optional
        Each aircraft's alerter, 1-based (default 1).
    parameters : BandsParameters, optional
        Replaces ``config.bands``.

    Returns
    -------
    DirectionBands

    Raises
    ------
    InputError
        For states of the wrong shape or not finite, an ownship without ground
        speed (``own_vel``), an infinite lookahead, an alerter out of range, an
        alerter without regions, or volumes the bands do not model (SUM's,
        TCAS II's).

    Examples
    --------
    Head-on at 200 m/s each from 20 km, flying north: the tracks within 8 degrees
    of north are red (a warning, the volume entered within 25 s), the others clear.

    >>> b = direction_bands([0, 0, 0], [0, 200, 0], [[0, 20000, 0]], [[0, -200, 0]])
    >>> [(round(math.degrees(lo)), round(math.degrees(hi)), BAND_REGIONS[r])
    ...  for lo, hi, r in zip(b.low.tolist(), b.high.tolist(), b.region.tolist())]
    [(0, 8, 'NEAR'), (8, 352, 'NONE'), (352, 360, 'NEAR')]
    >>> b.region_at(0.0), b.region_at(math.radians(90))
    ('NEAR', 'NONE')
    """
    params = config.bands if parameters is None else parameters
    if not math.isfinite(config.lookahead):  # (DaidalusConfig takes one, for alerting)
        raise InputError("the bands need a finite lookahead", field="lookahead",
                         value=config.lookahead)  # fmt: skip
    if not isinstance(params, BandsParameters):
        raise InputError("expected a BandsParameters", field="parameters", value=params)
    own_p = _vector(own_pos, "own_pos", (3,))
    own_v = _vector(own_vel, "own_vel", (3,))
    if math.hypot(own_v[0], own_v[1]) <= 0.0:
        raise InputError("the ownship has no ground speed: no direction bands", field="own_vel")
    tp = _vector(traffic_pos, "traffic_pos", (-1, 3))
    tv = _vector(traffic_vel, "traffic_vel", (tp.shape[0], 3))
    n = tp.shape[0]
    which = np.ones(n, dtype=np.intp) if alerters is None else np.asarray(alerters)
    if which.shape != (n,) or not np.issubdtype(which.dtype, np.integer):
        raise InputError(f"expected {n} integers", field="alerters", value=alerters)
    if n and (which.min() < 1 or which.max() > len(config.alerters)):
        raise InputError(f"expected 1 to {len(config.alerters)}", field="alerters",
                         value=alerters)  # fmt: skip
    corrective_alerter = config.alerters[0]
    if corrective_alerter.regions is None or any(
        config.alerters[a - 1].regions is None for a in set(which.tolist())
    ):
        raise InputError("an alerter without regions has no bands", field="regions")
    corrective = corrective_alerter.regions[config.corrective_level - 1]
    search = _Search(own_p, own_v, tp, tv, params, config.lookahead)
    lookahead = config.lookahead

    def members(region: str) -> list[tuple[int, _Modelled, float]]:
        out: list[tuple[int, _Modelled, float]] = []
        for i in range(n):
            alerter = config.alerters[which[i] - 1]
            level = alerter.level_of_region(region)
            if level == 0:
                continue
            volume = _modelled(alerter.volumes[level - 1], "config")
            at = alerter.alerting_times[level - 1]
            centre = search.max_left  # the current track, straight on
            s, v = search.rel_pos[i, centre], search.rel_vel[i, centre]
            t_in, t_out, _ = _interval(volume, s, v)
            # DAIDALUS's conflictBefore: entered (not just touched) within the
            # lookahead, now or before the alerting time
            with np.errstate(invalid="ignore"):
                start = np.maximum(t_in, 0.0)
                entered = start < np.minimum(t_out, lookahead)
                now_conflict = bool(entered & ((start == 0.0) | (start < at)))
            out.append((i, volume, lookahead if now_conflict else min(lookahead, at)))
        return out

    severity = {name: BAND_REGIONS.index(name) for name in BAND_REGIONS}
    segments = search.j.shape[0] - 1
    colour = np.zeros(segments, dtype=np.intp)
    recovery_time, factor = math.nan, 0
    present = {r for a in config.alerters for r in (a.regions or ()) if r != "NONE"}
    for region in ("NEAR", "MID", "FAR"):
        if region not in present:
            continue
        green = search.green(members(region))
        free = _segments_free(green)
        colour = np.where(free, colour, np.maximum(colour, severity[region]))
        if free.any():
            continue
        if params.recovery and severity[region] >= severity[corrective]:
            recovery_green, recovery_time, factor = _recovery(
                search, members(corrective), params, lookahead
            )
            if recovery_green is not None:
                rfree = _segments_free(recovery_green)
                colour = np.where(rfree, severity["RECOVERY"], colour)
        break
    low, high, region_of = _ranges(search, colour)
    return DirectionBands(low, high, region_of, search.course, recovery_time, factor)


def _recovery(
    search: _Search,
    aircraft: list[tuple[int, _Modelled, float]],
    params: BandsParameters,
    lookahead: float,
) -> tuple[NDArray[np.bool_] | None, float, int]:
    """The recovery directions, the time of recovery and the shrink count, DAIDALUS's way."""
    nmac = CylinderVolume(params.horizontal_nmac, params.vertical_nmac)

    def solid_red(volume_of: CylinderVolume | None, b: float,
                  cylinder: CylinderVolume | None) -> tuple[bool, NDArray[np.bool_]]:  # fmt: skip
        members: list[tuple[int, _Modelled, float]] = list(aircraft)
        if volume_of is not None:
            members = [(i, volume_of, horizon) for i, _, horizon in aircraft]
        green = search.green(members, b, cylinder)
        return not _segments_free(green).any(), green

    if solid_red(nmac, 0.0, None)[0]:
        return None, -math.inf, 0
    h, v = params.min_horizontal_recovery, params.min_vertical_recovery
    if h == 0.0 or v == 0.0:
        raise InputError("a recovery cylinder from TCAS II's tables is not modelled",
                         field="min_horizontal_recovery", value=h)  # fmt: skip
    factor = 0
    cylinder = CylinderVolume(h, v)
    while cylinder.d > nmac.d or cylinder.h > nmac.h:
        red_now = solid_red(cylinder, 0.0, None)[0]
        if not red_now:
            red, green_b, pivot = 0.0, lookahead + 1.0, lookahead
            while green_b - red > 0.5:
                if solid_red(None, pivot, cylinder)[0]:
                    red = pivot
                else:
                    green_b = pivot
                pivot = (red + green_b) / 2.0
            if green_b <= lookahead:
                b = min(lookahead, green_b + params.recovery_stability_time)
            else:
                b = red
            blocked, green = solid_red(None, b, cylinder)
            if not blocked:
                return green, b, factor
        if not params.ca_bands:
            break
        factor += 1
        cylinder = replace(
            cylinder,
            d=max(nmac.d, cylinder.d * (1.0 - params.ca_factor)),
            h=max(nmac.h, cylinder.h * (1.0 - params.ca_factor)),
        )
    return None, -math.inf, factor


def _ranges(
    search: _Search, colour: NDArray[np.intp]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intp]]:
    """Segment colours to absolute course ranges, split at north, neighbours merged."""
    two_pi = 2.0 * math.pi
    pieces: list[tuple[float, float, int]] = []
    for j, c in zip(search.j[:-1].tolist(), colour.tolist(), strict=True):
        # (the last steps may reach past left_hdir / right_hdir: clipped to them)
        rel_lo = max(j * search.step, -search.left)
        rel_hi = min((j + 1) * search.step, search.right)
        if rel_hi - rel_lo <= _EPS:
            continue
        lo = (search.course + rel_lo) % two_pi
        hi = lo + (rel_hi - rel_lo)
        if hi > two_pi * (1.0 + _EPS):
            pieces += [(lo, two_pi, int(c)), (0.0, hi - two_pi, int(c))]
        else:
            pieces.append((lo, min(hi, two_pi), int(c)))
    pieces.sort()
    merged: list[list[float]] = []
    for lo, hi, c in pieces:
        if hi - lo <= _EPS:
            continue
        if merged and merged[-1][2] == c and abs(merged[-1][1] - lo) <= 1e-9:
            merged[-1][1] = hi
        else:
            merged.append([lo, hi, c])
    out = np.array(merged, dtype=float).reshape(-1, 3)
    return out[:, 0], out[:, 1], out[:, 2].astype(np.intp)


def _vector(value: ArrayLike, field: str, shape: tuple[int, ...]) -> NDArray[np.float64]:
    array = np.asarray(value, dtype=float)
    if len(shape) == 2 and array.size == 0:
        array = array.reshape(0, 3)
    fits = array.ndim == len(shape) and all(
        w in (-1, g) for g, w in zip(array.shape, shape, strict=True)
    )
    if not fits:
        raise InputError(f"expected shape {shape}, got {array.shape}", field=field)
    if not np.all(np.isfinite(array)):
        raise InputError("must be finite", field=field)
    return array
