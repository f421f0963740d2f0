"""The compiled predictions of ``near-optimal``: least distances and states (optional: numba).

:func:`least_distances` does what ``NearOptimal._least_distance`` does (the least
distance and its time to every intruder of every encounter, for every candidate
velocity flown straight), one pair at a time in one compiled loop:

- a straight or static intruder (or one masked out): ``cone.hmd_straight``;
- a turning one: the certified least distance against its constant turn
  (``turn_distance.least_distance_turn``, through
  :func:`uavoid.conflict._turn_distance_kernel.solve_one`) over its trusted span,
  then, for a fast manoeuvring one, straight on from where ``Turn.from_state``
  puts it at the end of that span;
- a weaving one: the weave's least distance and, past ``turn_horizon_s``,
  straight on from its state then (:mod:`uavoid.guidance._weave_kernel`).

:func:`predict` does what ``NearOptimal._predict`` does (every intruder's
position and velocity some time ahead, on the same three models), and
:func:`refine_edges` what ``NearOptimal._refine_edges`` does (a turning or
weaving intruder's cone edge found by bracketing and Illinois regula falsi on
the least distance of the heading flown from where the turn onto it ends), one
edge at a time.

Operation by operation as the numpy code does them, so the answers are its
bits (``tests/test_near_optimal_kernel.py`` checks that they agree). Where a
pair has a state the numpy code would reject (a negative span or a non-finite
value), :func:`least_distances` returns False and the caller runs the numpy
code, which raises the error naming it.

numba's on-disk cache does not notice a change in the functions this one calls
from the other kernels' files: after editing those, delete the ``*.nbi`` and
``*.nbc`` files under ``src/uavoid/**/__pycache__``.
"""

from __future__ import annotations

import importlib.util
import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uavoid.conflict import _turn_distance_kernel as _turn
from uavoid.guidance import _weave_kernel as _weave

__all__ = ["AVAILABLE", "compiled", "least_distances", "predict", "refine_edges"]

FloatArray = NDArray[np.float64]

AVAILABLE = importlib.util.find_spec("numba") is not None
_MAX_TURN_RATE = 1e4  # turn_distance.MAX_TURN_RATE
_TINY_RATE = 1e-150  # turn_distance._TINY_RATE
_TOLERANCE = 1e-3  # turn_distance.TOLERANCE, the law's (default) accuracy
_SAMPLE_S = 1.0  # weave.least_distance_weave's default sample_s, the law's
_EPS = float(np.finfo(np.float64).eps)
_TWO_PI = 2.0 * math.pi
_HELPERS = ("_hmd", "_sinc", "_wrap", "_turn_state", "_least_turn", "_least_weave", "_gap")
_compiled: tuple[Callable[..., Any], ...] | None = None


def compiled() -> tuple[Callable[..., Any], ...] | None:
    """``(least_distances, predict, refine_edges)`` compiled by numba (cached), or None.

    Compiles the other two kernels first (their functions are called from this
    one). None where numba is not installed, and (with a warning) where it is
    installed but cannot be imported.
    """
    global _compiled, AVAILABLE
    if _compiled is None and AVAILABLE:
        if _turn.compiled_solver() is None or _weave.compiled() is None:
            AVAILABLE = False
            return None
        try:
            import numba
        except ImportError as err:  # pragma: no cover - numba present but broken
            AVAILABLE = False
            warnings.warn(
                f"numba cannot be imported ({err}); near-optimal runs its numpy code",
                stacklevel=2,
            )
            return None
        space = globals()
        jit = numba.njit(cache=True, error_model="numpy")
        for name in _HELPERS:  # called by their global names
            space[name] = jit(space[name])
        least = jit(least_distances)
        # compiled (or loaded from the cache) now, not in the first call that is timed
        em, ek = np.ones((1, 1)), np.ones((1, 1))
        yes = np.ones((1, 1), dtype=bool)
        least(
            np.ones((1, 1, 1, 2)), np.ones((1, 1, 1, 2)), em, yes, np.ones((1, 1, 2)), ek,
            yes, em, em, em, ek, True, 1.0, 1.0, np.empty((1, 1, 1)), np.empty((1, 1, 1)),
        )  # fmt: skip
        ahead = jit(predict)
        ahead(
            np.ones((1, 1, 2)), np.ones((1, 1, 2)), em, yes, ek, em, em, em, 1.0, 1.0,
            np.empty((1, 1, 1, 2)), np.empty((1, 1, 1, 2)),
        )  # fmt: skip
        refine = jit(refine_edges)
        one, two = np.ones(1), np.ones((1, 2))
        refine(
            one, two, two, one, np.zeros(1, dtype=bool), one, one, one, one, one, one, one,
            one, one, 1.0, 1.0, 1, 0.05, np.empty(1), np.empty(1, dtype=bool),
            np.empty(1, dtype=bool),
        )  # fmt: skip
        _compiled = (least, ahead, refine)
    return _compiled


