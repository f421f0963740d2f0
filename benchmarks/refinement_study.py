"""Refinement study of the numerical minimum-time optimum against the number of intervals N.

For paper-static-single (against the exact closed-form optimum) and paper-head-on
(against the finest N), prints the optimal time, its gap, the constraint points per
interval M, the minimum separation minus Rp and the wall time of the solve, for
N = 50, 100, 200, 400, 800. Each solve uses the first three generated starts
(straight, left and right at 1.25 Rp) to keep the study short; the default
solve tries more. Needs the optimal extra (CasADi).
Run: ``.venv/bin/python benchmarks/refinement_study.py [N ...]``.
"""

from __future__ import annotations

import sys
import time

from uavoid.io.scenario_file import load_scenario
from uavoid.optimal import NumericalSettings, exact_static_optimum, solve_numerical
from uavoid.optimal.numerical import resolve_subpoints

NODES = (50, 100, 200, 400, 800)


def main(nodes: tuple[int, ...] = NODES) -> None:
    for name in ("paper-static-single", "paper-head-on"):
        s = load_scenario(name)
        reference = None
        ref_label = "finest N"
        if name == "paper-static-single":
            c = s.intruders[0].motion.position0[0]  # type: ignore[attr-defined]
            exact = exact_static_optimum(
                s.position, s.heading, s.speed, s.max_turn_rate, s.goal, c, s.safety_radius
            )
            reference, ref_label = exact.time_s, "exact"
        rows = []
        for n in nodes:
            settings = NumericalSettings(nodes=n, max_starts=3)
            t0 = time.perf_counter()
            report = solve_numerical(s, settings)
            wall = time.perf_counter() - t0
            assert report.path is not None and report.verification is not None
            rows.append(
                (
                    n,
                    resolve_subpoints(s, settings, n),
                    report.path.time_s,
                    report.verification.min_separation_m - s.safety_radius,
                    wall,
                )
            )
        if reference is None:
            reference = rows[-1][2]
        print(f"\n{name}: reference {reference:.6f} s ({ref_label})")
        print(
            f"{'N':>5s} {'M':>3s} {'T [s]':>12s} {'gap [s]':>10s} {'gap [%]':>10s} "
            f"{'sep-Rp [m]':>10s} {'wall [s]':>8s}"
        )
        for n, m, t, sep, wall in rows:
            gap = t - reference
            print(
                f"{n:5d} {m:3d} {t:12.6f} {gap:10.6f} {100 * gap / reference:10.6f} "
                f"{sep:10.4f} {wall:8.2f}"
            )


if __name__ == "__main__":
    main(tuple(int(a) for a in sys.argv[1:]) or NODES)
