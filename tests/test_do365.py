"""Tests of uavoid.conflict.do365: DO-365 horizontal quantities as DAIDALUS computes them."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavoid.conflict.cpa import closest_approach
from uavoid.conflict.do365 import (
    ALERTING_M_OF_N,
    ALERTING_TIMES_PHASE_I,
    DMOD_PHASE_I,
    DO_365B_NO_SUM,
    DWC_NON_COOP,
    DWC_PHASE_I,
    HYSTERESIS_TIME,
    LOOKAHEAD,
    PERSISTENCE_TIME,
    TTHR_PHASE_I,
    ZTHR_ALERTS,
    Alerter,
    AlertingLogic,
    CylinderVolume,
    DaidalusConfig,
    WcvVolume,
    alert_levels,
    horizontal_closure_rate,
    horizontal_metrics,
    horizontal_separation,
    horizontal_wcv,
    projected_cpa,
    projected_hmd,
    relative_speed,
    taumod,
    time_to_cylinder,
    time_to_wcv,
    vertical_metrics,
    volume_alerts,
)
from uavoid.errors import InputError
from uavoid.io.daa import read_daa
from uavoid.units import FT, KT, NMI

DAIDALUS = Path(__file__).resolve().parents[2] / "shared" / "daidalus"

# zero or physically meaningful magnitudes (squares of 1e-300 m underflow to 0)
coord = st.floats(-1e5, 1e5, allow_nan=False).filter(lambda x: x == 0.0 or abs(x) > 1e-6)
speed = st.floats(-500.0, 500.0, allow_nan=False).filter(lambda x: x == 0.0 or abs(x) > 1e-3)


def test_defaults_match_do365b_configuration() -> None:
    conf = (DAIDALUS / "Configurations" / "DO_365B_no_SUM.conf").read_text()
    assert "lookahead_time = 180.0 [s]" in conf
    assert "DWC_Phase_I_det_1_WCV_DTHR = 0.66 [nmi]" in conf
    assert LOOKAHEAD == 180.0 and DMOD_PHASE_I == pytest.approx(0.66 * 1852.0)


def test_head_on_closing() -> None:
    m = horizontal_metrics([10_000.0, 100.0], [-200.0, 0.0], dmod=1000.0, lookahead=30.0)
    assert m.separation == pytest.approx(math.hypot(10_000.0, 100.0))
    assert m.relative_speed == 200.0
    assert m.closure_rate == pytest.approx(200.0 * 10_000.0 / math.hypot(10_000.0, 100.0))
    assert (m.tcpa, m.dcpa) == (50.0, 100.0)
    assert m.hmd == pytest.approx(math.hypot(4000.0, 100.0))  # at the 30 s horizon
    assert m.taumod == pytest.approx((1000.0**2 - (10_000.0**2 + 100.0**2)) / -2e6)


def test_diverging_pairs_clip_tcpa_and_have_no_taumod() -> None:
    m = horizontal_metrics([1000.0, 30.0], [100.0, 0.0])
    assert m.tcpa == 0.0 and not np.signbit(m.tcpa)
    assert m.dcpa == pytest.approx(math.hypot(1000.0, 30.0)) and m.hmd == m.dcpa
    assert m.closure_rate < 0.0 < m.relative_speed
    assert np.isnan(m.taumod)


def test_zero_relative_velocity_and_coincidence() -> None:
    m = horizontal_metrics([[300.0, 400.0], [0.0, 0.0], [0.0, 0.0]], [[0, 0], [0, 0], [5.0, 0.0]])
    np.testing.assert_array_equal(m.separation, [500.0, 0.0, 0.0])
    np.testing.assert_array_equal(m.tcpa, 0.0)
    np.testing.assert_array_equal(m.dcpa, [500.0, 0.0, 0.0])
    np.testing.assert_array_equal(m.closure_rate, [0.0, 0.0, -5.0])
    assert np.isnan(m.taumod).all()


def test_taumod_negative_inside_dmod() -> None:
    assert taumod([500.0, 0.0], [-100.0, 0.0], dmod=1000.0) == pytest.approx(-15.0)
    assert taumod([1000.0, 0.0], [-100.0, 0.0], dmod=0.0) == pytest.approx(10.0)  # = range/rate


def test_single_functions_agree_with_metrics() -> None:
    rng = np.random.default_rng(1)
    s = rng.uniform(-2e4, 2e4, (50, 2))
    v = rng.uniform(-300.0, 300.0, (50, 2))
    m = horizontal_metrics(s, v, dmod=1200.0, lookahead=60.0)
    np.testing.assert_allclose(horizontal_separation(s), m.separation)
    np.testing.assert_allclose(horizontal_closure_rate(s, v), m.closure_rate)
    np.testing.assert_allclose(relative_speed(v), m.relative_speed)
    np.testing.assert_allclose(projected_hmd(s, v, 60.0), m.hmd)
    tcpa, dcpa = projected_cpa(s, v)
    np.testing.assert_allclose(tcpa, m.tcpa)
    np.testing.assert_allclose(dcpa, m.dcpa)
    np.testing.assert_allclose(taumod(s, v, 1200.0), m.taumod)


@settings(max_examples=200, deadline=None)
@given(st.tuples(coord, coord), st.tuples(speed, speed), st.floats(0.0, 1e4), st.floats(0.0, 600))
def test_bounds(
    s: tuple[float, float], v: tuple[float, float], dmod: float, lookahead: float
) -> None:
    m = horizontal_metrics(s, v, dmod=dmod, lookahead=lookahead)
    _, d_cpa = closest_approach(s, v)
    tol = 1e-9 * (1.0 + m.separation)
    assert d_cpa - tol <= m.dcpa <= m.hmd + tol and m.hmd <= m.separation + tol
    assert abs(m.closure_rate) <= m.relative_speed * (1 + 1e-12) + 1e-12
    assert m.tcpa >= 0.0
    if m.closure_rate > 0.0:  # closing: taumod defined, positive outside DMOD
        assert np.isfinite(m.taumod)
        if m.separation > dmod * (1 + 1e-9):
            assert m.taumod > 0.0
    else:
        assert np.isnan(m.taumod)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"dmod": -1.0}, "dmod"),
        ({"dmod": np.inf}, "dmod"),
        ({"dmod": 1e300}, "dmod"),  # (its square overflowed: TAUMOD inf, with a warning)
        ({"lookahead": -1.0}, "lookahead"),
    ],
)
def test_rejects_bad_parameters(kwargs: dict[str, float], field: str) -> None:
    with pytest.raises(InputError, match=field):
        horizontal_metrics([1.0, 0.0], [0.0, 1.0], **kwargs)


def _gold(name: str) -> list[list[str]]:
    rows = (DAIDALUS / "gold" / name).read_text().splitlines()
    return [[f.strip() for f in row.split(",")] for row in rows[2:]]


@pytest.mark.parametrize(
    ("scenario", "gold"),
    [("H1.daa", "DaidalusqAlerting-no_sum.csv"), ("H1_SUM.daa", "DaidalusAlerting-sum.csv")],
)
def test_reproduces_daidalus_gold(scenario: str, gold: str) -> None:
    """Every row of DAIDALUS's output, to the last printed digit (6 decimals)."""
    enc = read_daa(DAIDALUS / "Scenarios" / scenario)
    _, traffic, rel_pos, rel_vel = enc.relative()
    m = horizontal_metrics(rel_pos[:, :2], rel_vel[:, :2])
    rows = _gold(gold)
    assert len(rows) == traffic.size
    np.testing.assert_array_equal([float(r[0]) for r in rows], enc.time[enc.step[traffic]])
    for col, ours in (
        (8, m.separation / NMI),
        (10, m.relative_speed / KT),  # DAIDALUS's "Horizontal Closure Rate"
        (12, m.hmd / NMI),
        (14, m.tcpa),
        (15, m.dcpa / NMI),
    ):
        want = np.array([float(r[col]) for r in rows])
        np.testing.assert_allclose(ours, want, rtol=1e-5, atol=5.1e-7, err_msg=rows[0][col])
    printed = np.array([r[17] != "" for r in rows])
    np.testing.assert_array_equal(m.taumod >= 0.0, printed)  # empty when negative or undefined
    want = np.array([float(r[17]) for r in rows if r[17]])
    np.testing.assert_allclose(m.taumod[printed], want, rtol=1e-5, atol=5.1e-7)


