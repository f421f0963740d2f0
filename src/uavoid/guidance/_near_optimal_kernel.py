"""The compiled clear and tracking steps of the ``near-optimal`` law (optional: numba).

Most steps of an encounter need no plan: the goal bearing keeps every intruder
away, or the committed edge of an intruder is only tracked between full plans.
With straight and static intruders such a step is a few closed forms per
intruder, and in numpy it costs about a hundred small array operations (some 300
to 600 us for one encounter). :func:`clear_step` does the same arithmetic in one
compiled loop: the state update every step needs (the trusted accelerations, the
manoeuvring flags, the history of sensed accelerations), and, for each encounter
whose masked intruders all fly straight or stand still and are not manoeuvring,
the goal-bearing check, the tracker onto the goal or the tracked edge, and the
law's bookkeeping (with the sign hold of ``reverse_deadband`` and the forgetting of
reversals). It follows ``NearOptimal.command`` operation
by operation (same formulas in the same order, the same ``wrap``, ``sinc`` and
saturation), so its commands are those of the numpy code; ``tests/
test_near_optimal_kernel.py`` checks that they agree.

Any encounter the step cannot finish (an intruder that turns or manoeuvres, a
goal bearing that is not clear and no edge to track, a turn onto the goal
bearing of more than a step) is left to the numpy code, which then takes the
step for the whole batch.

Without numba installed (the ``fast`` extra), :data:`AVAILABLE` is False and the
law is numpy only.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from uavoid import _numba
from uavoid.conflict.turning import STRAIGHT_RADIUS

__all__ = ["AVAILABLE", "MIN_SPEED", "REVERSAL_TURN", "clear_step", "compiled_clear_step"]

# numba takes about half a second to import, so it is imported (and the step compiled,
# or loaded from numba's cache on disk) only when a law first asks for the step
AVAILABLE = importlib.util.find_spec("numba") is not None
_HELPERS = (
    "_wrap", "_saturate", "_sinc", "_hmd", "_cone_edge", "_straight_clear",
    "_goal_inside", "_goal_target", "_fill_floor", "_bookkeep", "_held", "band_rate",
    "riding_buffer", "judged_way",
)  # fmt: skip
_compiled: Callable[..., bool] | None = None


def compiled_clear_step() -> Callable[..., bool] | None:
    """:func:`clear_step` compiled by numba (in nopython mode, cached on disk), or None.

    Compiled with numpy's error model, as the numpy code runs: a division by zero
    gives an infinity or NaN (which the saturation turns into a finite command), not
    an exception. The first call imports numba and compiles the step (a few
    seconds) or loads it from the cache (a fraction of a second); later calls
    return it at once. None where numba is not installed, and (with a warning)
    where it is installed but cannot be imported (one built for another numpy, say).
    """
    global _compiled, AVAILABLE
    if _compiled is None and AVAILABLE:
        jit = _numba.jit("near-optimal")
        if jit is None:
            AVAILABLE = False
            return None
        _numba.jit_globals(globals(), _HELPERS, jit)  # the step calls them by these names
        step = jit(clear_step)
        _warm_up(step)
        _compiled = step
    return _compiled


_TWO_PI = 2.0 * math.pi
MIN_SPEED = 1e-3
"""m/s: a slower intruder is taken as static (by the compiled step and the numpy code)."""
REVERSAL_TURN = 0.1
"""Fraction of C from which a command counts as a turn, for the reversal count (both)."""
_EPS = float(np.finfo(np.float64).eps)


def _wrap(a: float) -> float:
    # np.pi - np.mod(np.pi - a, 2 pi), with numpy's floor modulo (sign of the divisor)
    x = math.pi - a
    m = np.fmod(x, _TWO_PI)
    if m != 0.0:
        if m < 0.0:
            m += _TWO_PI
    else:
        m = 0.0
    return math.pi - m


def _saturate(u: float, limit: float) -> float:
    if not math.isfinite(u):
        u = 0.0
    return min(max(u, -limit), limit)


def _sinc(x: float) -> float:
    # np.sinc: y = pi x, or the float64 epsilon where that is 0; sin(y) / y
    y = math.pi * x
    if y == 0.0:
        y = _EPS
    return math.sin(y) / y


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


def _cone_edge(
    rx: float, ry: float, vx: float, vy: float, speed: float, radius: float, which: int
) -> tuple[float, bool]:  # cone.cone_edges, one pair and one of its four edges
    d = math.sqrt(rx * rx + ry * ry)
    los = math.atan2(ry, rx)
    beta = math.asin(min(radius / max(d, 1e-300), 1.0))
    ang = los + beta if which % 2 == 0 else los - beta
    ex = math.cos(ang)
    ey = math.sin(ang)
    b = vx * ex + vy * ey
    c = vx * vx + vy * vy - speed * speed
    disc = b * b - c
    ok = disc >= 0.0
    root = math.sqrt(disc if ok else 0.0)
    lam = -b + root if which < 2 else -b - root
    return math.atan2(vy + lam * ey, vx + lam * ex), ok and lam > 0.0


def _fill_floor(e: int, px: float, py: float, ipos: Any, keep: float, floor: Any) -> None:
    # the least distance each intruder must be kept at (near_optimal._floor): keep, or
    # the distance now if already closer, less a rounding hair
    for m in range(ipos.shape[1]):
        rx = ipos[e, m, 0] - px
        ry = ipos[e, m, 1] - py
        dist = math.sqrt(rx * rx + ry * ry)
        floor[m] = min(keep, dist) * (1.0 - 1e-9) - 1e-6


def _straight_clear(
    e: int,
    px: float,
    py: float,
    ipos: Any,
    ivel: Any,
    mask: Any,
    floor: Any,
    velx: float,
    vely: float,
    horizon: float,
) -> bool:
    for m in range(ipos.shape[1]):
        if not mask[e, m]:
            continue
        rx = ipos[e, m, 0] - px
        ry = ipos[e, m, 1] - py
        d, _ = _hmd(rx, ry, ivel[e, m, 0] - velx, ivel[e, m, 1] - vely, horizon)
        if not d >= floor[m]:
            return False
    return True


def _goal_target(
    e: int,
    px: float,
    py: float,
    psi: float,
    v: float,
    c: float,
    dt: float,
    goal: Any,
    chi_g: float,
    dist_goal: float,
    active: bool,
    ipos: Any,
    ivel: Any,
    mask: Any,
    floor: Any,
    min_horizon_s: float,
) -> float:
    """The tracker's heading at the end of the step, flying to the goal (as the numpy code)."""
    u0 = _saturate(_wrap(chi_g - psi) / dt, c)
    half = 0.5 * u0 * dt
    step = v * dt * _sinc(half / math.pi)
    p2x = px + step * math.cos(psi + half)
    p2y = py + step * math.sin(psi + half)
    target2 = math.atan2(goal[e, 1] - p2y, goal[e, 0] - p2x)
    if dist_goal < 5.0 * v * dt and abs(_wrap(chi_g - psi)) < 0.05:
        target2 = psi
    if (
        active
        and dist_goal <= 2.0 * v / max(c, 1e-12)
        and _goal_inside(px, py, psi, v, c, goal[e, 0], goal[e, 1], chi_g)
        and _straight_clear(
            e, px, py, ipos, ivel, mask, floor, v * math.cos(psi), v * math.sin(psi),
            min_horizon_s,
        )
    ):  # fmt: skip
        target2 = psi
    return target2


