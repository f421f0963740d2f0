"""Checks every guidance law must pass, shared by the laws' test modules."""

from __future__ import annotations

import numpy as np

from uavoid.guidance.base import GuidanceLaw, Observation


def random_observation(rng: np.random.Generator, e: int, m: int, t: float = 0.0) -> Observation:
    """``e`` encounters of ``m`` intruders (some masked out), anything plausible."""
    return Observation(
        t=t, dt=float(rng.choice([0.05, 0.1, 1.0])), position=rng.normal(0, 5000, (e, 2)),
        heading=rng.uniform(-np.pi, np.pi, e), speed=rng.uniform(10, 300, e),
        max_turn_rate=rng.uniform(0.01, 0.3, e), goal=rng.normal(0, 20000, (e, 2)),
        safety_radius=rng.uniform(10, 3000, e),
        intruder_position=rng.normal(0, 5000, (e, m, 2)),
        intruder_velocity=rng.normal(0, 150, (e, m, 2)),
        intruder_acceleration=np.zeros((e, m)), intruder_mask=rng.random((e, m)) < 0.8,
        active=np.ones(e, bool),
    )  # fmt: skip


def check_commands(law: GuidanceLaw, seed: int, e: int, m: int) -> None:
    """Four steps half a second apart: finite commands within the limit, typed outputs.

    The last step is degenerate: an intruder on the ownship, at rest relative to
    it, and the first encounter's goal reached.
    """
    rng = np.random.default_rng(seed)
    law.reset(e)
    for step in range(4):  # (through updates and between them)
        obs = random_observation(rng, e, m, t=0.5 * step)
        if step == 3:
            obs.intruder_position[:, :1] = obs.position[:, None, :]
            obs.intruder_velocity[:, :1] = obs.velocity[:, None, :]
            obs.goal[0] = obs.position[0]
        cmd = law.command(obs)
        assert np.all(np.isfinite(cmd.turn_rate))
        assert np.all(np.abs(cmd.turn_rate) <= obs.max_turn_rate)
        assert cmd.conflict.dtype == bool and cmd.side.dtype == np.int8
