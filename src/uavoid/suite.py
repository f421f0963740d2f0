"""Seeded suites of random encounters for Monte Carlo campaigns.

The ``random`` suite follows issue 5: the ownship of the paper scenarios
(start (0, 0) on course 0 deg, goal (0, 60760 ft), V = 337 ft/s, C = 0.1 rad/s,
Rp = 6000 ft, dt = 0.1 s), 1 to 3 intruders, each static, straight, turning at
a constant lateral acceleration or on a cosine wave, placed so that it would
pass close to the ownship's unavoided path: a random time to conflict of 30 to
150 s, a random miss distance under Rp at that time, a random crossing angle
(the intruder's course at the conflict relative to the ownship's, uniform over
the circle) and a random speed of 0.5 to 1.5 V. Encounters whose intruder would
start inside (or within 10 % of) the protected circle are drawn again, so every
encounter starts clear.

The same seed always gives the same suite (a test says so): the generator is a
:class:`numpy.random.Generator` seeded once, drawn in a fixed order.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from uavoid.angles import heading_to_course
from uavoid.errors import InputError, is_whole
from uavoid.motion import CosineTurn, Static, Straight, Track, Turn
from uavoid.motion.base import MotionModel, as_values
from uavoid.scenario import Intruder, Scenario
from uavoid.units import DEG, FT

__all__ = ["SUITES", "SuiteParams", "make_suite", "random_suite", "replayed"]

KINDS = ("static", "straight", "turn", "cosine-turn")


@dataclass(frozen=True)
class SuiteParams:
    """Parameters of the random suite (SI). Defaults are issue 5's."""

    speed: float = 337 * FT
    max_turn_rate: float = 0.1
    safety_radius: float = 6000 * FT
    goal_north: float = 60760 * FT
    dt: float = 0.1
    max_time: float = 600.0
    goal_tolerance: float = 100 * FT
    min_intruders: int = 1
    max_intruders: int = 3
    kinds: tuple[str, ...] = KINDS
    conflict_time: tuple[float, float] = (30.0, 150.0)
    speed_ratio: tuple[float, float] = (0.5, 1.5)
    lateral_acceleration: tuple[float, float] = (1.0 * FT, 6.0 * FT)
    cosine_period: tuple[float, float] = (60.0, 240.0)
    start_clearance: float = 1.1

    def __post_init__(self) -> None:
        if not 1 <= self.min_intruders <= self.max_intruders:
            raise InputError(
                "need 1 <= min_intruders <= max_intruders",
                field="max_intruders",
                value=self.max_intruders,
            )
        unknown = set(self.kinds) - set(KINDS)
        if unknown or not self.kinds:
            raise InputError(f"kinds must be among {KINDS}", field="kinds", value=self.kinds)


def _place(
    model_at_origin: MotionModel, t_c: float, heading_c: float, point: np.ndarray, build: Any
) -> MotionModel:
    """Rotate and translate a model so it is at ``point`` on ``heading_c`` at time ``t_c``.

    Every model here is equivariant under rotation and translation of its
    initial state, so the start follows from one evaluation at ``t_c``.
    """
    p_c = model_at_origin.position(t_c)[0]
    h_c = float(model_at_origin.heading(t_c)[0])
    turn = heading_c - h_c
    rot = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]])
    start = point - rot @ p_c
    return build(start, turn)


def _intruder(rng: np.random.Generator, prm: SuiteParams, index: int) -> tuple[Intruder, float]:
    kind = str(rng.choice(prm.kinds))
    t_c = float(rng.uniform(*prm.conflict_time))
    miss = float(rng.uniform(-1.0, 1.0)) * prm.safety_radius * 0.9
    crossing = float(rng.uniform(-np.pi, np.pi))
    ratio = float(rng.uniform(*prm.speed_ratio))
    accel = float(rng.uniform(*prm.lateral_acceleration)) * float(rng.choice([-1.0, 1.0]))
    period = float(rng.uniform(*prm.cosine_period))
    phase = float(rng.uniform(-np.pi, np.pi))
    own_heading = np.pi / 2
    # the conflict point: the ownship's unavoided position at t_c, offset across track
    point = np.array([0.0, prm.speed * t_c]) + miss * np.array([1.0, 0.0])
    heading_c = own_heading + crossing
    v_t = ratio * prm.speed
    spec: dict[str, Any] = {
        "motion": kind,
        "time_to_conflict_s": t_c,
        "miss_m": miss,
        "crossing_deg": crossing / DEG,
        "speed_mps": v_t,
    }
    model: MotionModel
    if kind == "static":
        model = Static(point)
        spec["speed_mps"] = 0.0
    elif kind == "straight":
        model = _place(
            Straight([0.0, 0.0], 0.0, v_t),
            t_c,
            heading_c,
            point,
            lambda s, h: Straight(s, h, v_t),
        )
    elif kind == "turn":
        spec["lateral_acceleration_mps2"] = accel
        model = _place(
            Turn([0.0, 0.0], 0.0, v_t, accel),
            t_c,
            heading_c,
            point,
            lambda s, h: Turn(s, h, v_t, accel),
        )
    else:
        spec.update(amplitude_mps2=abs(accel), period_s=period, phase_rad=phase)
        model = _place(
            CosineTurn([0.0, 0.0], 0.0, v_t, abs(accel), period, phase),
            t_c,
            heading_c,
            point,
            lambda s, h: CosineTurn(s, h, v_t, abs(accel), period, phase),
        )
    start = model.position(0.0)[0]
    spec["start_m"] = start.tolist()
    spec["course_deg"] = float(heading_to_course(model.heading(0.0)[0])) / DEG
    return Intruder(name=f"intruder-{index + 1}", motion=model, spec=spec), float(np.hypot(*start))


