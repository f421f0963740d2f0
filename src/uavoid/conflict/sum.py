"""DAIDALUS's sensor-uncertainty mitigation (SUM): well-clear volumes widened by the errors.

DAIDALUS v2's ``WCV_TAUMOD_SUM`` detector asks whether *some* pair of states
within the stated uncertainty of the recorded ones violates the WCV_TAUMOD
volume, and reports the earliest time it might. This module computes its
"Time to Volume of Alert", record by record, from the formulas of DAIDALUS v2's
``WCV_TAUMOD_SUM``, ``SUMData``, ``TangentLine``, ``WCV_TCOA`` and ``Horizontal``
(NASA's reference implementation, ``../shared/daidalus`` is its output). What
it does, with ``s`` and ``v`` the ownship's position and velocity *minus* the
intruder's, as DAIDALUS writes them:

- **The errors.** Each aircraft's horizontal error is the square root of the
  largest eigenvalue of its position covariance (``s_EW_std``, ``s_NS_std``,
  ``s_EN_std``; likewise its velocity's); the vertical ones are ``sz_std`` and
  ``vz_std``. The pair's errors are the sums of the two aircraft's, times the
  configuration's z-scores (:class:`SumParameters`); the horizontal velocity's
  z-score goes from ``h_vel_z_score_max`` at range 0 to ``h_vel_z_score_min``
  at ``h_vel_z_distance`` (the range less the position error). Each is at
  least 1 mm (or mm/s) when any is not 0; with none, the plain volume.
- **Horizontally**, the violation is entered at once if the plain volume is
  violated or the range is within DTHR plus the position error; else, the
  earliest of the plain entry and the entry of the "optimal pair", the
  position and velocity within the errors that point most at each other
  (built from the tangents to the error circles). It is left when the range,
  shrinking at the speed less its error, leaves DTHR plus the position error.
- **Vertically**, the union of the WCV_TCOA intervals of the extreme
  altitudes and vertical speeds within the errors.

The result is the time the two intervals first overlap within the lookahead,
``inf`` if they do not. For ``H1_SUM.daa`` under ``DO_365B_SUM.conf`` every
row equals DAIDALUS's gold output (``tests/test_sum.py``).
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

from uavoid.errors import InputError
from uavoid.units import NMI

__all__ = [
    "MIN_ERROR",
    "SumErrors",
    "SumParameters",
    "horizontal_uncertainty",
    "pair_errors",
    "time_to_wcv_sum",
]

MIN_ERROR = 0.001
"""DAIDALUS's floor of each of a pair's errors when any is not 0 (m, m/s)."""

_Vec = tuple[float, float]
_EMPTY = (math.inf, -math.inf)


@dataclass(frozen=True)
class SumParameters:
    """DAIDALUS's z-scores of the errors (``DO_365B_SUM.conf``'s by default).

    Attributes
    ----------
    h_pos_z_score : float
        Standard deviations of horizontal position.
    h_vel_z_score_min, h_vel_z_score_max : float
        Of horizontal velocity, far and near.
    h_vel_z_distance : float
        m: the range from which the velocity's z-score is the minimum.
    v_pos_z_score, v_vel_z_score : float
        Of altitude and vertical speed.
    """

    h_pos_z_score: float = 1.5
    h_vel_z_score_min: float = 0.5
    h_vel_z_score_max: float = 1.0
    h_vel_z_distance: float = 5.0 * NMI
    v_pos_z_score: float = 0.75
    v_vel_z_score: float = 1.5

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value >= 0.0):
                raise InputError("must be finite and >= 0", field=name, value=value)
            object.__setattr__(self, name, value)


@dataclass(frozen=True)
class SumErrors:
    """A pair's errors, z-scores applied: position and velocity, horizontal and vertical (SI)."""

    s_err: float
    sz_err: float
    v_err: float
    vz_err: float


