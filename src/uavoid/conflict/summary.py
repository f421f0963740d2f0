"""Alerting performance of recorded encounters: one summary per aircraft pair.

What a safety analyst reads off DAIDALUS's per-record output for each pair
(ownship, traffic aircraft): the highest alert level and when each level was
first raised, when the corrective volume (DO-365's well clear, in DAIDALUS's
configurations) was first violated and for how many records, the *alert lead
time* (that first violation less the first alert at the corrective level or
above: negative for a late alert), and the least horizontal separation, when,
and the vertical separation then. :func:`pair_summaries` computes them from the
records' arrays (struct of arrays, SI); ``uavoid conflicts FILE... --summary``
prints them for files.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.errors import InputError

__all__ = ["SUMMARY_FIELDS", "alerting_totals", "pair_summaries"]

SUMMARY_FIELDS = (
    "first_record",
    "records",
    "first_time",
    "last_time",
    "highest_level",
    "first_alert",
    "first_violation",
    "violation_records",
    "alert_lead_time",
    "least_separation",
    "least_separation_time",
    "vertical_separation",
)
"""The keys of :func:`pair_summaries`' result, besides ``pair``."""


def pair_summaries(
    pair: ArrayLike,
    times: ArrayLike,
    levels: ArrayLike,
    in_violation: ArrayLike,
    separation: ArrayLike,
    vertical_separation: ArrayLike,
    *,
    max_level: int,
    corrective_level: int,
) -> dict[str, NDArray]:
    """The alerting summary of each pair of records.

    Parameters
    ----------
    pair : array_like of int, shape (k,)
        Which pair each record is of.
    times : array_like, shape (k,)
        s, increasing within each pair.
    levels : array_like of int, shape (k,)
        Each record's alert level, 0 to ``max_level``.
    in_violation : array_like of bool, shape (k,)
        Whether each record is inside the corrective volume (its time to it 0).
    separation, vertical_separation : array_like, shape (k,)
        Horizontal and vertical separation of each record, m.
    max_level, corrective_level : int
        The most levels of the alerters, and the corrective one (1-based).

    Returns
    -------
    dict of str to ndarray
        One entry per pair, in order of their first records: ``pair``, and
        :data:`SUMMARY_FIELDS`: ``first_record`` (its index), ``records``
        (count), ``first_time`` and ``last_time`` (s), ``highest_level``, ``first_alert`` (shape
        ``(pairs, max_level)``: s of the first record at each level or above,
        NaN if none), ``first_violation`` (s, NaN if none),
        ``violation_records``, ``alert_lead_time`` (first violation less the
        first alert at the corrective level or above, s; NaN without either),
        ``least_separation`` (m), ``least_separation_time`` (s, the first
        record of it) and ``vertical_separation`` (m, at that record).

    Examples
    --------
    A pair alerted correctively at 2 s and in violation from 5 s: 3 s of lead.

    >>> s = pair_summaries([7] * 6, range(6), [0, 1, 2, 2, 3, 3], [0, 0, 0, 0, 0, 1],
    ...                    [9.0, 8.0, 7.0, 6.0, 5.0, 4.0], [0.0] * 6, max_level=3,
    ...                    corrective_level=2)
    >>> s["first_alert"].tolist(), float(s["first_violation"][0]), float(s["alert_lead_time"][0])
    ([[1.0, 2.0, 4.0]], 5.0, 3.0)
    """
    p = np.asarray(pair)
    t = np.asarray(times, dtype=float)
    lv = np.asarray(levels)
    bad = np.asarray(in_violation, dtype=bool)
    sep = np.asarray(separation, dtype=float)
    vsep = np.asarray(vertical_separation, dtype=float)
    k = p.shape[0] if p.ndim == 1 else -1
    for name, arr in (("times", t), ("levels", lv), ("in_violation", bad),
                      ("separation", sep), ("vertical_separation", vsep)):  # fmt: skip
        if arr.shape != (k,):
            raise InputError(f"expected shape ({k},) as pair's, got {arr.shape}", field=name)
    if p.dtype.kind not in "iu":
        raise InputError("expected integers", field="pair")
    if not (isinstance(max_level, int) and max_level >= 1):
        raise InputError("expected an integer >= 1", field="max_level", value=max_level)
    if not (isinstance(corrective_level, int) and 1 <= corrective_level <= max_level):
        raise InputError(f"expected 1 to {max_level}", field="corrective_level",
                         value=corrective_level)  # fmt: skip
    if lv.dtype.kind not in "iu" or np.any((lv < 0) | (lv > max_level)):
        raise InputError(f"expected integers 0 to {max_level}", field="levels")
    _, first_rows = np.unique(p, return_index=True)
    first_rows = np.sort(first_rows)
    order = p[first_rows]
    n = order.size
    out: dict[str, NDArray] = {
        "pair": order,
        "first_record": first_rows,
        "records": np.zeros(n, dtype=np.int64),
        "first_time": np.full(n, np.nan),
        "last_time": np.full(n, np.nan),
        "highest_level": np.zeros(n, dtype=np.int64),
        "first_alert": np.full((n, max_level), np.nan),
        "first_violation": np.full(n, np.nan),
        "violation_records": np.zeros(n, dtype=np.int64),
        "alert_lead_time": np.full(n, np.nan),
        "least_separation": np.full(n, np.nan),
        "least_separation_time": np.full(n, np.nan),
        "vertical_separation": np.full(n, np.nan),
    }
    for i, which in enumerate(order.tolist()):
        rows = np.flatnonzero(p == which)
        tr, lr = t[rows], lv[rows]
        out["records"][i] = rows.size
        out["first_time"][i], out["last_time"][i] = tr[0], tr[-1]
        out["highest_level"][i] = lr.max()
        for level in range(1, max_level + 1):
            at = np.flatnonzero(lr >= level)
            if at.size:
                out["first_alert"][i, level - 1] = tr[at[0]]
        inside = np.flatnonzero(bad[rows])
        out["violation_records"][i] = inside.size
        if inside.size:
            out["first_violation"][i] = tr[inside[0]]
        out["alert_lead_time"][i] = (
            out["first_violation"][i] - out["first_alert"][i, corrective_level - 1]
        )
        least = int(np.argmin(sep[rows]))
        out["least_separation"][i] = sep[rows][least]
        out["least_separation_time"][i] = tr[least]
        out["vertical_separation"][i] = vsep[rows][least]
    return out


