"""Noisy recorded traffic: smoothed by cross-validation, or to the noise the file states.

A DAIDALUS-style file is written for each case: an ownship flying north at 60
m/s and one aircraft turning right at 0.5, 1 or 2 deg/s (60 m/s), recorded every
second for 90 s with Gaussian noise of 20 m per coordinate, its position
uncertainty stated as 25 m (``s_EW_std``, ``s_NS_std``). Each is flown by
near-optimal as ``uavoid run`` flies it, with the smoothed track's smoothness
chosen by cross-validation (``stated_noise=False``) and to the stated noise (the
default), and the script prints the track's largest lateral acceleration over
its records (the turn's is 0.52, 1.05 or 2.09 m/s^2), the sign changes of u,
the least separation and the seconds in DO-365 horizontal well-clear violation.
Nothing is asserted or tuned.

    .venv/bin/python benchmarks/noisy_tracks.py [--seeds 4]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import math  # noqa: E402

import numpy as np  # noqa: E402

from uavoid import __version__  # noqa: E402
from uavoid.io.daa import parse_daa  # noqa: E402
from uavoid.io.daa_scenario import daa_scenario  # noqa: E402
from uavoid.sim import simulate  # noqa: E402
from uavoid.sim.well_clear import horizontal_wcv_time  # noqa: E402


def _file(turn_deg_s: float, seed: int, noise_m: float = 20.0, stated_m: float = 25.0) -> str:
    rng = np.random.default_rng(seed)
    rows = ["NAME sx sy sz vx vy vz time s_EW_std s_NS_std s_EN_std",
            "[none] [m] [m] [ft] [m/s] [m/s] [fpm] [s] [m] [m] [m]"]  # fmt: skip
    w, v = math.radians(turn_deg_s), 60.0
    for k in range(90):
        t = float(k)
        rows.append(f"Own 0.0 {v * t} 5000 0 {v} 0 {t} 0 0 0")
        psi = math.pi - w * t  # (west at first, turning right)
        x = 6000.0 - v / w * math.sin(psi) + noise_m * rng.standard_normal()
        y = 6000.0 + v / w * (math.cos(psi) + 1.0) + noise_m * rng.standard_normal()
        vel = f"{v * math.cos(psi)} {v * math.sin(psi)}"
        rows.append(f"Traffic {x} {y} 5000 {vel} 0 {t} {stated_m} {stated_m} 0")
    return "\n".join(rows) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=4, help="noise seeds per turn rate (4)")
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error("--seeds must be at least 1")
    print(f"uavoid {__version__}: near-optimal against noisy turning traffic (dt = 0.2 s)")
    print(f"  {'turn':>9} {'seed':>4}   {'smoothed by':<17} {'max |a|':>8} {'sign ch.':>8} "
          f"{'least sep':>10} {'WCV [s]':>8}")  # fmt: skip
    t = np.arange(1.0, 88.0, 0.5)
    for turn in (0.5, 1.0, 2.0):
        for seed in range(args.seeds):
            enc = parse_daa(_file(turn, seed))
            for stated in (False, True):
                s = daa_scenario(enc, goal_after=120.0, stated_noise=stated)
                (intruder,) = s.intruders
                res = simulate(s, "near-optimal", dt=0.2)
                wcv, _ = horizontal_wcv_time(res[0], s)
                acc = float(np.abs(intruder.motion.lateral_acceleration(t)).max())
                print(
                    f"  {turn:>5} d/s {seed:>4}   {intruder.spec.get('smoothed_by', '-'):<17} "
                    f"{acc:>8.2f} {res.turn_rate_sign_changes[0]:>8d} "
                    f"{res.min_separation_ratio[0]:>8.4f}Rp {wcv:>8.1f}"
                )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
