"""Angle helpers and the course <-> heading conversion done at the edges.

Inside: heading ``psi`` counter-clockwise from east, radians. Outside: course
clockwise from north, degrees in files. ``psi = pi/2 - course``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["course_to_heading", "heading_to_course", "wrap_2pi", "wrap_pi"]


def wrap_pi(angle: ArrayLike) -> NDArray[np.float64]:
    """Wrap angles to (-pi, pi].

    Examples
    --------
    >>> float(wrap_pi(3 * np.pi / 2))
    -1.5707963267948966
    >>> float(wrap_pi(-np.pi))
    3.141592653589793
    """
    a = np.asarray(angle, dtype=float)
    w = np.pi - np.mod(np.pi - a, 2.0 * np.pi)
    return w


def wrap_2pi(angle: ArrayLike) -> NDArray[np.float64]:
    """Wrap angles to [0, 2 pi)."""
    return np.mod(np.asarray(angle, dtype=float), 2.0 * np.pi)


def course_to_heading(course_rad: ArrayLike) -> NDArray[np.float64]:
    """Course (clockwise from north, rad) to heading (counter-clockwise from east, rad).

    Examples
    --------
    >>> float(course_to_heading(0.0))  # north
    1.5707963267948966
    """
    return wrap_pi(np.pi / 2.0 - np.asarray(course_rad, dtype=float))


def heading_to_course(psi: ArrayLike) -> NDArray[np.float64]:
    """Heading (counter-clockwise from east, rad) to course in [0, 2 pi) clockwise from north."""
    return wrap_2pi(np.pi / 2.0 - np.asarray(psi, dtype=float))
