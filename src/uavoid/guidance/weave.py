"""A weaving intruder, as a guidance law sees it: the fit of its weave and its prediction.

An intruder whose sensed lateral acceleration changes from step to step is
manoeuvring, and a constant-turn guess from its current acceleration is a poor
predictor of it: a cosine weave of 1 m/s^2 at 100 m/s, guessed at its peak,
turns 69 degrees in 120 s, while the weave swings about 11 degrees either side.
:func:`fit_weave` recognises a sinusoidal acceleration ``a(tau) = A cos(w tau +
phase)`` in the last few seconds of sensed accelerations (the recurrence
``a(t + T) + a(t - T) = 2 cos(w T) a(t)`` gives ``w``, linear least squares
``A`` and the phase) and accepts it only when every sample fits;
:func:`weave_state` and :func:`least_distance_weave` predict the intruder on it
(its heading in closed form, its position by two-point Gauss-Legendre
quadrature panel by panel).

The fit needs accurate accelerations: with a noisy track the residual check
fails and the law keeps its constant-turn prediction.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from uavoid.errors import InputError
from uavoid.guidance import _weave_kernel as _kernel

__all__ = ["fit_weave", "held_turn", "least_distance_weave", "parabola_vertex", "weave_state"]

FloatArray = NDArray[np.float64]

_GL2 = 0.5 / np.sqrt(3.0)  # two-point Gauss-Legendre nodes at the panel's middle -+ this
_MIN_OMEGA = 1e-4  # rad/s: a slower weave (a period over 17 h) is no weave
_PANEL_S = 2.0  # longest quadrature panel of weave_state, s


def fit_weave(
    history: FloatArray,
    dt: float,
    lag: int,
    tol: float = 1e-3,
    previous: tuple[FloatArray, FloatArray, FloatArray] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.bool_]]:
    """Fit ``a(tau) = amp cos(omega tau + phase)`` to the last accelerations sensed.

    Parameters
    ----------
    history : (..., L)
        Sensed lateral accelerations, m/s^2, oldest first, one every ``dt``; the
        last is now (``tau = 0``). ``L >= 2 lag + 1``; NaN where not yet sensed.
    dt : float
        Time between samples, s.
    lag : int
        Steps between the samples of the recurrence ``a_k + a_(k-2 lag) =
        2 cos(omega lag dt) a_(k-lag)``, solved for ``omega`` by least squares.
    tol : float
        A fit is accepted when every sample is within ``tol`` of the largest
        ``|a|`` sensed (plus 1e-6 m/s^2), and the samples spread over more than
        that (a constant fits samples that do not, and their frequency is then
        their noise's: a steady turn replayed from a recorded track gave
        "weaves" of 2,000 s periods that changed from step to step).
    previous : (omega, amp, phase), optional
        The weaves fitted a step (``dt``) ago, shaped like ``history[..., 0]``. Where
        one (``omega > 0``) still fits the samples by the same test, moved on by
        ``dt`` (its phase ``phase + omega dt``), it is kept instead of a new fit: on
        a track's samples the recurrence's frequency swings with the samples'
        period, and the weave with it (random-s1-0036 replayed: 0.0285 to
        0.0301 rad/s every 2 s, and 62 sign changes of u).

    Returns
    -------
    omega, amp, phase : (...)
        rad/s (> 0 where accepted), m/s^2 (>= 0) and rad (``tau = 0`` now); zero
        where not accepted.
    ok : (...) bool
        Where the fit is accepted.

    Examples
    --------
    >>> tau = np.arange(-45, 1) * 0.1
    >>> w, a, ph, ok = fit_weave(0.5 * np.cos(0.05 * tau + 1.0), 0.1, 15)
    >>> bool(ok), round(float(w), 9), round(float(a), 9), round(float(ph), 9)
    (True, 0.05, 0.5, 1.0)
    """
    h = np.asarray(history, dtype=float)
    n = h.shape[-1]
    if lag < 1 or n < 2 * lag + 1:
        zero = np.zeros(h.shape[:-1])
        return zero, zero.copy(), zero.copy(), np.zeros(h.shape[:-1], dtype=bool)
    full = np.isfinite(h).all(axis=-1)
    hh = np.where(np.isfinite(h), h, 0.0)
    mid = hh[..., lag : n - lag]
    ends = hh[..., 2 * lag :] + hh[..., : n - 2 * lag]
    den = np.sum(mid * mid, axis=-1)
    c = 0.5 * np.sum(mid * ends, axis=-1) / np.where(den > 0.0, den, 1.0)
    theta = np.arccos(np.clip(c, -1.0, 1.0))
    omega = theta / (lag * dt)
    ok = full & (den > 0.0) & (np.abs(c) < 1.0) & (omega > _MIN_OMEGA)
    # amplitude and phase: linear least squares on cos and sin of omega tau
    tau = (np.arange(n) - (n - 1)) * dt
    wt = omega[..., None] * tau
    cw, sw = np.cos(wt), np.sin(wt)
    s_cc = np.sum(cw * cw, -1)
    s_ss = np.sum(sw * sw, -1)
    s_cs = np.sum(cw * sw, -1)
    b_c = np.sum(hh * cw, -1)
    b_s = np.sum(hh * sw, -1)
    det = s_cc * s_ss - s_cs**2
    ok &= det > 1e-12 * np.maximum(s_cc * s_ss, 1e-300)
    safe = np.where(ok, det, 1.0)
    alpha = (b_c * s_ss - b_s * s_cs) / safe
    beta = (b_s * s_cc - b_c * s_cs) / safe
    fit = alpha[..., None] * cw + beta[..., None] * sw
    worst = np.max(np.abs(fit - hh), axis=-1)
    bound = tol * np.max(np.abs(hh), axis=-1) + 1e-6
    # (and not constant to within it: a constant fits such samples as well, and the
    # frequency of the recurrence is then that of their noise)
    varies = ~held_turn(h, tol)
    ok &= (worst <= bound) & varies
    amp = np.where(ok, np.hypot(alpha, beta), 0.0)
    phase = np.where(ok, np.arctan2(-beta, alpha), 0.0)
    omega = np.where(ok, omega, 0.0)
    if previous is not None:
        w0, a0, p0 = (np.broadcast_to(np.asarray(x, dtype=float), full.shape) for x in previous)
        p1 = p0 + w0 * dt
        kept = a0[..., None] * np.cos(w0[..., None] * tau + p1[..., None])
        still = full & (w0 > 0.0) & varies
        still &= np.max(np.abs(kept - hh), axis=-1) <= bound
        omega, amp, phase = (
            np.where(still, w0, omega),
            np.where(still, a0, amp),
            np.where(still, p1, phase),
        )
        ok = ok | still
    return omega, amp, phase, ok


def held_turn(history: FloatArray, tol: float = 1e-3) -> NDArray[np.bool_]:
    """Where the accelerations ``history`` (..., L) hold a turn: all sensed, and constant.

    Constant to within ``tol`` of the largest ``|a|`` (plus 1e-6 m/s^2), the bound
    of :func:`fit_weave`, which fits no weave to such samples; ``NearOptimal``
    takes an intruder whose last samples hold its turn as no longer manoeuvring.
    """
    h = np.asarray(history, dtype=float)
    sensed = np.isfinite(h).all(axis=-1)
    hh = np.where(np.isfinite(h), h, 0.0)
    bound = tol * np.max(np.abs(hh), axis=-1) + 1e-6
    held: NDArray[np.bool_] = sensed & (np.max(hh, axis=-1) - np.min(hh, axis=-1) <= bound)
    return held


def parabola_vertex(
    g0: FloatArray, g1: FloatArray, g2: FloatArray
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Vertex of the parabola through three evenly spaced samples ``g0, g1, g2``.

    Returns its value (``g1`` where the parabola is not convex), its offset from
    the middle sample in sample spacings (clipped to [-1, 1]) and where it is
    convex.
    """
    curv = g0 - 2.0 * g1 + g2
    curved = curv > 0.0
    off = np.clip(0.5 * (g0 - g2) / np.where(curved, curv, 1.0), -1.0, 1.0)
    vertex = np.where(curved, g1 - 0.25 * (g0 - g2) * off, g1)
    return vertex, off, curved


