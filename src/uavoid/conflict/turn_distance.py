"""Least distance between a straight ownship and a constant-turn intruder, certified and fast.

The ownship flies straight from the origin, ``p(t) = o t``; the intruder starts
at ``r`` with velocity ``v`` and keeps its speed ``V = |v|`` and lateral
acceleration ``a`` (positive left, turn rate ``w = a / V``):
``q(t) = r + v t sinc(w t / 2) e^{i w t / 2} - o t`` in complex notation (the
chord form of :class:`~uavoid.motion.Turn`). :func:`least_distance_turn` gives
the global minimum of ``d = |q|`` over ``[0, H]`` (ends included) and where it
is, for any number of pairs at once. Where numba is installed (the ``fast``
extra) the turning pairs are solved in one compiled loop
(:mod:`uavoid.conflict._turn_distance_kernel`, about a microsecond a pair),
otherwise by numpy calls on all the pairs of a grid size at once (no Python loop
over the pairs); both give the same bits. The numpy code uses real arithmetic
only: numpy's complex product and modulus may fuse a multiply with an add, or not,
by the arrays' memory layout, which no compiled loop could follow.

Method
------
With ``g = d^2 / 2``: ``g' = q . q'``, ``g'' = |q'|^2 + q . q''``.

1. *Grid.* ``k`` equal cells over ``[0, H]`` (each pair's own ``k``, a power of two
   from the largest turn per cell and sag ``A h^2 / 8`` allowed, ``A = |a|``, and
   never fewer than 16; pairs with the same ``k`` are evaluated together); the
   closed form gives ``g``, ``g'``, ``g''`` at the nodes.
2. *Bound every cell.* On a cell of length ``h`` the cubic Hermite interpolant of
   ``(g, g')`` at its two nodes is within ``M4 h^4 / 384`` of ``g`` (``M4`` bounds
   ``|g''''| = |3 |q''|^2 + 4 q' . q''' + q . q''''|``, and for a constant turn
   ``|q^(k)| = V |w|^(k - 1)``, ``k >= 2``, so
   ``M4 = 3 A^2 + 4 (V + |o|) A |w| + max|q| A w^2``, ``max|q|`` over the cell from
   its nodes and the largest relative speed). The cubic's minimum on the cell is
   closed form, so each cell gets a rigorous lower bound ``L_j`` on ``g``. It also
   gets a lower bound on ``g''`` (the smaller node value less ``h / 2`` times a
   bound on ``|g'''|``): where that is positive the cell is convex.
3. *Refine* the two cells with the smallest ``L_j``: Newton's method on ``g' = 0``
   from the cubic's minimiser, kept inside the cell (three evaluations).
4. *Certify.* A refined convex cell's minimum is at least
   ``g(t*) - g'(t*)^2 / (2 m)`` (``m`` its lower bound on ``g''``); any other cell's
   is at least ``L_j``. The answer ``d(t*)`` is accepted when it is within ``tol``
   of the smallest of these bounds (or ``d(t*) <= tol``). Pairs that fail (two
   minima within the bounds' slack of each other, a cell too curved) are solved
   again on a 4 times finer grid, up to :data:`MAX_CELLS` cells.

So ``d_min`` is a distance actually reached (``|q(t_min)|``, evaluated in
closed form), hence never below the true minimum, and not above it by more than
``tol`` whenever the certificate holds, which it does except for turns so fast
that :data:`MAX_CELLS` cells still turn by more than about a radian each (over
``[0, H]``, ``|w| H`` beyond a few thousand radians): there ``d_min`` is the best
distance found, an upper bound. A pair whose motion is straight (``a = 0`` or
``V = 0``) has a quadratic ``g`` and takes the closed form.

A pair's answer depends on that pair alone: the same bits whether it is solved
alone or in a batch of any size or make-up, and compiled or not (so a guidance
law that calls this flies an encounter the same way alone and in a campaign).
Of two cells with equal bounds the first is refined, as ``np.argmin`` picks it.

Turn rates are clamped to :data:`MAX_TURN_RATE` (a pair whose speed is so small
that ``a / V`` is larger circles within ``2 V / MAX_TURN_RATE`` of its centre, so
the positions differ by at most that). An infinite horizon is replaced by the
span beyond which the pair gets no closer than its current range
(:func:`~uavoid.conflict.exact.natural_span`), capped at :data:`INF_HORIZON`.
"""

