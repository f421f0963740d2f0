"""Exact minimum-time path round one static circle: the paper's case and timings.

Prints the paper's static single-obstacle optimum (V = 337 ft/s, R = 6000 ft,
C = 0.1 rad/s, start (0, 0) heading north, goal (0, 60760 ft), obstacle at
(500 ft, 30380 ft)), the same with a turn rate below V/R, and the wall time per
call for random far and near-circle problems.

Run: .venv/bin/python benchmarks/bench_exact_static.py
"""

from __future__ import annotations

import math
import time

import numpy as np

from uavoid.errors import NoSolutionError
from uavoid.optimal.exact_static import exact_static_optimum
from uavoid.units import FT


def paper(cmax: float) -> None:
    t0 = time.perf_counter()
    p = exact_static_optimum(
        (0.0, 0.0), math.pi / 2, 337 * FT, cmax, (0.0, 60760 * FT), (500 * FT, 30380 * FT),
        6000 * FT,
    )  # fmt: skip
    wall = time.perf_counter() - t0
    print(f"paper static case, C = {cmax} rad/s (V/R = {337 / 6000:.4f}):")
    print(f"  time {p.time_s:.4f} s  length {p.length_m / FT:.1f} ft  side {p.side}")
    print(f"  straight-line bound {60760 / 337:.4f} s   wall {wall * 1e3:.1f} ms")
    for s in p.segments:
        print(f"    {s.kind:4s} u = {s.turn_rate:+.5f} rad/s  {s.duration_s:8.3f} s")


def timing(label: str, near: bool, n: int = 40, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    walls = []
    infeasible = 0
    for _ in range(n):
        big_r, speed = 1000.0, 100.0
        cmax = speed / big_r / rng.choice([0.33, 0.8, 1.25, 2.5])
        a0, ag = rng.uniform(0, 2 * np.pi, 2)
        d0, dg = big_r * (rng.uniform(1.0, 1.3, 2) if near else rng.uniform(1.5, 5.0, 2))
        start = d0 * np.array([np.cos(a0), np.sin(a0)])
        goal = dg * np.array([np.cos(ag), np.sin(ag)])
        heading = a0 + rng.uniform(-1.5, 1.5) if near else rng.uniform(-np.pi, np.pi)
        t0 = time.perf_counter()
        try:
            exact_static_optimum(start, heading, speed, cmax, goal, (0.0, 0.0), big_r)
        except NoSolutionError:  # heading into the circle from too close to turn away
            infeasible += 1
        walls.append(time.perf_counter() - t0)
    w = np.array(walls) * 1e3
    print(
        f"{label}: {n} problems ({infeasible} without a solution), "
        f"median {np.median(w):.0f} ms, max {w.max():.0f} ms per call"
    )


if __name__ == "__main__":
    paper(0.1)
    paper(0.03)
    timing("random, start and goal 1.5-5 R away", near=False)
    timing("random, start and goal within 1.3 R", near=True)
