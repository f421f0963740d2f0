"""Throughput of the batch simulator with the ``goal`` law (prints figures, asserts nothing).

For E = 1, 100 and 10,000 encounters with one intruder each (the paper's
ownship; a straight intruder crossing at a random angle, or another kind with
``--kind``), prints encounter-steps per second and the simulator's own time
per step (the wall time minus the law's ``command`` calls).

    .venv/bin/python benchmarks/bench_simulator.py [--steps 300] [--kind straight]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from uavoid.io.scenario_file import load_scenario
from uavoid.motion import CosineTurn, Static, Straight, Turn
from uavoid.motion.base import MotionModel
from uavoid.scenario import Intruder, Scenario
from uavoid.sim import simulate


def encounters(n: int, kind: str, seed: int = 0) -> list[Scenario]:
    """``n`` copies of the paper's ownship, each with one intruder placed at random."""
    base = load_scenario("paper-crossing")
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        bearing = rng.uniform(0.0, 2.0 * np.pi)
        start = np.array([0.0, 9000.0]) + 6000.0 * np.array([np.cos(bearing), np.sin(bearing)])
        heading = bearing + np.pi + rng.uniform(-0.3, 0.3)
        model: MotionModel
        if kind == "static":
            model = Static(start)
        elif kind == "straight":
            model = Straight(start, heading, base.speed)
        elif kind == "turn":
            model = Turn(start, heading, base.speed, rng.uniform(-1.0, 1.0))
        else:
            model = CosineTurn(start, heading, base.speed, 1.0, 120.0)
        out.append(
            Scenario(
                name=f"bench-{k}",
                description="",
                display_units="ft",
                dt=base.dt,
                max_time=base.max_time,
                position=base.position,
                heading=base.heading,
                speed=base.speed,
                max_turn_rate=base.max_turn_rate,
                goal=base.goal,
                goal_tolerance=base.goal_tolerance,
                safety_radius=base.safety_radius,
                intruders=(Intruder("intruder", model),),
            )
        )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300, help="steps per run (default 300)")
    parser.add_argument(
        "--kind", default="straight", choices=["static", "straight", "turn", "cosine-turn"]
    )
    args = parser.parse_args()
    max_time = args.steps * 0.1
    x = np.linspace(0.0, 1.0, 10_000)
    t0 = time.perf_counter()
    for _ in range(200):
        np.sin(x)
    reference = (time.perf_counter() - t0) / 200 * 1e6
    print(f"goal law, one {args.kind} intruder per encounter, {args.steps} steps of 0.1 s")
    print(f"(machine reference: np.sin of 10,000 values takes {reference:.0f} us)")
    print(f"{'E':>7} {'enc-steps/s':>13} {'step ms':>9} {'sim ms/step':>12} {'law ms/step':>12}")
    for n in (1, 100, 10_000):
        batch = encounters(n, args.kind)
        simulate(batch[: min(n, 10)], "goal", max_time=1.0, record=False)  # warm up
        t0 = time.perf_counter()
        result = simulate(batch, "goal", max_time=max_time, record=False)
        wall = time.perf_counter() - t0
        steps = len(result.step_law_time_ns)
        law = result.step_law_time_ns.sum() * 1e-9
        encounter_steps = int(result.step_active.sum())
        print(
            f"{n:>7} {encounter_steps / wall:>13.3g} {wall / steps * 1e3:>9.3f} "
            f"{(wall - law) / steps * 1e3:>12.3f} {law / steps * 1e3:>12.3f}"
        )


if __name__ == "__main__":
    main()