def horizontal_uncertainty(x_std: float, y_std: float, xy_std: float) -> float:
    """The horizontal error of one aircraft: sqrt of the covariance's largest eigenvalue.

    ``xy_std`` is DAIDALUS's signed square root of the covariance.

    Examples
    --------
    >>> horizontal_uncertainty(37.5, 37.5, 0.0), horizontal_uncertainty(3.0, 4.0, 0.0)
    (37.5, 4.0)
    """
    var1, var2 = x_std * x_std, y_std * y_std
    cov = math.copysign(xy_std * xy_std, xy_std) if xy_std != 0.0 else 0.0
    mean = (var1 + var2) / 2.0
    det = var1 * var2 - cov * cov
    return math.sqrt(max(mean + math.sqrt(max(mean * mean - det, 0.0)), 0.0))


def pair_errors(
    own_std: tuple[float, ...],
    intruder_std: tuple[float, ...],
    range_h: float,
    params: SumParameters,
) -> SumErrors:
    """The pair's errors from each aircraft's eight standard deviations (SI).

    ``own_std`` and ``intruder_std`` are ``(s_EW, s_NS, s_EN, sz, v_EW, v_NS, v_EN,
    vz)`` standard deviations; ``range_h`` the horizontal range, m.
    """
    s_own = horizontal_uncertainty(*own_std[0:3])
    s_ac = horizontal_uncertainty(*intruder_std[0:3])
    v_own = horizontal_uncertainty(*own_std[4:7])
    v_ac = horizontal_uncertainty(*intruder_std[4:7])
    s_err = params.h_pos_z_score * (s_own + s_ac)
    sz_err = params.v_pos_z_score * (own_std[3] + intruder_std[3])
    reach = max(range_h - s_err, 0.0)
    if reach >= params.h_vel_z_distance:
        z = params.h_vel_z_score_min
    else:
        share = reach / params.h_vel_z_distance
        z = (1.0 - share) * params.h_vel_z_score_max + share * params.h_vel_z_score_min
    v_err = z * (v_own + v_ac)
    vz_err = params.v_vel_z_score * (own_std[7] + intruder_std[7])
    if s_err == 0.0 and sz_err == 0.0 and v_err == 0.0 and vz_err == 0.0:
        return SumErrors(0.0, 0.0, 0.0, 0.0)
    return SumErrors(
        max(s_err, MIN_ERROR), max(sz_err, MIN_ERROR), max(v_err, MIN_ERROR), max(vz_err, MIN_ERROR)
    )


# --- 2-D helpers and DAIDALUS's numerical conventions --------------------------------


def _almost_equals(a: float, b: float) -> bool:
    """DAIDALUS's ``Util.almost_equals``: at most 16348 doubles apart (about 13 digits)."""
    if a == b:
        return True
    if (a == 0.0 or b == 0.0) and abs(a) < 1e-13 and abs(b) < 1e-13:
        return True
    if math.isnan(a) or math.isnan(b) or math.isinf(a) or math.isinf(b):
        return False
    return abs(_ordered(a) - _ordered(b)) <= 16348


def _ordered(x: float) -> int:
    """A double's bits as an integer ordered as the doubles are."""
    (raw,) = struct.unpack("<q", struct.pack("<d", x))
    return int(raw) if raw >= 0 else -(int(raw) & 0x7FFFFFFFFFFFFFFF)


def _min(a: float, b: float) -> float:
    """Java's ``Math.min``: NaN if either is (Python's ``min`` would pick one)."""
    return math.nan if math.isnan(a) or math.isnan(b) else (a if a <= b else b)


def _dot(a: _Vec, b: _Vec) -> float:
    return a[0] * b[0] + a[1] * b[1]


def _det(a: _Vec, b: _Vec) -> float:
    return a[0] * b[1] - a[1] * b[0]


def _norm(a: _Vec) -> float:
    return math.sqrt(_dot(a, a))


def _scale(a: _Vec, k: float) -> _Vec:
    return (a[0] * k, a[1] * k)


def _hat(a: _Vec) -> _Vec:
    n = _norm(a)
    return (0.0, 0.0) if n == 0.0 else (a[0] / n, a[1] / n)


