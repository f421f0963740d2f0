"""Issue 5's targets, measured: each figure printed beside its target with PASS or MISS.

On the six paper scenarios and a random suite (200 encounters, seed 1, by
default), for the laws ``near-optimal`` and ``paper``:

(a) losses of separation among the solvable encounters (a run whose minimum
    separation is below Rp - 1 ft; "solvable": the optimum found a verified
    safe path);
(b) time over the minimum-time optimum: median and worst over the encounters
    with static and straight intruders only, median over those with a turning
    or cosine-turn intruder (a solvable encounter whose run did not arrive
    makes the worst infinite);
(c) sign changes of u per encounter: median and max (and, with no target, the
    median and largest total variation of u, which shows a ripple of u that
    never changes sign);
(d) decision time: the median time of one guidance decision for a single
    encounter with 1 intruder (paper-crossing) and with 10 (a 10-intruder
    random encounter), and the law's throughput in encounter-steps per second
    over a batch of 10,000 one-intruder random encounters (``record=False``;
    the first ``--batch-steps`` steps, which keeps the run short; 0 flies
    every encounter to its end, its goal or the scenario's time limit). For
    ``near-optimal`` it also prints, to show where that time goes, the rate of
    the same batch without the rollouts of a reversal and with every intruder
    put far away (every step then the compiled clear step); neither is the law
    as flown.

It prints, it never asserts and nothing in it is tuned to pass: the targets are
the constants in :data:`TARGETS`. The optimum of each encounter is solved one
by one and cached on disk by :mod:`uavoid.optimal` (``$UAVOID_CACHE_DIR`` or
``~/.cache/uavoid/optimal``), so an interrupted run resumes where it stopped;
progress goes to stderr. Threads of the numeric libraries are pinned to 1.
``--jobs N`` flies the campaigns (a) to (c) and solves their optima on N worker
processes (the same figures, to the bit, sooner); (d) is always timed in this
process, on one thread, with nothing else of the script running.

    .venv/bin/python benchmarks/issue5_targets.py [--n 200] [--seed 1] [--no-optimal]
        [--jobs 1] [--batch-n 10000] [--batch-steps 50]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import math  # noqa: E402
import operator  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from dataclasses import replace  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from uavoid import __version__  # noqa: E402
from uavoid.campaign import CampaignEvent, CampaignResult, run_campaign  # noqa: E402
from uavoid.guidance import make_law  # noqa: E402
from uavoid.io.scenario_file import load_scenario  # noqa: E402
from uavoid.motion import Static  # noqa: E402
from uavoid.scenarios import PAPER_SCENARIOS  # noqa: E402
from uavoid.sim import simulate  # noqa: E402
from uavoid.suite import SuiteParams, random_suite  # noqa: E402

LAWS = ("near-optimal", "paper")

# name: (comparison, target, unit). The targets of issue 5, in one place, as the issue
# states them (at most 4 sign changes per encounter: the max).
TARGETS: dict[str, tuple[str, float, str]] = {
    "los": ("<=", 0, ""),
    "static_straight_median_pct": ("<=", 0.1, "%"),
    "static_straight_worst_pct": ("<=", 1.0, "%"),
    "turning_median_pct": ("<=", 0.5, "%"),
    "sign_changes_median": ("<=", 4, ""),
    "sign_changes_max": ("<=", 4, ""),
    "decision_1_intruder_us": ("<=", 50.0, " us"),
    "decision_10_intruders_us": ("<=", 200.0, " us"),
    "batch_encounter_steps_per_s": (">=", 1e6, "/s"),
}

_OPS: dict[str, Callable[[float, float], bool]] = {"<=": operator.le, ">=": operator.ge}


def _say(message: str) -> None:
    sys.stderr.write(f"issue5: {message}\n")
    sys.stderr.flush()


class _Progress:
    """Progress lines on stderr, with an estimate of the time left for the optima.

    The estimate is the mean time of the solves so far that were not read from
    the cache, times the encounters left (an upper bound when some are cached).
    """

    def __init__(self, label: str) -> None:
        self.label = label
        self.t_unit = time.perf_counter()
        self.solved = 0
        self.solve_s = 0.0

    def __call__(self, event: CampaignEvent) -> None:
        now = time.perf_counter()
        if not event.message:
            self.t_unit = now
            if event.stage == "simulate":
                _say(f"{self.label}: simulating {event.label} ...")
            return
        left = ""
        if event.stage == "optimal":
            if "(cached)" not in event.message:
                self.solved += 1
                self.solve_s += now - self.t_unit
            if self.solved and event.done < event.total:
                mean = self.solve_s / self.solved
                left = f", at most about {mean * (event.total - event.done) / 60:.0f} min left"
        _say(
            f"{self.label}: {event.stage} {event.done}/{event.total} {event.label}: "
            f"{event.message}{left}"
        )


def _verdict(name: str, value: float | None) -> str:
    op, target, unit = TARGETS[name]
    if value is None:
        return f"{op} {target:g}{unit}".ljust(16) + "n/a"
    return f"{op} {target:g}{unit}".ljust(16) + ("PASS" if _OPS[op](value, target) else "MISS")


def _fmt(value: float | None, spec: str, unit: str = "") -> str:
    if value is None:
        return "-"
    if math.isinf(value):
        return "inf (a solvable run did not arrive)"
    return f"{format(value, spec)}{unit}"


def _row(label: str, shown: str, name: str, value: float | None) -> None:
    print(f"    {label:<44} {shown:<38} {_verdict(name, value)}")


def _report_campaign(title: str, res: CampaignResult) -> None:
    print(f"\n  {title}: {res.n_encounters} encounters", end="")
    if res.optimal:
        print(f", {int(res.solvable[: res.n_encounters].sum())} solvable")
    else:
        print(" (no optimum: --no-optimal)")
    summary = res.summary()
    for law in res.laws:
        s = summary[law]
        print(f"   law {law}: arrived {s['arrived']}/{s['encounters']}")
        los = s["loss_of_separation"]
        _row(f"(a) losses of separation among {los['among']}", f"{los['count']}/{los['of']}",
             "los", los["count"])  # fmt: skip
        if res.optimal:
            split = s["time_over_optimal_pct"]
            for group, stat, name in (
                ("static_straight", "median", "static_straight_median_pct"),
                ("static_straight", "worst", "static_straight_worst_pct"),
                ("turning", "median", "turning_median_pct"),
            ):
                g = split[group]
                value = g[stat]
                if stat == "worst" and g["arrived"] < g["solvable"]:
                    value = math.inf
                label = f"(b) over optimum, {group.replace('_', '/')} {stat}"
                shown = f"{_fmt(value, '.2f', ' %')} (n={g['solvable']})"
                _row(label, shown, name, value)
        sc = s["sign_changes"]
        _row("(c) sign changes of u, median", _fmt(sc["median"], ".0f"), "sign_changes_median",
             sc["median"])  # fmt: skip
        _row("(c) sign changes of u, max", _fmt(sc["max"], ".0f"), "sign_changes_max", sc["max"])
        # (no target: u's total variation shows the ripple that the sign count does not)
        tv = np.degrees(res.turn_rate_total_variation[res.rows_of(law)])
        print(f"    {'    total variation of u, median / max':<44} "
              f"{np.median(tv):.0f} / {np.max(tv):,.0f} deg/s (no target)")  # fmt: skip


def _ten_intruders(seed: int) -> Any:
    params = SuiteParams(min_intruders=10, max_intruders=10)
    return random_suite(1, seed=seed, params=params)[0]


def _law_rate(res: Any) -> float:
    # the law's encounter-steps per second of its own time (the simulator's left out)
    return float(res.step_active.sum()) / (float(res.step_law_time_ns.sum()) * 1e-9)


def _decision_times(laws: tuple[str, ...], seed: int, batch_n: int, batch_steps: int) -> None:
    one = load_scenario("paper-crossing")
    ten = _ten_intruders(seed)
    _say(f"building {batch_n:,} one-intruder encounters ...")
    batch = random_suite(batch_n, seed=seed, params=SuiteParams(max_intruders=1))
    # (s: the batch's first batch_steps steps; None, its whole flights)
    span = batch_steps * batch[0].dt if batch_steps else None
    batch_what = f"the first {batch_steps} steps" if batch_steps else "whole flights"
    print(f"\n  (d) decision time (one thread; batch: {batch_what})")
    for law in laws:
        print(f"   law {law}:")
        for label, sc, name in (
            ("1 encounter, 1 intruder (paper-crossing)", one, "decision_1_intruder_us"),
            ("1 encounter, 10 intruders (random)", ten, "decision_10_intruders_us"),
        ):
            _say(f"{law}: {label} ...")
            res = simulate(sc, law, record=False)
            value = res.decision_time_step_median_us
            _row(label, f"{value:.1f} us per step (median)", name, value)
            per_step = res.step_law_time_ns[res.step_active > 0] * 1e-3
            p90, top = np.percentile(per_step, 90), per_step.max()
            print(f"    {'':<44} (90th percentile {p90:,.1f} us, max {top:,.1f} us)")
        _say(f"{law}: batch of {batch_n:,} encounters, {batch_what} ...")
        law_obj = make_law(law)
        t0 = time.perf_counter()
        res = simulate(batch, law_obj, record=False, max_time=span)
        wall = time.perf_counter() - t0
        steps = float(res.step_active.sum())
        law_s = float(res.step_law_time_ns.sum()) * 1e-9
        law_rate = _law_rate(res)
        _row(f"batch of {batch_n:,}: the law's encounter-steps/s", f"{law_rate:,.0f}/s",
             "batch_encounter_steps_per_s", law_rate)  # fmt: skip
        print(f"    {'':<44} (with the simulator: {steps / wall:,.0f}/s)")
        plans = getattr(law_obj, "full_plans", None)
        if plans:  # where the law's time goes (near-optimal counts its full plans)
            plan_s = float(getattr(law_obj, "full_plan_time_s", 0.0))
            rest = steps - plans
            print(f"    {'':<44} (full plans: {plans:,} of {steps:,.0f} encounter-steps, "
                  f"{100 * plans / steps:.0f} %, {1e6 * plan_s / plans:.1f} us each; "
                  f"the rest {1e6 * (law_s - plan_s) / max(rest, 1):.1f} us each)")  # fmt: skip
        flights = getattr(law_obj, "rollouts", 0)
        if flights:  # (the law-steps its rollouts flew, for each encounter-step counted)
            flown = int(getattr(law_obj, "rollout_steps", 0))
            print(f"    {'':<44} (rollouts: {flights:,} flights of the law, {flown:,} "
                  f"law-steps, {flown / steps:.2f} for each encounter-step)")  # fmt: skip
        if law == "near-optimal":  # (how much of it the rollouts of a reversal take)
            _say(f"{law}: the same batch without the rollouts of a reversal ...")
            off = simulate(batch, make_law(law, rollout_dt_s=0.0), record=False, max_time=span)
            rate_off = _law_rate(off)
            print(f"    {'':<44} (the same law with rollout_dt_s=0, not the law flown: "
                  f"{rate_off:,.0f}/s)")  # fmt: skip
            # (and the cheapest step it has: the same encounters with every intruder put
            # far away, so every step is clear and no plan is made)
            _say(f"{law}: the same batch, every intruder far away ...")
            away = Static([[1e7, 1e7]])
            far = [
                replace(sc, intruders=tuple(replace(i, motion=away) for i in sc.intruders))
                for sc in batch
            ]
            clear = simulate(far, make_law(law), record=False, max_time=span)
            print(f"    {'':<44} (its clear step alone, every intruder put 1e4 km away: "
                  f"{_law_rate(clear):,.0f}/s)")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200, help="random encounters (default 200)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the suite (default 1)")
    parser.add_argument("--no-optimal", action="store_true", help="skip the optimum (quick)")
    parser.add_argument("--laws", default=",".join(LAWS), help="default near-optimal,paper")
    parser.add_argument("--batch-n", type=int, default=10_000, help="batch size for (d)")
    parser.add_argument(
        "--batch-steps", type=int, default=50, help="batch steps for (d); 0: whole flights"
    )
    parser.add_argument("--jobs", type=int, default=1, help="worker processes for (a)-(c)")
    args = parser.parse_args(argv)
    if args.n < 1 or args.batch_n < 1 or args.batch_steps < 0 or args.jobs < 0:
        parser.error("--n and --batch-n must be at least 1, --batch-steps and --jobs at least 0")
    laws = tuple(x.strip() for x in args.laws.split(","))
    optimal = not args.no_optimal

    print(f"issue 5 targets, measured (uavoid {__version__}; laws {', '.join(laws)}; optimum "
          f"{'solved, cached on disk' if optimal else 'skipped'})")  # fmt: skip
    t0 = time.perf_counter()
    paper = [load_scenario(i) for i in PAPER_SCENARIOS]
    res = run_campaign(paper, laws, optimal=optimal, progress=_Progress("paper"), jobs=args.jobs)
    _report_campaign("paper scenarios", res)
    suite = random_suite(args.n, seed=args.seed)
    res = run_campaign(
        suite,
        laws,
        optimal=optimal,
        progress=_Progress(f"random n={args.n} seed={args.seed}"),
        jobs=args.jobs,
    )
    _report_campaign(f"random suite (seed {args.seed})", res)
    if res.optimal:
        unsolved = [n for n in res.optimal_notes if n]
        print(f"    ({len(unsolved)} encounter(s) without a verified optimum)")
    _decision_times(laws, args.seed, args.batch_n, args.batch_steps)
    print(f"\n  total wall time {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
