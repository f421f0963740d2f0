"""The DAIDALUS alerts that guidance laws' flights raise, over the random suite.

Each law flies the random suite (``--n`` encounters of ``--seed``, recorded);
each flight is written as DAIDALUS records every second and read back
(:func:`uavoid.io.daa_scenario.flown_states`, :func:`uavoid.io.daa.format_xyz`,
co-altitude, as ``uavoid run --xyz`` writes it), and judged under a DAIDALUS
configuration (``--config``, default DAIDALUS's ``DO_365B_no_SUM``) as
``uavoid conflicts --summary`` judges a file. For each law it prints, over the
encounters' (ownship, intruder) pairs: how many raised each highest alert
level, how many entered alerter 1's corrective volume (DO-365's loss of well
clear: DTHR 0.66 nmi, TTHR 35 s; the suite's Rp is 6000 ft), and of those, how
many were alerted correctively before, late, or not at all, with the median
lead time. Nothing is asserted or tuned.

    .venv/bin/python benchmarks/daa_alerts_of_laws.py [--n 100] [--seed 1]
        [--laws paper,near-optimal,mvp,daa-bands] [--config CONF]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from uavoid import __version__  # noqa: E402
from uavoid.cli.conflicts import encounter_metrics, encounter_summaries  # noqa: E402
from uavoid.conflict.do365 import DO_365B_NO_SUM  # noqa: E402
from uavoid.conflict.summary import alerting_totals  # noqa: E402
from uavoid.io.daa import format_xyz, parse_daa  # noqa: E402
from uavoid.io.daa_config import read_daidalus_config  # noqa: E402
from uavoid.io.daa_scenario import flown_states  # noqa: E402
from uavoid.sim import simulate  # noqa: E402
from uavoid.suite import random_suite  # noqa: E402


def _judge(result, scenario, config) -> dict[str, np.ndarray]:
    enc = parse_daa(format_xyz(*flown_states(result, scenario)), source=scenario.name)
    return encounter_summaries(encounter_metrics(enc, config))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--laws", default="paper,near-optimal,mvp,daa-bands")
    parser.add_argument("--config", help="a DAIDALUS .conf (default DO_365B_no_SUM)")
    args = parser.parse_args()
    config = DO_365B_NO_SUM if args.config is None else read_daidalus_config(args.config)
    suite = random_suite(args.n, seed=args.seed)
    print(f"uavoid {__version__}: the random suite (seed {args.seed}, {args.n} encounters) "
          f"judged under {config.name}")  # fmt: skip
    header = (
        f"{'law':<13} {'pairs':>5} {'highest level 0/1/2/3...':>26} {'in violation':>12} "
        f"{'before':>6} {'late':>4} {'missed':>6} {'lead median':>11} {'time':>7}"
    )
    print(header)
    for law in args.laws.split(","):
        start = time.perf_counter()
        batch = simulate(suite, law)
        summaries = [_judge(batch[k], s, config) for k, s in enumerate(suite)]
        highest = np.concatenate([s["highest_level"] for s in summaries])
        t = alerting_totals(summaries)
        counts = "/".join(str(int(np.sum(highest == x))) for x in range(config.max_levels + 1))
        median = f"{t['lead_median']:.0f} s" if t["before"] else "-"
        print(
            f"{law:<13} {t['pairs']:>5} {counts:>26} {t['in_violation']:>12} "
            f"{t['before']:>6} {t['late']:>4} {t['missed']:>6} {median:>11} "
            f"{time.perf_counter() - start:>6.0f}s"
        )


if __name__ == "__main__":
    main()
