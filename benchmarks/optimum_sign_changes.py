"""How often the minimum-time optimum itself turns u round, beside the near-optimal law.

Issue 5 asks for at most 4 sign changes of u per encounter. This script asks
whether the fastest flight needs more. For every encounter of a random suite
(``--seed``, ``--n``) with a verified optimum in the disk cache (it never
solves: ``benchmarks/issue5_targets.py`` or ``uavoid compare --optimal`` fill
the cache), it counts the optimum's sign changes of u, with commands smaller
than a band (a fraction of the largest |u| of that optimum) taken as 0: the
collocation's u rings for a node where an arc meets a line, and a narrow band
counts that ringing. It then flies the suite with the near-optimal law and
prints the law's time over the optimum by its own sign count, and the
encounters above 4. Nothing is asserted or tuned. Threads of the numeric
libraries are pinned to 1.

    .venv/bin/python benchmarks/optimum_sign_changes.py [--seed 1] [--n 200]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402

import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from uavoid import __version__  # noqa: E402
from uavoid.guidance.near_optimal import NearOptimal  # noqa: E402
from uavoid.optimal.api import cached_optimal  # noqa: E402
from uavoid.sim import simulate  # noqa: E402
from uavoid.suite import random_suite  # noqa: E402

BANDS = (0.05, 0.2, 0.5)


def sign_changes(u: NDArray[np.float64], band: float) -> int:
    """Sign changes of ``u``, with ``|u| <= band max|u|`` taken as 0."""
    top = float(np.max(np.abs(u))) if u.size else 0.0
    sign = np.where(u > band * top, 1, np.where(u < -band * top, -1, 0))
    turned = sign[sign != 0]
    return int(np.sum(turned[1:] != turned[:-1]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1, help="suite seed (default 1)")
    parser.add_argument("--n", type=int, default=200, help="encounters (default 200)")
    args = parser.parse_args(argv)
    if args.n < 1 or args.seed < 0:
        parser.error("--n must be at least 1 and --seed at least 0")
    suite = random_suite(args.n, seed=args.seed)
    found = [cached_optimal(s) for s in suite]
    optima = {i: o for i, o in enumerate(found) if o is not None and o.verified}
    have = np.array([i in optima for i in range(args.n)])
    print(f"uavoid {__version__}: random suite seed {args.seed}, n = {args.n}, "
          f"{int(have.sum())} verified optima in the cache")  # fmt: skip
    if not have.any():
        print("  no cached optimum: run benchmarks/issue5_targets.py first")
        return 1
    print("  the optimum's sign changes of u (band: fraction of its largest |u| taken as 0)")
    for band in BANDS:
        counts = np.array([sign_changes(np.asarray(o.u), band) for o in optima.values()])
        print(f"    band {100 * band:>4.0f} %: median {np.median(counts):.0f}, max {counts.max()}, "
              f"above 4: {int((counts > 4).sum())}")  # fmt: skip
    res = simulate(suite, NearOptimal(), record=False)
    sc = res.turn_rate_sign_changes
    t_opt = np.full(args.n, np.nan)
    for i, o in optima.items():
        t_opt[i] = o.optimal_time_s if o.optimal_time_s is not None else np.nan
    t_law = np.where(res.arrived, res.arrival_time_s, np.inf)
    over = 100.0 * (t_law / t_opt - 1.0)
    print("  the near-optimal law's time over the optimum, by its sign changes of u")
    for lo, hi, label in ((0, 1, "0 or 1"), (2, 3, "2 or 3"), (4, 4, "4"), (5, 10**9, "above 4")):
        rows = have & (sc >= lo) & (sc <= hi)
        if rows.any():
            worse = int((over[rows] > 5).sum())
            print(f"    {label:>7}: {int(rows.sum()):>3} encounters, median "
                  f"{np.median(over[rows]):.2f} %, over 5 %: {worse}")  # fmt: skip
    print(f"    all:     {int(have.sum()):>3} encounters, over 5 %: {int((over[have] > 5).sum())}")
    for k in np.flatnonzero(have & (sc > 4)):
        i = int(k)
        o = optima[i]
        print(f"    {suite[i].name}: law {sc[i]} sign changes, {over[i]:.1f} % over; optimum "
              + ", ".join(f"{sign_changes(np.asarray(o.u), b)}" for b in BANDS)
              + " (bands " + ", ".join(f"{100 * b:.0f}" for b in BANDS) + " %)")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
