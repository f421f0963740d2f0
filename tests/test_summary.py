"""Tests of uavoid.conflict.summary: the alerting summary of each aircraft pair."""

from __future__ import annotations

import numpy as np
import pytest

from uavoid.conflict.summary import SUMMARY_FIELDS, alerting_totals, pair_summaries
from uavoid.errors import InputError


def test_pairs_in_order_of_first_record_and_late_alerts() -> None:
    # pair 5 first (never alerted, never in violation), then pair 2: in violation at 1 s,
    # alerted correctively at 3 s: a lead time of -2 s (a late alert)
    pair = [5, 2, 5, 2, 2]
    s = pair_summaries(
        pair, [0.0, 0.0, 1.0, 1.0, 3.0], [0, 0, 0, 1, 2], [0, 0, 0, 1, 1],
        [5.0, 9.0, 4.0, 3.0, 3.0], [10.0, 20.0, 30.0, 40.0, 50.0], max_level=3,
        corrective_level=2,
    )  # fmt: skip
    assert set(s) == {"pair", *SUMMARY_FIELDS}
    assert s["pair"].tolist() == [5, 2] and s["records"].tolist() == [2, 3]
    assert s["first_record"].tolist() == [0, 1]
    assert s["highest_level"].tolist() == [0, 2]
    assert np.isnan(s["first_alert"][0]).all() and np.isnan(s["first_violation"][0])
    assert s["first_alert"][1].tolist()[:2] == [1.0, 3.0] and np.isnan(s["first_alert"][1, 2])
    assert s["first_violation"][1] == 1.0 and s["violation_records"].tolist() == [0, 2]
    assert np.isnan(s["alert_lead_time"][0]) and s["alert_lead_time"][1] == -2.0
    # the least separation's first record, and the vertical separation there
    assert s["least_separation"].tolist() == [4.0, 3.0]
    assert s["least_separation_time"].tolist() == [1.0, 1.0]
    assert s["vertical_separation"].tolist() == [30.0, 40.0]


def test_bad_inputs_name_their_field() -> None:
    good = {
        "pair": [0, 0], "times": [0.0, 1.0], "levels": [0, 1], "in_violation": [0, 0],
        "separation": [1.0, 1.0], "vertical_separation": [0.0, 0.0],
    }  # fmt: skip
    for change, field in (
        ({"times": [0.0]}, "times"),
        ({"pair": [0.5, 1.0]}, "pair"),
        ({"levels": [0, 4]}, "levels"),
    ):
        with pytest.raises(InputError) as err:
            pair_summaries(**{**good, **change}, max_level=3, corrective_level=2)
        assert err.value.field == field
    with pytest.raises(InputError) as err:
        pair_summaries(**good, max_level=3, corrective_level=4)
    assert err.value.field == "corrective_level"


def test_totals_over_several_summaries() -> None:
    nan = float("nan")
    one = {"first_violation": np.array([5.0, nan]), "alert_lead_time": np.array([3.0, nan])}
    two = {"first_violation": np.array([8.0]), "alert_lead_time": np.array([1.0])}
    t = alerting_totals([one, two])
    assert (t["pairs"], t["in_violation"], t["before"], t["late"], t["missed"]) == (3, 2, 2, 0, 0)
    assert (t["lead_median"], t["lead_least"]) == (2.0, 1.0)
    empty = alerting_totals([])
    assert empty["pairs"] == 0 and np.isnan(empty["lead_median"])
