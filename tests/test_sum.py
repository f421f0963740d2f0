"""Tests of uavoid.conflict.sum: DAIDALUS's sensor-uncertainty mitigation, against its output."""

from __future__ import annotations

import math
from dataclasses import astuple
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from uavoid.cli.conflicts import format_number
from uavoid.conflict.do365 import DMOD_PHASE_I, LOOKAHEAD, TTHR_PHASE_I, ZTHR_ALERTS, time_to_wcv
from uavoid.conflict.sum import (
    MIN_ERROR,
    SumErrors,
    SumParameters,
    horizontal_uncertainty,
    pair_errors,
    time_to_wcv_sum,
)
from uavoid.errors import InputError
from uavoid.io.daa import read_daa, uncertainty

DAIDALUS = Path(__file__).resolve().parents[2] / "shared" / "daidalus"


def _h1_sum() -> tuple[list[list[str]], list[SumErrors], np.ndarray, np.ndarray]:
    enc = read_daa(DAIDALUS / "Scenarios" / "H1_SUM.daa")
    own, traffic, rel_pos, rel_vel = enc.relative()
    std = uncertainty(enc)
    assert std is not None
    errors = [
        pair_errors(tuple(std[o]), tuple(std[t]), math.hypot(*p[:2]), SumParameters())
        for o, t, p in zip(own, traffic, rel_pos, strict=True)
    ]
    text = (DAIDALUS / "gold" / "DaidalusAlerting-sum.csv").read_text().splitlines()
    return [line.split(", ") for line in text[2:]], errors, rel_pos, rel_vel


def test_reproduces_daidalus_sum_times_to_the_volumes() -> None:
    """H1_SUM.daa, DO_365B_SUM: each row's three times, to DAIDALUS's printed digit."""
    gold, errors, rel_pos, rel_vel = _h1_sum()
    assert len(gold) == len(errors) == 203
    earlier = []
    for row, err, s, v in zip(gold, errors, rel_pos, rel_vel, strict=True):
        times = [
            time_to_wcv_sum(
                tuple(-s), tuple(-v), dthr=DMOD_PHASE_I, zthr=z, tthr=TTHR_PHASE_I, tcoa=0.0,
                lookahead=LOOKAHEAD, errors=err,
            )
            for z in ZTHR_ALERTS
        ]  # fmt: skip
        assert [format_number(t) for t in times] == row[5:8]
        plain = float(time_to_wcv(s, v, zthr=ZTHR_ALERTS[1]))
        if math.isfinite(plain) and plain > 0.0:
            earlier.append(plain - times[1])
    # (the widening brings the volume 0.5 to 1 s closer)
    assert 0.4 < min(earlier) and max(earlier) < 1.1


def test_pair_errors_of_h1_sum() -> None:
    _, errors, _, _ = _h1_sum()
    first = errors[0]  # 38.6 nmi apart: the velocity's z-score is its minimum, 0.5
    # (the ownship's 0.020248 nmi, 37.5 m, east and north; the intruder's 75.5 m)
    assert first.s_err == pytest.approx(1.5 * (37.5 + 75.5))
    assert first.v_err == pytest.approx(0.5 * (1.25 + 1.25))
    assert first.sz_err == pytest.approx(0.75 * 2 * 100 * 0.3048, rel=1e-8)
    assert horizontal_uncertainty(0.0, 0.0, 0.0) == 0.0
    # the covariance's largest eigenvalue: [[9, 4], [4, 9]] has 13
    assert horizontal_uncertainty(3.0, 3.0, 2.0) == pytest.approx(math.sqrt(13.0))
    assert horizontal_uncertainty(3.0, 3.0, -2.0) == pytest.approx(math.sqrt(13.0))
    # near, the velocity's z-score rises to its maximum, 1; an error below 1 mm is 1 mm
    near = pair_errors((1.0, 1.0, 0.0, 1.0) * 2, (0.0,) * 8, 0.0, SumParameters())
    assert near.v_err == pytest.approx(1.0) and near.s_err == 1.5
    tiny = pair_errors((0.0,) * 7 + (1e-9,), (0.0,) * 8, 1e4, SumParameters())
    assert astuple(tiny) == (MIN_ERROR, MIN_ERROR, MIN_ERROR, MIN_ERROR)
    assert pair_errors((0.0,) * 8, (0.0,) * 8, 1e4, SumParameters()) == SumErrors(0, 0, 0, 0)


coordinate = st.floats(-20000.0, 20000.0)


@settings(max_examples=300, deadline=None)
@given(
    s=st.tuples(coordinate, coordinate, st.floats(-600.0, 600.0)),
    closing=st.floats(0.002, 0.02),
    drift=st.tuples(st.floats(-80.0, 80.0), st.floats(-80.0, 80.0), st.floats(-8.0, 8.0)),
    err=st.tuples(
        st.floats(0.001, 300.0),
        st.floats(0.001, 100.0),
        st.floats(0.001, 5.0),
        st.floats(0.001, 2.0),
    ),
)
@example(s=(0.0, 0.0, 0.0), closing=0.015625, drift=(0.0, 0.0, 2.2e-313), err=(1.0,) * 4)
def test_the_widened_volume_is_entered_no_later(s, closing, drift, err) -> None:
    """Widening by any errors never delays the entry (or loses a plain conflict)."""
    rel_pos = np.array(s)
    rel_vel = np.array([-s[0] * closing + drift[0], -s[1] * closing + drift[1], drift[2]])
    plain = float(time_to_wcv(rel_pos, rel_vel, zthr=ZTHR_ALERTS[1]))
    widened = time_to_wcv_sum(
        tuple(-rel_pos), tuple(-rel_vel), dthr=DMOD_PHASE_I, zthr=ZTHR_ALERTS[1],
        tthr=TTHR_PHASE_I, tcoa=0.0, lookahead=LOOKAHEAD, errors=SumErrors(*err),
    )  # fmt: skip
    assert widened <= plain + 1e-9
    assert 0.0 <= widened
    # without errors, the plain volume, as DAIDALUS
    none = time_to_wcv_sum(
        tuple(-rel_pos), tuple(-rel_vel), dthr=DMOD_PHASE_I, zthr=ZTHR_ALERTS[1],
        tthr=TTHR_PHASE_I, tcoa=0.0, lookahead=LOOKAHEAD, errors=SumErrors(0.0, 0.0, 0.0, 0.0),
    )  # fmt: skip
    assert none == plain or (math.isinf(none) and math.isinf(plain))


@pytest.mark.parametrize("field", list(SumParameters.__dataclass_fields__))
def test_sum_parameters_reject_bad_values(field: str) -> None:
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(InputError) as err:
            SumParameters(**{field: bad})
        assert err.value.field == field
