"""Throughput of straight-flight closest approach (uavoid.conflict.cpa) on one core.

Prints pairs per second of :func:`closest_approach` and :func:`predict_straight`
for a batch of n = 1e6 random pairs (best of several repeats).
Run: ``.venv/bin/python benchmarks/bench_cpa.py``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import timeit  # noqa: E402

import numpy as np  # noqa: E402

from uavoid.conflict.cpa import closest_approach, predict_straight  # noqa: E402


def main(n: int = 1_000_000, repeat: int = 7) -> None:
    rng = np.random.default_rng(0)
    rel_pos = rng.uniform(-20_000.0, 20_000.0, size=(n, 2))
    rel_vel = rng.uniform(-200.0, 200.0, size=(n, 2))
    print(f"n = {n:.0e} pairs, best of {repeat}")
    for name, call in (
        ("closest_approach", lambda: closest_approach(rel_pos, rel_vel)),
        ("predict_straight", lambda: predict_straight(rel_pos, rel_vel, 1000.0, lookahead=180.0)),
    ):
        call()  # warm up
        best = min(timeit.repeat(call, number=1, repeat=repeat))
        print(f"{name:18s} {best * 1e3:8.2f} ms  {n / best / 1e6:8.1f} M pairs/s")


if __name__ == "__main__":
    main()