def _tangent(s: _Vec, d: float, eps: int) -> _Vec:
    """DAIDALUS's ``TangentLine``: from ``s`` to its tangent point on the circle of radius d."""
    sq_s, sq_d = _dot(s, s), d * d
    if _almost_equals(sq_s, sq_d):
        return (eps * s[1], -eps * s[0])
    delta = sq_s - sq_d
    if delta < 0.0:
        return (0.0, 0.0)
    alpha = sq_d / sq_s
    beta = d * math.sqrt(max(delta, 0.0)) / sq_s
    q = (alpha * s[0] + eps * beta * s[1], alpha * s[1] - eps * beta * s[0])
    if q == (0.0, 0.0):
        return q
    return (q[0] - s[0], q[1] - s[1])


def _root(a: float, b: float, c: float, eps: int) -> float:
    """DAIDALUS's ``Util.root`` of ``a x^2 + b x + c`` (NaN without a real one)."""
    if a == 0.0 and b == 0.0:
        return math.nan
    if a == 0.0:
        return -c / b
    sqb, ac = b * b, 4.0 * a * c
    if _almost_equals(sqb, ac) or sqb > ac:
        return (-b + eps * math.sqrt(max(sqb - ac, 0.0))) / (2.0 * a)
    return math.nan


def _theta_d(s: _Vec, v: _Vec, eps: int, d: float) -> float:
    """When ``|s + v t| = d``: entry (-1) or exit (+1); NaN if never."""
    a, b, c = _dot(v, v), _dot(s, v), _dot(s, s) - d * d
    if a == 0.0 and b == 0.0:
        return math.nan
    if a == 0.0:
        return -c / (2.0 * b)
    sqb, ac = b * b, a * c
    if _almost_equals(sqb, ac) or sqb > ac:
        return (-b + eps * math.sqrt(max(sqb - ac, 0.0))) / a
    return math.nan


class _Volume:
    """One WCV_TAUMOD volume's horizontal and vertical tests (DTHR, ZTHR, TTHR, TCOA)."""

    def __init__(self, dthr: float, zthr: float, tthr: float, tcoa: float) -> None:
        self.dthr, self.zthr, self.tthr, self.tcoa = dthr, zthr, tthr, tcoa

    def horizontal_wcv(self, s: _Vec, v: _Vec) -> bool:
        if _norm(s) <= self.dthr:
            return True
        vv = _dot(v, v)
        t_cpa = -_dot(s, v) / vv if vv != 0.0 else 0.0
        if _norm((s[0] + t_cpa * v[0], s[1] + t_cpa * v[1])) <= self.dthr:
            sv = _dot(s, v)
            taumod = (self.dthr * self.dthr - _dot(s, s)) / sv if sv < 0.0 else -1.0
            return 0.0 <= taumod <= self.tthr
        return False

    def horizontal_interval(self, t_end: float, s: _Vec, v: _Vec) -> tuple[float, float]:
        """The plain WCV_TAUMOD horizontal interval over [0, t_end]: (t_end, 0) if none."""
        sqs, sv, sqd = _dot(s, s), _dot(s, v), self.dthr * self.dthr
        a = _dot(v, v)
        b = 2.0 * sv + self.tthr * a
        c = sqs + self.tthr * sv - sqd
        if _almost_equals(a, 0.0) and sqs <= sqd:
            return 0.0, t_end
        if sqs <= sqd:
            return 0.0, _min(t_end, _theta_d(s, v, 1, self.dthr))
        discr = b * b - 4.0 * a * c
        if sv >= 0.0 or discr < 0.0:
            return t_end, 0.0
        t = (-b - math.sqrt(discr)) / (2.0 * a)
        delta = sqd * a - _det(s, v) ** 2
        if delta >= 0.0 and t <= t_end:
            return max(0.0, t), _min(t_end, _theta_d(s, v, 1, self.dthr))
        return t_end, 0.0

    def vertical_interval(self, t_end: float, sz: float, vz: float) -> tuple[float, float]:
        """WCV_TCOA's vertical interval over [0, t_end]: (t_end, 0) if none."""
        if _almost_equals(vz, 0.0):
            return (0.0, t_end) if abs(sz) <= self.zthr else (t_end, 0.0)
        act_h = max(self.zthr, abs(vz) * self.tcoa)
        sign = 1.0 if vz >= 0.0 else -1.0
        entry = (-sign * act_h - sz) / vz
        exit_ = (sign * self.zthr - sz) / vz
        if t_end < entry or exit_ < 0.0:
            return t_end, 0.0
        return max(0.0, entry), min(t_end, exit_)


