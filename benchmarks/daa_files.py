"""A guidance law on DAIDALUS's own encounter files, flown as uavoid runs them.

Each ``.daa`` / ``.xyz`` file of ``../shared/daidalus/Scenarios`` (DAIDALUS
v2.0.4's scenarios) becomes a scenario by :func:`uavoid.io.daa_scenario.load_daa`
(Rp = DTHR = 0.66 nmi, C = 3 deg/s, the goal 180 s past the ownship's last
record) and is flown by ``--law`` (near-optimal) three ways: as ``uavoid run
FILE.daa`` flies it (traffic that a straight line fits to 1 m RMS, or within
the position noise the file states, flies that line, other traffic a smoothed
track), and with every aircraft a track (``straight_tol=None,
noise_significance=None``): smoothed (to the noise the file states, where it
states one; else by cross-validation), smoothed by cross-validation whatever the
file states (``stated_noise=False``), and interpolated. For each it prints whether
the ownship arrives, its arrival time, the least separation in Rp, the sign
changes of u, the time in DO-365 horizontal well-clear violation (DTHR = Rp,
TTHR 35 s; :func:`uavoid.sim.well_clear.horizontal_wcv_time`), the highest
DAIDALUS alert level the flight raises (DO_365B's alerting logic, horizontal, every 1 s;
:func:`uavoid.sim.well_clear.horizontal_alert_levels`), the traffic's
models and the largest lateral acceleration of
their replayed tracks (noise, for every one of these files: their traffic flies
straight). Nothing is asserted or tuned.

    .venv/bin/python benchmarks/daa_files.py [--law near-optimal] [--dir DIR]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from uavoid import __version__  # noqa: E402
from uavoid.io.daa import is_daa_file  # noqa: E402
from uavoid.io.daa_scenario import load_daa  # noqa: E402
from uavoid.sim import simulate  # noqa: E402
from uavoid.sim.well_clear import horizontal_alert_levels, horizontal_wcv_time  # noqa: E402

DEFAULT_DIR = Path(__file__).resolve().parents[2] / "shared" / "daidalus" / "Scenarios"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--law", default="near-optimal", help="guidance law (near-optimal)")
    parser.add_argument("--dir", type=Path, default=DEFAULT_DIR, help="the files' directory")
    args = parser.parse_args(argv)
    files = sorted(p for p in args.dir.glob("*") if is_daa_file(p))
    if not files:
        parser.error(f"no .daa or .xyz file in {args.dir}")
    print(f"uavoid {__version__}: {args.law} on the DAIDALUS files of {args.dir}")
    ways = {
        "default": {},
        "smoothed": {"straight_tol": None, "noise_significance": None},
        "cross-valid.": {"straight_tol": None, "noise_significance": None, "stated_noise": False},
        "interpolated": {"straight_tol": None, "noise_significance": None, "smoothing": False},
    }
    print(f"  {'file':<16} {'traffic':<12} {'arrived':>7} {'time [s]':>9} "
          f"{'least sep':>10} {'sign ch.':>8} {'WCV [s]':>8} {'alert':>5}  {'models':<8} "
          f"{'max |a| [m/s^2]':>16}")  # fmt: skip
    for path in files:
        for way, parameters in ways.items():
            s = load_daa(path, **parameters)
            t = np.arange(0.0, s.max_time, 0.5)[:, None]
            acc = max(float(np.abs(i.motion.lateral_acceleration(t)).max()) for i in s.intruders)
            models = ",".join(i.motion.name for i in s.intruders)
            res = simulate(s, args.law, record=True)
            wcv, _ = horizontal_wcv_time(res[0], s)
            _, levels = horizontal_alert_levels(res[0], s)
            print(
                f"  {path.name:<16} {way:<12} "
                f"{'yes' if res.arrived[0] else 'NO':>7} {res.arrival_time_s[0]:>9.2f} "
                f"{res.min_separation_ratio[0]:>8.4f}Rp {res.turn_rate_sign_changes[0]:>8d} "
                f"{wcv:>8.1f} {int(levels.max(initial=0)):>5d}  {models:<8} {acc:>16.2g}"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
