"""The compiled certified least distance of :mod:`uavoid.conflict.turn_distance` (optional: numba).

:func:`solve_pairs` solves the turning pairs of
:func:`~uavoid.conflict.turn_distance.least_distance_turn` one pair at a time in
one compiled loop: the same grid, Hermite bounds, Newton steps, certificate and
refinement as the numpy code (``_cells``, ``_solve_grid`` and ``_solve_all``
there), operation by operation, so its answers are those of the numpy code bit
for bit (``tests/test_turn_distance.py`` checks that they agree). Each pair is
solved on its own, as the numpy code does, which is what makes that possible.

It costs about a microsecond per pair and no Python-level call per pair, where
the numpy code costs some tens of numpy calls per grid size in the batch (so
about 0.3 ms for the few pairs a guidance step asks about).

The numpy semantics mirrored here: ``np.minimum`` and ``np.maximum`` (and the
``min`` and ``max`` reductions) return NaN where an operand is NaN, ``np.fmin``
and ``np.fmax`` ignore it, ``np.argmin`` gives the first of equal values and the
first NaN, and a division by zero gives an infinity or NaN (numba's numpy error
model).

Without numba installed (the ``fast`` extra), :data:`AVAILABLE` is False and the
numpy code is used.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uavoid import _numba

__all__ = ["AVAILABLE", "compiled_solver", "solve_one", "solve_pairs", "work"]

FloatArray = NDArray[np.float64]

AVAILABLE = importlib.util.find_spec("numba") is not None
_MAX_CELLS = 4096  # turn_distance.MAX_CELLS (that module imports this one)
_FIRST_CELLS = 16
_REFINE = 4
_PER_TURN = 1.0 / 0.5  # 1 / turn_distance._TURN_PER_CELL
_PER_SAG = 1.0 / (8.0 * 50.0)  # 1 / (8 turn_distance._SAG)
_HELPERS = (
    "_mn", "_mx", "_fmn", "_fmx", "_argmin", "_first_cells", "_evaluate", "_solve_pair",
    "solve_one", "work",
)  # fmt: skip
_compiled: Callable[..., None] | None = None


def compiled_solver() -> Callable[..., None] | None:
    """:func:`solve_pairs` compiled by numba (nopython, cached on disk), or None.

    Compiled with numpy's error model, as the numpy code runs. The first call
    imports numba and compiles (a few seconds) or loads the cache (a fraction of a
    second). None where numba is not installed, and (with a warning) where it is
    installed but cannot be imported.
    """
    global _compiled, AVAILABLE
    if _compiled is None and AVAILABLE:
        jit = _numba.jit("least_distance_turn")
        if jit is None:
            AVAILABLE = False
            return None
        _numba.jit_globals(globals(), _HELPERS, jit)
        solver: Any = jit(solve_pairs)
        # compiled (or loaded from the cache) now, not in the first call that is timed
        one = [np.ones(1) for _ in range(9)]
        solver(*one, 1e-3, np.empty(1), np.empty(1))
        _compiled = solver
    return _compiled


def _mn(a: float, b: float) -> float:  # np.minimum
    if a != a or b != b:
        return a + b
    return a if a < b else b


def _mx(a: float, b: float) -> float:  # np.maximum
    if a != a or b != b:
        return a + b
    return a if a > b else b


def _fmn(a: float, b: float) -> float:  # np.fmin
    if a != a:
        return b
    if b != b:
        return a
    return a if a < b else b


def _fmx(a: float, b: float) -> float:  # np.fmax
    if a != a:
        return b
    if b != b:
        return a
    return a if a > b else b


def _argmin(low: FloatArray, k: int) -> int:  # np.argmin of low[:k]
    best = 0
    value = low[0]
    if value != value:
        return 0
    for j in range(1, k):
        x = low[j]
        if x != x:
            return j
        if x < value:
            value = x
            best = j
    return best


def _first_cells(span: float, arate: float, acc: float) -> int:  # turn_distance._cells
    per_cell = _mx(arate * _PER_TURN, math.sqrt(acc * _PER_SAG))
    need = _mn(_mx(span * per_cell, float(_FIRST_CELLS)), float(_MAX_CELLS))
    k = _FIRST_CELLS
    while k < need:
        k *= 2
    return k


def _evaluate(
    t: float,
    rx: float,
    ry: float,
    vx: float,
    vy: float,
    ox: float,
    oy: float,
    half_rate: float,
    chord: float,
) -> tuple[float, float, float, float, float, float]:  # turn_distance._evaluate, one time
    y = t * half_rate
    ec = math.cos(y)
    es = math.sin(y)
    c = es * chord
    px = ec * vx - es * vy
    py = ec * vy + es * vx
    vix = px * ec - py * es
    viy = px * es + py * ec
    qx = c * px + rx - ox * t
    qy = c * py + ry - oy * t
    return qx, qy, vix - ox, viy - oy, vix, viy


def _solve_pair(
    rx: float,
    ry: float,
    vx: float,
    vy: float,
    ox: float,
    oy: float,
    rate: float,
    speed: float,
    span: float,
    k: int,
    tol: float,
    g: FloatArray,
    g1: FloatArray,
    low: FloatArray,
    sv: FloatArray,
) -> tuple[float, float, bool]:  # turn_distance._solve_grid, one pair
    half_rate = 0.5 * rate
    chord = 2.0 / rate
    h = span / k
    arate = abs(rate)
    acc = speed * arate
    aown = math.sqrt(ox * ox + oy * oy)
    wmax = speed + aown
    hw = h * wmax

    # 1. grid
    qmax = -np.inf
    for j in range(k + 1):
        t = float(j) * h
        qx, qy, wx, wy, _, _ = _evaluate(t, rx, ry, vx, vy, ox, oy, half_rate, chord)
        gj = qx * qx + qy * qy
        qn = math.sqrt(gj)
        qmax = _mx(qmax, qn)
        g[j] = gj * 0.5
        g1[j] = (qx * wx + qy * wy) * h

    # 2. the cubic's least value on every cell
    for j in range(k):
        g0 = g[j]
        gk = g[j + 1]
        d0 = g1[j]
        dg = gk - g0
        c3 = g1[j + 1] + d0
        c3 -= 2.0 * dg
        c2 = dg - c3
        c2 -= d0
        disc = c2 * c2
        disc -= 3.0 * d0 * c3
        disc = math.sqrt(_mx(disc, 0.0))
        if c2 >= 0.0:
            s = -d0 / (c2 + disc)
        else:
            s = (disc - c2) / (3.0 * c3)
        s = _fmn(_fmx(s, 0.0), 1.0)
        lw = s * c3
        lw += c2
        lw *= s
        lw += d0
        lw *= s
        lw += g0
        low[j] = _mn(lw, _mn(g0, gk))
        sv[j] = s
    err = (
        (math.pow(h, 4.0) / 384.0) * acc * (3.0 * acc + arate * (4.0 * wmax + arate * (qmax + hw)))
    )

    # 3. Newton on the two cells of lowest bound
    p0 = _argmin(low, k)
    lp0 = low[p0]
    low[p0] = np.inf
    p1 = _argmin(low, k)
    lp1 = low[p1]
    low[p1] = np.inf
    lp0 -= err
    lp1 -= err
    rest = low[0]
    for j in range(1, k):
        rest = _mn(rest, low[j])
    rest -= err
    out_g = np.empty(2)
    out_t = np.empty(2)
    bounds = np.empty(2)
    for i in range(2):
        p = p0 if i == 0 else p1
        lp = lp0 if i == 0 else lp1
        lo = float(p) * h
        hi = _mn(lo + h, span)
        tt = sv[p] * h
        tt += lo
        slope = 0.0
        curv = 0.0
        gg = 0.0
        for last in range(2):
            qx, qy, wx, wy, vix, viy = _evaluate(tt, rx, ry, vx, vy, ox, oy, half_rate, chord)
            slope = qx * wx + qy * wy
            curv = wx * wx + wy * wy
            curv -= rate * (qx * viy - qy * vix)
            if last == 1:
                gg = qx * qx + qy * qy
                break
            tt -= slope / _mx(curv, 1e-9)
            tt = _mn(_mx(tt, lo), hi)
        gg *= 0.5

        # 4. the certificate's bound on this cell
        m = math.sqrt(2.0 * gg)
        m += hw
        m *= (h / 3.0) * acc * arate
        m += h * acc * aown
        m = curv - m
        y0 = tt - lo
        y1 = tt - hi
        y2 = slope / m
        y2 = _fmn(_fmx(y2, y1), y0)
        f0 = 0.5 * m * y0
        f0 -= slope
        f0 *= y0
        f1 = 0.5 * m * y1
        f1 -= slope
        f1 *= y1
        f2 = 0.5 * m * y2
        f2 -= slope
        f2 *= y2
        bounds[i] = _mx(gg + _mn(_mn(f0, f1), f2), lp)
        out_g[i] = gg
        out_t[i] = tt
    g_min = _mn(out_g[0], out_g[1])
    floor = _mx(_mn(rest, _mn(bounds[0], bounds[1])), 0.0)
    ok = g_min - floor <= (0.5 * tol) * math.sqrt(2.0 * g_min)
    t_min = out_t[1] if out_g[1] < out_g[0] else out_t[0]
    return g_min, t_min, ok


def solve_one(
    rx: float,
    ry: float,
    vx: float,
    vy: float,
    ox: float,
    oy: float,
    rate: float,
    speed: float,
    span: float,
    tol: float,
    g: FloatArray,
    g1: FloatArray,
    low: FloatArray,
    sv: FloatArray,
) -> tuple[float, float]:  # turn_distance._solve_all, one pair
    """``(g_min, t_min)`` of one turning pair; ``g``, ``g1``, ``low``, ``sv`` work arrays."""
    k = _first_cells(span, abs(rate), speed * abs(rate))
    best_g = np.inf
    best_t = 0.0
    while True:
        g_s, t_s, ok = _solve_pair(
            rx, ry, vx, vy, ox, oy, rate, speed, span, k, tol, g, g1, low, sv
        )  # fmt: skip
        if g_s <= best_g:
            best_g = g_s
            best_t = t_s
        if ok or k >= _MAX_CELLS:
            break
        k = min(k * _REFINE, _MAX_CELLS)
    return best_g, best_t


def work() -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The work arrays of :func:`solve_one`."""
    return (
        np.empty(_MAX_CELLS + 1),
        np.empty(_MAX_CELLS + 1),
        np.empty(_MAX_CELLS),
        np.empty(_MAX_CELLS),
    )


def solve_pairs(
    rx: FloatArray,
    ry: FloatArray,
    vx: FloatArray,
    vy: FloatArray,
    ox: FloatArray,
    oy: FloatArray,
    rate: FloatArray,
    speed: FloatArray,
    span: FloatArray,
    tol: float,
    g_out: FloatArray,
    t_out: FloatArray,
) -> None:
    """``g_min = d_min^2 / 2`` and ``t_min`` of every turning pair, into ``g_out``, ``t_out``.

    The arguments are those of ``turn_distance._solve_all``, split into 1-d arrays
    (``rate`` already clamped and nudged off 0, ``span`` finite).
    """
    g, g1, low, sv = work()
    for i in range(rx.shape[0]):
        g_out[i], t_out[i] = solve_one(
            rx[i], ry[i], vx[i], vy[i], ox[i], oy[i], rate[i], speed[i], span[i], tol,
            g, g1, low, sv,
        )  # fmt: skip