def _hmd(rx: float, ry: float, wx: float, wy: float, horizon: float) -> tuple[float, float]:
    # cone.hmd_straight, one pair: distance and time
    ww = wx * wx + wy * wy
    rw = rx * wx + ry * wy
    t = -rw / ww if ww > 0.0 else 0.0
    if t == t:  # np.clip: NaN stays NaN
        t = min(max(t, 0.0), horizon)
    dx = rx + wx * t
    dy = ry + wy * t
    return math.sqrt(dx * dx + dy * dy), t


def _sinc(x: float) -> float:  # np.sinc
    y = math.pi * x
    if y == 0.0:
        y = _EPS
    return math.sin(y) / y


def _wrap(a: float) -> float:  # near_optimal._wrap: np.pi - np.mod(np.pi - a, 2 pi)
    x = math.pi - a
    m = np.fmod(x, _TWO_PI)
    if m != 0.0:
        if m < 0.0:
            m += _TWO_PI
    else:
        m = 0.0
    return math.pi - m


def _turn_state(
    rx: float, ry: float, vx: float, vy: float, a: float, t: float
) -> tuple[float, float, float, float]:
    # Turn.from_state(r, v, a).position(t) and .velocity(t)
    sp = math.hypot(vx, vy)
    head = math.atan2(vy, vx)
    acc = a if sp > 0.0 else 0.0
    w = acc / sp if sp > 0.0 else 0.0
    half = 0.5 * w * t
    chord = sp * t * _sinc(half / np.pi)
    mid = head + half
    psi = head + w * t
    return (
        rx + chord * math.cos(mid),
        ry + chord * math.sin(mid),
        sp * math.cos(psi),
        sp * math.sin(psi),
    )


def _least_turn(
    rx: float,
    ry: float,
    vx: float,
    vy: float,
    a: float,
    ox: float,
    oy: float,
    horizon: float,
    trust: float,
    straight: bool,
    work: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
) -> tuple[float, float, bool]:
    # near_optimal._least_turn_then_straight, one pair (and least_distance_turn's checks)
    span = horizon if horizon < trust or horizon != horizon else trust  # np.minimum
    if not span >= 0.0 or not math.isfinite(rx + ry + vx + vy + ox + oy + a + span):
        return 0.0, 0.0, False
    speed = math.sqrt(vx * vx + vy * vy)
    if a != 0.0 and speed > 0.0:
        rate = a / speed
        rate = min(max(rate, -_MAX_TURN_RATE), _MAX_TURN_RATE)
        rate += math.copysign(_TINY_RATE, rate)
        g, t = _turn.solve_one(
            rx, ry, vx, vy, ox, oy, rate, speed, span, _TOLERANCE,
            work[0], work[1], work[2], work[3],
        )  # fmt: skip
    else:  # turn_distance._straight
        wx = vx - ox
        wy = vy - oy
        ww = wx * wx + wy * wy
        rw = rx * wx + ry * wy
        t = -rw / ww if ww > 0.0 else 0.0
        t = min(max(t, 0.0), span)
        qx = rx + wx * t
        qy = ry + wy * t
        g = 0.5 * (qx * qx + qy * qy)
    d = math.sqrt(2.0 * g)
    if not math.isfinite(d):
        return 0.0, 0.0, False
    if straight and horizon > trust:
        px, py, qx, qy = _turn_state(rx, ry, vx, vy, a, trust)  # then straight on
        d2, t2 = _hmd(px - ox * trust, py - oy * trust, qx - ox, qy - oy, horizon - trust)
        if d2 < d:
            d = d2
            t = trust + t2
    return d, t, True


