"""The compiled predictions and tracking step of ``near-optimal`` (optional: numba).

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
edge at a time, and :func:`track_rows` what ``NearOptimal._track`` does (the
committed edge re-derived between full plans and checked against every
intruder), one encounter at a time. :func:`track_step` takes the whole rest of a
step (after the weave fit) where every encounter is clear or only tracked, with
any intruders: the compiled clear step of :mod:`uavoid.guidance._near_optimal_kernel`
takes it only for straight and static ones.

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
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uavoid import _numba
from uavoid.conflict import _turn_distance_kernel as _turn
from uavoid.guidance import _near_optimal_kernel as _kernel
from uavoid.guidance import _weave_kernel as _weave

__all__ = [
    "AVAILABLE", "compiled", "least_distances", "predict", "refine_edges", "track_rows",
    "track_step",
]  # fmt: skip

FloatArray = NDArray[np.float64]

AVAILABLE = importlib.util.find_spec("numba") is not None
_MAX_TURN_RATE = 1e4  # turn_distance.MAX_TURN_RATE
_TINY_RATE = 1e-150  # turn_distance._TINY_RATE
_TOLERANCE = 1e-3  # turn_distance.TOLERANCE, the law's (default) accuracy
_SAMPLE_S = 1.0  # weave.least_distance_weave's default sample_s, the law's
_HELPERS = (
    "_turn_state", "_least_turn", "_least_weave", "_least_pair", "_gap", "_refine_one",
    "_committed", "_track_one", "_clear_of_all",
)  # fmt: skip
_compiled: tuple[Callable[..., Any], ...] | None = None


def compiled() -> tuple[Callable[..., Any], ...] | None:
    """``(least_distances, predict, refine_edges, track_rows, track_step)``, compiled, or None.

    Compiles the other two kernels first (their functions are called from this
    one). None where numba is not installed, and (with a warning) where it is
    installed but cannot be imported.
    """
    global _compiled, AVAILABLE
    if _compiled is None and AVAILABLE:
        kernels = (_kernel.compiled_clear_step(), _turn.compiled_solver(), _weave.compiled())
        if any(x is None for x in kernels):  # (the clear step's _cone_edge is called here)
            AVAILABLE = False
            return None
        jit = _numba.jit("near-optimal")
        if jit is None:
            AVAILABLE = False
            return None
        _numba.jit_globals(globals(), _HELPERS, jit)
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
        track = jit(track_rows)
        i1, b1, b2 = np.zeros(1, dtype=np.int64), np.zeros(1, dtype=bool), yes
        track(
            i1, np.ones(1, dtype=np.int64), one, em, np.zeros((1, 1, 4)), b2, np.ones((1, 1, 2)),
            np.ones((1, 1, 2)), one, em, one, one, two, b2, em, b2, em, em, em, 0.1, 1.0, 1.0,
            1.0, 1.0, 1.0, 1, 0.05, np.empty(1, dtype=bool), np.empty(1), np.empty(1),
            np.empty(1), b1,
        )  # fmt: skip
        step = jit(track_step)
        _warm_step(step)
        _compiled = (least, ahead, refine, track, step)
    return _compiled


def _warm_step(step: Callable[..., bool]) -> None:
    # one call of the compiled track_step, for the array types the law passes
    e, m = 1, 1
    f = np.zeros
    own = (f((e, 2)), f(e), np.ones(e), np.ones(e), np.ones((e, 2)), np.ones(e))
    intruders = (f((e, m, 2)), f((e, m, 2)), f((e, m), dtype=bool), np.ones(e, dtype=bool))
    state = (f((e, m)), f((e, m), dtype=bool), f((e, m), dtype=bool), f((e, m)), f((e, m)))
    plan = (f(e, dtype=np.int64), f(e), f(e, dtype=np.int8), f(e), f((e, m, 4)))
    signs = (f(e, dtype=np.int8), f(e, dtype=np.int8), f(e))
    prm = np.ones(14)
    out = (f((e, m)), f((e, m)), f(e), f(e, dtype=np.int8), f(e, dtype=bool))
    step(*own, *intruders, *state, f((e, m)), *plan, *signs, prm, 1, *out)


def _turn_state(
    rx: float, ry: float, vx: float, vy: float, a: float, t: float
) -> tuple[float, float, float, float]:
    # Turn.from_state(r, v, a).position(t) and .velocity(t)
    sp = math.hypot(vx, vy)
    head = math.atan2(vy, vx)
    acc = a if sp > 0.0 else 0.0
    w = acc / sp if sp > 0.0 else 0.0
    half = 0.5 * w * t
    chord = sp * t * _kernel._sinc(half / np.pi)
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
        d2, t2 = _kernel._hmd(px - ox * trust, py - oy * trust, qx - ox, qy - oy, horizon - trust)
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
        d2, t2 = _kernel._hmd(qx - ox * trust, qy - oy * trust, wx - ox, wy - oy, horizon - trust)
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
            for m in range(n_m):
                d, t, ok = _least_pair(
                    r[e, k, m, 0], r[e, k, m, 1], v[e, k, m, 0], v[e, k, m, 1], acc[e, m],
                    mask[e, m], man[e, m], omega[e, m], amp[e, m], phase[e, m],
                    t0[e, k] * omega[e, m] if shifted else 0.0, vel[e, k, 0], vel[e, k, 1],
                    horizon[e, k], trust_man, turn_horizon, work, sq, taus,
                )  # fmt: skip
                if not ok:
                    return False
                d_out[e, k, m] = d
                t_out[e, k, m] = t
    return True


def _least_pair(
    rx: float,
    ry: float,
    vx: float,
    vy: float,
    a: float,
    masked_in: bool,
    fast: bool,
    omega: float,
    amp: float,
    phase: float,
    shift: float,
    ox: float,
    oy: float,
    h: float,
    trust_man: float,
    turn_horizon: float,
    work: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    sq: FloatArray,
    taus: FloatArray,
) -> tuple[float, float, bool]:
    # one pair of NearOptimal._least_distance (False: a state numpy would reject)
    weaves = omega > 0.0
    if masked_in and (a != 0.0 or weaves):
        if weaves:
            d, t = _least_weave(
                rx, ry, vx, vy, amp, omega, phase + shift, ox, oy, h, turn_horizon, sq, taus
            )  # fmt: skip
            return d, t, True
        trust = trust_man if fast else turn_horizon
        return _least_turn(rx, ry, vx, vy, a, ox, oy, h, trust, fast, work)
    d, t = _kernel._hmd(rx, ry, vx - ox, vy - oy, h)
    return d, t, True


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
    delta = _kernel._wrap(heading - psi)
    t1 = abs(delta) / cmax
    sign = 1.0 if delta > 0.0 else (-1.0 if delta < 0.0 else delta)  # np.sign
    half = 0.5 * sign * cmax * t1
    chord = speed * t1 * _kernel._sinc(half / np.pi)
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
        good[i], found[i], clear_start[i], ok = _refine_one(
            start[i], speed[i], r0[i, 0], r0[i, 1], v0[i, 0], v0[i, 1], a0[i], straight[i],
            omega[i], amp[i], phase[i], span[i], need[i], out_dir[i], psi[i], cmax[i],
            trust_s, turn_horizon, iterations, edge_tol, work, sq, taus,
        )  # fmt: skip
        if not ok:
            return False
    return True


def _refine_one(
    start: float,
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
    out_dir: float,
    psi: float,
    cmax: float,
    trust_s: float,
    turn_horizon: float,
    iterations: int,
    edge_tol: float,
    work: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    sq: FloatArray,
    taus: FloatArray,
) -> tuple[float, bool, bool, bool]:
    # one edge of NearOptimal._refine_edges: (edge, bracketed, start clear, computed)
    pair = (
        speed, rx, ry, vx, vy, a, straight, omega, amp, phase, span, need, psi, cmax,
        trust_s, turn_horizon,
    )  # fmt: skip
    f_start, ok = _gap(start, *pair, work, sq, taus)
    if not ok:
        return 0.0, False, False, False
    clear0 = f_start >= 0.0
    blocked = np.nan if clear0 else start
    f_blocked = np.nan if clear0 else f_start
    clear = start if clear0 else np.nan
    f_clear = f_start if clear0 else np.nan
    step = 0.004
    for _ in range(9):  # steps up to ~2 rad away
        if math.isfinite(blocked) and math.isfinite(clear):
            break
        probe = start + (-out_dir if clear0 else out_dir) * step
        f, ok = _gap(probe, *pair, work, sq, taus)
        if not ok:
            return 0.0, False, False, False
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
            return 0.0, False, False, False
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
    return (hi if bracketed else start), bracketed, clear0, True


def track_rows(
    rows: NDArray[np.int64],
    plan_k: NDArray[np.int64],
    plan_age: FloatArray,
    acc: FloatArray,
    edges: FloatArray,
    manoeuvring: NDArray[np.bool_],
    r: FloatArray,
    v: FloatArray,
    speed: FloatArray,
    ride: FloatArray,
    heading: FloatArray,
    cmax: FloatArray,
    to_goal: FloatArray,
    mask: NDArray[np.bool_],
    floor: FloatArray,
    man: NDArray[np.bool_],
    omega: FloatArray,
    amp: FloatArray,
    phase: FloatArray,
    dt: float,
    replan_s: float,
    min_horizon_s: float,
    horizon_s: float,
    trust_s: float,
    turn_horizon: float,
    iterations: int,
    edge_tol: float,
    young: NDArray[np.bool_],
    target: FloatArray,
    shift: FloatArray,
    new_edge: FloatArray,
    set_edge: NDArray[np.bool_],
) -> bool:
    """``NearOptimal._track`` for ``rows``; False: use numpy (which raises the error).

    Everything but ``rows`` (into the law's ``edges`` (E, M, 4), which is only read)
    and the scalars is already taken at ``rows``: ``plan_k``, ``plan_age``,
    ``speed``, ``heading``, ``cmax`` (n,), ``to_goal`` (n, 2), ``r``, ``v`` (n, M, 2),
    the rest (n, M). Writes which rows are tracked, their target and its change
    over the next step, and the refined edges to store (``new_edge`` where
    ``set_edge``), which the caller writes into the law's edges.
    """
    n = acc.shape[0]
    work = _turn.work()
    most = _weave.samples(turn_horizon, _SAMPLE_S)
    sq = np.empty(most + 1)
    taus = np.empty(most + 1)
    any_young = False
    for i in range(n):
        yg, _, _ = _committed(i, rows[i], plan_k[i], plan_age[i], acc, edges, manoeuvring, replan_s)
        young[i] = yg
        any_young = any_young or yg
        set_edge[i] = False
    if not any_young:
        for i in range(n):
            target[i] = 0.0
            shift[i] = 0.0
        return True
    for i in range(n):
        tracked, edge, turn, stored, edge_new, ok = _track_one(
            i, rows[i], plan_k[i], plan_age[i], acc, edges, manoeuvring, r, v, speed[i], ride,
            heading[i], cmax[i], to_goal[i, 0], to_goal[i, 1], mask, floor, man, omega, amp,
            phase, dt, replan_s, min_horizon_s, horizon_s, trust_s, turn_horizon, iterations,
            edge_tol, work, sq, taus,
        )  # fmt: skip
        if not ok:
            return False
        young[i] = tracked
        target[i] = edge
        shift[i] = turn
        set_edge[i] = stored
        new_edge[i] = edge_new
    return True


def _committed(
    i: int,
    row: int,
    k: int,
    age: float,
    acc: FloatArray,
    edges: FloatArray,
    manoeuvring: NDArray[np.bool_],
    replan_s: float,
) -> tuple[bool, int, float]:
    # the plan being flown (k, age) of row i (row ``row`` of the law's edges), as
    # NearOptimal._track reads it: whether it is an edge that may be tracked (an edge, not
    # a heading beyond one; young; of an intruder not turning, or turning steadily with an
    # edge found before), its slot (4 j + which) and that edge (the warm start)
    yg = 0 < k <= 4 * acc.shape[1] and age < replan_s
    slot = max(k - 1, 0) if yg else 0
    j = slot // 4
    warm = edges[row, j, slot % 4]
    if acc[i, j] != 0.0:
        yg = yg and math.isfinite(warm) and not manoeuvring[i, j]
    return yg, slot, warm


def _track_one(
    i: int,
    row: int,
    k: int,
    age: float,
    acc: FloatArray,
    edges: FloatArray,
    manoeuvring: NDArray[np.bool_],
    r: FloatArray,
    v: FloatArray,
    speed: float,
    ride: FloatArray,
    heading: float,
    cmax: float,
    gx: float,
    gy: float,
    mask: NDArray[np.bool_],
    floor: FloatArray,
    man: NDArray[np.bool_],
    omega: FloatArray,
    amp: FloatArray,
    phase: FloatArray,
    dt: float,
    replan_s: float,
    min_horizon_s: float,
    horizon_s: float,
    trust_s: float,
    turn_horizon: float,
    iterations: int,
    edge_tol: float,
    work: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    sq: FloatArray,
    taus: FloatArray,
) -> tuple[bool, float, float, bool, float, bool]:
    # one row of NearOptimal._track (row i of the gathered arrays, row ``row`` of the
    # law's edges): (tracked, target, its change over the step, store an edge, the
    # edge, computed)
    yg, slot, warm = _committed(i, row, k, age, acc, edges, manoeuvring, replan_s)
    j = slot // 4
    which = slot % 4
    turns = acc[i, j] != 0.0
    rx = r[i, j, 0]
    ry = r[i, j, 1]
    vx = v[i, j, 0]
    vy = v[i, j, 1]
    edge, exists = _kernel._cone_edge(rx, ry, vx, vy, speed, ride[i, j], which)
    yg = yg and (exists or turns)
    to_goal_s = math.sqrt(gx * gx + gy * gy) / speed
    stored = False
    edge_new = 0.0
    if yg and turns:
        weaves = omega[i, j] > 0.0
        fast = man[i, j]
        cap = horizon_s if (fast or weaves) else turn_horizon
        good, found, _, ok = _refine_one(
            warm, speed, rx, ry, vx, vy, acc[i, j], fast, omega[i, j], amp[i, j], phase[i, j],
            _turn._mn(to_goal_s, cap), ride[i, j], 1.0 if which % 2 == 0 else -1.0, heading, cmax,
            trust_s, turn_horizon, iterations, edge_tol, work, sq, taus,
        )  # fmt: skip
        if not ok:
            return False, 0.0, 0.0, False, 0.0, False
        edge = good
        yg = found
        stored = True
        edge_new = good if found else np.nan
    yg = yg and abs(_kernel._wrap(edge - heading)) <= 2.0 * cmax * dt
    velx = speed * math.cos(edge)
    vely = speed * math.sin(edge)
    _, t_star = _kernel._hmd(rx, ry, vx - velx, vy - vely, np.inf)
    if turns:
        t_star = _turn._mx(t_star, _turn._mn(min_horizon_s, to_goal_s))
    h = _turn._mn(t_star, horizon_s)
    clear, ok = _clear_of_all(
        i, r, v, acc, mask, man, omega, amp, phase, floor, velx, vely, h, trust_s, turn_horizon,
        work, sq, taus,
    )  # fmt: skip
    if not ok:
        return False, 0.0, 0.0, False, 0.0, False
    yg = yg and clear
    ahead, _ = _kernel._cone_edge(
        rx + (vx - velx) * dt, ry + (vy - vely) * dt, vx, vy, speed, ride[i, j], which
    )  # fmt: skip
    return yg, edge, 0.0 if turns else _kernel._wrap(ahead - edge), stored, edge_new, True


def _clear_of_all(
    e: int,
    r: FloatArray,
    v: FloatArray,
    acc: FloatArray,
    mask: NDArray[np.bool_],
    man: NDArray[np.bool_],
    omega: FloatArray,
    amp: FloatArray,
    phase: FloatArray,
    floor: FloatArray,
    velx: float,
    vely: float,
    h: float,
    trust_s: float,
    turn_horizon: float,
    work: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    sq: FloatArray,
    taus: FloatArray,
) -> tuple[bool, bool]:
    # every intruder of encounter e kept at floor[e] flying (velx, vely) over h: (clear,
    # computed), NearOptimal._least_distance for one candidate, then the law's test
    clear = True
    for m in range(acc.shape[1]):
        d, _, ok = _least_pair(
            r[e, m, 0], r[e, m, 1], v[e, m, 0], v[e, m, 1], acc[e, m], mask[e, m], man[e, m],
            omega[e, m], amp[e, m], phase[e, m], 0.0, velx, vely, h, trust_s, turn_horizon,
            work, sq, taus,
        )  # fmt: skip
        if not ok:
            return False, False
        if not (d >= floor[e, m] or not mask[e, m]):
            clear = False
    return clear, True


def track_step(
    position: FloatArray,
    heading: FloatArray,
    speed: FloatArray,
    cmax: FloatArray,
    goal: FloatArray,
    rp: FloatArray,
    r: FloatArray,
    ivel: FloatArray,
    mask: NDArray[np.bool_],
    active: NDArray[np.bool_],
    acc: FloatArray,
    manoeuvring: NDArray[np.bool_],
    man: NDArray[np.bool_],
    omega: FloatArray,
    amp: FloatArray,
    phase: FloatArray,
    plan_k: NDArray[np.int64],
    plan_age: FloatArray,
    side: NDArray[np.int8],
    target: FloatArray,
    edges: FloatArray,
    last_turn: NDArray[np.int8],
    last_sign: NDArray[np.int8],
    reversals: FloatArray,
    prm: FloatArray,
    iterations: int,
    ride: FloatArray,
    floor: FloatArray,
    u: FloatArray,
    out_side: NDArray[np.int8],
    conflict: NDArray[np.bool_],
) -> bool:
    """``NearOptimal.command`` after the weave fit, where every encounter is clear or tracked.

    Any intruders (straight, static, turning, fast manoeuvring, weaving). For each
    encounter: the riding radii and floors, the goal bearing's check, the tracking
    of the committed edge (:func:`_track_one`) where it is not clear, the tracker
    and the goal's last steps; then, only when every encounter got that far, the
    law's bookkeeping (the sign hold, the reversal count, the plan, the side, the
    held target, the edges), which is all this writes to the law's state. False
    (and the state untouched) where an encounter needs more: a full plan, a turn
    onto the goal bearing of more than a step, or a state the numpy code would
    reject; the caller then runs the numpy code.

    ``r`` (E, M, 2) is the intruders' positions relative to the ownship; ``prm``
    the law's parameters in the order of ``NearOptimal._kernel_params``; ``ride``,
    ``floor`` (E, M) work arrays; ``u``, ``out_side``, ``conflict`` (E,) the command.
    """
    (dt, buffer_ratio, buffer_m, man_buffer, commit_ratio, horizon_s, min_horizon_s,
     replan_s, deadband, reverse_deadband, decay, trust_s, turn_horizon, edge_tol,
     step_buffer_ratio) = (
        prm[0], prm[1], prm[2], prm[3], prm[4], prm[5], prm[6], prm[7], prm[8], prm[9],
        prm[10], prm[11], prm[12], prm[13], prm[14],
    )  # fmt: skip
    n_e, n_m = acc.shape
    work = _turn.work()
    most = _weave.samples(turn_horizon, _SAMPLE_S)
    sq = np.empty(most + 1)
    taus = np.empty(most + 1)
    tgt = np.empty(n_e)
    best = np.empty(n_e, dtype=np.int64)
    clear_e = np.empty(n_e, dtype=np.bool_)
    set_edge = np.empty(n_e, dtype=np.bool_)
    new_edge = np.empty(n_e)
    for e in range(n_e):
        px = position[e, 0]
        py = position[e, 1]
        psi = heading[e]
        v = speed[e]
        c = cmax[e]
        base = rp[e] * (1.0 + buffer_ratio) + _kernel.riding_buffer(
            buffer_m, step_buffer_ratio, v, dt, rp[e]
        )
        for m in range(n_m):
            ride[e, m] = base + (man_buffer * rp[e] if manoeuvring[e, m] else 0.0)
        tx = goal[e, 0] - px
        ty = goal[e, 1] - py
        dist_goal = math.sqrt(tx * tx + ty * ty)
        chi_g = math.atan2(ty, tx)
        velx = v * math.cos(chi_g)
        vely = v * math.sin(chi_g)
        horizon_g = _turn._mn(dist_goal / max(v, 1e-9), horizon_s)
        # the goal bearing being flown (plan 0) stays clear down to commit_ratio Rp
        for m in range(n_m):
            dist = math.sqrt(r[e, m, 0] * r[e, m, 0] + r[e, m, 1] * r[e, m, 1])
            keep = commit_ratio * rp[e] if plan_k[e] == 0 else 0.5 * (rp[e] + ride[e, m])
            floor[e, m] = _turn._mn(keep, dist) * (1.0 - 1e-9) - 1e-6
        clear, ok = _clear_of_all(
            e, r, ivel, acc, mask, man, omega, amp, phase, floor, velx, vely, horizon_g,
            trust_s, turn_horizon, work, sq, taus,
        )  # fmt: skip
        if not ok:
            return False
        for m in range(n_m):  # every other check keeps halfway to the riding radius
            dist = math.sqrt(r[e, m, 0] * r[e, m, 0] + r[e, m, 1] * r[e, m, 1])
            floor[e, m] = _turn._mn(0.5 * (rp[e] + ride[e, m]), dist) * (1.0 - 1e-9) - 1e-6
        clear_e[e] = clear
        set_edge[e] = False
        new_edge[e] = 0.0
        if clear and active[e] and abs(_kernel._wrap(chi_g - psi)) > c * dt:
            return False  # the turn onto the goal bearing: checked in numpy
        aim = chi_g
        shift = 0.0
        best[e] = 0
        out_side[e] = 0
        if not clear and active[e]:
            if not replan_s > 0.0:
                return False
            tracked, edge, turn, stored, edge_new, ok = _track_one(
                e, e, plan_k[e], plan_age[e], acc, edges, manoeuvring, r, ivel, v, ride, psi,
                c, tx, ty, mask, floor, man, omega, amp, phase, dt, replan_s, min_horizon_s,
                horizon_s, trust_s, turn_horizon, iterations, edge_tol, work, sq, taus,
            )  # fmt: skip
            if not (ok and tracked):
                return False  # a full plan
            aim = edge
            shift = turn
            best[e] = plan_k[e]
            out_side[e] = side[e]
            set_edge[e] = stored
            new_edge[e] = edge_new
        tgt[e] = aim
        # the tracker (dead-beat, with feed-forward), as NearOptimal.command
        u0 = _kernel._saturate(_kernel._wrap(aim - psi) / dt, c)
        half = 0.5 * u0 * dt
        step = v * dt * _kernel._sinc(half / np.pi)
        p2x = px + step * math.cos(psi + half)
        p2y = py + step * math.sin(psi + half)
        if best[e] == 0:
            target2 = math.atan2(goal[e, 1] - p2y, goal[e, 0] - p2x)
            if dist_goal < 5.0 * v * dt and abs(_kernel._wrap(chi_g - psi)) < 0.05:
                target2 = psi
            if (
                active[e]
                and dist_goal <= 2.0 * v / max(c, 1e-12)
                and _kernel._goal_inside(px, py, psi, v, c, goal[e, 0], goal[e, 1], chi_g)
            ):
                ahead, ok = _clear_of_all(
                    e, r, ivel, acc, mask, man, omega, amp, phase, floor, v * math.cos(psi),
                    v * math.sin(psi), min_horizon_s, trust_s, turn_horizon, work, sq, taus,
                )  # fmt: skip
                if not ok:
                    return False
                if ahead:
                    target2 = psi
        else:
            target2 = aim + shift
        uu = _kernel._wrap(target2 - psi) / dt
        if best[e] != 0:
            uu = _kernel.judged_way(uu, aim, psi, shift, dt)
        if abs(uu) < deadband * _kernel.band_rate(c, dt):
            uu = 0.0
        u[e] = _kernel._saturate(uu, c)
    # every encounter clear or tracked: the law's bookkeeping
    for e in range(n_e):
        _kernel._bookkeep(
            e, best[e], tgt[e], out_side[e], u, cmax, active, heading, dt, reverse_deadband,
            decay, last_turn, last_sign, reversals, plan_k, plan_age, side, target,
        )  # fmt: skip
        conflict[e] = best[e] != 0 and active[e]
        if clear_e[e]:
            edges[e, :, :] = np.nan
        if set_edge[e]:
            slot = max(best[e] - 1, 0)
            edges[e, slot // 4, slot % 4] = new_edge[e]
    return True
