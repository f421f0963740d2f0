"""least_distance_turn against exact_conflict on the same pairs (prints figures, asserts nothing).

Random pairs as the near-optimal law sees them (horizon 120 s, intruder speed
50-150 m/s, lateral acceleration up to 3 m/s^2 either way, ownship 100 m/s,
half of the pairs aimed at a near miss). For every size it prints the best of
a few repeats, per call and per pair, of the new kernel and of
``exact_conflict(zeros, vel, Turn.from_state(r, v, a), 1.0, horizon=H)`` (the
call the law makes today), the speed-up, and the largest difference of the
least distances. The two calls alternate, so both see the same machine load;
a reference ``a + a`` on a 33-element array is printed to calibrate. Threads of
the numeric libraries are pinned to 1.

    .venv/bin/python benchmarks/bench_turn_distance.py [--sizes 1,4,20,1000,40000] [--seed 1]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402

from uavoid.conflict.exact import exact_conflict  # noqa: E402
from uavoid.conflict.turn_distance import least_distance_turn  # noqa: E402
from uavoid.motion.base import Turn  # noqa: E402

HORIZON = 120.0


def encounters(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(r, v, a, own_vel)`` of ``n`` random pairs."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(-15_000.0, 15_000.0, (n, 2))
    speed = rng.uniform(50.0, 150.0, n)
    head = rng.uniform(-np.pi, np.pi, n)
    v = np.stack([speed * np.cos(head), speed * np.sin(head)], -1)
    a = rng.uniform(-3.0, 3.0, n)
    own_head = rng.uniform(-np.pi, np.pi, n)
    o = 100.0 * np.stack([np.cos(own_head), np.sin(own_head)], -1)
    aim = rng.random(n) < 0.5
    miss = rng.normal(0.0, 300.0, (int(aim.sum()), 2))
    r[aim] = (o[aim] - v[aim]) * rng.uniform(20.0, 100.0, (int(aim.sum()), 1)) + miss
    return r, v, a, o


def best_time(fn: Callable[[], object], budget_s: float) -> float:
    """Best wall time of one call over repeats filling about ``budget_s``."""
    t0 = time.perf_counter()
    fn()
    first = time.perf_counter() - t0
    reps = max(3, min(2000, int(budget_s / max(first, 1e-7))))
    best = first
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1,4,20,1000,40000")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--budget", type=float, default=1.0, help="s of repeats per timing")
    args = parser.parse_args(argv)
    sizes = [int(x) for x in args.sizes.split(",")]
    ref = np.ones((33, 1))
    t_ref = best_time(lambda: ref + ref, 0.2)
    print(f"reference: a + a on 33 floats {t_ref * 1e6:.2f} us per numpy call")
    print(f"horizon {HORIZON:g} s, |v| 50-150 m/s, |a| <= 3 m/s^2, ownship 100 m/s")
    print(
        f"{'n':>6} {'new us/call':>12} {'new us/pair':>12} {'exact us/call':>14} "
        f"{'exact us/pair':>14} {'speed-up':>9} {'max |dd| m':>11} {'max dd m':>10}"
    )
    for n in sizes:
        r, v, a, o = encounters(n, args.seed)
        horizon = np.full(n, HORIZON)
        zeros = np.zeros((n, 2))

        def new(r=r, v=v, a=a, o=o, horizon=horizon):  # type: ignore[no-untyped-def]
            return least_distance_turn(r, v, a, o, horizon)

        def old(r=r, v=v, a=a, o=o, horizon=horizon, zeros=zeros):  # type: ignore[no-untyped-def]
            return exact_conflict(zeros, o, Turn.from_state(r, v, a), 1.0, horizon=horizon)

        t_new = t_old = np.inf
        for _ in range(3):  # alternate, so that both see the same load
            t_new = min(t_new, best_time(new, args.budget / 3))
            t_old = min(t_old, best_time(old, args.budget / 3))
        d_new, _ = new()
        diff = d_new - old().d_min
        print(
            f"{n:>6} {t_new * 1e6:>12.1f} {t_new / n * 1e6:>12.2f} {t_old * 1e6:>14.1f} "
            f"{t_old / n * 1e6:>14.2f} {t_old / t_new:>8.1f}x {np.abs(diff).max():>11.2e} "
            f"{diff.max():>10.2e}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
