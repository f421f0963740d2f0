"""The compiled weave prediction of :mod:`uavoid.guidance.weave` (optional: numba).

:func:`fit_rows` does what :func:`~uavoid.guidance.weave.fit_weave` does for
the law's manoeuvring intruders (its sums in numpy's pairwise order), and
:func:`weave_rows` and :func:`least_weave_rows` what
:func:`~uavoid.guidance.weave.weave_state` and
:func:`~uavoid.guidance.weave.least_distance_weave` do, one row at a time in one
compiled loop, operation by operation as the numpy code does them (its
``_parts``, ``_heading`` and ``_displacement``, the sequential sum of the panels
as ``np.cumsum`` adds them, the first least sample as ``np.argmin`` takes it, and
:func:`~uavoid.guidance.weave.parabola_vertex`), so that their answers are those
of the numpy code bit for bit (``tests/test_weave.py`` checks that they agree).
Each row has its own panels and samples in the numpy code too, which is what
makes that possible.

Without numba installed (the ``fast`` extra), :data:`AVAILABLE` is False and the
numpy code is used.
"""

from __future__ import annotations

import importlib.util
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uavoid import _numba

__all__ = ["AVAILABLE", "compiled", "fit_rows", "least_weave_one", "samples", "weave_one"]

FloatArray = NDArray[np.float64]

AVAILABLE = importlib.util.find_spec("numba") is not None
_GL2 = 0.5 / math.sqrt(3.0)  # weave._GL2 (the same float: numpy's and math's sqrt agree)
_MIN_OMEGA = 1e-4  # weave._MIN_OMEGA
_PANEL_S = 2.0  # weave._PANEL_S
_HELPERS = (
    "_clip", "_parts", "_heading", "_panel", "weave_one", "samples", "least_weave_one", "_pw",
)  # fmt: skip
_compiled: tuple[Any, Any, Any] | None = None


def compiled() -> tuple[Any, Any, Any] | None:
    """``(weave_rows, least_weave_rows, fit_rows)`` compiled by numba (cached), or None.

    None where numba is not installed, and (with a warning) where it is installed
    but cannot be imported.
    """
    global _compiled, AVAILABLE
    if _compiled is None and AVAILABLE:
        jit = _numba.jit("the weave")
        if jit is None:
            AVAILABLE = False
            return None
        _numba.jit_globals(globals(), _HELPERS, jit)
        state, least = jit(weave_rows), jit(least_weave_rows)
        # compiled (or loaded from the cache) now, not in the first call that is timed
        row, one = np.ones((1, 2)), np.ones(1)
        state(row, row, one, one, one, one, np.empty((1, 2)), np.empty((1, 2)))
        least(row, row, one, one, one, row, one, 1.0, np.empty(1), np.empty(1))
        fit = jit(fit_rows)
        history = np.cos(0.05 * np.arange(46.0))[None, None, :]
        out = (np.empty((1, 1)), np.empty((1, 1)), np.empty((1, 1)))
        last = (np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)))
        fit(history, np.ones((1, 1), dtype=bool), 0.1, 15, 1e-3, *last, *out)
        _compiled = (state, least, fit)
    return _compiled


def _clip(x: float, lo: float, hi: float) -> float:  # np.clip: NaN stays NaN
    if x != x:
        return x
    return min(max(x, lo), hi)


def _parts(vx: float, vy: float, amp: float, omega: float) -> tuple[float, float, float]:
    speed = math.sqrt(vx * vx + vy * vy)
    psi0 = math.atan2(vy, vx)
    gain = amp / (max(omega, _MIN_OMEGA) * max(speed, 1e-9))
    return speed, psi0, gain


def _heading(psi0: float, gain: float, omega: float, phase: float, tau: float) -> float:
    half = 0.5 * omega * tau
    return psi0 + 2.0 * gain * math.sin(half) * math.cos(half + phase)


def _panel(
    psi0: float, speed: float, gain: float, omega: float, phase: float, a: float, b: float
) -> tuple[float, float]:  # one panel of weave._displacement
    mid = 0.5 * (a + b)
    half = 0.5 * (b - a)
    h1 = _heading(psi0, gain, omega, phase, mid - 2.0 * _GL2 * half)
    h2 = _heading(psi0, gain, omega, phase, mid + 2.0 * _GL2 * half)
    scale = speed * half
    return scale * (math.cos(h1) + math.cos(h2)), scale * (math.sin(h1) + math.sin(h2))


