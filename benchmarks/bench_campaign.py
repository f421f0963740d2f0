"""Encounters per second of a campaign, on one or more cores (prints figures, asserts nothing).

Runs :func:`uavoid.campaign.run_campaign` over a random suite (each law one
batch of the simulator, ``record=False``) and prints, per law, the wall time of
its batch, encounters per second and the median decision time per
encounter-step; then the whole campaign's wall time, suite generation included.
With ``--jobs 1,2`` it runs the campaign once per number of worker processes and
prints, for each after the first, the speed-up and how far its table is from
the first's (arrival time, least separation, sign changes). With ``--optimal``
the optima are solved too, into a fresh temporary cache each run (so every
solve is timed, none read from the cache; CasADi needed). Threads of the
numeric libraries are pinned to 1.

    .venv/bin/python benchmarks/bench_campaign.py [--n 100] [--seed 1] [--laws goal,paper]
        [--jobs 1] [--optimal]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from uavoid.campaign import CampaignResult, run_campaign  # noqa: E402
from uavoid.suite import random_suite  # noqa: E402


def _report(res: CampaignResult, n: int, jobs: int, total: float) -> None:
    print(f"\n{jobs} job(s): {'law':<14} {'batch s':>9} {'encounters/s':>13} {'us/enc-step':>12}")
    for law in res.laws:
        wall = res.elapsed_s[law]
        us = res.batch_decision_time_us[law]
        print(f"{'':<10}{law:<14} {wall:9.2f} {n / wall:13.1f} {us:12.1f}")
    if "optimal" in res.elapsed_s:
        print(f"{'':<10}{'optima':<14} {res.elapsed_s['optimal']:9.2f}")
    print(f"{'':<10}whole campaign {total:.2f} s")


def _agreement(first: CampaignResult, res: CampaignResult) -> str:
    d_arr = np.nanmax(np.abs(res.arrival_time_s - first.arrival_time_s), initial=0.0)
    d_sep = np.nanmax(np.abs(res.min_separation_m - first.min_separation_m), initial=0.0)
    d_opt = np.nanmax(np.abs(res.optimal_time_s - first.optimal_time_s), initial=0.0)
    same = bool(
        (res.turn_rate_sign_changes == first.turn_rate_sign_changes).all()
        and (res.arrived == first.arrived).all()
        and np.array_equal(res.solvable, first.solvable)
    )
    return (
        f"against 1st run: arrival within {d_arr:.1e} s, least separation within {d_sep:.1e} m, "
        f"optimum within {d_opt:.1e} s, "
        f"{'the same' if same else 'DIFFERENT'} arrivals, sign changes and solvable"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100, help="encounters (default 100)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--laws", default="goal,paper,near-optimal")
    parser.add_argument("--jobs", default="1", help="worker processes, a list (default 1)")
    parser.add_argument("--optimal", action="store_true", help="solve the optima too")
    args = parser.parse_args(argv)
    try:
        jobs = [int(x) for x in args.jobs.split(",")]
    except ValueError:
        parser.error(f"--jobs must be whole numbers, got {args.jobs!r}")
    if args.n < 1 or min(jobs) < 0:
        parser.error("--n must be at least 1 and --jobs at least 0")
    laws = [x.strip() for x in args.laws.split(",")]
    t0 = time.perf_counter()
    suite = random_suite(args.n, seed=args.seed)
    built = time.perf_counter() - t0
    optimum = "with" if args.optimal else "no"
    print(f"campaign of {args.n} random encounters (seed {args.seed}), {optimum} optimum")
    print(f"suite built in {built:.2f} s")
    first: tuple[CampaignResult, float] | None = None
    for j in jobs:
        with tempfile.TemporaryDirectory() as cache:
            t1 = time.perf_counter()
            res = run_campaign(
                suite, laws, optimal=args.optimal, optimal_kwargs={"cache_dir": cache}, jobs=j
            )
            total = time.perf_counter() - t1
        _report(res, args.n, j, total)
        if first is None:
            first = (res, total)
        else:
            print(f"{'':<10}{first[1] / total:.2f} times as fast; {_agreement(first[0], res)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