def _goal_inside(
    px: float, py: float, psi: float, v: float, c: float, gx: float, gy: float, chi_g: float
) -> bool:  # NearOptimal._goal_inside_turn, one encounter (turning.turn_circle inlined)
    w = _wrap(chi_g - psi)
    toward = 1.0 if w > 0.0 else (-1.0 if w < 0.0 else 0.0)
    vx = v * math.cos(psi)
    vy = v * math.sin(psi)
    s = math.sqrt(vx * vx + vy * vy)
    rate = toward * v * c / s if s > 0.0 else 0.0
    if abs(rate) * STRAIGHT_RADIUS <= s or not math.isfinite(rate):
        return False
    inv = 1.0 / rate
    ox = gx - (px - inv * vy)
    oy = gy - (py + inv * vx)
    radius = s * abs(inv) * (1.0 - 1e-9)
    return ox * ox + oy * oy < radius * radius


def riding_buffer(buffer_m: float, step_ratio: float, v: float, dt: float, rp: float) -> float:
    """The riding radius's fixed buffer: ``buffer_m``, or the step's lag if larger.

    (``max(buffer_m, step_ratio (V dt)^2 / Rp)``, as ``NearOptimal.command`` takes it.)
    """
    step = v * dt
    return max(buffer_m, step_ratio * step * step / rp)


