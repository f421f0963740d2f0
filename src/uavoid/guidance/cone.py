"""Collision-cone geometry at the ownship's constant speed, vectorised.

An intruder at relative position ``r = q - p`` with velocity ``v_T`` blocks every
ownship heading whose straight continuation comes within ``R`` of it. For
straight (and static) intruders the edges of that set are where the ownship's
velocity relative to the intruder, ``w = V (cos c, sin c) - v_T``, is tangent to
the circle of radius ``R`` about the intruder: ``w`` points along ``r`` turned
by ``+beta`` (left edge) or ``-beta`` (right edge), ``beta = asin(R / |r|)``.
With ``e`` that unit direction, ``V (cos c, sin c) = v_T + lam e`` with ``lam >
0`` and ``|v_T + lam e| = V``: ``lam = -(v_T . e) +- sqrt((v_T . e)^2 - |v_T|^2
+ V^2)``. One root when the ownship is faster, none or two when it is slower.

Everything here is in the library's frame (psi counter-clockwise from east).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["cone_edges", "hmd_straight"]

FloatArray = NDArray[np.float64]


def cone_edges(
    rel_pos: FloatArray, intruder_velocity: FloatArray, speed: FloatArray, radius: FloatArray
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Ownship headings on the edges of an intruder's collision cone.

    Parameters
    ----------
    rel_pos : (..., 2)
        Intruder minus ownship position, m.
    intruder_velocity : (..., 2)
        m/s.
    speed : (...)
        Ownship speed V, m/s (broadcast).
    radius : (...)
        Protected radius R, m (broadcast). Inside it (``|r| <= R``) the edges are
        taken at ``beta = pi/2``, perpendicular to the line of sight.

    Returns
    -------
    heading : (..., 4)
        Candidate headings, rad: [left edge root +, right edge root +, left edge
        root -, right edge root -].
    valid : (..., 4) bool
        Where the edge exists (a positive ``lam``).

    Examples
    --------
    A static obstacle 2 km north, R = 1 km: the edges are 30 degrees either side.

    >>> h, ok = cone_edges(np.array([0.0, 2000.0]), np.zeros(2), np.array(50.0), np.array(1000.0))
    >>> np.degrees(h[:2]).round(6).tolist(), ok.tolist()
    ([120.0, 60.0], [True, True, False, False])
    """
    rx = rel_pos[..., 0]
    ry = rel_pos[..., 1]
    d = np.sqrt(rx * rx + ry * ry)
    los = np.arctan2(ry, rx)
    ratio = np.minimum(radius / np.maximum(d, 1e-300), 1.0)
    beta = np.arcsin(ratio)
    ang = np.stack([los + beta, los - beta], axis=-1)  # (..., 2)
    ex = np.cos(ang)
    ey = np.sin(ang)
    vx = intruder_velocity[..., 0, None]
    vy = intruder_velocity[..., 1, None]
    b = vx * ex + vy * ey
    c = vx * vx + vy * vy - np.asarray(speed)[..., None] ** 2
    disc = b * b - c
    ok = disc >= 0.0
    root = np.sqrt(np.where(ok, disc, 0.0))
    lam = np.concatenate([-b + root, -b - root], axis=-1)  # (..., 4)
    ok4 = np.concatenate([ok, ok], axis=-1) & (lam > 0.0)
    ex4 = np.concatenate([ex, ex], axis=-1)
    ey4 = np.concatenate([ey, ey], axis=-1)
    heading = np.arctan2(vy + lam * ey4, vx + lam * ex4)
    return heading, ok4


def hmd_straight(
    rel_pos: FloatArray,
    rel_vel: FloatArray,
    horizon: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """Least distance over ``[0, horizon]`` of straight flight, and when it occurs.

    Parameters
    ----------
    rel_pos, rel_vel : (..., 2)
        Intruder minus ownship position (m) and velocity (m/s), broadcast.
    horizon : (...)
        Look-ahead, s (broadcast).

    Returns
    -------
    distance : (...)
        ``min |r + w t|`` for ``t`` in ``[0, horizon]``, m.
    time : (...)
        The ``t`` where it is reached, s.

    Examples
    --------
    >>> d, t = hmd_straight(np.array([1000.0, 30.0]), np.array([-100.0, 0.0]), np.array(5.0))
    >>> float(d.round(6)), float(t)
    (500.899191, 5.0)
    """
    rx = rel_pos[..., 0]
    ry = rel_pos[..., 1]
    wx = rel_vel[..., 0]
    wy = rel_vel[..., 1]
    ww = wx * wx + wy * wy
    rw = rx * wx + ry * wy
    t = np.where(ww > 0.0, -rw / np.where(ww > 0.0, ww, 1.0), 0.0)
    t = np.clip(t, 0.0, horizon)
    dx = rx + wx * t
    dy = ry + wy * t
    return np.sqrt(dx * dx + dy * dy), t
