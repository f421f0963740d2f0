"""Throughput of the intruder motion models (uavoid.motion) on one core.

Prints positions evaluated per second for every registered model, n = 1000
intruders x 100 times (t of shape (100, 1) over 0..600 s), best of several
repeats, plus the one-off cost of building each model (and, for the
quadrature models, of tabulating 600 s).
Run: ``.venv/bin/python benchmarks/bench_motion.py``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import time  # noqa: E402
import timeit  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402

from uavoid.motion import (  # noqa: E402
    MOTION_MODELS,
    CosineTurn,
    MotionModel,
    Static,
    Straight,
    TableTurn,
    Track,
    Turn,
)


def _builders(n: int, rng: np.random.Generator) -> dict[str, Callable[[], MotionModel]]:
    p0 = rng.uniform(-20_000.0, 20_000.0, size=(n, 2))
    psi = rng.uniform(-np.pi, np.pi, n)
    v = rng.uniform(50.0, 150.0, n)
    a = rng.uniform(-2.0, 2.0, n)
    tk = np.arange(0.0, 601.0, 5.0)
    acc = rng.uniform(-2.0, 2.0, (n, 13))
    recorded = Turn(p0, psi, v, a).position(tk[:, None])
    return {
        "static": lambda: Static(p0),
        "straight": lambda: Straight(p0, psi, v),
        "turn": lambda: Turn(p0, psi, v, a),
        "cosine-turn": lambda: CosineTurn(p0, psi, v, a, rng.uniform(60.0, 180.0, n)),
        "table-turn": lambda: TableTurn(p0, psi, v, np.linspace(0.0, 600.0, 13), acc),
        "track": lambda: Track(tk, recorded),
    }


def main(n: int = 1000, k: int = 100, repeat: int = 7) -> None:
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 600.0, k)[:, None]
    builders = _builders(n, rng)
    print(f"n = {n} intruders x {k} times = {n * k:.0e} positions per call, best of {repeat}")
    print(f"{'model':12s} {'build+table':>12s} {'position':>10s} {'positions/s':>14s}")
    for name in sorted(MOTION_MODELS, key=list(builders).index):
        start = time.perf_counter()
        model = builders[name]()
        model.position(t)  # tabulates what the quadrature models need
        setup = time.perf_counter() - start
        best = min(timeit.repeat(lambda m=model: m.position(t), number=1, repeat=repeat))
        print(
            f"{name:12s} {setup * 1e3:9.1f} ms {best * 1e3:7.2f} ms {n * k / best / 1e6:9.2f} M/s"
        )


if __name__ == "__main__":
    main()