def band_rate(c: float, dt: float) -> float:
    """The turn rate the deadbands are fractions of: ``C``, at most half a circle per step.

    (``min(C, pi / dt)``, as ``NearOptimal.command`` takes it.)
    """
    return min(c, math.pi / dt)


def judged_way(uu: float, aim: float, psi: float, shift: float, dt: float) -> float:
    """The command ``uu`` toward ``aim``, turned the way round the plan judged the turn.

    About half a circle away, the aim's change over the step (``shift``, fed forward)
    can carry ``aim + shift`` past the half circle, so ``uu`` turns the other way; the
    shift is then added to the judged (short-way) turn instead, as
    ``NearOptimal.command`` does.
    """
    to_aim = _wrap(aim - psi)
    if abs(to_aim) > 0.5 * np.pi and uu * to_aim < 0.0:
        return (to_aim + shift) / dt
    return uu


def _bookkeep(
    e: int,
    best: int,
    aim: float,
    new_side: int,
    u: Any,
    cmax: Any,
    active: Any,
    heading: Any,
    dt: float,
    reverse_deadband: float,
    decay: float,
    last_turn: Any,
    last_sign: Any,
    reversals: Any,
    plan_k: Any,
    plan_age: Any,
    side: Any,
    target: Any,
) -> None:
    """The law's bookkeeping of encounter ``e`` (NearOptimal.command, its end).

    With :meth:`NearOptimal._hold_sign` and :meth:`NearOptimal._count_reversals` on a
    step without a change of plan: the plan ``best`` (0: the goal bearing) and its
    side are kept, and the heading held for the plan is the one this step ends on
    once ``aim`` is reached, ``aim`` before.
    """
    uu = u[e]
    sign = 1 if uu > 0.0 else (-1 if uu < 0.0 else 0)
    c_band = band_rate(cmax[e], dt)
    if sign == -last_turn[e] and abs(uu) < reverse_deadband * c_band:
        u[e] = 0.0
    elif active[e] and sign != 0:
        last_turn[e] = sign
    if active[e]:
        reversals[e] = reversals[e] * decay
        if abs(u[e]) >= REVERSAL_TURN * c_band and sign != 0:
            last_sign[e] = sign
        plan_k[e] = best
        plan_age[e] += dt
        side[e] = new_side
    if active[e] and best != 0:
        psi = heading[e]
        if abs(_wrap(aim - psi)) <= cmax[e] * dt:
            target[e] = _wrap(psi + u[e] * dt)
        else:
            target[e] = aim
    else:
        target[e] = math.nan


def _held(history: Any, e: int, m: int, tol: float) -> bool:
    """Whether ``history[e, m]`` is all sensed and constant to within ``tol`` of its largest.

    (:func:`uavoid.guidance.weave.held_turn`: within ``tol max |a| + 1e-6``, m/s^2.)
    """
    hi = -math.inf
    lo = math.inf
    top = 0.0
    for j in range(history.shape[2]):
        x = history[e, m, j]
        if not math.isfinite(x):
            return False
        hi = max(hi, x)
        lo = min(lo, x)
        top = max(top, abs(x))
    return hi - lo <= tol * top + 1e-6


