"""The near-optimal law on recorded tracks: a random suite flown as modelled and replayed.

Each encounter of a random suite (200, seed 1, by default) is flown twice:
with its intruders' motion models, and replayed by :func:`uavoid.suite.replayed`:
every intruder replaced by the :class:`~uavoid.motion.Track` of its own
positions sampled every ``--every`` seconds (2 s by default), optionally with
Gaussian position noise of ``--noise`` metres per coordinate (seeded). That is
how a recorded surveillance track of the same flight reaches the law: as a
cubic spline whose lateral acceleration ripples between the samples.

For each flight it prints: how many arrive, the losses of separation (least
separation below Rp - 1 ft), the least separation, the sign changes of u
(median, max, how many encounters above 4) and, for the replay, the change of
arrival time against the modelled flight (median and largest). Nothing is
asserted or tuned; the run takes a few minutes on one core (the law is
compiled where numba is installed). Threads of the numeric libraries are
pinned to 1.

    .venv/bin/python benchmarks/track_replay.py [--n 200] [--seed 1] [--every 2] [--noise 0]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from uavoid import __version__  # noqa: E402
from uavoid.sim import BatchResult, simulate  # noqa: E402
from uavoid.suite import random_suite, replayed  # noqa: E402
from uavoid.units import FT  # noqa: E402


def _row(label: str, res: BatchResult, rp: np.ndarray, arrival: np.ndarray | None) -> None:
    sep = res.min_separation_m
    sc = res.turn_rate_sign_changes
    los = int(np.sum(sep < rp - 1 * FT))
    line = (
        f"  {label:<10} arrived {int(res.arrived.sum())}/{res.arrived.size}  LoS {los}  "
        f"least sep {float(np.min(sep / rp)):.4f} Rp  sign changes median "
        f"{float(np.median(sc)):.0f} max {int(sc.max())} (above 4: {int(np.sum(sc > 4))})"
    )
    if arrival is not None:
        shift = np.abs(res.arrival_time_s - arrival)
        shift = shift[np.isfinite(shift)]
        if shift.size:
            line += f"  arrival shift median {np.median(shift):.2f} s, max {shift.max():.1f} s"
    print(line)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200, help="random encounters (default 200)")
    parser.add_argument("--seed", type=int, default=1, help="suite seed (default 1)")
    parser.add_argument("--every", type=float, default=2.0, help="sample spacing, s (2)")
    parser.add_argument("--noise", type=float, default=0.0, help="position noise, m (0)")
    parser.add_argument("--law", default="near-optimal", help="guidance law (near-optimal)")
    args = parser.parse_args(argv)
    if args.n < 1 or not args.every > 0.0 or not args.noise >= 0.0:
        parser.error("--n must be at least 1, --every positive and --noise at least 0")
    suite = random_suite(args.n, seed=args.seed)
    rng = np.random.default_rng(args.seed)
    replays = [replayed(s, args.every, noise_m=args.noise, rng=rng) for s in suite]
    rp = np.array([s.safety_radius for s in suite])
    print(
        f"uavoid {__version__}: {args.law} on random suite seed {args.seed} (n = {args.n}), "
        f"intruders replayed from tracks every {args.every:g} s, noise {args.noise:g} m"
    )
    t0 = time.perf_counter()
    modelled = simulate(suite, args.law, record=False)
    _row("modelled", modelled, rp, None)
    _row("replayed", simulate(replays, args.law, record=False), rp, modelled.arrival_time_s)
    print(f"  ({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