def test_horizontal_violation_is_daidalus_time_to_volume_zero() -> None:
    """H1.daa is co-altitude: the horizontal violation is DAIDALUS's, 165 s to 203 s."""
    enc = read_daa(DAIDALUS / "Scenarios" / "H1.daa")
    _, traffic, rel_pos, rel_vel = enc.relative()
    m = horizontal_metrics(rel_pos[:, :2], rel_vel[:, :2])
    wcv = horizontal_wcv(m, dthr=DMOD_PHASE_I, tthr=TTHR_PHASE_I)
    rows = _gold("DaidalusqAlerting-no_sum.csv")
    assert all(r[9] == "0.0" for r in rows)  # (vertical separation: co-altitude)
    np.testing.assert_array_equal(wcv, [r[5] == "0.0" for r in rows])  # (else "infty" or > 0)
    times = enc.time[enc.step[traffic]]
    assert (times[wcv].min(), times[wcv].max()) == (165.0, 203.0)


def test_vertical_metrics() -> None:
    ft, fpm = 0.3048, 0.3048 / 60.0
    m = vertical_metrics(
        np.array([-33.0, -33.0, -33.0, 33.0, 0.0]) * ft,
        np.array([6.25, 12.5, 0.0, 6.25, 0.0]) * fpm,
    )
    np.testing.assert_allclose(m.vmd / ft, [14.25, 0.0, 33.0, 33.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(m.tcoa[:2], [316.8, 158.4])
    assert m.tcoa[2] == -np.inf and m.tcoa[3] == pytest.approx(-316.8)  # level; diverging
    np.testing.assert_allclose(m.closure_rate / fpm, [6.25, 12.5, 0.0, 6.25, 0.0])
    assert float(vertical_metrics(-100.0, 1.0, lookahead=50.0).vmd) == pytest.approx(50.0)
    for bad in ({"rel_z": np.nan, "rel_vz": 0.0}, {"rel_z": 0.0, "rel_vz": np.inf}):
        with pytest.raises(InputError, match="must be finite"):
            vertical_metrics(**bad)
    with pytest.raises(InputError, match="lookahead"):
        vertical_metrics(0.0, 0.0, lookahead=-1.0)


@pytest.mark.parametrize("tcoa", [0.0, 20.0])
def test_time_to_wcv_is_when_the_projected_pair_enters_the_volume(tcoa: float) -> None:
    # random straight pairs: at the time found (and on from it, while inside) the pair
    # projected there is in violation, and on a 0.05 s grid before it never is; with
    # TCOA, vertically |sz| <= ZTHR or closing to co-altitude within TCOA (WCV_TCOA)
    rng = np.random.default_rng(5)
    n = 400
    dz = 300.0 if tcoa == 0.0 else 1500.0
    s = np.concatenate([rng.uniform(-20000, 20000, (n, 2)), rng.uniform(-dz, dz, (n, 1))], 1)
    # (mostly closing, so that many enter within the lookahead)
    v_h = -s[:, :2] * rng.uniform(0.002, 0.02, (n, 1)) + rng.normal(0.0, 40.0, (n, 2))
    if tcoa == 0.0:
        v_z = rng.uniform(-5, 5, (n, 1))
    else:  # closing vertically, fast enough that |vz| TCOA passes ZTHR
        v_z = -np.sign(s[:, 2:]) * rng.uniform(0.0, 15.0, (n, 1))
    v = np.concatenate([v_h, v_z], 1)
    zthr, t_grid = ZTHR_ALERTS[1], np.arange(0.0, LOOKAHEAD + 1e-9, 0.05)
    t_in = time_to_wcv(s, v, zthr=zthr, tcoa=tcoa)
    if tcoa:  # (and TCOA brings some entries forward)
        assert np.sum(t_in < time_to_wcv(s, v, zthr=zthr)) > 10
    p = s[:, None, :] + v[:, None, :] * t_grid[None, :, None]  # (n, G, 3)
    m = horizontal_metrics(p[..., :2], np.broadcast_to(v[:, None, :2], p[..., :2].shape))
    sz, vz = p[..., 2], v[:, None, 2]
    closing = (sz * vz <= 0.0) & (vz != 0.0)
    coalt = closing & (-sz / np.where(vz == 0.0, 1.0, vz) <= tcoa)
    vertical = (np.abs(sz) <= zthr) | coalt
    inside = horizontal_wcv(m, dthr=DMOD_PHASE_I, tthr=TTHR_PHASE_I) & vertical
    first = np.where(inside.any(axis=1), t_grid[np.argmax(inside, axis=1)], np.inf)
    finite = np.isfinite(t_in)
    assert 20 < finite.sum() < n  # (some enter, 42 of 400 without TCOA; some do not)
    np.testing.assert_array_equal(np.isfinite(first), finite)
    assert np.all(first[finite] >= t_in[finite] - 1e-9)
    assert np.all(first[finite] <= t_in[finite] + 0.05 + 1e-9)
    with pytest.raises(InputError):
        time_to_wcv([0.0, 0.0], [1.0, 0.0], zthr=zthr)


def test_time_to_cylinder_is_when_the_projected_pair_enters_it() -> None:
    # random straight pairs: on a 0.05 s grid the first time projected strictly inside
    # the cylinder (range < D, |sz| < H) is within a grid step after the time found,
    # and no pair found never entering is inside at any grid time
    rng = np.random.default_rng(11)
    n = 400
    s = np.concatenate([rng.uniform(-30000, 30000, (n, 2)), rng.uniform(-600, 600, (n, 1))], 1)
    v_h = -s[:, :2] * rng.uniform(0.002, 0.02, (n, 1)) + rng.normal(0.0, 40.0, (n, 2))
    v = np.concatenate([v_h, rng.uniform(-6, 6, (n, 1))], 1)
    d, h, t_grid = 5000.0, 1000.0 * FT, np.arange(0.0, LOOKAHEAD + 1e-9, 0.05)
    t_in = time_to_cylinder(s, v, d=d, h=h)
    p = s[:, None, :] + v[:, None, :] * t_grid[None, :, None]
    inside = (np.hypot(p[..., 0], p[..., 1]) < d) & (np.abs(p[..., 2]) < h)
    first = np.where(inside.any(axis=1), t_grid[np.argmax(inside, axis=1)], np.inf)
    finite = np.isfinite(t_in)
    assert 50 < finite.sum() < n - 50  # (many enter, many do not)
    np.testing.assert_array_equal(np.isfinite(first), finite)
    assert np.all(first[finite] >= t_in[finite] - 1e-9)
    assert np.all(first[finite] <= t_in[finite] + 0.05 + 1e-9)
    # the same as the WCV volume with TTHR 0 and ZTHR H where neither only grazes
    wcv = time_to_wcv(s, v, dthr=d, zthr=h, tthr=0.0)
    np.testing.assert_allclose(t_in, wcv, rtol=0.0, atol=1e-9)


def test_time_to_cylinder_edges() -> None:
    def t(s, v, lookahead=LOOKAHEAD):
        return float(time_to_cylinder(s, v, d=1000.0, h=100.0, lookahead=lookahead))

    assert t([500.0, 0.0, 50.0], [0.0, 0.0, 0.0]) == 0.0  # inside, at rest
    assert t([500.0, 0.0, 50.0], [300.0, 0.0, 0.0]) == 0.0  # inside, leaving
    assert t([1000.0, 0.0, 0.0], [0.0, 0.0, 0.0]) == math.inf  # on the side: not inside
    assert t([0.0, 0.0, 100.0], [0.0, 0.0, 0.0]) == math.inf  # on the top
    assert t([5000.0, 1000.0, 0.0], [-100.0, 0.0, 0.0]) == math.inf  # grazing the side
    assert t([5000.0, 999.0, 0.0], [-100.0, 0.0, 0.0]) == pytest.approx(50.0 - 0.447, abs=1e-3)
    assert t([500.0, 0.0, 400.0], [0.0, 0.0, -10.0]) == pytest.approx(30.0)  # from above
    assert t([500.0, 0.0, 400.0], [0.0, 0.0, -10.0], lookahead=29.0) == math.inf
    assert t([-5000.0, 0.0, 0.0], [-100.0, 0.0, 0.0]) == math.inf  # diverging
    assert t([1e5, 0.0, 0.0], [-500.0, 0.0, 0.0]) == math.inf  # at 198 s: after 180 s
    assert t([1e5, 0.0, 0.0], [-500.0, 0.0, 0.0], lookahead=math.inf) == pytest.approx(198.0)
    out = time_to_cylinder(np.zeros((2, 4, 3)), np.ones((4, 3)), d=1.0, h=1.0)
    assert out.shape == (2, 4) and np.all(out == 0.0)
    for kwargs, field in (({"d": -1.0, "h": 1.0}, "d"), ({"d": 1.0, "h": math.nan}, "h")):
        with pytest.raises(InputError) as err:
            time_to_cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], **kwargs)
        assert err.value.field == field
    with pytest.raises(InputError):
        time_to_cylinder([0.0, 0.0, math.inf], [0.0, 0.0, 0.0], d=1.0, h=1.0)


