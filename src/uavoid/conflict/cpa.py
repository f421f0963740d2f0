"""Closest point of approach for straight, constant-velocity flight (paper Eqs. 14-17).

Two aircraft fly straight at constant velocity. With ``s = p_intruder - p_own``
and ``v = v_intruder - v_own`` their separation at time ``t`` is ``s + v t``;
it is least at ``t_cpa = -(s . v) / |v|^2`` (Eq. 17), where it equals ``d_cpa``.

Every function works ufunc-style on arrays of pairs: the last axis holds the
(east, north) components and any leading shape ``...`` is a batch of pairs,
broadcast against each other; a single pair gives 0-d (numpy float) results.
Everything is SI (metres, seconds, metres per second). Conventions:

- ``t_cpa`` is not clipped: it is negative when the pair is already diverging.
- Zero relative velocity (``|v| == 0``, exactly) means a constant range:
  ``t_cpa = 0`` and ``d_cpa`` is the current range.
- "Never" is ``+inf``: a pair whose straight line never comes strictly within
  the protected radius has ``t_in = t_out = +inf``; a pair at rest relative to
  each other inside the radius has ``t_in = -inf, t_out = +inf``. No NaN is
  returned, so comparisons such as ``t_in < lookahead`` work unguarded.
- Entry and exit times may lie in the past (a diverging pair that crossed the
  circle earlier has ``t_in < t_out <= 0``); ``conflict`` looks only forward.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.errors import InputError

__all__ = ["StraightConflict", "closest_approach", "predict_straight"]


def _as_pairs(rel_pos: ArrayLike, rel_vel: ArrayLike) -> tuple[NDArray, NDArray]:
    """Both inputs as float arrays of one broadcast shape ``(..., 2)``."""
    s = np.asarray(rel_pos, dtype=float)
    v = np.asarray(rel_vel, dtype=float)
    for name, arr in (("rel_pos", s), ("rel_vel", v)):
        if arr.ndim == 0 or arr.shape[-1] != 2:
            raise InputError(f"expected shape (..., 2) (east, north), got {arr.shape}", field=name)
    if s.shape != v.shape:
        try:
            s, v = np.broadcast_arrays(s, v)
        except ValueError:
            raise InputError(
                f"shapes {s.shape} and {v.shape} do not broadcast", field="rel_vel"
            ) from None
    return s, v


def _scalar(a: NDArray) -> NDArray:
    """A 0-d array as a numpy scalar, anything else unchanged."""
    return a[()] if a.ndim == 0 else a


def _norm(x: NDArray, y: NDArray) -> NDArray:
    """``sqrt(x^2 + y^2)``, overwriting ``x`` (np.hypot is ~5x slower here)."""
    x = np.asarray(x)
    out = np.multiply(x, x, out=x)
    out += np.multiply(y, y)
    return np.sqrt(out, out=out)


def _cpa(s: NDArray, v: NDArray) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """``(t_cpa, d_cpa, s.v, |v|^2)`` for float arrays of one shape ``(..., 2)``."""
    if s.ndim == 1:  # one pair: work on a batch of one so that ``out=`` buffers are arrays
        return tuple(a[0] for a in _cpa(s[np.newaxis], v[np.newaxis]))
    sx, sy = s[..., 0], s[..., 1]
    vx, vy = v[..., 0], v[..., 1]
    # s . v and |v|^2 component-wise, into reused buffers
    sv = np.multiply(sx, vx)
    buf = np.multiply(sy, vy)
    sv += buf
    vv = np.multiply(vx, vx)
    np.multiply(vy, vy, out=buf)
    vv += buf
    still = vv == 0.0
    # t = -(s.v)/|v|^2 = (0 - s.v)/|v|^2 (never -0.0), with t = 0 where |v| == 0 (s.v == 0 there)
    den = np.add(vv, still)  # 1 where |v| == 0
    t = np.subtract(0.0, sv)
    with np.errstate(over="ignore"):  # |v| denormal: t overflows to inf, d to inf
        np.divide(t, den, out=t)
    # d = |s + v t|
    dx = np.multiply(vx, t)
    dx += sx
    np.multiply(vy, t, out=buf)
    buf += sy
    d = _norm(dx, buf)
    return t, d, sv, vv


def closest_approach(rel_pos: ArrayLike, rel_vel: ArrayLike) -> tuple[NDArray, NDArray]:
    """Time and distance of closest approach of straight, constant-velocity flight.

    Parameters
    ----------
    rel_pos : array_like, shape (..., 2)
        ``p_intruder - p_own`` (east, north), m.
    rel_vel : array_like, shape (..., 2)
        ``v_intruder - v_own`` (east, north), m/s. Broadcast against ``rel_pos``.

    Returns
    -------
    t_cpa : ndarray, shape (...)
        Time of closest approach, s, relative to now. Not clipped: negative when
        the pair is diverging; 0 when ``|rel_vel| == 0``.
    d_cpa : ndarray, shape (...)
        Distance at ``t_cpa``, m (the current range when ``|rel_vel| == 0``).

    Raises
    ------
    InputError
        If the last axis is not of length 2 or the shapes do not broadcast.

    Examples
    --------
    Head-on at 100 m/s closure, 1 km apart, 30 m lateral offset:

    >>> t, d = closest_approach([1000.0, 30.0], [-100.0, 0.0])
    >>> float(t), float(d)
    (10.0, 30.0)
    >>> t, d = closest_approach([[1000.0, 0.0], [0.0, 50.0]], [[50.0, 0.0], [0.0, 0.0]])
    >>> t.tolist(), d.tolist()
    ([-20.0, 0.0], [0.0, 50.0])
    """
    s, v = _as_pairs(rel_pos, rel_vel)
    t, d, _, _ = _cpa(s, v)
    return _scalar(t), _scalar(d)


@dataclass(frozen=True)
class StraightConflict:
    """Straight-flight conflict prediction for a batch of pairs (all arrays of shape ``(...)``).

    Attributes
    ----------
    t_cpa : ndarray
        Time of closest approach, s, unclipped (negative when diverging).
    d_cpa : ndarray
        Distance at ``t_cpa``, m.
    range : ndarray
        Current distance ``|rel_pos|``, m.
    closure_rate : ndarray
        ``-d|s|/dt = -(s . v) / |s|``, m/s; positive while closing. At ``|s| == 0``
        it is ``-|v|`` (the range can only grow).
    t_in, t_out : ndarray
        Times, s, at which the straight line enters and leaves the open disc of
        the protected radius. ``+inf`` for both when it never comes strictly
        inside; ``-inf, +inf`` when at rest relative to each other inside. May
        be negative (an encounter already under way or already over).
    t_min : ndarray
        Time of least distance over ``[0, lookahead]``, s: ``t_cpa`` clipped.
    d_min : ndarray
        Least distance over ``[0, lookahead]``, m (the projected HMD).
    inside : ndarray of bool
        Separation lost now: ``range < radius``.
    conflict : ndarray of bool
        Separation lost at some time in ``[0, lookahead)``:
        ``t_in < lookahead`` and ``t_out > 0``.
    """

    t_cpa: NDArray
    d_cpa: NDArray
    range: NDArray
    closure_rate: NDArray
    t_in: NDArray
    t_out: NDArray
    t_min: NDArray
    d_min: NDArray
    inside: NDArray
    conflict: NDArray

    @property
    def time_to_conflict(self) -> NDArray:
        """Time until separation is lost, s: 0 when inside, ``+inf`` without a conflict."""
        return np.where(self.conflict, np.maximum(self.t_in, 0.0), np.inf)


def predict_straight(
    rel_pos: ArrayLike,
    rel_vel: ArrayLike,
    radius: ArrayLike,
    *,
    lookahead: ArrayLike = np.inf,
) -> StraightConflict:
    """Predict loss of horizontal separation for straight, constant-velocity flight.

    Parameters
    ----------
    rel_pos : array_like, shape (..., 2)
        ``p_intruder - p_own`` (east, north), m.
    rel_vel : array_like, shape (..., 2)
        ``v_intruder - v_own`` (east, north), m/s.
    radius : float or array_like, shape (...)
        Protected radius, m; finite and >= 0. Broadcast against the pairs.
    lookahead : float or array_like, shape (...), optional
        Horizon, s, >= 0 (``inf`` by default): a conflict counts only if
        separation is lost before it.

    Returns
    -------
    StraightConflict
        Arrays of the broadcast shape ``(...)`` (0-d scalars for one pair).

    Raises
    ------
    InputError
        For bad shapes, a negative or non-finite radius, or a negative or NaN
        lookahead.

    Examples
    --------
    >>> c = predict_straight([1000.0, 30.0], [-100.0, 0.0], radius=50.0, lookahead=60.0)
    >>> float(c.t_in), float(c.t_out), bool(c.conflict)
    (9.6, 10.4, True)
    >>> c = predict_straight([1000.0, 30.0], [-100.0, 0.0], radius=50.0, lookahead=5.0)
    >>> bool(c.conflict), round(float(c.d_min), 6)
    (False, 500.899191)
    """
    s, v = _as_pairs(rel_pos, rel_vel)
    r = np.asarray(radius, dtype=float)
    horizon = np.asarray(lookahead, dtype=float)
    if not np.all(np.isfinite(r) & (r >= 0.0)):
        raise InputError("must be finite and >= 0", field="radius", value=radius)
    if not np.all(horizon >= 0.0):  # also rejects NaN
        raise InputError("must be >= 0", field="lookahead", value=lookahead)

    t, d, sv, vv = _cpa(s, v)
    rng = _norm(s[..., 0].copy(), s[..., 1])
    speed = np.sqrt(vv)
    still = vv == 0.0
    at_zero = rng == 0.0
    closure = np.where(at_zero, -speed, -sv / np.where(at_zero, 1.0, rng)) + 0.0

    # entry/exit of the open disc |s + v t| < r
    hits = (d < r) & ~still
    half = np.sqrt(np.maximum((r - d) * (r + d), 0.0)) / np.where(still, 1.0, speed)
    # stable roots: the far one by addition, the near one from the product of roots
    sign = np.where(t >= 0.0, 1.0, -1.0)
    far = t + sign * half
    c = (rng - r) * (rng + r)
    with np.errstate(divide="ignore", invalid="ignore"):
        near = c / (np.where(still, 1.0, vv) * np.where(hits, far, 1.0))
    first = np.where(sign > 0.0, near, far)
    last = np.where(sign > 0.0, far, near)
    inside = rng < r
    t_in = np.where(hits, first, np.where(still & inside, -np.inf, np.inf))
    t_out = np.where(hits, last, np.inf)
    # an entry computed an ulp past 0 for a pair already inside stays <= 0
    t_in = np.where(inside & ~still, np.minimum(t_in, 0.0), t_in)

    t_min = np.clip(t, 0.0, horizon)
    dx = s[..., 0] + v[..., 0] * t_min
    dy = s[..., 1] + v[..., 1] * t_min
    d_min = _norm(dx, dy)
    conflict = (t_in < horizon) & (t_out > 0.0)
    shape = np.broadcast_shapes(t.shape, r.shape, horizon.shape)

    def out(a: ArrayLike) -> NDArray:
        arr = np.asarray(a)
        return _scalar(arr if arr.shape == shape else np.array(np.broadcast_to(arr, shape)))

    return StraightConflict(
        t_cpa=out(t),
        d_cpa=out(d),
        range=out(rng),
        closure_rate=out(closure),
        t_in=out(t_in),
        t_out=out(t_out),
        t_min=out(t_min),
        d_min=out(d_min),
        inside=out(inside),
        conflict=out(conflict),
    )