def _least_weave(
    rx: float,
    ry: float,
    vx: float,
    vy: float,
    amp: float,
    omega: float,
    phase: float,
    ox: float,
    oy: float,
    horizon: float,
    trust: float,
    sq: FloatArray,
    taus: FloatArray,
) -> tuple[float, float]:
    # near_optimal._least_weave_then_straight, one pair
    span = horizon if horizon < trust or horizon != horizon else trust  # np.minimum
    d, t = _weave.least_weave_one(
        rx, ry, vx, vy, amp, omega, phase, ox, oy, span, _SAMPLE_S, sq, taus
    )  # fmt: skip
    if horizon > trust:
        qx, qy, wx, wy = _weave.weave_one(rx, ry, vx, vy, amp, omega, phase, trust)
        d2, t2 = _hmd(qx - ox * trust, qy - oy * trust, wx - ox, wy - oy, horizon - trust)
        if d2 < d:
            d = d2
            t = trust + t2
    return d, t


def least_distances(
    r: FloatArray,
    v: FloatArray,
    acc: FloatArray,
    mask: NDArray[np.bool_],
    vel: FloatArray,
    horizon: FloatArray,
    man: NDArray[np.bool_],
    omega: FloatArray,
    amp: FloatArray,
    phase: FloatArray,
    t0: FloatArray,
    shifted: bool,
    trust_man: float,
    turn_horizon: float,
    d_out: FloatArray,
    t_out: FloatArray,
) -> bool:
    """``NearOptimal._least_distance`` into ``d_out``, ``t_out`` (E', K, M); False: use numpy.

    ``r``, ``v`` (E', K, M, 2) (broadcast views are fine); ``acc``, ``mask``, ``man``,
    ``omega``, ``amp``, ``phase`` (E', M) (``omega`` 0 where no weave is fitted);
    ``vel`` (E', K, 2); ``horizon``, ``t0`` (E', K) (``t0`` read only where
    ``shifted``); ``trust_man`` the span a fast manoeuvring intruder is trusted to
    keep its turn, ``turn_horizon`` the law's ``turn_horizon_s``.
    """
    n_e, n_k, n_m = d_out.shape
    work = _turn.work()
    most = _weave.samples(turn_horizon, _SAMPLE_S)
    sq = np.empty(most + 1)
    taus = np.empty(most + 1)
    for e in range(n_e):
        for k in range(n_k):
            ox = vel[e, k, 0]
            oy = vel[e, k, 1]
            h = horizon[e, k]
            for m in range(n_m):
                rx = r[e, k, m, 0]
                ry = r[e, k, m, 1]
                vx = v[e, k, m, 0]
                vy = v[e, k, m, 1]
                weaves = omega[e, m] > 0.0
                if mask[e, m] and (acc[e, m] != 0.0 or weaves):
                    if weaves:
                        ph = phase[e, m] + (t0[e, k] * omega[e, m] if shifted else 0.0)
                        d, t = _least_weave(
                            rx, ry, vx, vy, amp[e, m], omega[e, m], ph, ox, oy, h,
                            turn_horizon, sq, taus,
                        )  # fmt: skip
                    else:
                        fast = man[e, m]
                        trust = trust_man if fast else turn_horizon
                        d, t, ok = _least_turn(
                            rx, ry, vx, vy, acc[e, m], ox, oy, h, trust, fast, work
                        )  # fmt: skip
                        if not ok:
                            return False
                else:
                    d, t = _hmd(rx, ry, vx - ox, vy - oy, h)
                d_out[e, k, m] = d
                t_out[e, k, m] = t
    return True


