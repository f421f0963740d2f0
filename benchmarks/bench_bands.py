"""Time of DAIDALUS's direction bands (``uavoid bands``) along ``H1.daa``, record by record.

For each configuration: the whole file (230 records) through
:func:`uavoid.cli.bands.encounter_bands`, and each record's time alone, median
and slowest, apart for the records whose recovery bands are computed (a
bisection of the recovery time, the cylinder shrunk while no track recovers).
Configurations: DAIDALUS's ``DO_365B_no_SUM`` (kinematic, 3 deg/s, 361 tracks),
the same with instantaneous bands (turn rate 0), and ``CD3D.conf`` (a
cylinder, instantaneous).

Run: ``.venv/bin/python benchmarks/bench_bands.py``. Needs ../shared/daidalus
beside the repository.
"""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from uavoid.cli.bands import encounter_bands
from uavoid.conflict.do365 import DO_365B_NO_SUM
from uavoid.io.daa import read_daa
from uavoid.io.daa_config import read_daidalus_config

DAIDALUS = Path(__file__).resolve().parents[2] / "shared" / "daidalus"
H1 = DAIDALUS / "Scenarios" / "H1.daa"


def main() -> None:
    enc = read_daa(H1)
    instantaneous = replace(DO_365B_NO_SUM, bands=replace(DO_365B_NO_SUM.bands, turn_rate=0.0))
    instantaneous = replace(instantaneous, name="DO_365B_no_SUM, turn rate 0")
    configs = [
        DO_365B_NO_SUM,
        instantaneous,
        read_daidalus_config(DAIDALUS / "Configurations" / "CD3D.conf"),
    ]
    print(f"direction bands of {H1.name} ({enc.n_steps} records, one intruder)")
    for config in configs:
        encounter_bands(enc, config)  # (warm up)
        start = time.perf_counter()
        results = encounter_bands(enc, config)
        whole = time.perf_counter() - start
        plain, recovery = [], []
        for t, bands in results:
            best = math.inf
            for _ in range(3):
                start = time.perf_counter()
                encounter_bands(enc, config, at=t)
                best = min(best, time.perf_counter() - start)
            (plain if math.isnan(bands.recovery_time) else recovery).append(best)
        print(f"  {config.name}: whole file {whole * 1e3:.0f} ms")
        median = statistics.median(plain) * 1e3
        print(
            f"    records without recovery: {len(plain)}, median {median:.2f} ms, "
            f"slowest {max(plain) * 1e3:.2f} ms"
        )
        if recovery:
            print(
                f"    records with recovery bands: {len(recovery)}, median "
                f"{statistics.median(recovery) * 1e3:.2f} ms, slowest {max(recovery) * 1e3:.2f} ms"
            )
        first = {
            name: next((t for t, b in results if np.any(b.region == code)), None)
            for code, name in ((2, "MID"), (3, "NEAR"), (4, "RECOVERY"))
        }
        print("    first record with " + ", ".join(f"{k} {v}" for k, v in first.items()))


if __name__ == "__main__":
    main()
