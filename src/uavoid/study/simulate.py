"""The study's one call into the simulator: traces and metrics per scenario."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from uavoid.plot.trace import Trace
from uavoid.scenario import Scenario

__all__ = ["simulate_traces"]


def simulate_traces(
    scenarios: Sequence[Scenario], law: str, *, dt: float | None = None
) -> tuple[list[Trace], list[dict[str, Any]]]:
    """Fly the scenarios as one batch under ``law``.

    Scenarios with different steps are flown in one batch per step (the
    simulator needs one ``dt`` per batch), unless ``dt`` overrides them all.

    Returns
    -------
    traces : list of Trace
        One per scenario, in order, labelled with the law.
    metrics : list of dict
        The simulator's metrics per scenario, in order.
    """
    from uavoid.sim import simulate

    groups: dict[float, list[int]] = {}
    for k, sc in enumerate(scenarios):
        groups.setdefault(dt if dt is not None else sc.dt, []).append(k)
    traces: list[Trace | None] = [None] * len(scenarios)
    metrics: list[dict[str, Any]] = [{} for _ in scenarios]
    for step, idx in groups.items():
        batch = simulate([scenarios[k] for k in idx], law, dt=step)
        for j, k in enumerate(idx):
            run = batch[j]
            traces[k] = Trace.from_result(run, label=law)
            metrics[k] = run.metrics()
    return [tr for tr in traces if tr is not None], metrics