def _fractions(count: FloatArray) -> FloatArray:
    """``j / count`` for ``j = 0 .. count`` per row (N, max count + 1), 1 past each row's count."""
    j = np.arange(int(count.max(initial=1.0)) + 1.0)[None, :]
    out: FloatArray = np.minimum(j, count[:, None]) / count[:, None]
    return out


def _compiled(compiled: bool | None) -> tuple[Any, Any, Any] | None:
    kernel = _kernel.compiled() if compiled is not False else None
    if kernel is None and compiled:
        raise InputError("needs numba: pip install 'uavoid[fast]'", field="compiled")
    return kernel


def _contiguous(*arrays: FloatArray) -> tuple[FloatArray, ...]:
    return tuple(np.ascontiguousarray(x, dtype=float) for x in arrays)


def _heading(
    psi0: FloatArray, gain: FloatArray, omega: FloatArray, phase: FloatArray, tau: FloatArray
) -> FloatArray:
    """``psi0 + gain (sin(omega tau + phase) - sin(phase))``, without cancellation."""
    half = 0.5 * omega * tau
    out: FloatArray = psi0 + 2.0 * gain * np.sin(half) * np.cos(half + phase)
    return out


def _displacement(
    psi0: FloatArray,
    speed: FloatArray,
    gain: FloatArray,
    omega: FloatArray,
    phase: FloatArray,
    nodes: FloatArray,
) -> FloatArray:
    """Displacement (N, S + 1, 2) from ``tau = 0`` to each of ``nodes`` (N, S + 1).

    ``nodes`` start at 0 and increase; two-point Gauss-Legendre on each panel.
    """
    a, b = nodes[:, :-1], nodes[:, 1:]
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    args = (psi0[:, None], gain[:, None], omega[:, None], phase[:, None])
    h1 = _heading(*args, mid - 2.0 * _GL2 * half)
    h2 = _heading(*args, mid + 2.0 * _GL2 * half)
    step = (speed[:, None] * half)[..., None] * np.stack(
        [np.cos(h1) + np.cos(h2), np.sin(h1) + np.sin(h2)], axis=-1
    )
    out = np.zeros((*nodes.shape, 2))
    np.cumsum(step, axis=1, out=out[:, 1:])
    return out