def test_a_cylinder_alerter() -> None:
    # DAIDALUS's CD3D: one level, 5 nmi and 1000 ft within 180 s, no filter
    cd3d = DaidalusConfig(
        "CD3D",
        (Alerter("CD3D", (CylinderVolume(),), (180.0,)),),
        logic=AlertingLogic((0, 0), 0.0, 0.0),
        corrective_level=1,
    )
    assert cd3d.max_levels == 1 and not cd3d.has_taumod and DO_365B_NO_SUM.has_taumod
    assert cd3d.dmod == 5.0 * NMI and cd3d.corrective_volume.tthr == 0.0
    x = np.array([5.0 * NMI + 100.0 * 179.0, 5.0 * NMI + 100.0 * 181.0, 4.0 * NMI])
    rel_pos = np.stack([x, np.zeros(3), np.zeros(3)], axis=-1)
    rel_vel = np.tile([-100.0, 0.0, 0.0], (3, 1))
    to_volume, levels = volume_alerts(rel_pos, rel_vel, [0.0, 0.0, 0.0], cd3d, pair=[0, 1, 2])
    np.testing.assert_allclose(to_volume[:, 0], [179.0, np.inf, 0.0])
    assert levels.tolist() == [1, 0, 1]
    # a cylinder is not widened by SUM's errors
    errors = np.full((3, 4), 500.0)
    assert np.array_equal(
        volume_alerts(rel_pos, rel_vel, [0.0] * 3, cd3d, errors=errors, pair=[0, 1, 2])[0],
        to_volume,
    )
    wider = cd3d.overridden(dthr=6.0 * NMI)
    assert wider.alerters[0].volumes[0] == CylinderVolume(d=6.0 * NMI)
    with pytest.raises(InputError) as err:  # (a cylinder has no TTHR to replace)
        cd3d.overridden(tthr=20.0)
    assert err.value.field == "tthr"
    with pytest.raises(InputError) as err:
        CylinderVolume(d=-1.0)
    assert err.value.field == "d"
    with pytest.raises(InputError) as err:
        Alerter("x", ("cylinder",), (1.0,))  # type: ignore[arg-type]
    assert err.value.field == "volumes"


