"""Time histories: separation, turn rate, and the intruder's lateral acceleration."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from uavoid.errors import InputError
from uavoid.plot._common import (
    INTRUDER_COLOR,
    acceleration_unit,
    check_unit,
    fmt_length,
    law_color,
    length,
    length_label,
    new_figure,
)
from uavoid.plot.trace import Trace
from uavoid.units import DEG, to_unit

__all__ = ["plot_intruder_acceleration", "plot_separation", "plot_turn_rate"]

_STYLES = ("-", "--", "-.", ":")


def _items(traces: Sequence[Trace] | Trace) -> list[Trace]:
    items = [traces] if isinstance(traces, Trace) else list(traces)
    if not items:
        raise InputError("nothing to plot", field="traces")
    return items


def _target(ax: Axes | None, width: float, height: float) -> tuple[Figure, Axes]:
    """The given axes and their figure, or a new figure with one axes."""
    if ax is not None:
        return ax.get_figure(), ax  # type: ignore[return-value]
    fig = new_figure(width, height)
    return fig, fig.add_subplot()


def plot_separation(
    traces: Sequence[Trace] | Trace,
    *,
    safety_radius: float,
    unit: str = "m",
    intruder_names: Sequence[str] | None = None,
    title: str | None = None,
    ax: Axes | None = None,
) -> Figure:
    """Distance to each intruder against time, with the safety radius Rp marked.

    One colour per trace; with up to four intruders one line style per
    intruder, beyond that the distance to the closest intruder only. The band
    below Rp (a loss of separation) is shaded.

    Parameters
    ----------
    traces : Trace or sequence of Trace
    safety_radius : float
        Rp, m.
    unit : {"m", "ft", "nmi"}
        Length unit of the vertical axis.
    intruder_names : sequence of str, optional
    title : str, optional
    ax : matplotlib Axes, optional
        Draw into these axes instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> tr = Trace("demo", [0.0, 1.0], [[0.0, 0.0], [1.0, 0.0]], [[[3.0, 0.0]], [[2.0, 0.0]]])
    >>> plot_separation(tr, safety_radius=0.5).axes[0].get_ylabel()
    'distance to intruder [m]'
    """
    check_unit(unit)
    items = _items(traces)
    fig, ax = _target(ax, 8.0, 4.2)
    m = max(tr.n_intruders for tr in items)
    names = list(intruder_names) if intruder_names and len(intruder_names) == m else None
    names = names or [f"intruder {k + 1}" for k in range(m)]
    per_intruder = m <= len(_STYLES)
    ymax = 0.0
    for j, tr in enumerate(items):
        sep = length(tr.separation, unit)
        if sep.size == 0:
            continue
        ymax = max(ymax, float(sep.max()))
        if per_intruder:
            for k in range(tr.n_intruders):
                label = tr.label if m == 1 else f"{tr.label}, {names[k]}"
                ax.plot(tr.t, sep[:, k], color=law_color(j), ls=_STYLES[k], lw=1.4, label=label)
        else:
            ax.plot(tr.t, sep.min(axis=1), color=law_color(j), lw=1.4, label=f"{tr.label}")
    rp = float(length(safety_radius, unit))
    ax.axhline(
        rp, color=INTRUDER_COLOR, lw=1.2, ls="--", label=f"Rp = {fmt_length(safety_radius, unit)}"
    )
    ax.axhspan(0.0, rp, color=INTRUDER_COLOR, alpha=0.08, lw=0)
    ax.set_ylim(0.0, max(ymax, rp) * 1.05)
    ax.set_xlim(0.0, max(tr.t[-1] for tr in items))
    ax.set_xlabel("time [s]")
    what = "distance to intruder" if per_intruder else "distance to the closest intruder"
    ax.set_ylabel(f"{what} [{length_label(unit)}]")
    ax.grid(True, lw=0.4, alpha=0.5)
    if title:
        ax.set_title(title)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    return fig


def plot_turn_rate(
    traces: Sequence[Trace] | Trace,
    *,
    max_turn_rate: float,
    title: str | None = None,
    axes: Sequence[Axes] | None = None,
) -> Figure:
    """Turn-rate command u against time in deg/s, with the limit +-C marked.

    One panel per trace (stacked, shared axes), since a chattering command
    would hide the others. Positive u is a left turn. The command is held
    over each step, so it is drawn as a staircase.

    Parameters
    ----------
    traces : Trace or sequence of Trace
        Each must carry ``turn_rate``.
    max_turn_rate : float
        C, rad/s.
    title : str, optional
    axes : sequence of matplotlib Axes, optional
        One per trace, to draw into instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    InputError
        If a trace has no turn rate.
    """
    items = _items(traces)
    rates = []
    for tr in items:
        if tr.turn_rate is None:
            raise InputError("the trace has no turn rate", field="turn_rate", value=tr.label)
        rates.append(tr.turn_rate)
    n = len(items)
    if axes is None:
        fig = new_figure(8.0, 1.2 + 1.7 * n)
        axes = list(fig.subplots(n, 1, sharex=True, sharey=True, squeeze=False)[:, 0])
    elif len(axes) != n:
        raise InputError(f"expected {n} axes, one per trace", field="axes", value=len(axes))
    else:
        fig = axes[0].get_figure()  # type: ignore[assignment]
    c = max_turn_rate / DEG
    t_end = max(tr.t[-1] for tr in items)
    for j, (ax, tr, u) in enumerate(zip(axes, items, rates, strict=True)):
        ax.plot(tr.t, u / DEG, color=law_color(j), lw=1.0, drawstyle="steps-post")
        for s in (1.0, -1.0):
            ax.axhline(s * c, color="grey", lw=1.0, ls="--")
        ax.set_ylim(-1.25 * c, 1.25 * c)
        ax.set_xlim(0.0, t_end)
        ax.set_title(tr.label, loc="left", fontsize=9)
        ax.set_ylabel("u [deg/s]")
        ax.grid(True, lw=0.4, alpha=0.5)
    axes[-1].set_xlabel(f"time [s]    (u > 0: left turn; dashed: ±C = ±{c:.3g} deg/s)")
    if title:
        fig.suptitle(title)
    return fig


def plot_intruder_acceleration(
    t: ArrayLike,
    lateral_acceleration: ArrayLike,
    *,
    unit: str = "m",
    intruder_names: Sequence[str] | None = None,
    title: str | None = None,
    ax: Axes | None = None,
) -> Figure:
    """The intruders' lateral acceleration against time (the paper's Fig. 10).

    Parameters
    ----------
    t : array_like, shape (T,)
        Times, s.
    lateral_acceleration : array_like, shape (T,) or (T, M)
        The library's lateral acceleration, m/s^2, positive LEFT. It is drawn
        with the aviation sign (positive = RIGHT turn), as files speak it.
    unit : {"m", "ft", "nmi"}
        Display length unit; the axis is in ft/s^2 for "ft", else m/s^2.
    intruder_names : sequence of str, optional
    title : str, optional
    ax : matplotlib Axes, optional
        Draw into these axes instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> t = np.linspace(0.0, 10.0, 11)
    >>> fig = plot_intruder_acceleration(t, -np.cos(t), unit="ft")
    >>> fig.axes[0].get_ylabel()
    'lateral acceleration [ft/s²]\\n(positive = right turn)'
    """
    check_unit(unit)
    tt = np.asarray(t, dtype=float)
    a = np.asarray(lateral_acceleration, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[0] != tt.shape[0]:
        raise InputError(
            f"expected shape ({tt.shape[0]},) or ({tt.shape[0]}, M), got {a.shape}",
            field="lateral_acceleration",
        )
    aunit = acceleration_unit(unit)
    right = np.asarray(to_unit(-a, aunit), dtype=float)  # aviation sign at this edge
    m = right.shape[1]
    names = list(intruder_names) if intruder_names and len(intruder_names) == m else None
    names = names or [f"intruder {k + 1}" for k in range(m)]
    fig, ax = _target(ax, 8.0, 3.6)
    for k in range(m):
        ax.plot(
            tt,
            right[:, k],
            color=INTRUDER_COLOR,
            ls=_STYLES[k % len(_STYLES)],
            lw=1.5,
            label=names[k],
        )
    ax.axhline(0.0, color="grey", lw=0.8)
    ax.set_xlim(float(tt[0]), float(tt[-1]))
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"lateral acceleration [{aunit.replace('^2', '²')}]\n(positive = right turn)")
    ax.grid(True, lw=0.4, alpha=0.5)
    if m > 1:
        ax.legend(loc="upper right", fontsize=8)
    if title:
        ax.set_title(title)
    return fig
