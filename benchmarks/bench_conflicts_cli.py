"""Wall time of ``uavoid conflicts H1.daa`` (230 steps), in-process and as a subprocess.

Also ``H1_SUM.daa`` (203 steps) in-process under ``DO_365B_SUM.conf`` and
``DO_365B_no_SUM.conf``: the sensor-uncertainty volumes are computed record by
record (uavoid.conflict.sum), the plain ones vectorised; and ``H1.daa`` under
``CD3D.conf`` (a cylinder) and ``TCAS3D.conf`` (TCAS II's tables, one pass per
sensitivity level, vectorised).

Run: ``.venv/bin/python benchmarks/bench_conflicts_cli.py``. Needs ../shared/daidalus
beside the repository.
"""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys
import time
from pathlib import Path

from uavoid.cli import main as uavoid_main

DAIDALUS = Path(__file__).resolve().parents[2] / "shared" / "daidalus"
H1 = DAIDALUS / "Scenarios" / "H1.daa"
H1_SUM = DAIDALUS / "Scenarios" / "H1_SUM.daa"


def _best(call, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    argv = ["conflicts", str(H1)]

    def in_process(args: list[str] = argv) -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            status = uavoid_main(args)
        if status != 0:
            raise SystemExit(f"uavoid conflicts failed with status {status}")

    def as_subprocess() -> None:
        subprocess.run(
            [sys.executable, "-m", "uavoid", *argv], check=True, stdout=subprocess.DEVNULL
        )

    def import_only() -> None:
        subprocess.run([sys.executable, "-c", "import numpy, uavoid.cli"], check=True)

    in_process()  # warm up imports and caches
    print(f"uavoid conflicts {H1.name}")
    print(f"  in-process   {_best(in_process, 20) * 1e3:8.1f} ms (best of 20)")
    print(f"  subprocess   {_best(as_subprocess, 5) * 1e3:8.1f} ms (best of 5)")
    print(f"  of which python + import numpy {_best(import_only, 5) * 1e3:8.1f} ms")
    runs = [(H1_SUM, "DO_365B_SUM"), (H1_SUM, "DO_365B_no_SUM"), (H1, "CD3D"), (H1, "TCAS3D")]
    for file, conf in runs:
        args = [
            "conflicts",
            str(file),
            "--config",
            str(DAIDALUS / "Configurations" / f"{conf}.conf"),
        ]
        in_process(args)
        best = _best(lambda args=args: in_process(args), 10)
        print(f"uavoid conflicts {file.name} --config {conf}.conf")
        print(f"  in-process   {best * 1e3:8.1f} ms (best of 10)")


if __name__ == "__main__":
    main()