def test_alerting_defaults_match_do365b_configurations() -> None:
    for name, times in (("DO_365B_no_SUM", ALERTING_TIMES_PHASE_I), ("DO_365B_SUM", (50, 50, 25))):
        conf = (DAIDALUS / "Configurations" / f"{name}.conf").read_text()
        assert f"alerting_m = {ALERTING_M_OF_N[0]}\n" in conf
        assert f"alerting_n = {ALERTING_M_OF_N[1]}\n" in conf
        assert f"hysteresis_time = {HYSTERESIS_TIME} [s]\n" in conf
        assert f"persistence_time = {PERSISTENCE_TIME} [s]\n" in conf
        alerter = "DWC_Phase_I" if name.endswith("no_SUM") else "DWC_Phase_I_SUM"
        for level, t in enumerate(times, start=1):
            assert f"{alerter}_alert_{level}_alerting_time = {float(t)} [s]\n" in conf


def test_alert_levels_reproduce_daidalus_gold() -> None:
    """H1.daa from the times computed here; H1_SUM.daa from those DAIDALUS printed."""
    enc = read_daa(DAIDALUS / "Scenarios" / "H1.daa")
    _, traffic, rel_pos, rel_vel = enc.relative()
    times = np.stack([time_to_wcv(rel_pos, rel_vel, zthr=z) for z in ZTHR_ALERTS], axis=-1)
    record_times = enc.time[enc.step[traffic]]
    rows = _gold("DaidalusqAlerting-no_sum.csv")
    want = [int(r[4]) for r in rows]
    np.testing.assert_array_equal(alert_levels(times, record_times), want)
    # (persistence and hysteresis cannot show here: without them, the same levels)
    plain_logic = AlertingLogic(hysteresis_time=math.inf, persistence_time=0.0)
    plain = alert_levels(times, record_times, ALERTING_TIMES_PHASE_I, plain_logic)
    np.testing.assert_array_equal(plain, want)
    # the SUM configuration's alerting times (50, 50, 25 s) on its own times to the volumes
    rows = _gold("DaidalusAlerting-sum.csv")
    printed = np.array([[float(r[k].replace("infty", "inf")) for k in (5, 6, 7)] for r in rows])
    record_times = [float(r[0]) for r in rows]
    want = np.array([int(r[4]) for r in rows])
    got = alert_levels(printed, record_times, (50, 50, 25))
    np.testing.assert_array_equal(got, want)
    assert np.flatnonzero(want)[0] == np.flatnonzero(printed[:, 1] <= 50.0)[0] + 1  # 2 of 4
    # (with the other configuration's times the level would come at 111 s, not 116 s)
    assert not np.array_equal(alert_levels(printed, record_times), want)


