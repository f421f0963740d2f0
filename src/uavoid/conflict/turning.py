"""The paper's conflict prediction for an intruder turning at constant lateral acceleration.

Eqs. 18-27 of the paper with the corrections of NOTES.md, vectorised over
arrays of pairs (an ownship flying straight, an intruder flying a circular arc
at constant speed). Signs are the library's: heading counter-clockwise from
east, a positive lateral acceleration turns LEFT (turn rate ``w = a / V``).

The method, for one pair:

1. The intruder's turn circle: centre ``O_c = p_T + (1 / w) (-v_Ty, v_Tx)``
   (Eq. 19 in signed form) and radius ``R_T = V_T^2 / |a|``.
2. The time ``t_m`` at which the ownship's straight line passes closest to
   ``O_c`` and that distance ``R_m`` (Eqs. 21-22).
3. The search windows (Eqs. 23-24): the line enters the circle of radius
   ``R_T + Rp`` at ``t_A``, the circle ``R_T - Rp`` at ``t_B``, leaves it at
   ``t_C`` and leaves the outer one at ``t_D`` (``t_m -+ sqrt(R^2 - R_m^2) / V_I``).
   Only ``[t_A, t_B]`` and ``[t_C, t_D]`` can hold a conflict, because outside
   the annulus ``R_T - Rp < |x - O_c| < R_T + Rp`` no point of the circle the
   intruder flies is within ``Rp``. Cases:

   - ``R_m >= R_T + Rp`` (the paper's Case 2): no window, no conflict possible;
   - ``R_T - Rp <= R_m < R_T + Rp``: the inner circle is not crossed, one
     window ``[t_A, t_D]``;
   - ``R_T <= Rp`` (the *whole disc* is dangerous: every point within
     ``Rp - R_T`` of ``O_c`` is within ``Rp`` of the whole circle): there is
     no inner circle, so this is the single-window case ``[t_A, t_D]``, the
     chord of the outer circle;
   - otherwise two windows ``[t_A, t_B]`` and ``[t_C, t_D]``.

   Windows are clipped to ``[0, horizon]``; a window wholly in the past (or
   beyond the horizon) is dropped.
4. In each window the intruder's arc is replaced by its tangent line at the
   window's (clipped) start ``t_s`` (Eq. 26 with NOTES.md's alpha, beta,
   gamma, delta: position and velocity of the arc at ``t_s``), and the
   closest approach of the ownship to that line (Eq. 27, which is Eq. 17) is
   clipped to the window: ``(t_c, d_c)``, ``d_c`` the distance between the
   ownship and the *linearized* intruder at ``t_c``.
5. The expected conflict of the pair: the first window (in time) whose
   ``d_c < Rp``; if none, the window with the smaller ``d_c``. With no window
   at all the time and the distance are ``+inf``.

Static and straight intruders (``a == 0`` or ``V_T == 0``) take Eq. 17 in the
same call: they get one window ``[0, horizon]`` and the linearization at 0 is
exact, so ``t_c`` is the closest-approach time clipped to ``[0, horizon]``. In
particular a diverging pair (``t_cpa < 0``) has ``t_c = 0`` and ``d_c`` the
current range. A lateral acceleration with zero speed is ignored (a static
obstacle), and so is one whose turn radius exceeds :data:`STRAIGHT_RADIUS`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.conflict.cpa import _scalar, closest_approach
from uavoid.errors import InputError

__all__ = [
    "STRAIGHT_RADIUS",
    "TurningConflict",
    "arc_state",
    "predict_turning",
    "turn_circle",
]

FloatArray = NDArray[np.float64]

STRAIGHT_RADIUS = 1e12
"""Turn radius, m, above which an intruder is treated as flying straight.

Beyond it the sagitta over 1000 s at 300 m/s is below 5 cm while the circle's
centre, 1e12 m away, would cost that much in rounding."""


def _vec(value: ArrayLike, field: str) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise InputError(f"expected shape (..., 2) (east, north), got {arr.shape}", field=field)
    if not np.isfinite(arr).all():
        raise InputError("must be finite", field=field, value=float(arr[~np.isfinite(arr)][0]))
    return arr


def _num(value: ArrayLike, field: str) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if not np.isfinite(arr).all():
        raise InputError("must be finite", field=field, value=float(arr[~np.isfinite(arr)][0]))
    return arr


def _turn_rate(velocity: FloatArray, acceleration: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(w, speed)``: turn rate ``a / V`` in rad/s (0 where straight or static) and speed."""
    speed = np.sqrt(velocity[..., 0] ** 2 + velocity[..., 1] ** 2)
    moving = speed > 0.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        w = np.where(moving, acceleration / np.where(moving, speed, 1.0), 0.0)
        # R_T = V / |w| >= STRAIGHT_RADIUS, or a speed so small that w overflows
        straight = (np.abs(w) * STRAIGHT_RADIUS <= speed) | ~np.isfinite(w)
    return np.where(straight, 0.0, w), speed