def predict(
    r: FloatArray,
    v: FloatArray,
    acc: FloatArray,
    man: NDArray[np.bool_],
    tau: FloatArray,
    omega: FloatArray,
    amp: FloatArray,
    phase: FloatArray,
    trust_man: float,
    turn_horizon: float,
    pos: FloatArray,
    vel: FloatArray,
) -> None:
    """``NearOptimal._predict`` into ``pos``, ``vel`` (E', K, M, 2).

    ``r``, ``v`` (E', M, 2); ``acc``, ``man``, ``omega``, ``amp``, ``phase`` (E', M);
    ``tau`` (E', K); ``trust_man`` and ``turn_horizon`` as for :func:`least_distances`.
    """
    n_e, n_k, n_m = pos.shape[:3]
    for e in range(n_e):
        for k in range(n_k):
            t = tau[e, k]
            for m in range(n_m):
                rx = r[e, m, 0]
                ry = r[e, m, 1]
                vx = v[e, m, 0]
                vy = v[e, m, 1]
                a = acc[e, m]
                if omega[e, m] > 0.0:
                    t_w = t if t < turn_horizon or t != t else turn_horizon  # np.minimum
                    px, py, qx, qy = _weave.weave_one(
                        rx, ry, vx, vy, amp[e, m], omega[e, m], phase[e, m], t_w
                    )  # fmt: skip
                    px += qx * (t - t_w)
                    py += qy * (t - t_w)
                elif a != 0.0:
                    t_c = t
                    if man[e, m] and not t < trust_man and t == t:  # np.minimum(t, trust)
                        t_c = trust_man
                    px, py, qx, qy = _turn_state(rx, ry, vx, vy, a, t_c)
                    px += qx * (t - t_c)
                    py += qy * (t - t_c)
                else:
                    px = rx + vx * t
                    py = ry + vy * t
                    qx = vx
                    qy = vy
                pos[e, k, m, 0] = px
                pos[e, k, m, 1] = py
                vel[e, k, m, 0] = qx
                vel[e, k, m, 1] = qy


def _gap(
    heading: float,
    speed: float,
    rx: float,
    ry: float,
    vx: float,
    vy: float,
    a: float,
    straight: bool,
    omega: float,
    amp: float,
    phase: float,
    span: float,
    need: float,
    psi: float,
    cmax: float,
    trust_s: float,
    turn_horizon: float,
    work: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    sq: FloatArray,
    taus: FloatArray,
) -> tuple[float, bool]:
    # gap() of NearOptimal._refine_edges, one edge: _turn_onto from the origin, then the
    # least distance of the heading from where that turn ends, less the riding radius
    delta = _wrap(heading - psi)
    t1 = abs(delta) / cmax
    sign = 1.0 if delta > 0.0 else (-1.0 if delta < 0.0 else delta)  # np.sign
    half = 0.5 * sign * cmax * t1
    chord = speed * t1 * _sinc(half / np.pi)
    mid = psi + half
    p1x = 0.0 + chord * math.cos(mid)
    p1y = 0.0 + chord * math.sin(mid)
    ox = speed * math.cos(heading)
    oy = speed * math.sin(heading)
    if omega > 0.0:
        qx, qy, wx, wy = _weave.weave_one(rx, ry, vx, vy, amp, omega, phase, t1)
        d, _ = _least_weave(
            qx - p1x, qy - p1y, wx, wy, amp, omega, phase + omega * t1, ox, oy, span,
            turn_horizon, sq, taus,
        )  # fmt: skip
        return d - need, True
    t_c = t1
    if straight and not t1 < trust_s and t1 == t1:  # np.minimum(t1, trust_s)
        t_c = trust_s
    sp = math.hypot(vx, vy)
    acc = a if sp > 0.0 else 0.0  # Turn.from_state's accel
    px, py, wx, wy = _turn_state(rx, ry, vx, vy, a, t_c)
    qx = px + wx * (t1 - t_c) - p1x
    qy = py + wy * (t1 - t_c) - p1y
    trust = trust_s if straight else turn_horizon
    d, _, ok = _least_turn(qx, qy, wx, wy, acc, ox, oy, span, trust, straight, work)
    return d - need, ok


