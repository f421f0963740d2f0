"""Minimum-time optimum of the six built-in paper scenarios: times, separation, solve cost.

Solves every scenario with :func:`uavoid.optimal.solve_optimal` and the default
settings, without the cache, and prints the method, the optimal time, the gap to
the straight line, the minimum separation minus Rp, N, the starts tried and
converged, the best start and the wall time. ``--numerical`` also solves the
static scenarios numerically (paper-static-single then gives the exact-vs-numerical
gap). ``--single-stage`` solves every start on the full mesh (no coarse stage, the
method of formulation 1) for comparison. "starts" counts every solve (coarse and
refined). Needs the optimal extra (CasADi).
Run: ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_optimal.py [--numerical]
[--single-stage]``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from uavoid.io.scenario_file import load_scenario
from uavoid.optimal import NumericalSettings, solve_optimal

SCENARIOS = (
    "paper-static-single",
    "paper-static-multi",
    "paper-head-on",
    "paper-crossing",
    "paper-turning",
    "paper-cosine",
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--numerical", action="store_true", help="static ones numerically too")
    parser.add_argument(
        "--single-stage", action="store_true", help="every start on the full mesh (no coarse stage)"
    )
    args = parser.parse_args()
    settings = NumericalSettings(coarse_node_spacing_s=None) if args.single_stage else None
    head = (
        f"{'scenario':22s} {'method':12s} {'T* [s]':>10s} {'T*-T0 [s]':>9s} "
        f"{'sep-Rp [m]':>10s} {'N':>4s} {'starts':>6s} {'conv':>4s} {'best':>8s} {'wall [s]':>8s}"
    )
    print(head)
    print("-" * len(head))
    runs = [(name, "auto") for name in SCENARIOS]
    if args.numerical:
        runs += [("paper-static-single", "numerical"), ("paper-static-multi", "numerical")]
    for name, method in runs:
        s = load_scenario(name)
        straight = float(np.hypot(*(s.goal - s.position))) / s.speed
        t0 = time.perf_counter()
        r = solve_optimal(s, method=method, settings=settings, cache=False)
        wall = time.perf_counter() - t0
        if r.optimal_time_s is None:
            print(f"{name:22s} {r.method:12s} no solution: {r.message}")
            continue
        sep = r.min_separation_m - s.safety_radius if r.min_separation_m is not None else math.nan
        n = str(r.nodes) if r.nodes is not None else "-"
        print(
            f"{name:22s} {r.method:12s} {r.optimal_time_s:10.4f} "
            f"{r.optimal_time_s - straight:9.4f} {sep:10.4f} {n:>4s} {r.starts_tried:6d} "
            f"{r.starts_converged:4d} {r.best_start!s:>8s} {wall:8.2f}"
        )


if __name__ == "__main__":
    main()
