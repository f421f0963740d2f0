"""The minimum-time optimum of every encounter of a random suite (and the paper scenarios).

Solves each encounter of ``uavoid.suite.random_suite(n, seed=seed)`` through
:func:`uavoid.optimal.solve_optimal` with the default settings, so the disk cache
is the one ``run_campaign(..., optimal=True)`` and ``benchmarks/issue5_targets.py``
read; a rerun (or a restart after an interruption) reads the solved ones back.
Pinned to one thread. One line per encounter: id, intruder kinds, verified,
optimal time, solve time (of the original solve when cached), best start, cached.
Then a summary: how many verified, median and worst solve time of the solves
done now and of all.

``--old-settings-check`` also prints, for every encounter with a cache entry
under the previous default settings (formulation "1", single-stage multi-start on
the full mesh), the old and new optimum, their relative difference and both
solve times.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/optimal_suite.py
[--n 200] [--seed 1] [--paper] [--old-settings-check] [--only 0,5,9]``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before numpy / casadi load their threads

import argparse
import statistics
import time
from typing import Any

from uavoid.io.scenario_file import load_scenario
from uavoid.optimal.api import OptimalResult, cached_optimal, solve_optimal
from uavoid.suite import random_suite

PAPER = (
    "paper-static-single",
    "paper-static-multi",
    "paper-head-on",
    "paper-crossing",
    "paper-turning",
    "paper-cosine",
)

OLD_SETTINGS: dict[str, Any] = {
    "nodes": None,
    "node_spacing_s": 1.0,
    "min_nodes": 40,
    "max_nodes": 400,
    "subpoints": 4,
    "separation_margin_m": 0.05,
    "separation_tolerance_m": 0.1,
    "goal_tolerance_m": 0.01,
    "verify_dt_s": 0.01,
    "sample_dt_s": 0.25,
    "max_starts": 16,
    "lateral_offsets": [1.25, 2.0, 3.0],
    "max_iter": 1500,
    "tol": 1e-9,
    "refine_rounds": 2,
}
"""The default settings of formulation "1" (``NumericalSettings().as_dict()`` then)."""

OLD_FORMULATION = "1"


def kinds(scenario: Any) -> str:
    """The intruders' motion kinds, e.g. "static+cosine-turn"."""
    names = []
    for intr in scenario.intruders:
        name = type(intr.motion).__name__
        names.append({"CosineTurn": "cosine", "Straight": "straight"}.get(name, name.lower()))
    return "+".join(names) or "-"


def line(name: str, kind: str, r: OptimalResult) -> str:
    t = f"{r.optimal_time_s:10.4f}" if r.optimal_time_s is not None else f"{'-':>10s}"
    return (
        f"{name:22s} {kind:26s} {'yes' if r.verified else 'NO':>3s} {t} "
        f"{r.solve_time_s:8.1f} {r.best_start or '-':>10s} {'cached' if r.from_cache else 'solved'}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200, help="encounters (default 200)")
    parser.add_argument("--seed", type=int, default=1, help="suite seed (default 1)")
    parser.add_argument("--paper", action="store_true", help="the six paper scenarios first")
    parser.add_argument(
        "--old-settings-check",
        action="store_true",
        help="compare with entries cached under the old default settings",
    )
    parser.add_argument("--only", default="", help="comma list of suite indices to solve")
    args = parser.parse_args()
    scenarios = [load_scenario(name) for name in PAPER] if args.paper else []
    suite = random_suite(args.n, seed=args.seed)
    if args.only:
        suite = [suite[int(k)] for k in args.only.split(",")]
    scenarios += suite
    head = (
        f"{'encounter':22s} {'intruders':26s} {'ok':>3s} {'T* [s]':>10s} {'solve [s]':>8s} "
        f"{'best':>10s} cache"
    )
    print(head, flush=True)
    print("-" * len(head), flush=True)
    results: list[tuple[Any, OptimalResult, float]] = []
    for s in scenarios:
        t0 = time.perf_counter()
        r = solve_optimal(s)
        wall = time.perf_counter() - t0
        results.append((s, r, wall))
        print(line(s.name, kinds(s), r), flush=True)
    verified = sum(r.verified for _, r, _ in results)
    fresh = [r.solve_time_s for _, r, _ in results if not r.from_cache]
    every = [r.solve_time_s for _, r, _ in results]
    print(f"\n{verified}/{len(results)} verified")
    for label, times in (("solved now", fresh), ("all (cached: original solve)", every)):
        if times:
            med = statistics.median(times)
            print(
                f"solve time, {label}: {len(times)} solves, median {med:.1f} s, "
                f"worst {max(times):.1f} s, total {sum(times):.0f} s"
            )
    if args.old_settings_check:
        print("\nold default settings (formulation 1) vs new:")
        print(
            f"{'encounter':22s} {'T* old [s]':>11s} {'T* new [s]':>11s} {'rel diff':>10s} "
            f"{'old solve':>9s} {'new solve':>9s}"
        )
        worst = 0.0
        for s, r, _ in results:
            old = cached_optimal(s, settings=OLD_SETTINGS, formulation=OLD_FORMULATION)
            if old is None:
                continue
            if old.optimal_time_s is None or r.optimal_time_s is None:
                print(f"{s.name:22s} old verified {old.verified}, new verified {r.verified}")
                continue
            rel = r.optimal_time_s / old.optimal_time_s - 1.0
            worst = max(worst, rel)
            print(
                f"{s.name:22s} {old.optimal_time_s:11.4f} {r.optimal_time_s:11.4f} "
                f"{rel:10.2e} {old.solve_time_s:9.1f} {r.solve_time_s:9.1f}"
            )
        print(f"largest (new - old) / old: {worst:.2e} (negative: the new one is faster)")


if __name__ == "__main__":
    main()
