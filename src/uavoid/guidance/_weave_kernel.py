"""The compiled weave prediction of :mod:`uavoid.guidance.weave` (optional: numba).

:func:`weave_rows` and :func:`least_weave_rows` do what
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
import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["AVAILABLE", "compiled"]

FloatArray = NDArray[np.float64]

AVAILABLE = importlib.util.find_spec("numba") is not None
_GL2 = 0.5 / math.sqrt(3.0)  # weave._GL2 (the same float: numpy's and math's sqrt agree)
_MIN_OMEGA = 1e-4  # weave._MIN_OMEGA
_PANEL_S = 2.0  # weave._PANEL_S
_HELPERS = ("_clip", "_parts", "_heading", "_panel")
_compiled: tuple[Any, Any] | None = None


def compiled() -> tuple[Any, Any] | None:
    """``(weave_rows, least_weave_rows)`` compiled by numba (nopython, cached), or None.

    None where numba is not installed, and (with a warning) where it is installed
    but cannot be imported.
    """
    global _compiled, AVAILABLE
    if _compiled is None and AVAILABLE:
        try:
            import numba
        except ImportError as err:  # pragma: no cover - numba present but broken
            AVAILABLE = False
            warnings.warn(
                f"numba cannot be imported ({err}); the weave runs its numpy code",
                stacklevel=2,
            )
            return None
        space = globals()
        jit = numba.njit(cache=True, error_model="numpy")
        for name in _HELPERS:  # called by their global names
            space[name] = jit(space[name])
        _compiled = (jit(weave_rows), jit(least_weave_rows))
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
        speed, psi0, gain = _parts(v[i, 0], v[i, 1], amp[i], omega[i])
        panels = max(np.ceil(tau[i] / _PANEL_S), 1.0)
        count = int(panels)
        sx = 0.0
        sy = 0.0
        a = tau[i] * (0.0 / panels)
        for j in range(count):
            b = tau[i] * ((j + 1.0) / panels)
            dx, dy = _panel(psi0, speed, gain, omega[i], phase[i], a, b)
            if j == 0:
                sx = dx
                sy = dy
            else:
                sx += dx
                sy += dy
            a = b
        pos[i, 0] = r[i, 0] + sx
        pos[i, 1] = r[i, 1] + sy
        head = _heading(psi0, gain, omega[i], phase[i], tau[i])
        vel[i, 0] = speed * math.cos(head)
        vel[i, 1] = speed * math.sin(head)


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
        most = max(most, int(max(np.ceil(horizon[i] / sample_s), 16.0)))
    sq = np.empty(most + 1)
    taus = np.empty(most + 1)
    for i in range(r.shape[0]):
        h = horizon[i]
        samples = max(np.ceil(h / sample_s), 16.0)
        count = int(samples)
        speed, psi0, gain = _parts(v[i, 0], v[i, 1], amp[i], omega[i])
        sx = 0.0
        sy = 0.0
        prev = 0.0
        best = 0
        for j in range(count + 1):
            t = h * (j / samples)
            if j > 0:
                dx, dy = _panel(psi0, speed, gain, omega[i], phase[i], prev, t)
                if j == 1:
                    sx = dx
                    sy = dy
                else:
                    sx += dx
                    sy += dy
            prev = t
            qx = r[i, 0] + sx - own[i, 0] * t
            qy = r[i, 1] + sy - own[i, 1] * t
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
        step = h / samples
        t_out[i] = taus[mid] + off * step if use else taus[best]
        d_out[i] = math.sqrt(max(vertex if use else at, 0.0))