def _sumof(v1: _Vec, v2: _Vec, w: _Vec) -> bool:
    d21 = _det(v2, v1)
    return _det(w, v1) * d21 >= 0.0 and _det(w, v2) * d21 <= 0.0


def _optimal_pair(s: _Vec, v: _Vec, s_err: float, v_err: float) -> tuple[_Vec, _Vec]:
    """The position and velocity within the errors that close fastest (DAIDALUS's pair)."""
    v1, v2 = _hat(_tangent(s, s_err, -1)), _hat(_tangent(s, s_err, 1))
    w = (-v[0], -v[1])
    w1, w2 = _hat(_tangent(w, v_err, -1)), _hat(_tangent(w, v_err, 1))

    # where one pair of tangents lies between the other (or they interleave), the
    # mean direction of the two inner ones; else the two most aligned
    cases = (
        ((v1, v2, w1), (v1, v2, w2), (w1, w2)),
        ((w1, w2, v1), (w1, w2, v2), (v1, v2)),
        ((w1, w2, v1), (v1, v2, w1), (v1, w1)),
        ((w1, w2, v1), (v1, v2, w2), (v1, w2)),
        ((w1, w2, v2), (v1, v2, w1), (v2, w1)),
        ((w1, w2, v2), (v1, v2, w2), (v2, w2)),
    )
    for one, other, (a, b) in cases:
        if _sumof(*one) and _sumof(*other):
            first = second = _hat((a[0] + b[0], a[1] + b[1]))
            break
    else:  # (the first of equal dot products, as DAIDALUS's order of tests)
        pairs = ((v1, w1), (v1, w2), (v2, w1), (v2, w2))
        first, second = max(pairs, key=lambda pair: _dot(*pair))
    return _scale(first, -(_norm(s) - s_err)), _scale(second, _norm(v) + v_err)


def _horizontal(
    vol: _Volume, s: _Vec, v: _Vec, s_err: float, v_err: float, t_end: float
) -> tuple[float, float]:
    """The horizontal interval of the widened volume over [0, t_end], or _EMPTY."""
    sqv, reach = _dot(v, v), vol.dthr + s_err
    slow = sqv <= v_err * v_err  # (the velocity may be 0 within its error)
    inside = _dot(s, s) <= reach * reach
    if slow and not inside:
        # the nearest position within the error, closing head-on at the fastest
        # speed within it: entered at all, and when
        s_hat = _hat(s)
        near = _scale(s_hat, _norm(s) - s_err)
        at = _scale(s_hat, -(_norm(v) + v_err))
        head_in, head_out = vol.horizontal_interval(t_end, near, at)
        head_on = not head_out < head_in
    # entry
    if vol.horizontal_wcv(s, v) or inside:
        entry = 0.0
    elif slow:
        entry = head_in if head_on else t_end + 1.0
    else:
        p, w = _optimal_pair(s, v, s_err, v_err)
        if _dot(p, w) < 0.0:
            entry = min(
                vol.horizontal_interval(t_end, s, v)[0], vol.horizontal_interval(t_end, p, w)[0]
            )
        else:
            entry = t_end + 1.0
    # exit
    if slow:
        exit_ = t_end if inside or head_on else -1.0
    else:
        root = _root(
            sqv - v_err * v_err, 2.0 * (_dot(s, v) - v_err * reach), _dot(s, s) - reach**2, 1
        )
        exit_ = root if math.isfinite(root) else -1.0
    if entry > t_end or exit_ < 0.0 or entry > exit_:
        return _EMPTY
    return max(0.0, entry), min(t_end, exit_)


