"""The weave fit and prediction that near-optimal uses for cosine-turn intruders."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from uavoid.errors import InputError
from uavoid.guidance import _weave_kernel as kernel
from uavoid.guidance import weave
from uavoid.guidance.weave import fit_weave, least_distance_weave, weave_state
from uavoid.motion.cosine import CosineTurn

DT = 0.1
LAG = 15
NEEDS_NUMBA = pytest.mark.skipif(not kernel.AVAILABLE, reason="numba is not installed")
COMPILED = [False, pytest.param(True, marks=NEEDS_NUMBA)]


def _history(model: CosineTurn, t_now: float) -> np.ndarray:
    steps = np.arange(-3 * LAG, 1) * DT
    n = model.n
    return np.stack([model.lateral_acceleration(np.full(n, t_now + s)) for s in steps], axis=-1)


@settings(max_examples=60, deadline=None)
@given(
    amp=st.floats(0.05, 3.0),
    period=st.floats(20.0, 600.0),
    phase=st.floats(-np.pi, np.pi),
    t_now=st.floats(0.0, 500.0),
)
def test_fit_recovers_the_weave(amp: float, period: float, phase: float, t_now: float) -> None:
    model = CosineTurn([0.0, 0.0], 0.3, 100.0, amp, period, phase)
    history = _history(model, t_now)
    # (where the window is not constant to within the tolerance: near the top of a long
    # weave it is, and a constant turn fits it as well; see the test below)
    assume(np.ptp(history) > 1e-3 * np.abs(history).max() + 1e-6)
    omega, a, ph, ok = fit_weave(history, DT, LAG)
    assert ok.all()
    assert omega[0] == pytest.approx(2 * np.pi / period, rel=1e-6)
    # the fitted weave gives the acceleration now and a quarter period on
    for tau in (0.0, 0.25 * period):
        sensed = model.lateral_acceleration(t_now + tau)[0]
        assert a[0] * np.cos(omega[0] * tau + ph[0]) == pytest.approx(sensed, abs=1e-6 * amp)


def test_fit_rejects_what_is_no_weave() -> None:
    tau = np.arange(-3 * LAG, 1) * DT
    rng = np.random.default_rng(3)
    cases = np.stack(
        [
            np.full(tau.size, 0.8),  # a constant turn
            np.where(tau < -1.0, 0.0, 0.8),  # a turn that starts
            0.2 * tau,  # a ramp
            0.5 * np.cos(0.05 * tau) + rng.normal(0.0, 0.01, tau.size),  # a noisy weave
            np.zeros(tau.size),  # straight
        ]
    )
    _, _, _, ok = fit_weave(cases, DT, LAG)
    assert not ok.any()
    partial = 0.5 * np.cos(0.05 * tau)
    partial[0] = np.nan  # not yet sensed long enough
    assert not fit_weave(partial, DT, LAG)[3]


def test_a_weave_is_kept_while_it_fits() -> None:
    # a weave replayed from a track ripples with the samples' period; the recurrence's
    # frequency then swings from step to step, and the last step's weave, moved on by
    # a step, is kept while it still fits
    tau = np.arange(-3 * LAG, 1) * DT
    w, a, p = 0.032, 0.6, 0.4
    ripple = 4e-4 * np.cos(2.0 * np.pi * tau / 2.0)
    history = a * np.cos(w * tau + p) + ripple
    fresh = fit_weave(history, DT, LAG)
    assert fresh[3] and abs(fresh[0] - w) > 1e-5  # a fit, but off
    last = (np.array(w), np.array(a), np.array(p - w * DT))
    omega, amp, phase, ok = fit_weave(history, DT, LAG, previous=last)
    assert ok and (omega, amp, phase) == (w, a, (p - w * DT) + w * DT)
    # one that no longer fits gives way to a new fit
    off = (np.array(1.3 * w), np.array(a), np.array(p))
    np.testing.assert_array_equal(fit_weave(history, DT, LAG, previous=off), fresh)


def test_fit_rejects_a_turn_held_to_within_the_tolerance() -> None:
    # a steady turn replayed from a recorded track (a cubic spline through samples 2 s
    # apart) ripples by a few 1e-4 m/s^2 with the samples' period. The recurrence then
    # found "weaves" of 1,000 to 2,000 s periods, a different one at every step, that fit
    # the 4.5 s window as well as the turn does; a constant fits such a window, so no
    # weave is fitted
    tau = np.arange(-3 * LAG, 1) * DT
    phases = np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)[:, None]
    rippled = 1.56 + 2.7e-4 * np.cos(2.0 * np.pi * tau / 2.0 + phases)
    assert not fit_weave(rippled, DT, LAG)[3].any()
    # nor the top of a weave so long that its window is as flat (600 s period), while
    # the same weave away from its top is fitted
    top = 0.05 * np.cos(2.0 * np.pi * (tau + 2.25) / 600.0)  # (the top mid-window)
    assert not fit_weave(top, DT, LAG)[3]
    side = 0.05 * np.cos(2.0 * np.pi * (tau + 150.0) / 600.0)
    omega, _, _, ok = fit_weave(side, DT, LAG)
    assert ok and omega == pytest.approx(2.0 * np.pi / 600.0, rel=1e-6)


def test_state_and_least_distance_follow_the_cosine_model() -> None:
    rng = np.random.default_rng(0)
    n = 40
    model = CosineTurn(
        np.zeros((n, 2)),
        rng.uniform(-3, 3, n),
        rng.uniform(50, 150, n),
        rng.uniform(-1.8, 1.8, n),
        rng.uniform(60, 240, n),
        rng.uniform(-3, 3, n),
    )
    t_now = 30.0
    omega, amp, phase, ok = fit_weave(_history(model, t_now), DT, LAG)
    assert ok.all()
    now = np.full(n, t_now)
    p0, v0 = model.position(now), model.velocity(now)
    tau = rng.uniform(0.0, 300.0, n)
    p, v = weave_state(p0, v0, amp, omega, phase, tau)
    np.testing.assert_allclose(p, model.position(t_now + tau), atol=1e-3)
    np.testing.assert_allclose(v, model.velocity(t_now + tau), atol=1e-8)

    r = rng.normal(0.0, 5000.0, (n, 2))  # intruder relative to the ownship, now
    own = np.stack([np.zeros(n), np.full(n, 103.0)], axis=-1)
    horizon = np.full(n, 120.0)
    d, t = least_distance_weave(r, v0, amp, omega, phase, own, horizon)
    times = np.linspace(0.0, 120.0, 24001)
    rel = r + model.position(t_now + times[:, None]) - p0 - own * times[:, None, None]
    dense = np.sqrt(np.sum(rel**2, axis=-1))
    # within 5 cm of the dense minimum (the parabola may land either side of it)
    np.testing.assert_allclose(d, dense.min(axis=0), atol=0.05)
    np.testing.assert_allclose(t, times[np.argmin(dense, axis=0)], atol=0.05)


@pytest.mark.parametrize("compiled", COMPILED)
def test_a_row_answers_the_same_alone_and_in_any_batch(compiled: bool) -> None:
    # (each row its own panels and samples: an encounter is flown the same way alone
    # and in a campaign)
    rng = np.random.default_rng(3)
    n = 30
    r = rng.normal(0.0, 5000.0, (n, 2))
    v = rng.normal(0.0, 80.0, (n, 2))
    amp, omega = rng.uniform(0.1, 2.0, n), rng.uniform(0.01, 0.3, n)
    phase = rng.uniform(-np.pi, np.pi, n)
    own = rng.normal(0.0, 70.0, (n, 2))
    tau = rng.uniform(0.0, 200.0, n)
    horizon = rng.uniform(0.0, 300.0, n)
    p, vel = weave_state(r, v, amp, omega, phase, tau, compiled=compiled)
    d, t = least_distance_weave(r, v, amp, omega, phase, own, horizon, compiled=compiled)
    for e in range(n):
        one = slice(e, e + 1)
        args = (r[one], v[one], amp[one], omega[one], phase[one])
        p_e, v_e = weave_state(*args, tau[one], compiled=compiled)
        d_e, t_e = least_distance_weave(*args, own[one], horizon[one], compiled=compiled)
        np.testing.assert_array_equal(np.concatenate([p_e[0], v_e[0]]), np.r_[p[e], vel[e]])
        assert (d_e[0], t_e[0]) == (d[e], t[e])


@NEEDS_NUMBA
@pytest.mark.parametrize("seed", [0, 1])
def test_the_compiled_weave_gives_the_numpy_bits(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 400
    r = rng.uniform(-15_000.0, 15_000.0, (n, 2))
    v = rng.uniform(-150.0, 150.0, (n, 2))
    v[::29] = 0.0  # a weave with no speed
    amp, omega = rng.uniform(0.0, 3.0, n), rng.uniform(1e-5, 0.5, n)  # some below _MIN_OMEGA
    phase = rng.uniform(-np.pi, np.pi, n)
    own = rng.uniform(-100.0, 100.0, (n, 2))
    tau = rng.uniform(0.0, 300.0, n)
    tau[::7] = 0.0
    tau[::11] = rng.uniform(0.0, 5.0, tau[::11].shape)  # fewer than 16 samples' worth
    args = (r, v, amp, omega, phase)
    for fast, slow in (
        (weave_state(*args, tau, compiled=True), weave_state(*args, tau, compiled=False)),
        (
            least_distance_weave(*args, own, tau, 0.7, compiled=True),
            least_distance_weave(*args, own, tau, 0.7, compiled=False),
        ),
    ):
        for x, y in zip(fast, slow, strict=True):
            np.testing.assert_array_equal(x, y)


def test_the_compiled_weave_keeps_the_numpy_constants() -> None:
    assert kernel._GL2 == weave._GL2
    assert kernel._MIN_OMEGA == weave._MIN_OMEGA
    assert kernel._PANEL_S == weave._PANEL_S


def test_compiled_without_numba_is_an_input_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(kernel, "AVAILABLE", False)
    monkeypatch.setattr(kernel, "_compiled", None)
    one = (np.zeros((1, 2)), np.array([[100.0, 0.0]]), np.ones(1), np.full(1, 0.1), np.zeros(1))
    with pytest.raises(InputError, match="numba") as err:
        weave_state(*one, np.ones(1), compiled=True)
    assert err.value.field == "compiled"
    p, _ = weave_state(*one, np.ones(1))  # the default falls back to the numpy code
    assert np.isfinite(p).all()


@NEEDS_NUMBA
def test_the_compiled_fit_gives_the_numpy_bits() -> None:
    # weaves that fit, noisy ones that do not, a constant turn, unsensed samples, and
    # rows that are not manoeuvring (left at 0)
    rng = np.random.default_rng(7)
    e, m, n = 5, 6, 3 * LAG + 1
    tau = (np.arange(n) - (n - 1)) * DT
    amp = rng.uniform(0.05, 3.0, (e, m, 1))
    omega = rng.uniform(0.005, 0.5, (e, m, 1))
    phi = rng.uniform(-np.pi, np.pi, (e, m, 1))
    history = amp * np.cos(omega * tau + phi)
    history[0] += rng.normal(0.0, 0.05, (m, n))  # noisy: rejected
    history[1, 0] = 1.5  # a constant turn: no weave
    history[1, 1, :3] = np.nan  # not yet sensed
    history[1, 2] = 0.0
    history[1, 3] = 1.56 + 2.7e-4 * np.cos(2.0 * np.pi * tau / 2.0)  # a rippled turn: none
    manoeuvring = rng.random((e, m)) < 0.8
    # last step's weaves: the true ones a step back (kept), a little off (kept or
    # not), far off (not kept), and none
    last = (
        np.where(rng.random((e, m)) < 0.8, omega[..., 0], 0.0),
        amp[..., 0] * rng.choice([1.0, 1.0005, 1.2], (e, m)),
        phi[..., 0] - omega[..., 0] * DT,
    )
    fit = kernel.compiled()
    assert fit is not None
    for previous in (None, last):
        out = [np.full((e, m), 9.0) for _ in range(3)]
        given = previous if previous is not None else tuple(np.zeros((e, m)) for _ in range(3))
        assert fit[2](history, manoeuvring, DT, LAG, 1e-3, *given, *out)
        ee, mm = np.nonzero(manoeuvring)
        rows = tuple(x[ee, mm] for x in given)
        want = fit_weave(history[ee, mm], DT, LAG, 1e-3, rows)[:3]
        for got, ref in zip(out, want, strict=True):
            np.testing.assert_array_equal(got[ee, mm], ref)
            np.testing.assert_array_equal(got[~manoeuvring], 0.0)
        assert out[0][manoeuvring].astype(bool).any()  # some were accepted
    kept = (out[0] == last[0]) & (out[2] == last[2] + last[0] * DT) & (last[0] > 0.0)
    assert kept[manoeuvring].any() and not kept[manoeuvring].all()
