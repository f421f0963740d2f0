"""Tangent geometry of a safety circle and the maneuvering times of paper Eqs. 28-32.

A point ``X`` outside a circle of centre ``O`` and radius ``Rp`` sees it under
a cone of half-angle ``theta = asin(Rp / |O - X|)`` about the bearing
``theta_c = atan2(O_y - X_y, O_x - X_x)`` (Eq. 28, with ``atan2`` as NOTES.md
asks). The two tangent lines leave ``X`` at the headings

- ``theta_c + theta``: the **left** tangent (the circle passes on the right),
- ``theta_c - theta``: the **right** tangent (the circle passes on the left).

A **left maneuver** (Eqs. 30-32) flies the left tangent from ``X`` to its
tangent point ``W_LA``, goes round the circle **clockwise** to the point
``W_LB`` where a tangent line reaches the goal, and flies that line to the goal.
A right maneuver is its mirror image (counter-clockwise round the circle). The
length of each is ``|W_A - X| + Rp * arc + |X_f - W_B|``; a maneuvering time is
that length over the speed ``V``.

The arcs come from ``atan2`` bearings and a modulo 2 pi (NOTES.md), not from
the paper's ``sin^-1`` formulas (Eqs. 30-31), which lose the quadrant. With
``sweep`` the clockwise angle about the centre from ``X`` to the goal, in
``[0, 2 pi)``, and ``a = acos(Rp / d) = pi/2 - theta`` the cone angle at each
tangent point,

- left arc  ``= sweep - a_X - a_G`` (clockwise from ``W_LA`` to ``W_LB``),
- right arc ``= 2 pi - sweep - a_X - a_G`` (counter-clockwise from ``W_RA`` to ``W_RB``),

so ``left + right = 2 pi - 2 a_X - 2 a_G`` always. This is the paper's Eq. 31
(``theta_OL = theta_c + theta + theta_gC + theta_gL - pi`` and its mirror, a
plain sum) with the quadrants right. Where the straight line from ``X`` to the
goal is blocked by the circle both arcs are in ``[0, 2 pi)`` and equal the arc
between the tangent points in the direction of travel. Where it is not
blocked, the arc of the side the straight line passes is **negative** (the
aircraft is already past ``W_B`` on that side; e.g. riding the circle beyond
the goal's tangent point): Eq. 31's sum continues below zero, instead of
wrapping, as a bare modulo of that arc would, to almost a full turn, which
would make the law turn back into the circle. That side's length is then close
to the straight-line distance.

Conventions for the degenerate cases (no NaN is ever returned):

- On or inside the circle (``d <= Rp``, including ``d == 0``) the half-angle is
  ``pi / 2`` (its limit as ``d -> Rp``) and the tangent length is 0, so the
  "tangent point" is the point itself and the tangent headings are square to
  the bearing. The same holds for a goal on or inside the circle.
- At ``d == 0`` the bearing is ``atan2(0, 0) = 0`` (east).
- Aircraft and goal on one ray from the centre (``sweep`` 0): the left arc is
  the negative one (the sweep jumps between 0 and 2 pi there; the straight
  line is clear either way).
- A speed of 0 gives an infinite time.

Every function broadcasts like a ufunc: points have shape ``(..., 2)`` (east,
north, m), radii and speeds shape ``(...)``; SI units throughout, headings
counter-clockwise from east in rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.errors import InputError

__all__ = [
    "ManeuverPaths",
    "TangentCone",
    "maneuver_paths",
    "maneuver_times",
    "tangent_cone",
    "tangent_half_angle",
    "travel_arc",
]

FloatArray = NDArray[np.float64]

TWO_PI = 2.0 * np.pi
_FULL_TURN_TOL = 1e-9
"""An arc closer than this (rad) to a full turn is a zero arc pushed below 0 by rounding."""


def _points(value: ArrayLike, field: str) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise InputError(f"expected shape (..., 2) (east, north), got {arr.shape}", field=field)
    return arr


def tangent_half_angle(distance: ArrayLike, radius: ArrayLike) -> FloatArray:
    """Half-angle ``theta = asin(Rp / d)`` of the tangent cone (Eq. 28), rad.

    Parameters
    ----------
    distance : array_like, shape (...)
        Distance ``d`` from the point to the centre, m, >= 0.
    radius : array_like, shape (...)
        Circle radius ``Rp``, m, >= 0.

    Returns
    -------
    ndarray, shape (...)
        In ``[0, pi/2]``; ``pi / 2`` where ``d <= Rp`` (on or inside the circle).

    Examples
    --------
    >>> round(float(np.degrees(tangent_half_angle(2.0, 1.0))), 9)
    30.0
    >>> tangent_half_angle([0.5, 0.0], 1.0).tolist() == [np.pi / 2, np.pi / 2]
    True
    """
    d = np.asarray(distance, dtype=float)
    r = np.asarray(radius, dtype=float)
    outside = d > r
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(outside, r / np.where(outside, d, 1.0), 1.0)
    out: FloatArray = np.arcsin(np.clip(ratio, 0.0, 1.0))
    return out


@dataclass(frozen=True, eq=False)
class TangentCone:
    """The two tangents from points to circles (arrays of one broadcast shape ``(...)``).

    Attributes
    ----------
    origin : (..., 2)
        The points ``X`` the tangents leave from, m.
    bearing : (...)
        ``theta_c``, bearing from ``X`` to the centre, rad, in ``(-pi, pi]``.
    half_angle : (...)
        ``theta`` in ``[0, pi/2]``, rad (``pi/2`` on or inside the circle).
    distance : (...)
        ``|O - X|``, m.
    length : (...)
        Length of either tangent segment ``sqrt(max(d^2 - Rp^2, 0))``, m.
    """

    origin: FloatArray
    bearing: FloatArray
    half_angle: FloatArray
    distance: FloatArray
    length: FloatArray

    @property
    def left_heading(self) -> FloatArray:
        """Heading of the left tangent ``theta_c + theta``, rad (not wrapped)."""
        return self.bearing + self.half_angle

    @property
    def right_heading(self) -> FloatArray:
        """Heading of the right tangent ``theta_c - theta``, rad (not wrapped)."""
        return self.bearing - self.half_angle

    @property
    def left_contact_angle(self) -> FloatArray:
        """Polar angle about the centre of the left tangent point, rad (not wrapped).

        ``theta_c + theta + pi/2``; on or inside the circle it is the angle of ``X`` itself.
        """
        return self.bearing + self.half_angle + 0.5 * np.pi

    @property
    def right_contact_angle(self) -> FloatArray:
        """Polar angle about the centre of the right tangent point, rad (not wrapped)."""
        return self.bearing - self.half_angle - 0.5 * np.pi

    def _point(self, heading: FloatArray) -> FloatArray:
        step = np.stack([np.cos(heading), np.sin(heading)], axis=-1)
        out: FloatArray = self.origin + self.length[..., None] * step
        return out

    @property
    def left_point(self) -> FloatArray:
        """Left tangent point ``W_LA`` (..., 2), m (``X`` itself on or inside the circle)."""
        return self._point(self.left_heading)

    @property
    def right_point(self) -> FloatArray:
        """Right tangent point ``W_RA`` (..., 2), m."""
        return self._point(self.right_heading)


def tangent_cone(point: ArrayLike, center: ArrayLike, radius: ArrayLike) -> TangentCone:
    """Tangents from ``point`` to the circle ``(center, radius)`` (Eq. 28).

    Parameters
    ----------
    point : array_like, shape (..., 2)
        Where the tangents leave from, m.
    center : array_like, shape (..., 2)
        Circle centre, m. Broadcast against ``point``.
    radius : array_like, shape (...)
        Circle radius, m, >= 0.

    Returns
    -------
    TangentCone

    Raises
    ------
    InputError
        If a point array does not end in an axis of length 2.

    Examples
    --------
    A unit circle 2 m east: tangents at +-30 degrees, sqrt(3) m long.

    >>> c = tangent_cone([0.0, 0.0], [2.0, 0.0], 1.0)
    >>> round(float(np.degrees(c.left_heading)), 9), round(float(c.length) ** 2, 9)
    (30.0, 3.0)
    >>> np.round(c.left_point, 9).tolist()
    [1.5, 0.866025404]
    """
    p = _points(point, "point")
    o = _points(center, "center")
    r = np.asarray(radius, dtype=float)
    rel = o - p
    dx, dy = rel[..., 0], rel[..., 1]
    d = np.hypot(dx, dy)
    d, r_b = np.broadcast_arrays(d, r)
    bearing = np.arctan2(dy, dx)
    half = tangent_half_angle(d, r_b)
    length = np.sqrt(np.maximum((d - r_b) * (d + r_b), 0.0))
    origin = np.broadcast_to(p, (*d.shape, 2))
    return TangentCone(
        origin=origin,
        bearing=np.broadcast_to(bearing, d.shape),
        half_angle=half,
        distance=d,
        length=length,
    )


def travel_arc(start: ArrayLike, end: ArrayLike, clockwise: ArrayLike) -> FloatArray:
    """Angle swept going round a circle from polar angle ``start`` to ``end``, rad.

    Parameters
    ----------
    start, end : array_like, shape (...)
        Polar angles about the centre, rad (any branch).
    clockwise : array_like of bool, shape (...)
        Direction of travel: True clockwise (a left maneuver), False counter-clockwise.

    Returns
    -------
    ndarray, shape (...)
        In ``[0, 2 pi)``; an arc within 1e-9 rad of a full turn is returned as 0.

    Examples
    --------
    >>> float(travel_arc(0.0, np.pi / 2, False) * 2 / np.pi)
    1.0
    >>> float(travel_arc(0.0, np.pi / 2, True) * 2 / np.pi)
    3.0
    """
    a = np.asarray(start, dtype=float)
    b = np.asarray(end, dtype=float)
    arc = np.mod(np.where(clockwise, a - b, b - a), TWO_PI)
    out: FloatArray = np.where(arc > TWO_PI - _FULL_TURN_TOL, 0.0, arc)
    return out


@dataclass(frozen=True, eq=False)
class ManeuverPaths:
    """Left and right tangent-arc-tangent paths to a goal (Eqs. 30-32), shape ``(...)``.

    Attributes
    ----------
    left_heading, right_heading : (...)
        Headings of the first tangent, ``theta_c +- theta``, rad (not wrapped).
    left_arc, right_arc : (...)
        Angle swept round the circle, rad, in ``(-pi, 2 pi)``; negative on the side
        where the straight line to the goal passes clear of the circle (see the
        module docstring). ``left_arc + right_arc = 2 pi - 2 acos(Rp/d_X) - 2 acos(Rp/d_G)``.
    left_length, right_length : (...)
        ``|W_A - X| + Rp * arc + |X_f - W_B|``, m.
    """

    left_heading: FloatArray
    right_heading: FloatArray
    left_arc: FloatArray
    right_arc: FloatArray
    left_length: FloatArray
    right_length: FloatArray

    def times(self, speed: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Left and right maneuvering times (Eq. 32), s: length / speed (inf at speed 0)."""
        v = np.asarray(speed, dtype=float)
        return _over(self.left_length, v), _over(self.right_length, v)


