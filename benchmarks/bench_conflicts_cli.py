"""Wall time of ``uavoid conflicts H1.daa`` (230 steps), in-process and as a subprocess.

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

H1 = Path(__file__).resolve().parents[2] / "shared" / "daidalus" / "Scenarios" / "H1.daa"


def _best(call, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    argv = ["conflicts", str(H1)]

    def in_process() -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            status = uavoid_main(argv)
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


if __name__ == "__main__":
    main()