def _vertical_positive(
    vol: _Volume, t_end: float, lo_z: float, hi_z: float, lo_vz: float, hi_vz: float
) -> tuple[float, float]:
    """Altitudes in [lo_z, hi_z] >= 0 and vertical speeds in [lo_vz, hi_vz]."""
    only_up = lo_vz >= 0.0
    only_down = not only_up and hi_vz <= 0.0
    up = _EMPTY
    if not only_down:
        up = vol.vertical_interval(t_end, lo_z, max(lo_vz, 0.0))
    down = _EMPTY
    if not only_up:
        first = vol.vertical_interval(t_end, lo_z, lo_vz)
        last = vol.vertical_interval(t_end, hi_z, min(hi_vz, 0.0))
        if first[0] > first[1]:
            down = _EMPTY
        elif last[0] > last[1]:
            down = (first[0], t_end)
        else:
            down = (first[0], last[1])
    if only_up or down[0] > down[1]:
        return up
    if only_down or up[0] > up[1]:
        return down
    return min(up[0], down[0]), max(up[1], down[1])


def _vertical(
    vol: _Volume, t_end: float, sz: float, vz: float, sz_err: float, vz_err: float
) -> tuple[float, float]:
    lo_z, hi_z, lo_vz, hi_vz = sz - sz_err, sz + sz_err, vz - vz_err, vz + vz_err
    only_above = lo_z >= 0.0
    only_below = not only_above and hi_z <= 0.0
    above = _EMPTY
    if not only_below:
        above = _vertical_positive(vol, t_end, max(lo_z, 0.0), hi_z, lo_vz, hi_vz)
    below = _EMPTY
    if not only_above:
        below = _vertical_positive(vol, t_end, -min(hi_z, 0.0), -lo_z, -hi_vz, -lo_vz)
    if only_above or below[0] > below[1]:
        both = above
    elif only_below or above[0] > above[1]:
        both = below
    else:
        both = (min(above[0], below[0]), max(above[1], below[1]))
    if both[0] > both[1] or both[1] < 0.0:
        return _EMPTY
    return max(0.0, both[0]), min(t_end, both[1])


def time_to_wcv_sum(
    own_minus_intruder: tuple[float, float, float],
    velocity: tuple[float, float, float],
    *,
    dthr: float,
    zthr: float,
    tthr: float,
    tcoa: float,
    lookahead: float,
    errors: SumErrors,
) -> float:
    """Time to the SUM-widened WCV_TAUMOD volume of one record, s (``inf``: not within lookahead).

    Parameters
    ----------
    own_minus_intruder, velocity : (float, float, float)
        The ownship's position (m) and velocity (m/s) *minus* the intruder's
        (DAIDALUS's ``s``, ``v``), east, north, up.
    dthr, zthr, tthr, tcoa : float
        The volume's thresholds (m, m, s, s).
    lookahead : float
        s.
    errors : SumErrors
        :func:`pair_errors`. With all four 0, the plain volume's time
        (:func:`uavoid.conflict.do365.time_to_wcv`), as DAIDALUS.
    """
    if errors == SumErrors(0.0, 0.0, 0.0, 0.0):
        from uavoid.conflict.do365 import time_to_wcv

        plain = time_to_wcv(
            [-x for x in own_minus_intruder], [-x for x in velocity],
            dthr=dthr, zthr=zthr, tthr=tthr, tcoa=tcoa, lookahead=lookahead,
        )  # fmt: skip
        return float(plain)
    vol = _Volume(dthr, zthr, tthr, tcoa)
    s, v = own_minus_intruder[:2], velocity[:2]
    vertical = _vertical(
        vol, lookahead, own_minus_intruder[2], velocity[2], errors.sz_err, errors.vz_err
    )
    if vertical[0] > vertical[1]:
        return math.inf
    horizontal = _horizontal(vol, s, v, errors.s_err, errors.v_err, lookahead)
    if horizontal[0] > horizontal[1] or horizontal[1] < 0.0:
        return math.inf
    t_in, t_out = max(vertical[0], horizontal[0]), min(vertical[1], horizontal[1])
    if not (t_in < t_out and not _almost_equals(t_in, t_out)):
        return math.inf
    return t_in
