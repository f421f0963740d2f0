"""The near-optimal law on random suites it was not tuned on (held-out seeds).

Issue 5's figures are measured on seed 1, on which the law's parameters were
tuned. This script flies ``--n`` encounters of each seed of ``--seeds`` (2 to 6
by default) with ``simulate`` and prints, per seed, how many arrive, the losses
of separation (least separation below Rp - 1 ft) and the sign changes of u
(median, max, encounters above 4), and names every encounter that loses
separation, does not arrive or makes more than 4 sign changes. It does not solve
the optimum: whether an encounter that loses separation is solvable is for
``uavoid optimal random-sS-NNNN`` to say. Nothing is asserted or tuned. Threads
of the numeric libraries are pinned to 1.

    .venv/bin/python benchmarks/held_out.py [--seeds 2,3,4,5,6] [--n 200]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from uavoid import __version__  # noqa: E402
from uavoid.guidance.near_optimal import NearOptimal  # noqa: E402
from uavoid.sim import simulate  # noqa: E402
from uavoid.suite import random_suite  # noqa: E402
from uavoid.units import FT  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="2,3,4,5,6", help="suite seeds (default 2,3,4,5,6)")
    parser.add_argument("--n", type=int, default=200, help="encounters per seed (default 200)")
    args = parser.parse_args(argv)
    try:
        seeds = [int(x) for x in args.seeds.split(",")]
    except ValueError:
        parser.error(f"--seeds must be whole numbers separated by commas, not {args.seeds!r}")
    if args.n < 1 or any(s < 0 for s in seeds):
        parser.error("--n must be at least 1 and every seed at least 0")
    print(f"uavoid {__version__}: near-optimal on held-out random suites, n = {args.n} each")
    head = "sign changes med/max/above 4"
    print(f"  {'seed':>4}  {'arrived':>9}  {'LoS':>4}  {head:>28}  wall [s]")
    for seed in seeds:
        suite = random_suite(args.n, seed=seed)
        t0 = time.perf_counter()
        res = simulate(suite, NearOptimal(), record=False)
        wall = time.perf_counter() - t0
        lost = res.min_separation_m < res.safety_radius - 1 * FT
        sc = res.turn_rate_sign_changes
        print(
            f"  {seed:>4}  {int(res.arrived.sum()):>5}/{args.n:<3}  {int(lost.sum()):>4}  "
            f"{np.median(sc):>16.0f} / {sc.max():>3d} / {int((sc > 4).sum()):>3d}  {wall:>8.0f}"
        )
        for i in np.flatnonzero(lost | ~res.arrived | (sc > 4)):
            notes = []
            if lost[i]:
                notes.append(f"least separation {res.min_separation_ratio[i]:.4f} Rp")
            if not res.arrived[i]:
                notes.append("not arrived")
            notes.append(f"{sc[i]} sign changes")
            print(f"        {suite[i].name}: {', '.join(notes)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