def refine_edges(
    speed: FloatArray,
    r0: FloatArray,
    v0: FloatArray,
    a0: FloatArray,
    straight: NDArray[np.bool_],
    omega: FloatArray,
    amp: FloatArray,
    phase: FloatArray,
    span: FloatArray,
    need: FloatArray,
    out_dir: FloatArray,
    psi: FloatArray,
    cmax: FloatArray,
    start: FloatArray,
    trust_s: float,
    turn_horizon: float,
    iterations: int,
    edge_tol: float,
    good: FloatArray,
    found: NDArray[np.bool_],
    clear_start: NDArray[np.bool_],
) -> bool:
    """``NearOptimal._refine_edges`` into ``good``, ``found``, ``clear_start``; False: numpy.

    One edge per row (N,): the ownship's ``speed``, ``psi``, ``cmax``; the intruder's
    ``r0``, ``v0`` (N, 2), ``a0``, ``straight`` (fast manoeuvring), weave; the
    ``span`` searched, the riding radius ``need``, the edge's opening side
    ``out_dir`` and the heading ``start`` searched from.
    """
    work = _turn.work()
    most = _weave.samples(turn_horizon, _SAMPLE_S)
    sq = np.empty(most + 1)
    taus = np.empty(most + 1)
    for i in range(start.shape[0]):
        pair = (
            speed[i], r0[i, 0], r0[i, 1], v0[i, 0], v0[i, 1], a0[i], straight[i], omega[i],
            amp[i], phase[i], span[i], need[i], psi[i], cmax[i], trust_s, turn_horizon,
        )  # fmt: skip
        f_start, ok = _gap(start[i], *pair, work, sq, taus)
        if not ok:
            return False
        clear0 = f_start >= 0.0
        blocked = np.nan if clear0 else start[i]
        f_blocked = np.nan if clear0 else f_start
        clear = start[i] if clear0 else np.nan
        f_clear = f_start if clear0 else np.nan
        step = 0.004
        for _ in range(9):  # steps up to ~2 rad away
            if math.isfinite(blocked) and math.isfinite(clear):
                break
            probe = start[i] + (-out_dir[i] if clear0 else out_dir[i]) * step
            f, ok = _gap(probe, *pair, work, sq, taus)
            if not ok:
                return False
            if f < 0.0:
                blocked = probe
                f_blocked = f
            else:
                clear = probe
                f_clear = f
            step *= 2.0
        bracketed = math.isfinite(blocked) and math.isfinite(clear)
        lo = blocked if bracketed else 0.0
        f_lo = f_blocked if bracketed else -1.0
        hi = clear if bracketed else 0.0
        f_hi = f_clear if bracketed else 1.0
        kept = 0
        for _ in range(iterations):
            if not (bracketed and f_hi > edge_tol):
                break
            den = f_hi - f_lo
            mid = hi - f_hi * (hi - lo) / den if den > 0.0 else hi
            fm, ok = _gap(mid, *pair, work, sq, taus)
            if not ok:
                return False
            if fm >= 0.0:
                if kept == 1:
                    f_lo = 0.5 * f_lo
                f_hi = fm
                hi = mid
                kept = 1
            else:
                f_lo = fm
                if kept == -1:
                    f_hi = 0.5 * f_hi
                lo = mid
                kept = -1
        good[i] = hi if bracketed else start[i]
        found[i] = bracketed
        clear_start[i] = clear0
    return True