def weave_one(
    rx: float,
    ry: float,
    vx: float,
    vy: float,
    amp: float,
    omega: float,
    phase: float,
    tau: float,
) -> tuple[float, float, float, float]:
    """One row of :func:`~uavoid.guidance.weave.weave_state`: position and velocity."""
    speed, psi0, gain = _parts(vx, vy, amp, omega)
    panels = max(np.ceil(tau / _PANEL_S), 1.0)
    count = int(panels)
    sx = 0.0
    sy = 0.0
    a = tau * (0.0 / panels)
    for j in range(count):
        b = tau * ((j + 1.0) / panels)
        dx, dy = _panel(psi0, speed, gain, omega, phase, a, b)
        if j == 0:
            sx = dx
            sy = dy
        else:
            sx += dx
            sy += dy
        a = b
    head = _heading(psi0, gain, omega, phase, tau)
    return rx + sx, ry + sy, speed * math.cos(head), speed * math.sin(head)


def weave_rows(
    r: FloatArray,
    v: FloatArray,
    amp: FloatArray,
    omega: FloatArray,
    phase: FloatArray,
    tau: FloatArray,
    pos: FloatArray,
    vel: FloatArray,
) -> None:
    """:func:`~uavoid.guidance.weave.weave_state` into ``pos``, ``vel`` (N, 2)."""
    for i in range(r.shape[0]):
        pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1] = weave_one(
            r[i, 0], r[i, 1], v[i, 0], v[i, 1], amp[i], omega[i], phase[i], tau[i]
        )


def samples(horizon: float, sample_s: float) -> int:
    """Samples of :func:`least_weave_one` over ``horizon`` (the work arrays need one more)."""
    return int(max(np.ceil(horizon / sample_s), 16.0))


def least_weave_one(
    rx: float,
    ry: float,
    vx: float,
    vy: float,
    amp: float,
    omega: float,
    phase: float,
    ox: float,
    oy: float,
    h: float,
    sample_s: float,
    sq: FloatArray,
    taus: FloatArray,
) -> tuple[float, float]:
    """One row of :func:`~uavoid.guidance.weave.least_distance_weave`: distance and time.

    ``sq`` and ``taus`` are work arrays of at least ``samples(h, sample_s) + 1``.
    """
    count = samples(h, sample_s)
    n_samples = float(count)
    speed, psi0, gain = _parts(vx, vy, amp, omega)
    sx = 0.0
    sy = 0.0
    prev = 0.0
    best = 0
    for j in range(count + 1):
        t = h * (j / n_samples)
        if j > 0:
            dx, dy = _panel(psi0, speed, gain, omega, phase, prev, t)
            if j == 1:
                sx = dx
                sy = dy
            else:
                sx += dx
                sy += dy
        prev = t
        qx = rx + sx - ox * t
        qy = ry + sy - oy * t
        g = qx * qx + qy * qy
        sq[j] = g
        taus[j] = t
        # np.argmin: the first of equal values, and the first NaN
        lead = sq[best]
        if lead == lead and (g != g or g < lead):
            best = j
    mid = min(max(best, 1), count - 1)
    g0 = sq[mid - 1]
    g1 = sq[mid]
    g2 = sq[mid + 1]
    curv = g0 - 2.0 * g1 + g2
    curved = curv > 0.0
    off = _clip(0.5 * (g0 - g2) / (curv if curved else 1.0), -1.0, 1.0)
    vertex = g1 - 0.25 * (g0 - g2) * off if curved else g1
    at = sq[best]
    use = curved and vertex < at
    step = h / n_samples
    t_min = taus[mid] + off * step if use else taus[best]
    return math.sqrt(max(vertex if use else at, 0.0)), t_min


def least_weave_rows(
    r: FloatArray,
    v: FloatArray,
    amp: FloatArray,
    omega: FloatArray,
    phase: FloatArray,
    own: FloatArray,
    horizon: FloatArray,
    sample_s: float,
    d_out: FloatArray,
    t_out: FloatArray,
) -> None:
    """:func:`~uavoid.guidance.weave.least_distance_weave` into ``d_out``, ``t_out`` (N,)."""
    most = 16
    for i in range(r.shape[0]):
        most = max(most, samples(horizon[i], sample_s))
    sq = np.empty(most + 1)
    taus = np.empty(most + 1)
    for i in range(r.shape[0]):
        d_out[i], t_out[i] = least_weave_one(
            r[i, 0], r[i, 1], v[i, 0], v[i, 1], amp[i], omega[i], phase[i],
            own[i, 0], own[i, 1], horizon[i], sample_s, sq, taus,
        )  # fmt: skip


_PW_BLOCK = 128  # numpy's PW_BLOCKSIZE: its pairwise sum's largest unsplit block