class _DaidalusAlerting:
    """DAIDALUS v2's alerting of one pair, record by record: its rules as it states them.

    ``DaidalusCore`` answers a record at the last time with the last alert;
    ``AlertingHysteresis`` resets at a record earlier than or more than the
    hysteresis time after the last, applies ``MofN``, then holds an alert for
    the persistence time after it was raised; ``MofN`` resets its queue of N to M
    copies of the level, then N - M invalid entries (-1).
    """

    def __init__(self, m: int, n: int, hysteresis: float, persistence: float) -> None:
        self.m, self.n, self.hysteresis, self.persistence = m, n, hysteresis, persistence
        self.queue: list[int] = []
        self.last_time, self.last, self.raised = math.nan, -1, math.nan

    def _m_of_n(self, level: int) -> int:
        if not (self.queue and 0 < self.m <= self.n):
            return level
        self.queue = [*self.queue[1:], level]
        reached = [lv for lv in range(4) if sum(v >= lv for v in self.queue) >= self.m]
        return max(reached, default=-1)

    def update(self, level: int, time: float) -> int:
        if time == self.last_time:
            return self.last
        gap = time - self.last_time
        if math.isnan(self.last_time) or time < self.last_time or gap > self.hysteresis:
            self.queue = [level if i < self.m else -1 for i in range(self.n)]
            self.last_time, self.last, self.raised = math.nan, -1, math.nan
        filtered = self._m_of_n(level)
        held = (
            not math.isnan(self.raised)
            and self.last > 0
            and filtered < self.last
            and time >= self.raised
            and time - self.raised < self.persistence
        )
        if not held:
            if filtered > 0 and filtered > self.last:
                self.raised = time
            self.last = max(0, filtered)
        self.last_time = time
        return self.last


