"""Decision time of the ``paper`` guidance law (uavoid.guidance.paper) on one core.

Prints the median time of one :meth:`PaperLaw.command` call for one encounter
with 1 and with 10 intruders, and the throughput (encounter-steps per second)
for a batch of E = 10,000 encounters with 1 and with 10 intruders. The
observations are random encounters, about half of them in conflict, with a mix
of static, straight and turning intruders.
Run: ``.venv/bin/python benchmarks/bench_paper_law.py``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import timeit  # noqa: E402

import numpy as np  # noqa: E402

from uavoid.guidance.base import Observation  # noqa: E402
from uavoid.guidance.paper import PaperLaw  # noqa: E402


def random_observation(e: int, m: int, seed: int = 0) -> Observation:
    """``e`` encounters heading north to a goal 20 km ahead, ``m`` intruders each."""
    rng = np.random.default_rng(seed)
    rp = 1800.0
    ipos = np.stack(
        [rng.uniform(-4000.0, 4000.0, (e, m)), rng.uniform(2000.0, 18_000.0, (e, m))], axis=-1
    )
    kind = rng.integers(0, 3, (e, m))  # 0 static, 1 straight, 2 turning
    speed = np.where(kind == 0, 0.0, 100.0)
    psi_t = rng.uniform(-np.pi, np.pi, (e, m))
    ivel = speed[..., None] * np.stack([np.cos(psi_t), np.sin(psi_t)], axis=-1)
    accel = np.where(kind == 2, rng.uniform(-3.0, 3.0, (e, m)), 0.0)
    return Observation(
        t=0.0,
        dt=0.5,
        position=np.zeros((e, 2)),
        heading=np.full(e, np.pi / 2) + rng.normal(0.0, 0.05, e),
        speed=np.full(e, 100.0),
        max_turn_rate=np.full(e, 0.1),
        goal=np.tile([0.0, 20_000.0], (e, 1)),
        safety_radius=np.full(e, rp),
        intruder_position=ipos,
        intruder_velocity=ivel,
        intruder_acceleration=accel,
        intruder_mask=np.ones((e, m), bool),
        active=np.ones(e, bool),
    )


def main(repeat: int = 7) -> None:
    law = PaperLaw()
    print("paper law, one core")
    for m in (1, 10):
        obs = random_observation(1, m)
        law.command(obs)
        number = 200
        times = np.array(timeit.repeat(lambda o=obs: law.command(o), number=number, repeat=repeat))
        print(f"E = 1,      M = {m:2d}: median {np.median(times) / number * 1e6:8.1f} us per step")
    e = 10_000
    for m in (1, 10):
        obs = random_observation(e, m)
        frac = law.command(obs).conflict.mean()
        best = min(timeit.repeat(lambda o=obs: law.command(o), number=1, repeat=repeat))
        print(
            f"E = {e:,}, M = {m:2d}: {best * 1e3:8.1f} ms per step, "
            f"{e / best:12,.0f} encounter-steps/s ({frac:.0%} in conflict)"
        )


if __name__ == "__main__":
    main()