def _parts(
    v: FloatArray, amp: FloatArray, omega: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    speed = np.sqrt(np.sum(v * v, axis=-1))
    psi0 = np.arctan2(v[..., 1], v[..., 0])
    gain = amp / (np.maximum(omega, _MIN_OMEGA) * np.maximum(speed, 1e-9))
    return speed, psi0, gain


def weave_state(
    r: FloatArray,
    v: FloatArray,
    amp: FloatArray,
    omega: FloatArray,
    phase: FloatArray,
    tau: FloatArray,
    *,
    compiled: bool | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Position and velocity of weaving intruders ``tau`` seconds ahead.

    Parameters
    ----------
    r, v : (N, 2)
        Position (m, any origin) and velocity (m/s) now.
    amp, omega, phase : (N,)
        The weave ``a(t) = amp cos(omega t + phase)`` from now (``omega > 0``).
    tau : (N,)
        Seconds ahead, >= 0.
    compiled : bool or None, optional
        Compute in compiled code (numba, the ``fast`` extra; the same bits as the
        numpy code): None (the default) where numba is installed, False never, True
        always (an :class:`~uavoid.errors.InputError` without numba).

    Returns
    -------
    position, velocity : (N, 2)
    """
    kernel = _compiled(compiled)
    if kernel is not None:
        pos, vel = np.empty((tau.shape[0], 2)), np.empty((tau.shape[0], 2))
        kernel[0](*_contiguous(r, v, amp, omega, phase, tau), pos, vel)
        return pos, vel
    speed, psi0, gain = _parts(v, amp, omega)
    # each row its own panels (the last repeated: a panel of no width adds nothing), so
    # a row's answer does not depend on the others in its batch
    panels = np.maximum(np.ceil(tau / _PANEL_S), 1.0)
    nodes = tau[:, None] * _fractions(panels)
    pos = r + _displacement(psi0, speed, gain, omega, phase, nodes)[:, -1]
    head = _heading(psi0, gain, omega, phase, tau)
    vel = speed[:, None] * np.stack([np.cos(head), np.sin(head)], axis=-1)
    return pos, vel


def least_distance_weave(
    r: FloatArray,
    v: FloatArray,
    amp: FloatArray,
    omega: FloatArray,
    phase: FloatArray,
    own_velocity: FloatArray,
    horizon: FloatArray,
    sample_s: float = 1.0,
    *,
    compiled: bool | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Least distance over ``[0, horizon]`` between a straight ownship and a weaving intruder.

    ``r`` (N, 2) is the intruder's position relative to the ownship now, ``v`` its
    velocity, ``own_velocity`` the ownship's (flown straight); ``amp``, ``omega``,
    ``phase``, ``horizon`` (N,). The distance is sampled at evenly spaced times (at
    most ``sample_s`` apart, at least 16 intervals) and its least sample refined by
    the parabola through it and its neighbours (the lower of the two is kept): within
    4 cm of the true least distance at 1 s for intruders of the random suite.
    Returns the distance and its time, (N,) each. ``compiled`` as for
    :func:`weave_state`.
    """
    n = r.shape[0]
    if n == 0:
        return np.zeros(0), np.zeros(0)
    kernel = _compiled(compiled)
    if kernel is not None:
        d_k, t_k = np.empty(n), np.empty(n)
        args = _contiguous(r, v, amp, omega, phase, own_velocity, horizon)
        kernel[1](*args, float(sample_s), d_k, t_k)
        return d_k, t_k
    # (each row its own samples, the last repeated, as in weave_state)
    samples = np.maximum(np.ceil(horizon / sample_s), 16.0)
    speed, psi0, gain = _parts(v, amp, omega)
    tau = horizon[:, None] * _fractions(samples)
    rel = r[:, None, :] + _displacement(psi0, speed, gain, omega, phase, tau)
    rel = rel - own_velocity[:, None, :] * tau[..., None]
    sq = np.sum(rel * rel, axis=-1)  # (N, S + 1)
    j = np.argmin(sq, axis=1)  # (the first of equal samples: never a repeated one)
    mid = np.clip(j, 1, samples.astype(np.int64) - 1)
    rows = np.arange(n)
    g0, g1, g2 = sq[rows, mid - 1], sq[rows, mid], sq[rows, mid + 1]
    vertex, off, curved = parabola_vertex(g0, g1, g2)
    use = curved & (vertex < sq[rows, j])
    step = horizon / samples
    t = np.where(use, tau[rows, mid] + off * step, tau[rows, j])
    d: FloatArray = np.sqrt(np.maximum(np.where(use, vertex, sq[rows, j]), 0.0))
    return d, np.asarray(t, dtype=float)