def random_suite(n: int, *, seed: int, params: SuiteParams | None = None) -> list[Scenario]:
    """``n`` random encounters, reproducible from ``seed``.

    Parameters
    ----------
    n : int
        Number of encounters (>= 1).
    seed : int
        Seed of the generator; the same seed gives the same suite.
    params : SuiteParams, optional

    Returns
    -------
    list of Scenario
        Named ``random-s{seed}-{k:04d}``.

    Examples
    --------
    >>> suite = random_suite(3, seed=1)
    >>> [s.name for s in suite]
    ['random-s1-0000', 'random-s1-0001', 'random-s1-0002']
    >>> all(1 <= len(s.intruders) <= 3 for s in suite)
    True
    """
    if n < 1:
        raise InputError("must be at least 1", field="n", value=n)
    if not is_whole(seed, 0):
        raise InputError("must be an integer >= 0", field="seed", value=seed)
    prm = params or SuiteParams()
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        count = int(rng.integers(prm.min_intruders, prm.max_intruders + 1))
        intruders: list[Intruder] = []
        while len(intruders) < count:
            intruder, start_range = _intruder(rng, prm, len(intruders))
            if start_range >= prm.start_clearance * prm.safety_radius:
                intruders.append(intruder)
        content = {
            "suite": "random",
            "seed": seed,
            "index": k,
            "params": {key: getattr(prm, key) for key in prm.__dataclass_fields__},
            "intruders": [i.spec for i in intruders],
        }
        out.append(
            Scenario(
                name=f"random-s{seed}-{k:04d}",
                description=f"random suite, seed {seed}, encounter {k}",
                display_units="ft",
                dt=prm.dt,
                max_time=prm.max_time,
                position=np.zeros(2),
                heading=np.pi / 2,
                speed=prm.speed,
                max_turn_rate=prm.max_turn_rate,
                goal=np.array([0.0, prm.goal_north]),
                goal_tolerance=prm.goal_tolerance,
                safety_radius=prm.safety_radius,
                intruders=tuple(intruders),
                source=None,
                content=content,
            )
        )
    return out


SUITES = {"random": random_suite}
"""Suites by name for ``uavoid compare --suite``."""


def make_suite(name: str, n: int, *, seed: int) -> list[Scenario]:
    """A registered suite by name."""
    if name not in SUITES:
        raise InputError(f"unknown suite (known: {', '.join(SUITES)})", field="suite", value=name)
    return SUITES[name](n, seed=seed)


def replayed(
    scenario: Scenario,
    every_s: float = 2.0,
    *,
    noise_m: float = 0.0,
    rng: np.random.Generator | None = None,
) -> Scenario:
    """``scenario`` with each intruder replaced by a recorded track of its own flight.

    Each intruder's positions are sampled every ``every_s`` seconds from 10 s
    before the start to 10 s after ``max_time`` and replayed as a
    :class:`~uavoid.motion.Track` (a cubic spline), as a surveillance record of
    the same flight would reach a guidance law; ``noise_m`` adds Gaussian noise
    of that standard deviation to each coordinate of each sample. Comparing a
    law on both measures what the interpolation (and the noise) costs it
    (``benchmarks/track_replay.py``).

    Parameters
    ----------
    scenario : Scenario
    every_s : float
        Time between samples, s (positive).
    noise_m : float
        Standard deviation of the position noise, m (>= 0).
    rng : numpy.random.Generator, optional
        Where the noise comes from (needed when ``noise_m > 0``).

    Raises
    ------
    InputError
        Naming ``every_s``, ``noise_m`` or ``rng``.

    Examples
    --------
    >>> s = replayed(random_suite(1, seed=1)[0])
    >>> type(s.intruders[0].motion).__name__
    'Track'
    """
    every_s = float(as_values(every_s, "every_s", n=1, minimum=0.0, strictly=True)[0])
    noise_m = float(as_values(noise_m, "noise_m", n=1, minimum=0.0)[0])
    if noise_m > 0.0 and rng is None:
        raise InputError("a generator is needed for noise", field="rng")
    times = np.arange(-10.0, scenario.max_time + 10.0 + 0.5 * every_s, every_s)
    intruders = []
    for intruder in scenario.intruders:
        track = Track.sampled(intruder.motion, times)
        if noise_m > 0.0:
            assert rng is not None
            noisy = track.positions + rng.normal(0.0, noise_m, track.positions.shape)
            track = Track(times, noisy)
        intruders.append(replace(intruder, motion=track))
    return replace(scenario, intruders=tuple(intruders))
