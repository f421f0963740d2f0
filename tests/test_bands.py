"""DAIDALUS's horizontal direction bands (uavoid.conflict.bands, uavoid bands)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from uavoid.cli import main
from uavoid.conflict.bands import BAND_REGIONS, DirectionBands, _Search, direction_bands
from uavoid.conflict.do365 import (
    DO_365B_NO_SUM,
    Alerter,
    BandsParameters,
    CylinderVolume,
    DaidalusConfig,
    WcvVolume,
    horizontal_metrics,
    horizontal_wcv,
)
from uavoid.errors import InputError
from uavoid.io.daa import read_daa
from uavoid.io.daa_config import read_daidalus_config
from uavoid.units import DEG, NMI

SHARED = Path(__file__).resolve().parents[2] / "shared" / "daidalus"
H1 = SHARED / "Scenarios" / "H1.daa"
GOLD = SHARED / "gold" / "DaidalusqAlerting-no_sum.csv"
CONFIGURATIONS = SHARED / "Configurations"


def _own_path(p0, v0, rate, j, step, tau, instantaneous):
    """The ownship along the manoeuvre onto direction j, sampled at ``tau``: brute force."""
    gs, c0 = math.hypot(v0[0], v0[1]), math.atan2(v0[0], v0[1])
    target = c0 + j * step
    if instantaneous or j == 0:
        c = np.full_like(tau, target)
        x, y = p0[0] + gs * np.sin(target) * tau, p0[1] + gs * np.cos(target) * tau
    else:
        sign = 1.0 if j > 0 else -1.0
        turning = np.minimum(tau, abs(j) * step / rate)
        c = c0 + sign * rate * turning
        w = sign * rate
        x = p0[0] + gs * (math.cos(c0) - np.cos(c)) / w + gs * np.sin(c) * (tau - turning)
        y = p0[1] + gs * (np.sin(c) - math.sin(c0)) / w + gs * np.cos(c) * (tau - turning)
    pos = np.stack([x, y, p0[2] + v0[2] * tau], -1)
    vel = np.stack([gs * np.sin(c), gs * np.cos(c), np.full_like(tau, v0[2])], -1)
    return pos, vel


def _violated(volume, s, v):
    if isinstance(volume, CylinderVolume):
        return (np.hypot(s[..., 0], s[..., 1]) < volume.d) & (np.abs(s[..., 2]) < volume.h)
    m = horizontal_metrics(s[..., :2], v[..., :2], dmod=volume.dthr)
    wcv = horizontal_wcv(m, dthr=volume.dthr, tthr=volume.tthr)
    return wcv & (np.abs(s[..., 2]) <= volume.zthr)


def _brute_green(search, p0, v0, tp, tv, volume, horizon, rate, step, instantaneous):
    """Each direction's test sampled: the turn's instants, then every 0.05 s of its window."""
    lookahead = search.lookahead
    out = []
    for j in search.j.tolist():
        tk = 0.0 if instantaneous else abs(j) * step / rate
        taus = []
        if not instantaneous:
            instants = np.arange(abs(j) + 1) * step / rate
            taus.append(instants[instants < lookahead])
        end = min(lookahead, horizon + tk)
        if tk <= end:
            taus.append(np.linspace(tk, end, int((end - tk) / 0.05) + 2))
        tau = np.concatenate(taus)
        own_p, own_v = _own_path(p0, v0, rate, j, step, tau, instantaneous)
        out.append(not _violated(volume, tp + tv * tau[:, None] - own_p, tv - own_v).any())
    return np.array(out)


def test_each_direction_is_its_manoeuvre_flown_and_sampled() -> None:
    # the closed-form test of every direction (the turn's instants, then the window
    # [t_k, min(lookahead, T + t_k)]) against the manoeuvre flown and sampled, on
    # pairs set up to conflict (the intruder aimed near the ownship's path)
    rng = np.random.default_rng(11)
    checked = red = 0
    for trial in range(40):
        gs, c0 = rng.uniform(30.0, 250.0), rng.uniform(0.0, 2.0 * math.pi)
        v0 = np.array([gs * math.sin(c0), gs * math.cos(c0), rng.choice([0.0, 3.0])])
        p0 = np.zeros(3)
        t_cpa = rng.uniform(10.0, 120.0)
        meet = p0 + v0 * t_cpa + np.append(rng.uniform(-1500.0, 1500.0, 2), 0.0)
        sp, ci = rng.uniform(20.0, 250.0), rng.uniform(0.0, 2.0 * math.pi)
        tv = np.array([sp * math.sin(ci), sp * math.cos(ci), rng.choice([0.0, -2.0])])
        tp = meet - tv * t_cpa + np.array([0.0, 0.0, rng.uniform(-100.0, 100.0)])
        instantaneous = trial % 5 == 0
        rate = 0.0 if instantaneous else float(rng.choice([1.5, 3.0])) * DEG
        params = BandsParameters(turn_rate=rate, step=float(rng.choice([2.0, 5.0])) * DEG)
        tthr = float(rng.choice([0.0, 35.0]))
        volume = (
            CylinderVolume(rng.uniform(500.0, 3000.0), 300.0)
            if trial % 4 == 1
            else WcvVolume(dthr=rng.uniform(500.0, 2500.0), zthr=137.0, tthr=tthr)
        )
        horizon = float(rng.choice([180.0, 55.0, 25.0]))
        search = _Search(p0, v0, tp[None], tv[None], params, 180.0)
        green = search.green([(0, volume, horizon)])
        want = _brute_green(search, p0, v0, tp, tv, volume, horizon, rate or 1.0,
                            params.step, instantaneous)  # fmt: skip
        np.testing.assert_array_equal(green, want, err_msg=f"trial {trial}")
        checked += green.size
        red += int((~green).sum())
    assert red > checked // 10  # (the pairs do conflict)


def _ranges(b: DirectionBands) -> list[tuple[float, float, str]]:
    return [(round(math.degrees(lo), 6), round(math.degrees(hi), 6), BAND_REGIONS[r])
            for lo, hi, r in zip(b.low.tolist(), b.high.tolist(), b.region.tolist(),
                                 strict=True)]  # fmt: skip


def test_no_traffic_is_one_clear_range() -> None:
    b = direction_bands([0.0, 0.0, 0.0], [100.0, 0.0, 0.0], np.empty((0, 3)), np.empty((0, 3)))
    assert _ranges(b) == [(0.0, 360.0, "NONE")]
    assert math.isnan(b.recovery_time) and b.course == pytest.approx(math.pi / 2)


def test_ranges_partition_the_circle_and_mirror_a_symmetric_encounter() -> None:
    # head-on on the ownship's path: the bands left and right are mirror images
    b = direction_bands([0, 0, 0], [0, 200, 0], [[0, 20000, 0]], [[0, -200, 0]])
    assert b.low[0] == 0.0 and b.high[-1] == pytest.approx(2.0 * math.pi)
    np.testing.assert_allclose(b.low[1:], b.high[:-1])
    assert _ranges(b) == [(0.0, 8.0, "NEAR"), (8.0, 352.0, "NONE"), (352.0, 360.0, "NEAR")]
    assert b.region_at(0.0) == "NEAR" and b.region_at(math.radians(90)) == "NONE"


def test_a_level_without_conflict_now_is_red_over_its_alerting_time_only() -> None:
    # 40 km head-on: the warning volume is entered in about 65 s, after NEAR's 25 s
    # and MID's 55 s alerting times, so no track is red; at 30 km (about 40 s) MID's
    # level conflicts now (red over the lookahead), NEAR's does not
    far = direction_bands([0, 0, 0], [0, 200, 0], [[0, 40000, 0]], [[0, -200, 0]])
    assert _ranges(far) == [(0.0, 360.0, "NONE")]
    mid = direction_bands([0, 0, 0], [0, 200, 0], [[0, 30000, 0]], [[0, -200, 0]])
    assert {r for _, _, r in _ranges(mid)} == {"MID", "NONE"}
    assert mid.region_at(0.0) == "MID"


def test_inside_the_volume_every_track_is_red_and_recovery_tracks_recover() -> None:
    # an intruder 0.3 nmi ahead, crossing: the ownship is in well-clear violation,
    # no track is clear, so DAIDALUS's recovery bands are computed
    own_p, own_v = np.zeros(3), np.array([0.0, 100.0, 0.0])
    tp, tv = np.array([[0.0, 0.3 * NMI, 0.0]]), np.array([[-100.0, 0.0, 0.0]])
    b = direction_bands(own_p, own_v, tp, tv)
    regions = {r for _, _, r in _ranges(b)}
    assert "NONE" not in regions and "RECOVERY" in regions
    assert 0.0 < b.recovery_time <= DO_365B_NO_SUM.lookahead
    # flying the middle of the widest recovery range: out of the corrective (and
    # warning) volume from the recovery time on, out of the recovery cylinder
    # (shrunk recovery_factor times) before it
    params = DO_365B_NO_SUM.bands
    rec = np.flatnonzero(b.region == BAND_REGIONS.index("RECOVERY"))
    widest = rec[np.argmax(b.high[rec] - b.low[rec])]
    course = (b.low[widest] + b.high[widest]) / 2.0
    j = round(((course - b.course + math.pi) % (2.0 * math.pi) - math.pi) / params.step)
    shrink = (1.0 - params.ca_factor) ** b.recovery_factor
    cylinder = CylinderVolume(
        max(params.horizontal_nmac, params.min_horizontal_recovery * shrink),
        max(params.vertical_nmac, params.min_vertical_recovery * shrink),
    )
    tau = np.linspace(0.0, DO_365B_NO_SUM.lookahead, 3601)
    p, v = _own_path(own_p, own_v, params.turn_rate, j, params.step, tau, False)
    s, rv = tp + tv * tau[:, None] - p, tv - v
    after = tau >= b.recovery_time
    assert not _violated(DO_365B_NO_SUM.corrective_volume, s[after], rv[after]).any()
    assert not _violated(cylinder, s[~after], rv[~after]).any()


def test_instantaneous_bands_of_a_cylinder() -> None:
    # CD3D: one NEAR level, a 5 nmi cylinder, no turn rate: each track flown straight
    # from now. Head-on from 40 km at 200 m/s each, track j degrees off passes at
    # 40 km |sin| of the angle between the line of sight and the relative velocity;
    # the red sector ends at the first track from which the passing distance is
    # 5 nmi or more for two neighbouring tracks (a lone clear track is no band)
    config = read_daidalus_config(CONFIGURATIONS / "CD3D.conf")
    b = direction_bands([0, 0, 0], [0, 200, 0], [[0, 40000, 0]], [[0, -200, 0]], config)
    j = np.arange(0, 181)
    rel = np.stack([-200.0 * np.sin(np.radians(j)), -200.0 - 200.0 * np.cos(np.radians(j))])
    miss = 40000.0 * np.abs(rel[0]) / np.hypot(rel[0], rel[1])
    clear = miss >= 5.0 * NMI
    edge = int(np.flatnonzero(clear[:-1] & clear[1:])[0])
    assert _ranges(b) == [(0.0, edge, "NEAR"), (edge, 360.0 - edge, "NONE"),
                          (360.0 - edge, 360.0, "NEAR")]  # fmt: skip
    assert math.isnan(b.recovery_time)


def test_bands_at_h1_straight_ahead_agree_with_daidalus_time_to_volume() -> None:
    # the current track (direction 0) is red in a region exactly when DAIDALUS's
    # own output puts the straight projection into that level's volume within its
    # alerting time (MID: level 2 and 55 s; NEAR: level 3 and 25 s), record by record
    enc = read_daa(H1)
    _, traffic = enc.traffic_rows()
    rows = np.genfromtxt(GOLD, delimiter=",", skip_header=2, usecols=(0, 6, 7))
    alerter = DO_365B_NO_SUM.alerters[0]
    for step in range(enc.n_steps):
        o, t = int(enc.ownship[step]), traffic[enc.step[traffic] == step]
        search = _Search(enc.position[o], enc.velocity[o], enc.position[t], enc.velocity[t],
                         DO_365B_NO_SUM.bands, DO_365B_NO_SUM.lookahead)  # fmt: skip
        centre = search.max_left
        for level, column in ((2, 1), (3, 2)):
            at = alerter.alerting_times[level - 1]
            conflict_now = rows[step, column] < at
            horizon = DO_365B_NO_SUM.lookahead if conflict_now else at
            green = search.green([(0, alerter.volumes[level - 1], horizon)])
            assert green[centre] == (not conflict_now), (enc.time[step], level)


def test_refused_input_names_the_field() -> None:
    good = ([0, 0, 0], [0, 200, 0], [[0, 20000, 0]], [[0, -200, 0]])
    with pytest.raises(InputError) as err:
        direction_bands([0, 0, 0], [0, 0, 5], *good[2:])
    assert err.value.field == "own_vel"
    with pytest.raises(InputError) as err:
        direction_bands(good[0], good[1], [[0, 1, 2, 3]], good[3])
    assert err.value.field == "traffic_pos"
    with pytest.raises(InputError) as err:
        direction_bands(*good, alerters=[4])
    assert err.value.field == "alerters"
    with pytest.raises(InputError) as err:
        direction_bands(good[0], [np.nan, 1, 0], *good[2:])
    assert err.value.field == "own_vel"
    with pytest.raises(InputError) as err:  # (the alerting takes one; the bands cannot)
        direction_bands(*good, replace(DO_365B_NO_SUM, lookahead=math.inf))
    assert err.value.field == "lookahead"
    sum_config = read_daidalus_config(CONFIGURATIONS / "DO_365B_SUM.conf")
    with pytest.raises(InputError, match="SUM"):
        direction_bands(*good, sum_config)
    with pytest.raises(InputError, match="TCAS"):
        direction_bands(*good, read_daidalus_config(CONFIGURATIONS / "TCAS3D.conf"))
    bare = Alerter("bare", (WcvVolume(),), (55.0,))
    with pytest.raises(InputError) as err:
        direction_bands(*good, DaidalusConfig(alerters=(bare,), corrective_level=1))
    assert err.value.field == "regions"
    with pytest.raises(InputError) as err:
        BandsParameters(step=0.0)
    assert err.value.field == "step"
    with pytest.raises(InputError) as err:
        BandsParameters(ca_factor=1.0)
    assert err.value.field == "ca_factor"
    with pytest.raises(InputError) as err:
        Alerter("x", (WcvVolume(),), (55.0,), ("SOON",))
    assert err.value.field == "regions"


def test_a_bank_angle_gives_its_turn_rate() -> None:
    # g tan(bank) / gs: 30 degrees at 100 m/s turns at 3.24 deg/s
    bank = replace(DO_365B_NO_SUM.bands, turn_rate=0.0, bank_angle=30.0 * DEG)
    rate = 9.80665 * math.tan(30.0 * DEG) / 100.0
    own, vel = np.zeros(3), np.array([0.0, 100.0, 0.0])
    search = _Search(own, vel, np.zeros((1, 3)), np.zeros((1, 3)), bank, 180.0)
    assert search.tstep == pytest.approx(DEG / rate)
    assert math.degrees(rate) == pytest.approx(3.24, abs=0.01)


def test_cli_bands_prints_writes_and_draws(tmp_path: Path, capsys) -> None:
    assert main(["bands", str(H1), "--time", "170"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 2 and out[1].split()[0] == "170.00"
    assert "NEAR" in out[1] and "RECOVERY" in out[1] and "well clear again in" in out[1]
    csv, png = tmp_path / "b.csv", tmp_path / "b.png"
    assert main(["bands", str(H1), "--csv", str(csv), "--plot", str(png)]) == 0
    lines = csv.read_text().splitlines()
    assert lines[0].startswith("Time, Ownship Track, Low, High, Region")
    times = {float(line.split(",")[0]) for line in lines[2:]}
    assert len(times) == 230 and png.stat().st_size > 10_000
    # every record's ranges cover 0 to 360 degrees
    first = [line.split(", ") for line in lines[2:] if float(line.split(",")[0]) == 0.0]
    assert first == [["0.0", "0.0", "0.0", "360.0", "NONE", ""]]
    # instantaneous bands with --turn-rate 0
    assert main(["bands", str(H1), "--time", "150", "--turn-rate", "0deg/s"]) == 0
    assert "NEAR" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (["--time", "1000"], "--time"),
        (["--turn-rate", "fast"], "--turn-rate"),
        (["--lookahead", "-1"], "--lookahead"),
        (["--config", str(CONFIGURATIONS / "DO_365B_SUM.conf")], "--config"),
        (["--config", str(CONFIGURATIONS / "TCAS3D.conf")], "--config"),
        (["--csv", "/no/such/dir/x.csv"], "--csv"),
        (["--plot", "/no/such/dir/x.png"], "--plot"),
    ],
)
def test_cli_bands_refuses_in_one_line(argv: list[str], field: str, capsys) -> None:
    assert main(["bands", str(H1), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0]


def test_limits_left_and_right_clip_the_ranges_and_boundaries_prefer_clear() -> None:
    # 50 degrees left and 20 right in 3-degree steps: DAIDALUS searches 17 and 7
    # steps (51 and 21 degrees) and clips the bands to the limits; outside them
    # the region is UNKNOWN. On a boundary a clear range wins.
    params = replace(DO_365B_NO_SUM.bands, left=50.0 * DEG, right=20.0 * DEG, step=3.0 * DEG)
    b = direction_bands([0, 0, 0], [0, 200, 0], [[0, 20000, 0]], [[0, -200, 0]],
                        parameters=params)  # fmt: skip
    assert _ranges(b) == [(0.0, 9.0, "NEAR"), (9.0, 20.0, "NONE"), (310.0, 351.0, "NONE"),
                          (351.0, 360.0, "NEAR")]  # fmt: skip
    assert b.region_at(math.radians(100.0)) == "UNKNOWN"
    assert b.region_at(math.radians(9.0)) == "NONE" and b.region_at(0.0) == "NEAR"
    assert b.region_at(math.radians(5.0)) == "NEAR"
