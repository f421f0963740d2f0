"""Encounters per second of a campaign without the optimum (prints figures, asserts nothing).

Runs :func:`uavoid.campaign.run_campaign` over a random suite (each law one
batch of the simulator, ``record=False``) and prints, per law, the wall time of
its batch, encounters per second and the median decision time per
encounter-step; then the whole campaign's wall time, suite generation included.
Threads of the numeric libraries are pinned to 1.

    .venv/bin/python benchmarks/bench_campaign.py [--n 100] [--seed 1] [--laws goal,paper]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import time  # noqa: E402

from uavoid.campaign import run_campaign  # noqa: E402
from uavoid.suite import random_suite  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100, help="encounters (default 100)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--laws", default="goal,paper,near-optimal")
    args = parser.parse_args(argv)
    if args.n < 1:
        parser.error("--n must be at least 1")
    laws = [x.strip() for x in args.laws.split(",")]
    t0 = time.perf_counter()
    suite = random_suite(args.n, seed=args.seed)
    t_suite = time.perf_counter() - t0
    res = run_campaign(suite, laws)
    total = time.perf_counter() - t0
    print(f"campaign of {args.n} random encounters (seed {args.seed}), no optimum")
    print(f"{'law':<14} {'batch s':>9} {'encounters/s':>13} {'decision us/enc-step':>21}")
    for law in res.laws:
        wall = res.elapsed_s[law]
        print(
            f"{law:<14} {wall:9.2f} {args.n / wall:13.1f} {res.batch_decision_time_us[law]:21.1f}"
        )
    print(f"suite generation {t_suite:.2f} s; whole campaign {total:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