def clear_step(
    position: Any,
    heading: Any,
    speed: Any,
    cmax: Any,
    goal: Any,
    rp: Any,
    ipos: Any,
    ivel: Any,
    iacc: Any,
    mask: Any,
    active: Any,
    dt: float,
    fresh: bool,
    manoeuvre_tol: float,
    weave_tol: float,
    acc: Any,
    acc_seen: Any,
    manoeuvring: Any,
    history: Any,
    buffer_ratio: float,
    buffer_m: float,
    step_buffer_ratio: float,
    horizon_s: float,
    min_horizon_s: float,
    deadband: float,
    replan_s: float,
    u: Any,
    tracked: Any,
    out_side: Any,
    tgt: Any,
    floor: Any,
    plan_k: Any,
    plan_age: Any,
    side: Any,
    target: Any,
    edges: Any,
    reverse_deadband: float,
    commit_ratio: float,
    decay: float,
    last_turn: Any,
    last_sign: Any,
    reversals: Any,
) -> bool:
    n_e, n_m = iacc.shape
    n_h = history.shape[2]
    all_done = True
    for e in range(n_e):
        # -- the state update of every step (NearOptimal._update_state); the rest only
        # while every encounter so far was finished here (else numpy takes the step)
        ok = all_done
        for m in range(n_m):
            vx = ivel[e, m, 0]
            vy = ivel[e, m, 1]
            moving = vx * vx + vy * vy >= MIN_SPEED * MIN_SPEED
            a = iacc[e, m] if (moving and mask[e, m]) else 0.0
            if fresh:
                acc_seen[e, m] = a
            elif abs(a - acc_seen[e, m]) > manoeuvre_tol and active[e]:
                manoeuvring[e, m] = True
            acc[e, m] = a
            if n_h > 0:
                for j in range(n_h - 1):
                    history[e, m, j] = history[e, m, j + 1]
                history[e, m, n_h - 1] = a
                if manoeuvring[e, m] and active[e] and _held(history, e, m, weave_tol):
                    manoeuvring[e, m] = False
                    acc_seen[e, m] = a
            if mask[e, m] and (a != 0.0 or manoeuvring[e, m]):
                ok = False
        if not ok:
            all_done = False
            continue
        # -- the goal bearing (NearOptimal.command, the first branch)
        px = position[e, 0]
        py = position[e, 1]
        psi = heading[e]
        v = speed[e]
        c = cmax[e]
        ride = rp[e] * (1.0 + buffer_ratio) + riding_buffer(
            buffer_m, step_buffer_ratio, v, dt, rp[e]
        )
        hold = 0.5 * (rp[e] + ride)
        # (the goal bearing being flown, plan 0, stays clear down to commit_ratio Rp)
        _fill_floor(e, px, py, ipos, commit_ratio * rp[e] if plan_k[e] == 0 else hold, floor)
        tx = goal[e, 0] - px
        ty = goal[e, 1] - py
        dist_goal = math.sqrt(tx * tx + ty * ty)
        chi_g = math.atan2(ty, tx)
        horizon_g = min(dist_goal / max(v, 1e-9), horizon_s)
        clear = _straight_clear(
            e, px, py, ipos, ivel, mask, floor, v * math.cos(chi_g), v * math.sin(chi_g), horizon_g
        )
        if plan_k[e] == 0:  # every other check keeps halfway to the riding radius
            _fill_floor(e, px, py, ipos, hold, floor)
        edge = 0.0
        shift = 0.0
        if not clear:
            # between full plans, the committed edge of a straight or static intruder is
            # only tracked (NearOptimal._track); it must still exist, be (nearly) reached
            # and be clear of every intruder until its own is passed
            k = plan_k[e]
            # (an edge only: a heading turned beyond one, past 4 n_m, is planned afresh)
            if not (active[e] and replan_s > 0.0 and 0 < k <= 4 * n_m and plan_age[e] < replan_s):
                all_done = False
                continue
            j = (k - 1) // 4
            which = (k - 1) % 4
            rx = ipos[e, j, 0] - px
            ry = ipos[e, j, 1] - py
            vx = ivel[e, j, 0]
            vy = ivel[e, j, 1]
            edge, exists = _cone_edge(rx, ry, vx, vy, v, ride, which)  # (none manoeuvres)
            if not (exists and abs(_wrap(edge - psi)) <= 2.0 * c * dt):
                all_done = False
                continue
            velx = v * math.cos(edge)
            vely = v * math.sin(edge)
            wx = vx - velx
            wy = vy - vely
            ww = wx * wx + wy * wy
            t_star = max(-(rx * wx + ry * wy) / ww if ww > 0.0 else 0.0, 0.0)
            if not _straight_clear(
                e, px, py, ipos, ivel, mask, floor, velx, vely, min(t_star, horizon_s)
            ):
                all_done = False
                continue
            # the edge's rate of turn: where it will be seen from after one step
            edge2, _ = _cone_edge(rx + wx * dt, ry + wy * dt, vx, vy, v, ride, which)
            shift = _wrap(edge2 - edge)
            target2 = edge + shift
            tracked[e] = True
            tgt[e] = edge  # (the law's state changes below, once every encounter is done)
        elif active[e] and abs(_wrap(chi_g - psi)) > c * dt:
            all_done = False  # the turn onto the goal bearing is checked in numpy
            continue
        else:
            target2 = _goal_target(
                e, px, py, psi, v, c, dt, goal, chi_g, dist_goal, active[e], ipos, ivel, mask,
                floor, min_horizon_s,
            )  # fmt: skip
            tracked[e] = False
        uu = _wrap(target2 - psi) / dt
        if tracked[e]:
            uu = judged_way(uu, edge, psi, shift, dt)
        if abs(uu) < deadband * band_rate(c, dt):
            uu = 0.0
        u[e] = _saturate(uu, c)
    if all_done:  # the law's bookkeeping: a tracked plan and its side are kept
        for e in range(n_e):
            out_side[e] = side[e] if tracked[e] else 0
            _bookkeep(
                e, plan_k[e] if tracked[e] else 0, tgt[e], out_side[e], u, cmax, active,
                heading, dt, reverse_deadband, decay, last_turn, last_sign, reversals, plan_k,
                plan_age, side, target,
            )  # fmt: skip
            if not tracked[e]:
                edges[e, :, :] = math.nan
    return all_done


def _warm_up(step: Callable[..., bool]) -> None:
    """Call ``step`` on a one-encounter batch, so that it is compiled for the usual types.

    The observation's arrays come both writeable and read-only (the simulator's
    are read-only), each a type of its own to numba.
    """
    e, m = 1, 1
    f, b = np.zeros, np.ones
    state = (f((e, m)), f((e, m)), f((e, m), dtype=bool), f((e, m, 4)))
    params = (0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0)
    work = (f(e), f(e, dtype=bool), f(e, dtype=np.int8), f(e), f(m))
    plan = (f(e, dtype=np.int64), f(e), f(e, dtype=np.int8), f(e), f((e, m, 4)))
    signs = (0.0, 1.0, 1.0, f(e, dtype=np.int8), f(e, dtype=np.int8), f(e))
    for writeable in (True, False):
        ownship = (f((e, 2)), f(e), b(e), b(e), b((e, 2)), b(e))
        intruders = (f((e, m, 2)), f((e, m, 2)), f((e, m)), b((e, m), bool), b(e, bool))
        for a in (*ownship, *intruders):
            a.flags.writeable = writeable
        step(*ownship, *intruders, 0.1, True, 2e-5, 1e-3, *state, *params, *work, *plan, *signs)
