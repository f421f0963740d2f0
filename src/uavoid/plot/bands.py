"""DAIDALUS's direction bands over time, drawn (``uavoid bands --plot``)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from numpy.typing import ArrayLike

from uavoid.conflict.bands import BAND_REGIONS, DirectionBands
from uavoid.errors import InputError
from uavoid.plot._common import new_figure

__all__ = ["REGION_COLORS", "plot_direction_bands"]

REGION_COLORS = {"FAR": "khaki", "MID": "orange", "NEAR": "tab:red", "RECOVERY": "tab:green"}
"""The colour of each region drawn (NONE is left blank), as on DAIDALUS's displays."""


def plot_direction_bands(
    times: ArrayLike, bands: Sequence[DirectionBands], *, title: str | None = None
) -> Figure:
    """The bands of each time as a column of coloured courses, with the ownship's track.

    Parameters
    ----------
    times : array_like, shape (n,)
        s, increasing.
    bands : sequence of DirectionBands
        One per time (:func:`uavoid.conflict.bands.direction_bands`).
    title : str, optional

    Raises
    ------
    InputError
        Naming ``bands`` when there is not one per time, ``times`` when there are
        none or they do not increase.
    """
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or t.size == 0 or np.any(np.diff(t) <= 0.0) or not np.all(np.isfinite(t)):
        raise InputError("expected increasing finite times, at least one", field="times")
    if len(bands) != t.size or not all(isinstance(b, DirectionBands) for b in bands):
        raise InputError(f"expected {t.size} DirectionBands, one per time", field="bands")
    # each time's column spans half the gap to its neighbours
    gaps = np.diff(t) if t.size > 1 else np.array([1.0])
    left = t - np.concatenate([[gaps[0]], gaps]) / 2.0
    right = t + np.concatenate([gaps, [gaps[-1]]]) / 2.0
    fig = new_figure(11.0, 5.5)
    ax = fig.add_subplot()
    # the axis spans 360 degrees centred on the first track (to 45 degrees), so that
    # the ownship's track runs through the middle and not along an edge
    base = 45.0 * round(math.degrees(bands[0].course) / 45.0) - 180.0
    for name, color in REGION_COLORS.items():
        code = BAND_REGIONS.index(name)
        xs, bottoms, heights, widths = [], [], [], []
        for i, b in enumerate(bands):
            for lo, hi in _shifted(b, code, base):
                xs.append(left[i])
                widths.append(right[i] - left[i])
                bottoms.append(lo)
                heights.append(hi - lo)
        if xs:
            ax.bar(xs, heights, width=widths, bottom=bottoms, align="edge", color=color,
                   linewidth=0.0)  # fmt: skip
    course = (np.degrees([b.course for b in bands]) - base) % 360.0 + base
    # (no line across north: a track from 359 to 1 degree is broken there)
    jump = np.abs(np.diff(course)) > 180.0
    tt = np.insert(t, np.flatnonzero(jump) + 1, np.nan)
    cc = np.insert(course, np.flatnonzero(jump) + 1, np.nan)
    ax.plot(tt, cc, color="black", lw=1.2, label="ownship track")
    top = base + 360.0
    recovery = np.array([b.recovery_time for b in bands])
    if np.any(recovery == -math.inf):
        ax.plot(t[recovery == -math.inf], np.full(int(np.sum(recovery == -math.inf)), top),
                "kx", clip_on=False, label="no recovery")  # fmt: skip
    handles = [Patch(color=c, label=n) for n, c in REGION_COLORS.items()]
    line_handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + line_handles, loc="upper left", fontsize="small",
              bbox_to_anchor=(1.0, 1.0))  # fmt: skip
    ax.set_xlim(left[0], right[-1])
    ax.set_ylim(base, top)
    ticks = np.arange(base, top + 1.0, 45.0)
    ax.set_yticks(ticks, [f"{v % 360.0:g}" for v in ticks])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("track [deg clockwise from north]    (blank: NONE, conflict free)")
    ax.grid(alpha=0.3)
    if title:
        ax.set_title(title)
    fig.set_layout_engine("tight")
    return fig


def _shifted(b: DirectionBands, code: int, base: float) -> list[tuple[float, float]]:
    """The ranges of one region in degrees within ``[base, base + 360]``, split there."""
    out = []
    mine = b.region == code
    for lo, hi in zip(np.degrees(b.low[mine]).tolist(), np.degrees(b.high[mine]).tolist(),
                      strict=True):  # fmt: skip
        lo2 = (lo - base) % 360.0 + base
        hi2 = lo2 + (hi - lo)
        if hi2 > base + 360.0:
            out += [(lo2, base + 360.0), (base, hi2 - 360.0)]
        else:
            out.append((lo2, hi2))
    return out