def alerting_totals(summaries: list[dict[str, NDArray]]) -> dict[str, float]:
    """Totals over the pairs of :func:`pair_summaries` results (of one or more files).

    Of the pairs in violation, the corrective alert came *before* it with a
    lead time >= 0, *late* with one below 0, and was *missed* where there was none.

    Returns
    -------
    dict of str to float
        ``pairs``, ``in_violation``, ``before``, ``late``, ``missed`` (counts),
        ``lead_median`` and ``lead_least`` (s, of the pairs alerted before; NaN
        without any).

    Examples
    --------
    >>> nan = float("nan")
    >>> s = {"first_violation": np.array([165.0, 60.0, 70.0, nan]),
    ...      "alert_lead_time": np.array([53.0, -2.0, nan, nan])}
    >>> t = alerting_totals([s])
    >>> [t[k] for k in ("pairs", "in_violation", "before", "late", "missed", "lead_median")]
    [4, 3, 1, 1, 1, 53.0]
    """
    if summaries:
        violated = np.concatenate([np.isfinite(s["first_violation"]) for s in summaries])
        lead = np.concatenate([s["alert_lead_time"] for s in summaries])
    else:
        violated, lead = np.zeros(0, dtype=bool), np.zeros(0)
    with np.errstate(invalid="ignore"):
        before = violated & (lead >= 0.0)
        late = violated & (lead < 0.0)
    early = lead[before]
    return {
        "pairs": int(violated.size),
        "in_violation": int(violated.sum()),
        "before": int(before.sum()),
        "late": int(late.sum()),
        "missed": int((violated & ~np.isfinite(lead)).sum()),
        "lead_median": float(np.median(early)) if early.size else float("nan"),
        "lead_least": float(early.min()) if early.size else float("nan"),
    }
