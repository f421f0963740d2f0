"""The encounter plane: paths, safety circles at the closest approach, start and goal."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from matplotlib.ticker import MaxNLocator
from numpy.typing import ArrayLike

from uavoid.errors import InputError
from uavoid.plot._common import (
    INTRUDER_COLOR,
    OPTIMAL_COLOR,
    check_unit,
    fmt_length,
    law_color,
    length,
    length_label,
    new_figure,
)
from uavoid.plot.trace import Trace

__all__ = ["plot_encounter"]

_STATIC_TOL = 1e-6
"""An intruder that moves less than this (m) over a run is drawn as static."""


def _intruder_names(names: Sequence[str] | None, m: int) -> list[str]:
    if names is None or len(names) != m:
        return [f"intruder {k + 1}" for k in range(m)]
    return [str(n) for n in names]


_MIN_ASPECT = 0.5
"""The view is widened (or heightened) to at least this width/height ratio (or its inverse)."""


def _view(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Limits around ``[lo, hi]`` widened so the equal-aspect view is not a sliver."""
    centre, half = (lo + hi) / 2.0, np.maximum((hi - lo) / 2.0, 1e-9)
    half = np.maximum(half, _MIN_ASPECT * half[::-1])
    return centre - half, centre + half


def _figure_size(extent: np.ndarray) -> tuple[float, float]:
    """Figure size (in) for data of width/height ``extent`` with a legend at the right."""
    w, h = float(max(extent[0], 1e-9)), float(max(extent[1], 1e-9))
    aspect = w / h
    height = 7.0 if aspect <= 1.0 else max(7.0 / aspect, 3.5)
    width = height * aspect + 3.4  # room for the legend
    return width, height


def plot_encounter(
    traces: Sequence[Trace] | Trace,
    *,
    safety_radius: float,
    start: ArrayLike | None = None,
    goal: ArrayLike | None = None,
    unit: str = "m",
    intruder_names: Sequence[str] | None = None,
    optimal: ArrayLike | None = None,
    optimal_label: str = "minimum-time reference",
    title: str | None = None,
    ax: Axes | None = None,
    legend: str = "right",
) -> Figure:
    """Draw one encounter in the horizontal plane.

    Every trace's ownship path is drawn in its own colour; the intruders' paths
    (taken from the longest trace) in red, dashed. For each trace and intruder
    the safety circle of radius ``safety_radius`` is drawn around the intruder
    at the instant of closest approach, with the ownship's position at that
    instant marked; a static intruder gets one shaded circle.

    Parameters
    ----------
    traces : Trace or sequence of Trace
        The runs to overlay (one per guidance law, usually).
    safety_radius : float
        Protected radius Rp, m.
    start, goal : array_like, shape (2,), optional
        Ownship start and goal, m.
    unit : {"m", "ft", "nmi"}
        Length unit of the axes.
    intruder_names : sequence of str, optional
        One name per intruder, for the legend.
    optimal : array_like, shape (K, 2), optional
        A reference path (the minimum-time solution), m, drawn black dashed.
    optimal_label : str
        Its legend label.
    title : str, optional
    ax : matplotlib Axes, optional
        Draw into these axes instead of a new figure.
    legend : {"right", "below"}
        Where the legend goes, outside the axes either way.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    InputError
        For no traces, an unknown unit or a non-positive radius.

    Examples
    --------
    >>> tr = Trace("demo", [0.0, 10.0], [[0.0, 0.0], [100.0, 0.0]], [[[50.0, 5.0]]] * 2)
    >>> fig = plot_encounter(tr, safety_radius=20.0, start=[0, 0], goal=[100, 0])
    >>> fig.axes[0].get_xlabel()
    'east [m]'
    """
    check_unit(unit)
    items = [traces] if isinstance(traces, Trace) else list(traces)
    if not items:
        raise InputError("nothing to plot", field="traces")
    if legend not in ("right", "below"):
        raise InputError("must be 'right' or 'below'", field="legend", value=legend)
    if not (np.isfinite(safety_radius) and safety_radius > 0):
        raise InputError("must be positive", field="safety_radius", value=safety_radius)

    pts = [tr.position for tr in items]
    pts += [tr.intruder_position.reshape(-1, 2) for tr in items]
    ref = None
    if optimal is not None:
        ref = np.asarray(optimal, dtype=float).reshape(-1, 2)
        pts.append(ref)
    for p in (start, goal):
        if p is not None:
            pts.append(np.asarray(p, dtype=float).reshape(1, 2))
    allp = np.concatenate(pts, axis=0)
    lo, hi = _view(allp.min(axis=0) - safety_radius, allp.max(axis=0) + safety_radius)
    if ax is None:
        fig = new_figure(*_figure_size(hi - lo))
        ax = fig.add_subplot()
    else:
        fig = ax.get_figure()  # type: ignore[assignment]

    longest = max(items, key=lambda tr: tr.t[-1])
    m = longest.n_intruders
    names = _intruder_names(intruder_names, m)
    moved = (
        np.ptp(longest.intruder_position, axis=0).max(axis=-1) > _STATIC_TOL
        if m
        else np.zeros(0, bool)
    )
    styles = ("--", "-.", ":", (0, (5, 2, 1, 2)))
    rp_text = f"safety circle Rp = {fmt_length(safety_radius, unit)}"

    # intruders: paths, initial positions, static circles
    rp_legend = False
    for k in range(m):
        ip = length(longest.intruder_position[:, k, :], unit)
        if moved[k]:
            ax.plot(
                ip[:, 0],
                ip[:, 1],
                color=INTRUDER_COLOR,
                ls=styles[k % len(styles)],
                lw=1.3,
                label=f"{names[k]} path",
            )
            ax.plot(
                ip[0, 0], ip[0, 1], marker="o", mfc="white", color=INTRUDER_COLOR, ms=6, ls="none"
            )
            _arrow(ax, ip, INTRUDER_COLOR)
        else:
            ax.add_patch(
                Circle(
                    (ip[0, 0], ip[0, 1]),
                    float(length(safety_radius, unit)),
                    facecolor=INTRUDER_COLOR,
                    alpha=0.15,
                    edgecolor=INTRUDER_COLOR,
                    lw=1.2,
                    label=None if rp_legend else rp_text,
                )
            )
            rp_legend = True
            ax.plot(ip[0, 0], ip[0, 1], marker="x", color=INTRUDER_COLOR, ms=7, ls="none")

    if ref is not None:
        r = length(ref, unit)
        ax.plot(
            r[:, 0], r[:, 1], color=OPTIMAL_COLOR, ls="--", lw=1.4, label=optimal_label, zorder=3
        )

    for j, tr in enumerate(items):
        col = law_color(j)
        p = length(tr.position, unit)
        ax.plot(p[:, 0], p[:, 1], color=col, lw=1.8, label=tr.label)
        idx = tr.closest_index
        for k in range(tr.n_intruders):
            i = int(idx[k])
            own = p[i]
            ax.plot(own[0], own[1], marker="o", color=col, ms=5, ls="none", mec="white", mew=0.6)
            if k < m and moved[k]:
                c = length(tr.intruder_position[i, k], unit)
                ax.add_patch(
                    Circle(
                        (float(c[0]), float(c[1])),
                        float(length(safety_radius, unit)),
                        fill=False,
                        edgecolor=col,
                        ls="--",
                        lw=1.1,
                        label=None if rp_legend else rp_text + " at closest approach",
                    )
                )
                rp_legend = True
                ax.plot(c[0], c[1], marker="o", color=INTRUDER_COLOR, ms=4, ls="none")
                ax.plot([own[0], c[0]], [own[1], c[1]], color=col, lw=0.7, ls=":")

    if start is not None:
        s = length(np.asarray(start, dtype=float), unit)
        ax.plot(s[0], s[1], marker="s", color="black", ms=7, ls="none", label="start")
    if goal is not None:
        g = length(np.asarray(goal, dtype=float), unit)
        ax.plot(
            g[0], g[1], marker="*", color="gold", mec="black", ms=13, ls="none", label="goal point"
        )
    ax.plot([], [], marker="o", color="grey", ms=5, ls="none", label="ownship at closest approach")

    lo_u, hi_u = length(lo, unit), length(hi, unit)
    ax.set_xlim(lo_u[0], hi_u[0])
    ax.set_ylim(lo_u[1], hi_u[1])
    ax.set_aspect("equal", adjustable="box")
    _ticks(ax, hi_u - lo_u)
    ax.set_xlabel(f"east [{length_label(unit)}]")
    ax.set_ylabel(f"north [{length_label(unit)}]")
    ax.grid(True, lw=0.4, alpha=0.5)
    if title:
        ax.set_title(title)
    _legend(ax, [tr.label for tr in items], legend)
    return fig