def _pw(x: FloatArray, n: int) -> float:
    # np.sum of x[:n] (n <= _PW_BLOCK): numpy's pairwise summation, in its order
    if n < 8:
        res = -0.0
        for i in range(n):
            res += x[i]
        return res
    r0, r1, r2, r3 = x[0], x[1], x[2], x[3]
    r4, r5, r6, r7 = x[4], x[5], x[6], x[7]
    i = 8
    while i < n - (n % 8):
        r0 += x[i]
        r1 += x[i + 1]
        r2 += x[i + 2]
        r3 += x[i + 3]
        r4 += x[i + 4]
        r5 += x[i + 5]
        r6 += x[i + 6]
        r7 += x[i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += x[i]
        i += 1
    return res


def fit_rows(
    history: FloatArray,
    manoeuvring: NDArray[np.bool_],
    dt: float,
    lag: int,
    tol: float,
    last_omega: FloatArray,
    last_amp: FloatArray,
    last_phase: FloatArray,
    omega: FloatArray,
    amp: FloatArray,
    phase: FloatArray,
) -> bool:
    """``NearOptimal._fit_weaves``: :func:`~uavoid.guidance.weave.fit_weave` of the
    manoeuvring intruders' ``history`` (E, M, L), with the last step's weaves
    ``last_*`` as its ``previous``, into ``omega``, ``amp``, ``phase`` (E, M; 0 where
    not manoeuvring). False (nothing written) where a sum is longer than numpy sums
    in one block, or ``L < 2 lag + 1``: the caller uses the numpy code.
    """
    n_e, n_m, n = history.shape
    if lag < 1 or n < 2 * lag + 1 or n > _PW_BLOCK:
        return False
    w = n - 2 * lag
    a = np.empty(n)
    b = np.empty(n)
    c_ = np.empty(n)
    d = np.empty(n)
    f = np.empty(n)
    hh = np.empty(n)
    cw = np.empty(n)
    sw = np.empty(n)
    span = lag * dt
    for e in range(n_e):
        for m in range(n_m):
            omega[e, m] = 0.0
            amp[e, m] = 0.0
            phase[e, m] = 0.0
            if not manoeuvring[e, m]:
                continue
            full = True
            for j in range(n):
                x = history[e, m, j]
                if math.isfinite(x):
                    hh[j] = x
                else:
                    hh[j] = 0.0
                    full = False
            for j in range(w):
                mid = hh[lag + j]
                a[j] = mid * mid
                b[j] = mid * (hh[2 * lag + j] + hh[j])
            den = _pw(a, w)
            c = 0.5 * _pw(b, w) / (den if den > 0.0 else 1.0)
            theta = math.acos(_clip(c, -1.0, 1.0))
            om = theta / span
            ok = full and den > 0.0 and abs(c) < 1.0 and om > _MIN_OMEGA
            for j in range(n):
                wt = om * ((j - (n - 1)) * dt)
                cw[j] = math.cos(wt)
                sw[j] = math.sin(wt)
            for j in range(n):
                a[j] = cw[j] * cw[j]
                b[j] = sw[j] * sw[j]
                c_[j] = cw[j] * sw[j]
                d[j] = hh[j] * cw[j]
                f[j] = hh[j] * sw[j]
            s_cc = _pw(a, n)
            s_ss = _pw(b, n)
            s_cs = _pw(c_, n)
            b_c = _pw(d, n)
            b_s = _pw(f, n)
            det = s_cc * s_ss - s_cs * s_cs
            floor = s_cc * s_ss
            if floor != floor:  # np.maximum(x, 1e-300): NaN stays
                ok = False
            ok = ok and det > 1e-12 * max(floor, 1e-300)
            safe = det if ok else 1.0
            alpha = (b_c * s_ss - b_s * s_cs) / safe
            beta = (b_s * s_cc - b_c * s_cs) / safe
            worst = 0.0
            top = 0.0
            hi = hh[0]
            lo = hh[0]
            for j in range(n):
                hi = max(hi, hh[j])
                lo = min(lo, hh[j])
                gap = abs(alpha * cw[j] + beta * sw[j] - hh[j])
                if gap != gap or worst != worst:
                    worst = np.nan
                elif gap > worst:
                    worst = gap
                size = abs(hh[j])
                if size > top:
                    top = size
            bound = tol * top + 1e-6
            varies = hi - lo > bound
            ok = ok and worst <= bound and varies
            if ok:
                omega[e, m] = om
                amp[e, m] = math.hypot(alpha, beta)
                phase[e, m] = math.atan2(-beta, alpha)
            # the last step's weave, moved on by dt, where it still fits
            w0 = last_omega[e, m]
            if full and w0 > 0.0 and varies:
                a0 = last_amp[e, m]
                p1 = last_phase[e, m] + w0 * dt
                worst = 0.0
                for j in range(n):
                    gap = abs(a0 * math.cos(w0 * ((j - (n - 1)) * dt) + p1) - hh[j])
                    if gap != gap or worst != worst:
                        worst = np.nan
                    elif gap > worst:
                        worst = gap
                if worst <= bound:
                    omega[e, m] = w0
                    amp[e, m] = a0
                    phase[e, m] = p1
    return True