def _over(length: FloatArray, speed: FloatArray) -> FloatArray:
    length, speed = np.broadcast_arrays(length, speed)
    out = np.full(length.shape, np.inf)
    np.divide(length, speed, out=out, where=speed > 0.0)
    return out


def maneuver_paths(
    position: ArrayLike, goal: ArrayLike, center: ArrayLike, radius: ArrayLike
) -> ManeuverPaths:
    """The left and right tangent-arc-tangent paths from ``position`` to ``goal`` (Eqs. 28-32).

    The left path leaves on the left tangent, goes clockwise round the circle and
    leaves it on the tangent through the goal that continues that sense (the
    goal's *right* tangent point seen from the goal); the right path is its mirror.
    The arcs are Eq. 31's sums with ``atan2`` quadrants (see the module docstring).

    Parameters
    ----------
    position : array_like, shape (..., 2)
        Aircraft position ``X``, m.
    goal : array_like, shape (..., 2)
        Goal ``X_f``, m.
    center : array_like, shape (..., 2)
        Centre of the (static-equivalent) obstacle, m.
    radius : array_like, shape (...)
        Safety radius ``Rp``, m, >= 0.

    Returns
    -------
    ManeuverPaths

    Examples
    --------
    Obstacle midway between aircraft and goal, 2 Rp from each: both sides are a
    tangent of sqrt(3) Rp, an arc of 60 degrees and another tangent.

    >>> p = maneuver_paths([-2.0, 0.0], [2.0, 0.0], [0.0, 0.0], 1.0)
    >>> expected = 2 * np.sqrt(3) + np.pi / 3
    >>> bool(np.isclose(p.left_length, expected) and np.isclose(p.right_length, expected))
    True
    >>> round(float(np.degrees(p.left_heading)), 9), round(float(np.degrees(p.right_heading)), 9)
    (30.0, -30.0)
    """
    r = np.asarray(radius, dtype=float)
    own = tangent_cone(position, center, r)
    fin = tangent_cone(goal, center, r)
    # clockwise angle about the centre from the aircraft to the goal, in [0, 2 pi)
    sweep = travel_arc(own.bearing, fin.bearing, True)
    # less the two cone angles acos(Rp / d) = pi/2 - theta at the tangent points: the left arc
    # is clockwise from the aircraft's left tangent point to the goal's right one, the right
    # arc its complement; left + right = 2 pi - 2 acos(Rp / d_X) - 2 acos(Rp / d_G)
    cones = np.pi - own.half_angle - fin.half_angle
    left_arc = sweep - cones
    right_arc = TWO_PI - sweep - cones
    r_b = np.broadcast_to(r, left_arc.shape)
    ends = own.length + fin.length
    return ManeuverPaths(
        left_heading=own.left_heading,
        right_heading=own.right_heading,
        left_arc=left_arc,
        right_arc=right_arc,
        left_length=ends + r_b * left_arc,
        right_length=ends + r_b * right_arc,
    )


def maneuver_times(
    position: ArrayLike,
    goal: ArrayLike,
    center: ArrayLike,
    radius: ArrayLike,
    speed: ArrayLike,
) -> tuple[FloatArray, FloatArray]:
    """Left and right maneuvering times ``t_L-man``, ``t_R-man`` of Eq. 32, s.

    Parameters
    ----------
    position, goal, center : array_like, shape (..., 2)
        Aircraft, goal and obstacle centre, m.
    radius : array_like, shape (...)
        Safety radius ``Rp``, m.
    speed : array_like, shape (...)
        Aircraft speed ``V_I``, m/s (a speed of 0 gives ``inf``).

    Returns
    -------
    t_left, t_right : ndarray, shape (...)

    Examples
    --------
    An obstacle just right of the straight line: going left is shorter.

    >>> tl, tr = maneuver_times([0.0, 0.0], [0.0, 100.0], [1.0, 50.0], 10.0, 10.0)
    >>> bool(tl < tr)
    True
    """
    return maneuver_paths(position, goal, center, radius).times(speed)
