"""Figures of a Monte Carlo campaign (:class:`uavoid.campaign.CampaignResult`), one curve per law.

Each figure draws empirical distribution functions (ECDF): the fraction of the
encounters at or below a value. A curve that stays below 1 counts encounters
whose value is not defined (a run that did not arrive has no time over the
optimum) as beyond the axis. Wide ranges get a symmetric-log axis.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import NDArray

from uavoid.campaign import LOS_MARGIN_M
from uavoid.errors import InputError
from uavoid.plot._common import INTRUDER_COLOR, law_color, new_figure

if TYPE_CHECKING:
    from uavoid.campaign import CampaignResult

__all__ = [
    "campaign_figures",
    "plot_min_separation",
    "plot_sign_changes",
    "plot_time_over_optimal",
    "plot_time_over_straight",
]


def _ecdf(ax: Axes, values: NDArray[np.float64], total: int, **style: Any) -> None:
    """Draw the ECDF of the finite ``values`` normalised by ``total`` (>= their count)."""
    v = np.sort(values[np.isfinite(values)])
    if v.size == 0:
        ax.plot([], [], **style)  # keeps the legend entry
        return
    y = np.arange(1, v.size + 1) / total
    ax.step(np.concatenate([[v[0]], v]), np.concatenate([[0.0], y]), where="post", **style)


def _wide_axis(ax: Axes, values: Sequence[NDArray[np.float64]], linthresh: float) -> None:
    """Symmetric-log x when the largest value is over 100 ``linthresh`` and over 30 times the
    smallest median of a curve (one law's spread would squash another's)."""
    finite = [np.abs(v[np.isfinite(v)]) for v in values]
    finite = [v for v in finite if v.size]
    if not finite:
        return
    hi = max(float(v.max()) for v in finite)
    low = min(float(np.median(v)) for v in finite)
    if hi > 100.0 * linthresh and hi > 30.0 * max(low, linthresh):
        ax.set_xscale("symlog", linthresh=linthresh)


def _finish(ax: Axes, xlabel: str, title: str | None) -> None:
    ax.set_ylim(0.0, 1.02)
    ax.set_ylabel("fraction of encounters")
    ax.set_xlabel(xlabel)
    ax.grid(True, lw=0.4, alpha=0.5)
    if title:
        ax.set_title(title, fontsize=10)
    ax.legend(loc="lower right", fontsize=8)


def _per_law(result: CampaignResult, name: str) -> list[NDArray[np.float64]]:
    col = result.column(name).astype(float)
    return [col[result.rows_of(law)] for law in result.laws]


def plot_time_over_optimal(result: CampaignResult, *, title: str | None = None) -> Figure:
    """ECDF of the time over the optimum (%) per law: static/straight beside turning encounters.

    Over the solvable encounters of each group; runs that did not arrive keep
    their curve below 1.

    Raises
    ------
    InputError
        If the campaign did not solve the optimum.
    """
    if not result.optimal:
        raise InputError("the campaign has no optimum (optimal=False)", field="optimal")
    fig = new_figure(12.0, 4.6)
    axes = fig.subplots(1, 2, sharey=True)
    groups = (("static and straight intruders only", False), ("with turning intruders", True))
    pct = _per_law(result, "time_over_optimal_pct")
    for ax, (label, turning) in zip(axes, groups, strict=True):
        shown = []
        for k, law in enumerate(result.laws):
            rows = result.rows_of(law)
            scope = result.solvable[rows] & (result.turning[rows] == turning)
            values = pct[k][scope]
            shown.append(values)
            n_ok = int(np.isfinite(values).sum())
            _ecdf(ax, values, int(scope.sum()), color=law_color(k), lw=1.5,
                  label=f"{law} ({n_ok}/{int(scope.sum())} arrived)")  # fmt: skip
        _wide_axis(ax, shown, 0.1)
        _finish(ax, "arrival time over the optimum [%]", label)
    fig.suptitle(title or "Time over the minimum-time optimum (solvable encounters)")
    return fig


def plot_time_over_straight(result: CampaignResult, *, title: str | None = None) -> Figure:
    """ECDF of the time lost against the straight line to the goal (s) per law.

    The figure of a campaign without the optimum (the straight line is a lower
    bound of the optimum).
    """
    fig = new_figure(7.5, 4.6)
    ax = fig.add_subplot()
    values = _per_law(result, "time_over_straight_s")
    for k, law in enumerate(result.laws):
        _ecdf(ax, values[k], result.n_encounters, color=law_color(k), lw=1.5, label=law)
    _wide_axis(ax, values, 1.0)
    _finish(ax, "arrival time over the straight line [s]", None)
    fig.suptitle(title or "Time over the straight line to the goal")
    return fig


def plot_min_separation(result: CampaignResult, *, title: str | None = None) -> Figure:
    """ECDF of the minimum separation over Rp per law, with the loss-of-separation line.

    Over every encounter with intruders; the legend counts the losses of
    separation (below Rp - 1 ft) as the summary does (among solvable
    encounters when the optimum was solved).
    """
    fig = new_figure(7.5, 4.6)
    ax = fig.add_subplot()
    ratio = _per_law(result, "min_separation_ratio")
    among = "solvable" if result.optimal else "all"
    for k, law in enumerate(result.laws):
        rows = result.rows_of(law)
        scope = result.solvable[rows] if result.optimal else np.ones(result.n_encounters, bool)
        los = int((result.loss_of_separation[rows] & scope).sum())
        n = int(np.isfinite(ratio[k]).sum())
        _ecdf(ax, ratio[k], n, color=law_color(k), lw=1.5,
              label=f"{law} ({los} LoS among {int(scope.sum())} {among})")  # fmt: skip
    rp = float(np.median(result.safety_radius_m))
    ax.axvline(1.0 - LOS_MARGIN_M / rp, color=INTRUDER_COLOR, ls="--", lw=1.2, label="Rp - 1 ft")
    _finish(ax, "minimum separation / Rp", None)
    fig.suptitle(title or "Minimum separation over the safety radius")
    return fig


def plot_sign_changes(result: CampaignResult, *, title: str | None = None) -> Figure:
    """ECDF of the number of sign changes of the turn-rate command u per encounter, per law."""
    fig = new_figure(7.5, 4.6)
    ax = fig.add_subplot()
    values = _per_law(result, "turn_rate_sign_changes")
    for k, law in enumerate(result.laws):
        med = float(np.median(values[k]))
        top = float(np.max(values[k]))
        _ecdf(ax, values[k], result.n_encounters, color=law_color(k), lw=1.5,
              label=f"{law} (median {med:.0f}, max {top:.0f})")  # fmt: skip
    _wide_axis(ax, values, 1.0)
    ax.set_xlim(left=0.0)
    _finish(ax, "sign changes of u per encounter", None)
    fig.suptitle(title or "Chattering: sign changes of the turn-rate command")
    return fig


def campaign_figures(result: CampaignResult) -> dict[str, Figure]:
    """Every figure of a campaign by file stem.

    ``time-over-optimal`` (or ``time-over-straight`` without the optimum),
    ``min-separation`` and ``sign-changes``.

    Examples
    --------
    >>> from uavoid.campaign import run_campaign
    >>> from uavoid.suite import random_suite
    >>> sorted(campaign_figures(run_campaign(random_suite(2, seed=3), ["goal"])))
    ['min-separation', 'sign-changes', 'time-over-straight']
    """
    out: dict[str, Figure] = {}
    if result.optimal:
        out["time-over-optimal"] = plot_time_over_optimal(result)
    else:
        out["time-over-straight"] = plot_time_over_straight(result)
    out["min-separation"] = plot_min_separation(result)
    out["sign-changes"] = plot_sign_changes(result)
    return out
