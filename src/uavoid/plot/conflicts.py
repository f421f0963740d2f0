"""The DO-365 horizontal quantities of a recorded encounter, drawn (``uavoid conflicts --plot``)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from uavoid.conflict.do365 import TTHR_PHASE_I, HorizontalMetrics, horizontal_wcv
from uavoid.errors import InputError
from uavoid.plot._common import law_color, new_figure
from uavoid.units import NMI

__all__ = ["plot_conflicts"]


def plot_conflicts(
    times: ArrayLike,
    traffic: ArrayLike,
    rel_pos: ArrayLike,
    metrics: HorizontalMetrics,
    *,
    names: Sequence[str],
    dthr: float,
    tthr: float = TTHR_PHASE_I,
    alert_levels: ArrayLike | None = None,
    level_names: Sequence[str] = ("none", "preventive", "corrective", "warning"),
    title: str | None = None,
) -> Figure:
    """Each traffic aircraft relative to the ownship, and its DO-365 quantities over time.

    Left, the relative plane (east, north of the ownship, NM) with the DTHR circle
    round the ownship and each aircraft's closest recorded point. Right, the
    horizontal separation and projected HMD (NM) above, the projected TAUMOD and
    TCPA (s) below, with DTHR and TTHR; the times of a horizontal well-clear
    violation (:func:`uavoid.conflict.do365.horizontal_wcv`) are shaded. With
    ``alert_levels``, a third panel steps through each aircraft's alert level.

    Parameters
    ----------
    times : array_like, shape (n,)
        Time of each row, s.
    traffic : array_like of int, shape (n,)
        Index into ``names`` of each row's traffic aircraft.
    rel_pos : array_like, shape (n, 2)
        Traffic minus ownship position, east, north, m.
    metrics : HorizontalMetrics
        The rows' quantities (:func:`uavoid.conflict.do365.horizontal_metrics`).
    names : sequence of str
        Aircraft names.
    dthr, tthr : float
        Distance (m) and modified-tau (s) thresholds.
    alert_levels : array_like of int, shape (n,), optional
        Each row's DAIDALUS alert level, 0 to ``len(level_names) - 1``
        (:func:`uavoid.conflict.do365.alert_levels`).
    level_names : sequence of str
        The names of levels 0, 1, ... (default DO-365's: none, preventive,
        corrective, warning).
    title : str, optional
        Figure title.

    Raises
    ------
    InputError
        Naming the argument, for rows of different lengths or no rows.
    """
    t = np.asarray(times, dtype=float)
    who = np.asarray(traffic, dtype=np.intp)
    rel = np.asarray(rel_pos, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise InputError("expected one time per row, at least one row", field="times")
    for field, arr in (("traffic", who), ("metrics", metrics.separation)):
        if arr.shape != t.shape:
            raise InputError(f"expected shape {t.shape}, got {arr.shape}", field=field)
    if rel.shape != (t.size, 2):
        raise InputError(f"expected shape ({t.size}, 2), got {rel.shape}", field="rel_pos")
    levels = None if alert_levels is None else np.asarray(alert_levels)
    top = len(level_names) - 1
    if top < 1:
        raise InputError("expected two names or more", field="level_names", value=level_names)
    if levels is not None and (
        levels.shape != t.shape or not np.all((levels >= 0) & (levels <= top))
    ):
        raise InputError(f"expected {t.size} levels of 0 to {top}", field="alert_levels")
    wcv = horizontal_wcv(metrics, dthr=dthr, tthr=tthr)

    fig = new_figure(13.0, 6.0 if levels is None else 7.5)
    grid = fig.add_gridspec(
        2 if levels is None else 3, 2, width_ratios=(1.0, 1.5),
        height_ratios=None if levels is None else (2.0, 2.0, 1.0),
    )  # fmt: skip
    plane = fig.add_subplot(grid[:, 0])
    dist = fig.add_subplot(grid[0, 1])
    tau = fig.add_subplot(grid[1, 1], sharex=dist)
    alert = None if levels is None else fig.add_subplot(grid[2, 1], sharex=dist)
    ring = np.linspace(0.0, 2.0 * np.pi, 361)
    plane.fill(dthr / NMI * np.cos(ring), dthr / NMI * np.sin(ring), color="tab:red", alpha=0.12)
    plane.plot(0.0, 0.0, "k^", label="ownship")
    for k in np.unique(who).tolist():
        rows = np.flatnonzero(who == k)
        color, name = law_color(k), names[k]
        x, y = rel[rows, 0] / NMI, rel[rows, 1] / NMI
        plane.plot(x, y, color=color, label=name)
        plane.plot(x[0], y[0], "o", color=color, mfc="none")
        near = int(np.argmin(metrics.separation[rows]))
        plane.plot(x[near], y[near], "o", color=color)
        tk = t[rows]
        dist.plot(tk, metrics.separation[rows] / NMI, color=color, label=f"{name}: separation")
        dist.plot(tk, metrics.hmd[rows] / NMI, "--", color=color, label=f"{name}: projected HMD")
        taumod = np.where(metrics.taumod[rows] >= 0.0, metrics.taumod[rows], np.nan)
        tau.plot(tk, taumod, color=color, label=f"{name}: TAUMOD")
        tau.plot(tk, metrics.tcpa[rows], ":", color=color, label=f"{name}: TCPA")
        if alert is not None and levels is not None:
            alert.step(tk, levels[rows], where="post", color=color, label=name)
        if wcv[rows].any():
            for ax in (dist, tau):
                ax.fill_between(
                    tk, 0.0, 1.0, where=wcv[rows], transform=ax.get_xaxis_transform(),
                    color=color, alpha=0.12, step="mid", lw=0.0,
                )  # fmt: skip
    plane.set_aspect("equal", adjustable="datalim")
    plane.set_xlabel("east of the ownship [NM]")
    plane.set_ylabel("north of the ownship [NM]")
    plane.set_title(f"relative tracks; DTHR = {dthr / NMI:.3g} NM (shaded), o: first, closest")
    plane.legend(loc="best", fontsize="small")
    plane.grid(alpha=0.3)
    dist.axhline(dthr / NMI, color="tab:red", lw=0.8, ls="--", label="DTHR")
    dist.set_ylabel("distance [NM]")
    dist.set_ylim(bottom=0.0)
    dist.legend(loc="upper right", fontsize="small")
    dist.grid(alpha=0.3)
    tau.axhline(tthr, color="tab:red", lw=0.8, ls="--", label="TTHR")
    (tau if alert is None else alert).set_xlabel(
        "time [s]    (shaded: horizontal well-clear violation)"
    )
    if alert is not None:
        alert.set_yticks(range(top + 1), list(level_names))
        alert.set_ylim(-0.3, top + 0.3)
        alert.set_ylabel("alert level")
        alert.grid(alpha=0.3)
    tau.set_ylabel("time [s]")
    tau.set_ylim(bottom=0.0)
    tau.legend(loc="upper right", fontsize="small")
    tau.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    fig.set_layout_engine("tight")
    return fig