@settings(max_examples=300, deadline=None)
@given(
    rows=st.lists(
        st.tuples(
            st.integers(0, 2),
            st.sampled_from([0.0, 0.5, 1.0, 1.0, 1.0, 2.0, 4.0, 6.0, -3.0]),
            st.lists(st.sampled_from([0.0, 10.0, 30.0, 60.0, math.inf]), min_size=3, max_size=3),
        ),
        max_size=40,
    ),
    mn=st.tuples(st.integers(0, 6), st.integers(0, 5)).map(lambda t: (t[0], t[0] + t[1])),
    at=st.lists(st.sampled_from([0.0, 10.0, 25.0, 55.0]), min_size=3, max_size=3),
    hysteresis=st.sampled_from([0.0, 1.0, 2.5, 5.0, math.inf]),
    persistence=st.sampled_from([0.0, 1.0, 3.0, 4.0, math.inf]),
)
def test_alert_levels_are_daidalus_alerting_per_pair(rows, mn, at, hysteresis, persistence):
    """Against the record-by-record model, with gaps, repeated and earlier times."""
    pair = [p for p, _, _ in rows]
    clock: dict[int, float] = {}
    times = [clock.__setitem__(p, clock.get(p, 0.0) + dt) or clock[p] for p, dt, _ in rows]
    tv = np.array([t for _, _, t in rows], dtype=float).reshape(len(rows), 3)
    logic = AlertingLogic(mn, hysteresis, persistence)
    got = alert_levels(tv, times, at, logic, pair=pair)
    assert got.dtype == np.int64 and got.shape == (len(rows),)
    models: dict[int, _DaidalusAlerting] = {}
    want = []
    for p, time, row in zip(pair, times, tv, strict=True):
        raw = max([i + 1 for i in range(3) if row[i] <= at[i]], default=0)
        model = models.setdefault(p, _DaidalusAlerting(*mn, hysteresis, persistence))
        want.append(model.update(raw, time))
    assert got.tolist() == want
    # (a record's level depends on its pair's records only)
    if rows:
        mine = np.array(pair) == pair[0]
        alone = alert_levels(tv[mine], np.array(times)[mine], at, logic)
        np.testing.assert_array_equal(alone, got[mine])


