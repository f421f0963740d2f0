"""The near-optimal law at coarser steps: the least separation against ``dt``.

Every encounter of a random suite (50, seed 7, by default) is flown by
``near-optimal`` with its step replaced by each ``--dts`` value (0.1 s is the
suite's own, the paper's), up to 300 s. For each step it prints how many
arrive, the losses of separation (least separation below Rp - 1 ft), the
least separation in Rp and in metres below Rp, and the sign changes of u
(median, max). The law's riding buffer grows with a coarse step
(``step_buffer_ratio``); ``--step-buffer-ratio 0`` flies it with the fixed
buffer alone, as before 2026-12-18. Nothing is asserted or tuned. Threads of
the numeric libraries are pinned to 1.

    .venv/bin/python benchmarks/step_size.py [--n 50] [--seed 7] [--dts 0.1,0.5,1,2]
        [--step-buffer-ratio 2]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402

import numpy as np  # noqa: E402

from uavoid import __version__  # noqa: E402
from uavoid.errors import InputError  # noqa: E402
from uavoid.guidance.near_optimal import NearOptimal  # noqa: E402
from uavoid.sim import simulate  # noqa: E402
from uavoid.suite import random_suite  # noqa: E402
from uavoid.units import FT  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=50, help="encounters (default 50)")
    parser.add_argument("--seed", type=int, default=7, help="suite seed (default 7)")
    parser.add_argument("--dts", default="0.1,0.5,1,2", help="steps, s (default 0.1,0.5,1,2)")
    parser.add_argument(
        "--step-buffer-ratio", type=float, default=None, help="the law's (default: its own)"
    )
    args = parser.parse_args(argv)
    try:
        dts = [float(x) for x in args.dts.split(",")]
    except ValueError:
        parser.error(f"--dts: expected numbers separated by commas, got {args.dts!r}")
    if args.n < 1 or args.seed < 0 or not all(0.0 < d <= 300.0 for d in dts):
        parser.error("--n must be at least 1, --seed at least 0, every step in (0, 300] s")
    try:
        extra = (
            {} if args.step_buffer_ratio is None else {"step_buffer_ratio": args.step_buffer_ratio}
        )
        NearOptimal(**extra)
    except InputError as err:
        parser.error(str(err))
    suite = random_suite(args.n, seed=args.seed)
    rp = suite[0].safety_radius
    print(f"near-optimal at coarser steps (uavoid {__version__}; random suite seed {args.seed},"
          f" n = {args.n}, up to 300 s)\n")  # fmt: skip
    print(f"  {'dt [s]':>6}  {'arrived':>8}  {'LoS':>4}  {'least sep/Rp':>12}  "
          f"{'m below Rp':>10}  {'sign changes med/max':>20}  {'wall [s]':>8}")  # fmt: skip
    for dt in dts:
        items = [replace(s, dt=dt, max_time=300.0) for s in suite]
        t0 = time.perf_counter()
        res = simulate(items, NearOptimal(**extra), record=False)
        wall = time.perf_counter() - t0
        sep = res.min_separation_m
        least = float(np.min(sep))
        los = int(np.sum(sep < rp - 1 * FT))
        sc = res.turn_rate_sign_changes
        print(f"  {dt:6g}  {int(res.arrived.sum()):>4}/{args.n:<3}  {los:>4}  {least / rp:12.4f}"
              f"  {max(rp - least, 0.0):10.1f}  {np.median(sc):>9g} / {int(sc.max()):<8}"
              f"  {wall:8.1f}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