from __future__ import annotations

from functools import lru_cache
from math import isfinite
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.conflict import _turn_distance_kernel as _kernel
from uavoid.errors import InputError

__all__ = ["INF_HORIZON", "MAX_CELLS", "MAX_TURN_RATE", "TOLERANCE", "least_distance_turn"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complexfloating[Any, Any]]

TOLERANCE = 1e-3
"""Default certified accuracy of the least distance, m."""
MAX_CELLS = 4096
"""Finest grid, cells per pair, the refinement of uncertified pairs goes to."""
MAX_TURN_RATE = 1e4
"""Turn rates are clamped to this, rad/s."""
INF_HORIZON = 3600.0
"""Cap on the span searched for an infinite horizon, s."""
_FIRST_CELLS = 16  # fewest cells of a pair's first grid
_TURN_PER_CELL = 0.5  # largest heading change of the intruder over one cell, rad
_SAG = 50.0  # largest A h^2 / 8 of a cell of the first grid, m
_REFINE = 4  # each refinement divides the cells by this
_BLOCK = 1 << 16  # grid nodes x pairs evaluated at once (larger batches go in blocks)
_TINY_RATE = 1e-150  # added to w (with its sign): 2 / w stays finite, the arc stays exact


def _complex(value: ArrayLike, field: str) -> ComplexArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise InputError(f"expected shape (..., 2), got {arr.shape}", field=field)
    return np.ascontiguousarray(arr).view(np.complex128)[..., 0]