def test_alert_levels_start_afresh_after_a_gap() -> None:
    """Records 1e9 s apart: each is its own raw level, not 2 of 4 across the gaps."""
    tv = [[10.0]] * 3 + [[np.inf]] * 3
    gaps = alert_levels(tv, [0.0, 1e9, 2e9, 3e9, 4e9, 5e9], [55.0])
    assert gaps.tolist() == [1, 1, 1, 0, 0, 0]
    # 1 s apart: at once (a pair's first record counts M times), then held by 2 of 4
    # and for 4 s after it was raised
    steady = alert_levels(tv, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0], [55.0])
    assert steady.tolist() == [1, 1, 1, 1, 1, 0]
    # M = 0 (DAIDALUS's alerting_m = 0) turns the M of N off
    off = alert_levels(tv, [0, 1, 2, 3, 4, 5], [55.0], AlertingLogic(m_of_n=(0, 0)))
    assert off.tolist() == [1, 1, 1, 1, 0, 0]  # (persistence: raised at 0 s, held to 4 s)


def test_alert_levels_take_alerting_times_record_by_record() -> None:
    """Traffic of two alerters in one call: each pair with its own alerting times."""
    rng = np.random.default_rng(5)
    tv = rng.choice([0.0, 20.0, 40.0, 60.0, np.inf], size=(60, 3))
    pair = np.repeat([0, 1], 30)
    times = np.tile(np.arange(30.0), 2)
    own = np.where(pair[:, None] == 0, [55.0, 55.0, 25.0], [45.0, 45.0, 45.0])
    got = alert_levels(tv, times, own, pair=pair)
    for p, at in ((0, [55.0, 55.0, 25.0]), (1, [45.0, 45.0, 45.0])):
        mine = pair == p
        np.testing.assert_array_equal(got[mine], alert_levels(tv[mine], times[mine], at))


