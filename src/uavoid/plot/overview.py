"""One figure of a run: the encounter plane beside its time histories."""

from __future__ import annotations

from collections.abc import Sequence

from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from uavoid.errors import InputError
from uavoid.plot._common import new_figure
from uavoid.plot.encounter import plot_encounter
from uavoid.plot.timeseries import (
    plot_intruder_acceleration,
    plot_separation,
    plot_turn_rate,
)
from uavoid.plot.trace import Trace

__all__ = ["plot_overview"]


def plot_overview(
    traces: Sequence[Trace] | Trace,
    *,
    safety_radius: float,
    max_turn_rate: float,
    start: ArrayLike | None = None,
    goal: ArrayLike | None = None,
    unit: str = "m",
    intruder_names: Sequence[str] | None = None,
    optimal: ArrayLike | None = None,
    intruder_acceleration: tuple[ArrayLike, ArrayLike] | None = None,
    title: str | None = None,
) -> Figure:
    """The encounter plane (left) with separation and u against time (right).

    Parameters are those of :func:`plot_encounter`, :func:`plot_separation`
    and :func:`plot_turn_rate`; ``intruder_acceleration``, a pair ``(t, a)``
    as :func:`plot_intruder_acceleration` takes, adds a panel for it.

    Returns
    -------
    matplotlib.figure.Figure
    """
    items = [traces] if isinstance(traces, Trace) else list(traces)
    if not items:
        raise InputError("nothing to plot", field="traces")
    rows = 1 + len(items) + (intruder_acceleration is not None)
    fig = new_figure(15.0, max(7.0, 1.9 * rows + 1.0))
    subs = fig.subfigures(1, 2, width_ratios=[1.0, 1.3], squeeze=False)
    left, right = subs[0, 0], subs[0, 1]
    plot_encounter(
        items,
        safety_radius=safety_radius,
        start=start,
        goal=goal,
        unit=unit,
        intruder_names=intruder_names,
        optimal=optimal,
        ax=left.add_subplot(),
        legend="below",
    )
    heights = [1.4] + [1.0] * len(items) + ([1.0] if intruder_acceleration is not None else [])
    axes = right.subplots(rows, 1, sharex=True, height_ratios=heights)
    plot_separation(
        items, safety_radius=safety_radius, unit=unit, intruder_names=intruder_names, ax=axes[0]
    )
    plot_turn_rate(items, max_turn_rate=max_turn_rate, axes=list(axes[1 : 1 + len(items)]))
    for ax in axes[:-1]:
        ax.set_xlabel("")
    if intruder_acceleration is not None:
        t, a = intruder_acceleration
        plot_intruder_acceleration(t, a, unit=unit, intruder_names=intruder_names, ax=axes[-1])
        axes[-1].set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    return fig