def _arrow(ax: Axes, path: np.ndarray, color: str) -> None:
    """An arrowhead on ``path`` (K, 2) a tenth of the way along it, pointing forward."""
    step = np.hypot(*np.diff(path, axis=0).T)
    if step.size == 0 or step.sum() <= 0:
        return
    along = np.concatenate([[0.0], np.cumsum(step)])
    i = int(np.searchsorted(along, 0.1 * along[-1]))
    i = min(max(i, 1), path.shape[0] - 1)
    ax.annotate(
        "",
        xy=(float(path[i, 0]), float(path[i, 1])),
        xytext=(float(path[i - 1, 0]), float(path[i - 1, 1])),
        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.2, "mutation_scale": 14},
    )


def _ticks(ax: Axes, extent: np.ndarray) -> None:
    """Fewer ticks along the shorter side of an equal-aspect view, so labels do not collide."""
    ratio = float(extent[0] / extent[1])
    ax.xaxis.set_major_locator(MaxNLocator(nbins=int(np.clip(round(6 * ratio), 3, 8))))
    ax.yaxis.set_major_locator(MaxNLocator(nbins=int(np.clip(round(6 / ratio), 3, 8))))


def _legend(ax: Axes, first: Sequence[str], where: str = "right") -> None:
    """A legend outside the axes (right or below), with the ownship paths listed first."""
    handles, labels = ax.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: (labels[i] not in first, i))
    right = where == "right"
    ax.legend(
        [handles[i] for i in order],
        [labels[i] for i in order],
        loc="upper left" if right else "upper center",
        bbox_to_anchor=(1.02, 1.0) if right else (0.5, -0.09),
        ncol=1 if right else 2,
        fontsize=8,
        frameon=False,
    )