@pytest.mark.parametrize(
    ("tv", "times", "kwargs", "field"),
    [
        ([1.0, 2.0], [0.0, 1.0], {}, "times_to_volume"),
        ([[[np.nan]]], [0.0], {}, "times_to_volume"),
        ([[-1.0]], [0.0], {}, "times_to_volume"),
        (np.zeros((2, 0)), [0.0, 1.0], {}, "times_to_volume"),
        ([[1.0, 2.0]], [0.0], {}, "alerting_times"),  # (two levels, one alerting time)
        ([[1.0]], [0.0], {"alerting_times": [np.inf]}, "alerting_times"),
        ([[1.0]] * 2, [0.0, 1.0], {"alerting_times": [[1.0]] * 3}, "alerting_times"),
        ([[1.0]], [0.0, 1.0], {}, "times"),
        ([[1.0]], [np.nan], {}, "times"),
        ([[1.0]], [0.0], {"pair": [0, 1]}, "pair"),
        ([[1.0]], [0.0], {"logic": (55.0,)}, "logic"),
    ],
)
def test_alert_levels_rejects_bad_input(tv, times, kwargs, field) -> None:
    kwargs = {"alerting_times": [1.0]} | kwargs
    with pytest.raises(InputError) as err:
        alert_levels(tv, times, **kwargs)
    assert err.value.field == field


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"m_of_n": (3, 2)}, "m_of_n"),
        ({"m_of_n": (-1, 2)}, "m_of_n"),
        ({"m_of_n": (1.5, 2)}, "m_of_n"),
        ({"m_of_n": (1,)}, "m_of_n"),
        ({"m_of_n": (1, 1001)}, "m_of_n"),
        ({"hysteresis_time": -1.0}, "hysteresis_time"),
        ({"persistence_time": np.nan}, "persistence_time"),
    ],
)
def test_alerting_logic_rejects_bad_parameters(kwargs, field) -> None:
    with pytest.raises(InputError) as err:
        AlertingLogic(**kwargs)
    assert err.value.field == field


def test_volume_alerts_per_alerter() -> None:
    """Each record's volumes are its alerter's; levels beyond an alerter's print NaN."""
    rel_pos = np.array([[8000.0, 0.0, 30.0]] * 3)
    rel_vel = np.array([[-200.0, 0.0, 0.0]] * 3)
    two = Alerter("two", (WcvVolume(dthr=900.0, tthr=20.0),) * 2, (60.0, 30.0))
    config = DaidalusConfig("mixed", (DWC_PHASE_I, DWC_NON_COOP, two))
    times, levels = volume_alerts(
        rel_pos, rel_vel, [0.0, 0.0, 0.0], config, alerter=[1, 2, 3], pair=[0, 1, 2]
    )
    for row, alerter in enumerate(config.alerters):
        for level, v in enumerate(alerter.volumes):
            want = time_to_wcv(rel_pos[row], rel_vel[row], dthr=v.dthr, zthr=v.zthr, tthr=v.tthr)
            assert times[row, level] == want
    assert np.isnan(times[2, 2]) and not np.isnan(times[:2]).any()
    # (one pair each, first records: each its raw level)
    assert levels.tolist() == [3, 2, 2]  # (19 s to both of alerter 3's volumes)
    assert config.max_levels == 3 and config.dmod == DMOD_PHASE_I
    for bad in (0, 4, [1, 2], 1.5):
        with pytest.raises(InputError) as err:
            volume_alerts(rel_pos, rel_vel, [0.0] * 3, config, alerter=bad)
        assert err.value.field == "alerter"
    with pytest.raises(InputError) as err:
        volume_alerts(rel_pos, rel_vel, [0.0] * 3, config="DO_365B_no_SUM")  # type: ignore[arg-type]
    assert err.value.field == "config"


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: WcvVolume(dthr=-1.0), "dthr"),
        (lambda: WcvVolume(tcoa=np.inf), "tcoa"),
        (lambda: Alerter("a", (), ()), "volumes"),
        (lambda: Alerter("a", (WcvVolume(),), (1.0, 2.0)), "alerting_times"),
        (lambda: DaidalusConfig(alerters=()), "alerters"),
        (lambda: DaidalusConfig(lookahead=np.nan), "lookahead"),
        (lambda: DaidalusConfig(corrective_level=4), "corrective_level"),
        (lambda: DaidalusConfig(logic=(2, 4)), "logic"),  # type: ignore[arg-type]
    ],
)
def test_configuration_classes_reject_bad_values(build, field: str) -> None:
    with pytest.raises(InputError) as err:
        build()
    assert err.value.field == field


def test_configuration_overridden() -> None:
    config = DO_365B_NO_SUM.overridden(dthr=500.0, alerting_times=(10.0, 20.0, 30.0))
    assert {v.dthr for a in config.alerters for v in a.volumes} == {500.0}
    assert {a.alerting_times for a in config.alerters} == {(10.0, 20.0, 30.0)}
    assert config.alerters[0].volumes[0].zthr == ZTHR_ALERTS[0]  # (the rest kept)
    assert DO_365B_NO_SUM.overridden() == DO_365B_NO_SUM
