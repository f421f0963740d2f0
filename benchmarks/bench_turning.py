"""Throughput of conflict prediction against turning intruders, on one core.

Prints intruders per second of

- :func:`uavoid.conflict.exact.exact_conflict` for ``n`` intruders of a
  :class:`~uavoid.motion.Turn` model (the closed-form fast path) over a
  300 s horizon, and through the generic :class:`~uavoid.motion.MotionModel`
  path (the same model wrapped in a ``Composite``);
- :func:`uavoid.conflict.turning.predict_turning` (the paper's method);
- :func:`uavoid.conflict.predict.predict_conflicts` for ``E`` encounters of
  ``M`` intruders, both methods, as a guidance law calls it every step.

Geometry: ownship at the origin flying east at 100 m/s; intruders uniform in a
40 km square, headings uniform, speeds 50-150 m/s, lateral accelerations
0.5-5 m/s^2 either way; Rp = 6000 ft. Best of several repeats, wall clock and
CPU time (the CPU figure is the one to quote on a shared machine).

Run: ``.venv/bin/python benchmarks/bench_turning.py [n]``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402

from uavoid.conflict.exact import exact_conflict  # noqa: E402
from uavoid.conflict.predict import predict_conflicts  # noqa: E402
from uavoid.conflict.turning import predict_turning  # noqa: E402
from uavoid.motion import Composite, Turn  # noqa: E402
from uavoid.units import FT  # noqa: E402

RP = 6000.0 * FT
HORIZON = 300.0


def best_of(call: Callable[[], object], repeat: int) -> tuple[float, float]:
    """Best wall-clock and best CPU seconds of ``repeat`` calls (after a warm-up)."""
    call()
    wall, cpu = np.inf, np.inf
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        call()
        wall = min(wall, time.perf_counter() - w0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def report(name: str, count: int, unit: str, times: tuple[float, float]) -> None:
    wall, cpu = times
    print(
        f"{name:34s} {wall * 1e3:8.1f} ms wall {count / wall:11,.0f} {unit}/s"
        f"   {cpu * 1e3:8.1f} ms cpu {count / cpu:11,.0f} {unit}/s"
    )


def main(n: int = 10_000, repeat: int = 7) -> None:
    rng = np.random.default_rng(0)
    pos = rng.uniform(-20_000.0, 20_000.0, (n, 2))
    heading = rng.uniform(-np.pi, np.pi, n)
    speed = rng.uniform(50.0, 150.0, n)
    accel = rng.choice([-1.0, 1.0], n) * rng.uniform(0.5, 5.0, n)
    model = Turn(pos, heading, speed, accel)
    own_v = np.array([100.0, 0.0])
    vel = model.velocity(0.0)

    print(
        f"n = {n:,} turning intruders, horizon {HORIZON:.0f} s, Rp = {RP:.1f} m, best of {repeat}"
    )
    res = exact_conflict([0.0, 0.0], own_v, model, RP, horizon=HORIZON)
    print(f"  (conflicts: {int(np.isfinite(res.t_in).sum()):,})")
    report(
        "exact_conflict, Turn fast path",
        n,
        "intruders",
        best_of(lambda: exact_conflict([0.0, 0.0], own_v, model, RP, horizon=HORIZON), repeat),
    )
    generic = Composite([model])
    report(
        "exact_conflict, generic model",
        n,
        "intruders",
        best_of(lambda: exact_conflict([0.0, 0.0], own_v, generic, RP, horizon=HORIZON), 3),
    )
    report(
        "predict_turning (paper)",
        n,
        "intruders",
        best_of(lambda: predict_turning([0.0, 0.0], own_v, pos, vel, accel, RP), repeat),
    )

    e, m = n // 4, 4
    own_p = np.zeros((e, 2))
    own_vb = np.broadcast_to(own_v, (e, 2))
    ip, iv, ia = pos.reshape(e, m, 2), vel.reshape(e, m, 2), accel.reshape(e, m)
    for method, kwargs in (("paper", {}), ("exact", {"horizon": HORIZON})):
        report(
            f"predict_conflicts {method} (E={e:,}, M={m})",
            e * m,
            "pairs",
            best_of(
                lambda method=method, kwargs=kwargs: predict_conflicts(
                    own_p, own_vb, ip, iv, ia, RP, method=method, **kwargs
                ),
                repeat,
            ),
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10_000)