def turn_circle(
    position: ArrayLike, velocity: ArrayLike, acceleration: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Centre and radius of the circle an intruder at constant lateral acceleration flies.

    Parameters
    ----------
    position, velocity : array_like, shape (..., 2)
        Intruder position, m, and velocity, m/s (east, north).
    acceleration : array_like, shape (...)
        Lateral acceleration, m/s^2, positive LEFT.

    Returns
    -------
    center : ndarray, shape (..., 2)
        ``O_c = p + (1 / w) (-v_y, v_x)`` with ``w = a / V`` (NOTES.md's signed
        Eq. 19), m; ``+inf`` where the intruder flies straight or stands still.
    radius : ndarray, shape (...)
        ``R_T = V^2 / |a|``, m; ``+inf`` where straight or static.

    Examples
    --------
    Flying east at 10 m/s, turning left at 1 m/s^2: centre 100 m to the north.

    >>> c, r = turn_circle([0.0, 0.0], [10.0, 0.0], 1.0)
    >>> c.tolist(), float(r)
    ([0.0, 100.0], 100.0)
    """
    p = _vec(position, "position")
    v = _vec(velocity, "velocity")
    a = _num(acceleration, "acceleration")
    w, speed = _turn_rate(v, a)
    turning = w != 0.0
    inv = 1.0 / np.where(turning, w, 1.0)
    center = np.stack([p[..., 0] - inv * v[..., 1], p[..., 1] + inv * v[..., 0]], axis=-1)
    center = np.where(turning[..., None], center, np.inf)
    radius = np.where(turning, speed * np.abs(inv), np.inf)
    return center, _scalar(radius)


def _arc(
    px: FloatArray,
    py: FloatArray,
    vx: FloatArray,
    vy: FloatArray,
    w: FloatArray,
    t: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Position and velocity components after ``t`` s on the arc of turn rate ``w``.

    Chord form without cancellation as ``w -> 0``: with ``h = w t / 2``,
    ``p(t) = p + t sinc(h) R(h) v`` and ``v(t) = R(2 h) v`` (``R`` a rotation).
    """
    h = 0.5 * w * t
    sh = np.sin(h)
    ch = np.cos(h)
    turning = h != 0.0
    chord = np.where(turning, sh / np.where(turning, h, 1.0), 1.0) * t
    ux = ch * vx - sh * vy
    uy = sh * vx + ch * vy
    return px + chord * ux, py + chord * uy, ch * ux - sh * uy, sh * ux + ch * uy


def arc_state(
    position: ArrayLike, velocity: ArrayLike, acceleration: ArrayLike, t: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Position and velocity after ``t`` s of flight at constant speed and lateral acceleration.

    Parameters
    ----------
    position, velocity : array_like, shape (..., 2)
        State now, m and m/s.
    acceleration : array_like, shape (...)
        Lateral acceleration, m/s^2, positive LEFT (ignored where the speed is 0).
    t : array_like, shape (...)
        Time from now, s (finite). Everything broadcasts.

    Returns
    -------
    position, velocity : ndarray, shape (..., 2)

    Examples
    --------
    A quarter turn left of radius 100 m from heading east:

    >>> p, v = arc_state([0.0, 0.0], [10.0, 0.0], 1.0, 5 * np.pi)
    >>> np.round(p, 9).tolist(), np.round(v, 9).tolist()
    ([100.0, 100.0], [0.0, 10.0])
    """
    p = _vec(position, "position")
    v = _vec(velocity, "velocity")
    a = _num(acceleration, "acceleration")
    tt = _num(t, "t")
    w, _ = _turn_rate(v, a)
    x, y, vx, vy = _arc(p[..., 0], p[..., 1], v[..., 0], v[..., 1], w, tt)
    return np.stack([x, y], axis=-1), np.stack([vx, vy], axis=-1)


@dataclass(frozen=True, eq=False)
class TurningConflict:
    """The paper's conflict prediction for a batch of pairs (arrays of shape ``(...)``).

    Attributes
    ----------
    turning : ndarray of bool
        True where the intruder turns (Eqs. 19-27 apply); False where Eq. 17 does.
    center : ndarray, shape (..., 2)
        Turn centre ``O_c``, m (``+inf`` where not turning).
    turn_radius : ndarray
        ``R_T``, m (``+inf`` where not turning).
    t_m, r_m : ndarray
        Time, s, at which the ownship line passes closest to ``O_c`` and that
        distance, m (Eqs. 21-22); ``+inf`` where not turning. ``t_m = 0`` for
        an ownship at rest.
    windows : ndarray, shape (..., 2, 2)
        ``windows[..., i, :] = (start, end)`` of search window ``i`` in s,
        clipped to ``[0, horizon]``; ``(+inf, +inf)`` where the window does not
        exist. Window 0 is ``[t_A, t_B]`` (or ``[t_A, t_D]`` in the single-window
        case, or ``[0, horizon]`` for straight and static intruders), window 1
        is ``[t_C, t_D]``.
    valid : ndarray of bool, shape (..., 2)
        Which windows exist.
    t_c, d_c : ndarray, shape (..., 2)
        Each window's linearized closest approach clipped to it (Eq. 27), s and
        m; ``+inf`` for a missing window.
    window : ndarray of int
        The window the expected conflict comes from (0 or 1), -1 if none.
    time, distance : ndarray
        The paper's expected conflict time, s (>= 0), and distance, m:
        ``t_c, d_c`` of the first window with ``d_c < Rp``, else of the one
        with the smaller ``d_c``; ``+inf`` with no window.
    conflict : ndarray of bool
        ``distance < Rp``.
    """

    turning: NDArray[np.bool_]
    center: FloatArray
    turn_radius: FloatArray
    t_m: FloatArray
    r_m: FloatArray
    windows: FloatArray
    valid: NDArray[np.bool_]
    t_c: FloatArray
    d_c: FloatArray
    window: NDArray[np.intp]
    time: FloatArray
    distance: FloatArray
    conflict: NDArray[np.bool_]


def predict_turning(
    own_position: ArrayLike,
    own_velocity: ArrayLike,
    intruder_position: ArrayLike,
    intruder_velocity: ArrayLike,
    intruder_acceleration: ArrayLike,
    radius: ArrayLike,
    *,
    horizon: float = np.inf,
) -> TurningConflict:
    """The paper's expected conflict time and distance (Eqs. 17-27), for arrays of pairs.

    Parameters
    ----------
    own_position, own_velocity : array_like, shape (..., 2)
        Ownship position, m, and velocity, m/s; it flies straight.
    intruder_position, intruder_velocity : array_like, shape (..., 2)
        Intruder position, m, and velocity, m/s.
    intruder_acceleration : array_like, shape (...)
        Intruder lateral acceleration, m/s^2, positive LEFT; 0 for straight flight.
    radius : float or array_like, shape (...)
        Protected radius ``Rp``, m, finite and >= 0.
    horizon : float, optional
        Look-ahead, s, > 0: windows are clipped to ``[0, horizon]``
        (``inf``, the paper's, by default).

    Returns
    -------
    TurningConflict
        Arrays of the broadcast shape ``(...)`` of all inputs.

    Raises
    ------
    InputError
        For bad shapes, non-finite values, a negative radius or a horizon <= 0.

    Examples
    --------
    Head-on straight intruder 10 km ahead, 100 m/s each: Eq. 17.

    >>> c = predict_turning([0.0, 0.0], [100.0, 0.0], [10_000.0, 0.0], [-100.0, 0.0], 0.0, 500.0)
    >>> float(c.time), float(c.distance), bool(c.conflict)
    (50.0, 0.0, True)

    An intruder circling (radius 1 km) around a point 5 km ahead of the ownship:
    two windows, one on each side of the circle.

    >>> c = predict_turning([0.0, 0.0], [100.0, 0.0], [5000.0, -1000.0], [100.0, 0.0], 10.0, 300.0)
    >>> c.windows.round(1).tolist()
    [[37.0, 43.0], [57.0, 63.0]]
    """
    p_i = _vec(own_position, "own_position")
    v_i = _vec(own_velocity, "own_velocity")
    p_t = _vec(intruder_position, "intruder_position")
    v_t = _vec(intruder_velocity, "intruder_velocity")
    a_t = _num(intruder_acceleration, "intruder_acceleration")
    rp = np.asarray(radius, dtype=float)
    if not np.all(np.isfinite(rp) & (rp >= 0.0)):
        raise InputError("must be finite and >= 0 (m)", field="radius", value=radius)
    horizon = float(horizon)
    if not horizon > 0.0:  # also rejects NaN
        raise InputError("must be > 0 (s)", field="horizon", value=horizon)
    try:
        shape = np.broadcast_shapes(
            p_i.shape[:-1], v_i.shape[:-1], p_t.shape[:-1], v_t.shape[:-1], a_t.shape, rp.shape
        )
    except ValueError:
        raise InputError("input shapes do not broadcast", field="intruder_position") from None

    w, speed_t = _turn_rate(v_t, a_t)
    turning = w != 0.0
    ix, iy = p_i[..., 0], p_i[..., 1]
    ivx, ivy = v_i[..., 0], v_i[..., 1]
    tx, ty = p_t[..., 0], p_t[..., 1]
    tvx, tvy = v_t[..., 0], v_t[..., 1]

    # Eq. 19 (signed): centre and radius; safe values (0) where straight
    inv = np.where(turning, 1.0 / np.where(turning, w, 1.0), 0.0)
    ocx = tx - inv * tvy
    ocy = ty + inv * tvx
    r_t = speed_t * np.abs(inv)

    # Eqs. 21-22: closest approach of the ownship line to O_c
    vi2 = ivx * ivx + ivy * ivy
    moving = vi2 > 0.0
    rx, ry = ocx - ix, ocy - iy
    t_m = np.where(moving, (rx * ivx + ry * ivy) / np.where(moving, vi2, 1.0), 0.0)
    r_m = np.hypot(rx - ivx * t_m, ry - ivy * t_m)

    # Eqs. 23-24: half-chords of the outer and inner circles, in s
    outer = turning & (r_m < r_t + rp)
    inner = outer & (r_m < r_t - rp)
    speed_i = np.sqrt(vi2)
    with np.errstate(divide="ignore", invalid="ignore"):
        half_a = np.sqrt(np.maximum((r_t + rp - r_m) * (r_t + rp + r_m), 0.0))
        half_b = np.sqrt(np.maximum((r_t - rp - r_m) * (r_t - rp + r_m), 0.0))
        half_a = np.where(moving, half_a / np.where(moving, speed_i, 1.0), np.inf)
        half_b = np.where(moving, half_b / np.where(moving, speed_i, 1.0), np.inf)
    t_a, t_d = t_m - half_a, t_m + half_a
    t_b, t_c_in = t_m - half_b, t_m + half_b

    # windows (..., 2) before clipping; straight/static: one window [0, horizon]
    lo0 = np.where(turning, t_a, 0.0)
    hi0 = np.where(turning, np.where(inner, t_b, t_d), np.inf)
    ok0 = np.where(turning, outer, True)
    lo = np.maximum(np.stack([lo0, t_c_in], axis=-1), 0.0)
    hi = np.minimum(np.stack([hi0, t_d], axis=-1), horizon)
    valid = np.stack([ok0, inner], axis=-1) & (lo <= hi) & (lo < np.inf)
    lo = np.where(valid, lo, 0.0)
    span = np.where(valid, hi - lo, 0.0)

    # Eq. 26: the tangent line of the arc at each window's start; Eq. 27 = Eq. 17
    w2 = w[..., None]
    sx, sy, svx, svy = _arc(tx[..., None], ty[..., None], tvx[..., None], tvy[..., None], w2, lo)
    relx = sx - (ix[..., None] + ivx[..., None] * lo)
    rely = sy - (iy[..., None] + ivy[..., None] * lo)
    dvx = svx - ivx[..., None]
    dvy = svy - ivy[..., None]
    tau, _ = closest_approach(np.stack([relx, rely], axis=-1), np.stack([dvx, dvy], axis=-1))
    tau = np.clip(tau, 0.0, span)
    d_c = np.hypot(relx + dvx * tau, rely + dvy * tau)
    t_c = lo + tau
    t_c = np.where(valid, t_c, np.inf)
    d_c = np.where(valid, d_c, np.inf)

    # combine: the first window below Rp, else the smaller distance
    rp_b = np.broadcast_to(rp, shape)
    below = d_c < rp_b[..., None]
    smaller = np.where(d_c[..., 1] < d_c[..., 0], 1, 0)
    choice = np.where(below[..., 0], 0, np.where(below[..., 1], 1, smaller))
    choice = np.where(valid.any(axis=-1), choice, -1)
    pick = np.maximum(choice, 0)[..., None]
    time = np.where(choice >= 0, np.take_along_axis(t_c, pick, axis=-1)[..., 0], np.inf)
    dist = np.where(choice >= 0, np.take_along_axis(d_c, pick, axis=-1)[..., 0], np.inf)

    windows = np.stack([np.where(valid, lo, np.inf), np.where(valid, hi, np.inf)], axis=-1)

    def out(a: ArrayLike, tail: tuple[int, ...] = ()) -> NDArray:
        return _scalar(np.broadcast_to(np.asarray(a), shape + tail))

    return TurningConflict(
        turning=out(turning),
        center=out(np.where(turning[..., None], np.stack([ocx, ocy], axis=-1), np.inf), (2,)),
        turn_radius=out(np.where(turning, r_t, np.inf)),
        t_m=out(np.where(turning, t_m, np.inf)),
        r_m=out(np.where(turning, r_m, np.inf)),
        windows=out(windows, (2, 2)),
        valid=out(valid, (2,)),
        t_c=out(t_c, (2,)),
        d_c=out(d_c, (2,)),
        window=out(choice),
        time=out(time),
        distance=out(dist),
        conflict=out(dist < rp_b),
    )