def _straight(
    r: ComplexArray, w_rel: ComplexArray, horizon: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Closed-form least ``g = |r + w_rel t|^2 / 2`` over ``[0, horizon]`` and its time.

    In real arithmetic, as :func:`_evaluate` (a compiled caller gives the same bits).
    """
    rx, ry, wx, wy = r.real, r.imag, w_rel.real, w_rel.imag
    ww = wx * wx + wy * wy
    rw = rx * wx + ry * wy
    t = np.divide(-rw, ww, out=np.zeros_like(rw), where=ww > 0.0)
    t = np.minimum(np.maximum(t, 0.0), horizon)
    qx = rx + wx * t
    qy = ry + wy * t
    return 0.5 * (qx * qx + qy * qy), t


def _evaluate(
    t: FloatArray, pair: tuple[FloatArray, ...]
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Relative position ``q``, relative velocity ``q'`` and intruder velocity at ``t``.

    ``pair`` is ``(rx, ry, vx, vy, ox, oy, half_rate, chord)``. Real arithmetic
    only (numpy's complex product and modulus may fuse a multiply and an add, and do
    so or not by memory layout), so that the compiled kernel gives the same bits.
    """
    rx, ry, vx, vy, ox, oy, half_rate, chord = pair
    y = t * half_rate
    ec = np.cos(y)  # e^{i w t / 2}
    es = np.sin(y)
    c = es * chord  # t sinc(w t / 2)
    px = ec * vx - es * vy
    py = ec * vy + es * vx
    vix = px * ec - py * es  # the intruder's velocity v e^{i w t}
    viy = px * es + py * ec
    qx = c * px + rx - ox * t
    qy = c * py + ry - oy * t
    return qx, qy, vix - ox, viy - oy, vix, viy


def _cells(span: FloatArray, rate: FloatArray, accel: FloatArray) -> NDArray[np.intp]:
    """Cells of each pair's first grid: a power of two in ``[_FIRST_CELLS, MAX_CELLS]``.

    Enough that the pair turns by at most ``_TURN_PER_CELL`` and sags by at most
    ``_SAG`` per cell. A pair's grid depends on that pair alone, never on the
    others in its batch, so its answer is the same alone or in any batch. (The
    least power of two not below the need, found exactly by ``frexp``.)
    """
    per_cell = np.maximum(rate * (1.0 / _TURN_PER_CELL), np.sqrt(accel * (1.0 / (8.0 * _SAG))))
    need = np.minimum(np.maximum(span * per_cell, float(_FIRST_CELLS)), float(MAX_CELLS))
    mant, expo = np.frexp(need)
    return np.ldexp(1.0, expo - (mant == 0.5)).astype(np.intp)


@lru_cache(maxsize=32)
def _nodes(k: int) -> FloatArray:
    nodes = np.arange(k + 1.0)[:, None]
    nodes.flags.writeable = False
    return nodes


def _solve(pair: tuple[FloatArray, ...], k: int, tol: float) -> tuple[FloatArray, ...]:
    """``(g_min, t_min, certified)`` for 1-d arrays of pairs on a ``k``-cell grid.

    ``pair`` is ``(rx, ry, vx, vy, ox, oy, rate, speed, span)``.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return _solve_grid(pair, k, tol)


def _solve_grid(pair: tuple[FloatArray, ...], k: int, tol: float) -> tuple[FloatArray, ...]:
    """:func:`_solve` without its ``errstate`` (divisions by 0 give values that are clipped).

    Mirrored operation by operation in :mod:`uavoid.conflict._turn_distance_kernel`
    (change both).
    """
    rx, ry, vx, vy, ox, oy, rate, speed, span = pair
    n = rx.shape[0]
    motion = (rx, ry, vx, vy, ox, oy, 0.5 * rate, 2.0 / rate)
    h = span / k
    arate = np.abs(rate)
    acc = speed * arate  # |q''|; |q'''| = acc |w|, |q''''| = acc w^2
    aown = np.sqrt(ox * ox + oy * oy)
    wmax = speed + aown  # >= |q'|
    hw = h * wmax

    # 1. grid: g = |q|^2 / 2 and h g' at the nodes
    qx, qy, wx, wy, _, _ = _evaluate(_nodes(k) * h, motion)
    g = qx * qx + qy * qy
    qn = np.sqrt(g)
    g *= 0.5
    g1 = qx * wx + qy * wy
    g1 *= h

    # 2. least value of the cubic Hermite interpolant on every cell, s = (t - t_j) / h
    g0, gk, d0 = g[:-1], g[1:], g1[:-1]
    dg = gk - g0
    c3 = g1[1:] + d0
    c3 -= 2.0 * dg
    c2 = dg - c3
    c2 -= d0
    disc = c2 * c2
    disc -= 3.0 * d0 * c3
    np.sqrt(np.maximum(disc, 0.0, out=disc), out=disc)
    pos = c2 >= 0.0  # the stable form of the local minimum's root
    s = np.where(pos, -d0, disc - c2) / np.where(pos, c2 + disc, 3.0 * c3)  # inf, nan: clipped
    s = np.fmin(np.fmax(s, 0.0, out=s), 1.0, out=s)
    low = s * c3
    low += c2
    low *= s
    low += d0
    low *= s
    low += g0
    np.minimum(low, np.minimum(g0, gk), out=low)
    # |g''''| = |3 |q''|^2 + 4 q'.q''' + q.q''''| <= acc (3 acc + |w| (4 W + |w| max|q|)) and
    # the interpolant is within h^4 / 384 that of g; max|q| <= max_j |q_j| + W h / 2
    err = (h**4 / 384.0) * acc * (3.0 * acc + arate * (4.0 * wmax + arate * (qn.max(0) + hw)))

    # 3. one Newton step on the two cells of lowest bound (the first of equal ones), from
    # the cubic's minimiser
    cols = np.arange(n)
    pick = np.empty((2, n), dtype=np.intp)
    low_pick = np.empty((2, n))
    for i in range(2):
        pick[i] = np.argmin(low, axis=0)
        low_pick[i] = low[pick[i], cols]
        low[pick[i], cols] = np.inf
    low_pick -= err
    lo = pick * h
    hi = np.minimum(lo + h, span)  # (k cells of span / k can end an ulp past span)
    tt = s[pick, cols] * h
    tt += lo
    rest = low.min(axis=0) - err
    for last in (False, True):
        qx, qy, wx, wy, vix, viy = _evaluate(tt, motion)
        slope = qx * wx + qy * wy
        curv = wx * wx + wy * wy
        curv -= rate * (qx * viy - qy * vix)  # g'' = |q'|^2 + q . q'', q'' = i w v_i
        if last:
            break
        tt -= slope / np.maximum(curv, 1e-9)
        np.minimum(np.maximum(tt, lo, out=tt), hi, out=tt)
    gg = qx * qx + qy * qy
    gg *= 0.5

    # 4. certify. On the cell |g'''| = |3 q'.q'' + q.q'''| <= acc (3 |o| + |w| (|q| + W h)),
    # so with y = tt - t: g >= gg - slope y + m y^2 / 2, m = g'' - h |g'''| / 3, whose least
    # value on the cell is at y = slope / m (clipped) or at an end
    m = np.sqrt(2.0 * gg)
    m += hw
    m *= (h / 3.0) * acc * arate
    m += h * acc * aown
    np.subtract(curv, m, out=m)
    y = np.empty((3, *tt.shape))
    np.subtract(tt, lo, out=y[0])
    np.subtract(tt, hi, out=y[1])
    np.divide(slope, m, out=y[2])
    np.fmin(np.fmax(y[2], y[1], out=y[2]), y[0], out=y[2])
    phi = 0.5 * m * y
    phi -= slope
    phi *= y
    bound = np.maximum(gg + phi.min(axis=0), low_pick)
    second = gg[1] < gg[0]
    g_min = np.minimum(gg[0], gg[1])
    floor = np.maximum(np.minimum(rest, bound.min(axis=0)), 0.0)
    ok = g_min - floor <= (0.5 * tol) * np.sqrt(2.0 * g_min)
    return g_min, np.where(second, tt[1], tt[0]), ok


def _solve_blocks(pair: tuple[FloatArray, ...], k: int, tol: float) -> tuple[FloatArray, ...]:
    """:func:`_solve` in blocks of at most ``_BLOCK`` grid nodes."""
    n = pair[0].shape[0]
    step = max(1, _BLOCK // (k + 1))
    if n <= step:
        return _solve(pair, k, tol)
    g, t, ok = np.empty(n), np.empty(n), np.empty(n, dtype=bool)
    for a in range(0, n, step):
        b = slice(a, a + step)
        g[b], t[b], ok[b] = _solve(tuple(x[b] for x in pair), k, tol)
    return g, t, ok


def _solve_all(pair: tuple[FloatArray, ...], tol: float) -> tuple[FloatArray, FloatArray]:
    """Each pair's first grid, then finer grids for the uncertified ones.

    Pairs with the same number of cells are solved together, one call per number.
    ``pair`` is ``(rx, ry, vx, vy, ox, oy, rate, speed, span)``.
    """
    rate, speed, span = pair[6:]
    arate = np.abs(rate)
    k = _cells(span, arate, speed * arate)
    n = rate.shape[0]
    g, t, ok = np.full(n, np.inf), np.zeros(n), np.zeros(n, dtype=bool)
    todo = np.arange(n)
    while todo.size:
        k_todo = k[todo]
        for cells in np.unique(k_todo):
            idx = todo[k_todo == cells]
            g_s, t_s, ok_s = _solve_blocks(tuple(x[idx] for x in pair), int(cells), tol)
            better = g_s <= g[idx]
            g[idx] = np.where(better, g_s, g[idx])
            t[idx] = np.where(better, t_s, t[idx])
            ok[idx] = ok_s
        todo = np.flatnonzero(~ok & (k < MAX_CELLS))
        k[todo] = np.minimum(k[todo] * _REFINE, MAX_CELLS)
    return g, t


def least_distance_turn(
    rel_pos: ArrayLike,
    rel_int_vel: ArrayLike,
    accel: ArrayLike,
    own_vel: ArrayLike,
    horizon: ArrayLike,
    *,
    tol: float = TOLERANCE,
    compiled: bool | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Least distance over ``[0, horizon]`` between a straight ownship and a constant-turn intruder.

    Parameters
    ----------
    rel_pos : array_like, shape (..., 2)
        Intruder position relative to the ownship now, m.
    rel_int_vel : array_like, shape (..., 2)
        The intruder's velocity (its own, not relative), m/s.
    accel : array_like, shape (...)
        The intruder's lateral acceleration, m/s^2, positive LEFT; 0 (or a zero
        speed) is straight flight.
    own_vel : array_like, shape (..., 2)
        The ownship's velocity, m/s; it flies straight from the origin.
    horizon : array_like, shape (...)
        Span searched, s, >= 0; ``inf`` searches until the pair can get no
        closer than its current range (at most :data:`INF_HORIZON`).
    tol : float, optional
        Certified accuracy of the distance, m (see the module docstring).
    compiled : bool or None, optional
        Solve the turning pairs in compiled code (numba, the ``fast`` extra): the
        same bits as the numpy code, in about a microsecond per pair. None (the
        default) where numba is installed, False never, True always (an
        :class:`~uavoid.errors.InputError` without numba). The first compiled call
        of a process imports numba and loads the compiled code (a fraction of a
        second; a few seconds the first time, while numba caches it on disk).

    All leading shapes broadcast (an extra leading axis of candidate ownship
    velocities costs one call for all of them).

    Returns
    -------
    d_min : ndarray, shape (...)
        The least distance, m: ``|q(t_min)|``, never below the true minimum and
        not above it by more than ``tol``.
    t_min : ndarray, shape (...)
        When it is reached, s in ``[0, horizon]``.

    Raises
    ------
    InputError
        For a vector argument without a last axis of 2, shapes that do not
        broadcast, a negative or NaN horizon, or non-finite states.

    Examples
    --------
    An intruder circling ``(5000, 0)`` at radius 1 km and 100 m/s, phased to be
    at ``(6000, 0)`` when the ownship gets there at t = 60 s:

    >>> th = -6.0
    >>> r = [5000 + 1000 * np.cos(th), 1000 * np.sin(th)]
    >>> v = [-100 * np.sin(th), 100 * np.cos(th)]
    >>> d, t = least_distance_turn(r, v, 10.0, [100.0, 0.0], 120.0)
    >>> round(float(d), 6), round(float(t), 6)
    (0.0, 60.0)

    Straight flight is the closed form, here 30 m at t = 50 s:

    >>> d, t = least_distance_turn([10_000.0, 30.0], [-100.0, 0.0], 0.0, [100.0, 0.0], np.inf)
    >>> round(float(d), 9), round(float(t), 9)
    (30.0, 50.0)
    """
    r = _complex(rel_pos, "rel_pos")
    vel = _complex(rel_int_vel, "rel_int_vel")
    own = _complex(own_vel, "own_vel")
    a = np.asarray(accel, dtype=float)
    span = np.asarray(horizon, dtype=float)
    if not tol > 0.0:
        raise InputError("must be > 0 (m)", field="tol", value=tol)
    shape = r.shape
    if not shape == vel.shape == own.shape == a.shape == span.shape:
        try:
            shape = np.broadcast_shapes(r.shape, vel.shape, own.shape, a.shape, span.shape)
        except ValueError:
            raise InputError("shapes do not broadcast", field="rel_pos") from None
        r, vel, own = (np.broadcast_to(x, shape) for x in (r, vel, own))
        a, span = (np.broadcast_to(x, shape) for x in (a, span))
    r, vel, own = r.reshape(-1), vel.reshape(-1), own.reshape(-1)
    a, span = a.reshape(-1), span.reshape(-1)
    if span.size and not span.min() >= 0.0:
        raise InputError("must be >= 0 (s)", field="horizon", value=float(span.min()))
    if not isfinite(abs(complex(r.sum() + vel.sum() + own.sum())) + float(a.sum())):
        _diagnose(r, vel, own, a)  # (or a sum too large: then this passes)
    # (each pair on its own: a straight one in closed form, a turning one on its own grid)
    speed = np.sqrt(vel.real * vel.real + vel.imag * vel.imag)
    turns = (a != 0.0) & (speed > 0.0)
    if turns.size and turns.all():
        g, t = _turning(r, vel, own, a, speed, span, tol, compiled)
    else:
        g, t = _straight(r, vel - own, span)
        if turns.any():
            idx = np.flatnonzero(turns)
            sub = (r[idx], vel[idx], own[idx], a[idx], speed[idx], span[idx])
            g[idx], t[idx] = _turning(*sub, tol, compiled)
    d = np.sqrt(2.0 * g)
    if not np.isfinite(d.sum()):
        _diagnose(r, vel, own, a)
        raise InputError("the least distance overflows (states too large)", field="rel_pos")
    if not shape:
        return d[0], t[0]
    return d.reshape(shape), t.reshape(shape)


def _turning(
    r: ComplexArray,
    vel: ComplexArray,
    own: ComplexArray,
    a: FloatArray,
    speed: FloatArray,
    span: FloatArray,
    tol: float,
    compiled: bool | None,
) -> tuple[FloatArray, FloatArray]:
    """``(g_min, t_min)`` of turning pairs (``a != 0``, ``speed > 0``) on their grids."""
    rate = a / speed
    rate = np.minimum(np.maximum(rate, -MAX_TURN_RATE, out=rate), MAX_TURN_RATE, out=rate)
    rate += np.copysign(_TINY_RATE, rate)
    if span.max() == np.inf:
        span = _finite_span(r, vel, own, a, span)
    pair: tuple[FloatArray, ...] = tuple(
        np.ascontiguousarray(x, dtype=float)
        for x in (r.real, r.imag, vel.real, vel.imag, own.real, own.imag, rate, speed, span)
    )
    solver = _kernel.compiled_solver() if compiled is not False else None
    if solver is None:
        if compiled:
            raise InputError("needs numba: pip install 'uavoid[fast]'", field="compiled")
        return _solve_all(pair, tol)
    g, t = np.empty(rate.shape[0]), np.empty(rate.shape[0])
    solver(*pair, tol, g, t)
    return g, t


def _finite_span(
    r: ComplexArray, vel: ComplexArray, own: ComplexArray, a: FloatArray, span: FloatArray
) -> FloatArray:
    from uavoid.conflict.exact import natural_span

    inf = span == np.inf
    reach = natural_span(
        np.zeros((int(inf.sum()), 2)),
        own[inf, None].view(float),
        r[inf, None].view(float),
        vel[inf, None].view(float),
        a[inf],
    )
    out = span.copy()
    out[inf] = np.minimum(reach, INF_HORIZON)
    return out


def _diagnose(r: ComplexArray, vel: ComplexArray, own: ComplexArray, a: FloatArray) -> None:
    """Raise :class:`InputError` naming the first argument with a non-finite value."""
    for name, x in (("rel_pos", r), ("rel_int_vel", vel), ("own_vel", own), ("accel", a)):
        if not np.isfinite(x).all():
            raise InputError("must be finite", field=name)
