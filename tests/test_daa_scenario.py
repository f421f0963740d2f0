"""Tests of uavoid.io.daa_scenario: a DAIDALUS encounter file flown as a scenario."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from uavoid.cli import main
from uavoid.errors import DaaFormatError, InputError, ScenarioError
from uavoid.io.daa import format_xyz, parse_daa, read_daa, uncertainty
from uavoid.io.daa_scenario import (
    DAA_SAFETY_RADIUS,
    DAA_TURN_RATE,
    DAA_VERTICAL_THRESHOLD,
    _fixed_frame,
    daa_scenario,
    flown_states,
    load_daa,
)
from uavoid.io.scenario_file import load_scenario
from uavoid.motion import Straight, Track
from uavoid.sim import simulate
from uavoid.units import DEG, FT, KT, NMI

SCENARIOS = Path(__file__).resolve().parents[2] / "shared" / "daidalus" / "Scenarios"

ONE_STEP = """NAME sx sy sz trk gs vs
[none] [nmi] [nmi] [ft] [deg] [knot] [fpm]
Ownship 1.0 2.0 5000 0 120 0
Intruder 1.0 6.0 5000 180 150 0
"""


def test_h1_ownship_goal_and_limits() -> None:
    s = load_daa(SCENARIOS / "H1.daa")
    assert s.name == "H1" and s.display_units == "nmi"
    np.testing.assert_array_equal(s.position, [0.0, 0.0])
    assert s.heading == pytest.approx(90.0 * DEG)  # course 0 (north)
    assert s.speed == pytest.approx(200.0 * KT)
    assert (s.safety_radius, s.max_turn_rate) == (DAA_SAFETY_RADIUS, DAA_TURN_RATE)
    assert s.safety_radius == pytest.approx(0.66 * NMI) and s.dt == 0.1
    # the goal: the ownship's last record (t = 229 s), 180 s further on at 200 kt
    enc = read_daa(SCENARIOS / "H1.daa")
    pos, _ = _fixed_frame(enc, 0)
    last = pos[enc.ownship[-1]]
    assert s.goal[0] == pytest.approx(last[0], abs=1e-6)
    # (the orthographic plane shortens 37 km of flight by 1.4e-5)
    assert s.goal[1] - last[1] == pytest.approx(180.0 * 200.0 * KT, rel=2e-5)
    assert s.max_time == pytest.approx(3.0 * math.hypot(*s.goal) / s.speed)
    # the records, not the file's name, make its content hash
    assert s.content_hash() == load_daa(SCENARIOS / "H1.daa").content_hash()
    assert s.content_hash() != load_daa(SCENARIOS / "H1_SUM.daa", name="H1").content_hash()
    one, other = parse_daa(ONE_STEP), parse_daa(ONE_STEP.replace("180 150", "180 160"))
    assert daa_scenario(one).content_hash() != daa_scenario(other).content_hash()


@pytest.mark.parametrize("smoothing", [True, False])
def test_recorded_traffic_is_replayed_in_one_fixed_plane(smoothing: bool) -> None:
    enc = read_daa(SCENARIOS / "H1.daa")
    s = daa_scenario(enc, smoothing=smoothing, straight_tol=None)
    (intruder,) = s.intruders
    assert intruder.name == "Intruder" and isinstance(intruder.motion, Track)
    by = {"smoothed_by": "cross-validation"} if smoothing else {}  # (H1 states no noise)
    assert intruder.spec == {"model": "track", "records": 230, "smoothed": smoothing, **by,
                             "line": 4, "least_vertical_separation_m": 0.0}  # fmt: skip
    pos, _ = _fixed_frame(enc, 0)
    recorded = pos[enc.aircraft == 1]
    # clean records: the smoother (cross-validated) keeps them to a few nm
    got = intruder.motion.position(enc.time[:, None])[:, 0]
    np.testing.assert_allclose(got, recorded, rtol=0, atol=1e-6)
    # 600 kt south, as written, to the 0.17 % by which the records' spacing
    # (their generator's earth) differs from it; its meridian, 263 m east of the
    # ownship's, converges on the plane at 9 mm/s
    v = intruder.motion.velocity(100.0)[0]
    assert v[0] == pytest.approx(-0.0086, abs=1e-3)
    assert v[1] == pytest.approx(-600.0 * KT, rel=2e-3)


def test_daa_and_xyz_of_the_same_encounter_give_the_same_scenario() -> None:
    # H0_0_120 as lat/lon and as sx/sy: DAIDALUS's generator projected them about
    # another point, so they differ by metres, not by the frame
    a = load_daa(SCENARIOS / "H0_0_120.daa")
    b = load_daa(SCENARIOS / "H0_0_120.xyz")
    assert a.speed == pytest.approx(b.speed, rel=1e-6)
    assert a.heading == pytest.approx(b.heading, abs=0.1 * DEG)
    np.testing.assert_allclose(a.goal, b.goal, atol=20.0)
    t = np.array([0.0, 60.0, 120.0])[:, None]
    ma, mb = a.intruders[0].motion, b.intruders[0].motion
    np.testing.assert_allclose(ma.position(t), mb.position(t), atol=15.0)
    np.testing.assert_allclose(ma.velocity(t), mb.velocity(t), atol=0.1)


def test_rounded_records_are_smoothed() -> None:
    # a .daa file prints latitude to 1e-6 deg (0.1 m); through 1 s records the
    # interpolating spline turns that into lateral accelerations of 0.3 m/s^2
    t = np.arange(5.0, 115.0, 0.5)[:, None]
    path = SCENARIOS / "H0_0_120.daa"
    rough = load_daa(path, smoothing=False, straight_tol=None).intruders[0].motion
    smooth = load_daa(path, straight_tol=None).intruders[0].motion
    assert np.abs(rough.lateral_acceleration(t)).max() > 0.1
    assert np.abs(smooth.lateral_acceleration(t)).max() < 2e-3


@pytest.mark.parametrize(
    ("name", "rms"),
    [
        ("H0_0_120.xyz", 0.0),
        ("H0_0_120.daa", 0.039),  # the rounding of the printed latitudes
        ("H1.daa", 0.501),  # a great circle at constant speed bends on the plane over 71 km
    ],
)
def test_records_a_line_fits_fly_straight(name: str, rms: float) -> None:
    (intruder,) = load_daa(SCENARIOS / name).intruders
    assert isinstance(intruder.motion, Straight)
    assert intruder.spec["model"] == "straight" and intruder.spec["records"] >= 121
    assert intruder.spec["fit_rms_m"] == pytest.approx(rms, abs=1e-3)
    # the sensor noise of H1_SUM is 29 m: without its stated noise, a smoothed track
    (noisy,) = load_daa(SCENARIOS / "H1_SUM.daa", noise_significance=None).intruders
    assert isinstance(noisy.motion, Track) and noisy.spec["smoothed"]
    with pytest.raises(ScenarioError) as err:
        load_daa(SCENARIOS / name, straight_tol=-1.0)
    assert err.value.field == "straight_tol"


def test_noisy_records_of_a_line_fly_it_within_the_noise_the_file_states() -> None:
    # H1_SUM.daa's intruder is stated to 75.5 m (s_EW_std, s_NS_std 0.0408 nmi) and lies
    # 29.4 m RMS from its line: chi-square 30.7 on 402 degrees of freedom, the line
    s = load_daa(SCENARIOS / "H1_SUM.daa")
    (noisy,) = s.intruders
    assert isinstance(noisy.motion, Straight) and noisy.spec["straight_by"] == "stated noise"
    assert noisy.spec["fit_rms_m"] == pytest.approx(29.39, abs=0.01)
    assert noisy.spec["fit_dof"] == 402 and noisy.spec["fit_chi2"] == pytest.approx(30.74, abs=0.01)
    # the clean file's line (its heading and speed within the noise)
    (clean,) = load_daa(SCENARIOS / "H1.daa").intruders
    assert noisy.motion.heading0[0] == pytest.approx(clean.motion.heading0[0], abs=1e-3)
    assert noisy.motion.speed[0] == pytest.approx(clean.motion.speed[0], rel=2e-3)
    # the test, and the noise stated, are part of what the scenario is made of; a file
    # that states none has no such parameter
    assert s.content["noise_significance"] == 1e-3
    other = load_daa(SCENARIOS / "H1_SUM.daa", noise_significance=0.01)
    assert s.content_hash() != other.content_hash()
    assert "noise_significance" not in load_daa(SCENARIOS / "H1.daa").content


def _sum_file(turn_deg_s: float, noise_m: float, stated_m: str) -> str:
    """An ownship and one intruder recorded every 2 s with noise, and that noise stated."""
    rng = np.random.default_rng(7)
    rows = ["NAME sx sy sz vx vy vz time s_EW_std s_NS_std s_EN_std",
            "[none] [m] [m] [ft] [m/s] [m/s] [fpm] [s] [m] [m] [m]"]  # fmt: skip
    w, v = math.radians(turn_deg_s), 60.0
    for k in range(60):
        t = 2.0 * k
        rows.append(f"Own 0.0 {v * t} 5000 0 {v} 0 {t} 0 0 0")
        psi = math.pi - w * t  # (flying west, turning right)
        if w == 0.0:
            x, y = 9000.0 - v * t, 4000.0
        else:
            x, y = 9000.0 - v / w * math.sin(psi), 4000.0 + v / w * (math.cos(psi) + 1.0)
        x, y = x + noise_m * rng.standard_normal(), y + noise_m * rng.standard_normal()
        vel = f"{v * math.cos(psi)} {v * math.sin(psi)}"
        rows.append(f"Traffic {x} {y} 5000 {vel} 0 {t} {stated_m} {stated_m} 0")
    return "\n".join(rows) + "\n"


def test_the_noise_test_keeps_a_turn_a_track_and_needs_the_noise_stated() -> None:
    line = daa_scenario(parse_daa(_sum_file(0.0, 20.0, "25")))
    assert line.intruders[0].spec["straight_by"] == "stated noise"
    assert line.intruders[0].spec["fit_chi2"] < 116 + 3.1 * math.sqrt(2 * 116)
    # a turn of 0.5 deg/s bends the records by hundreds of m: far beyond 25 m of noise
    turn = daa_scenario(parse_daa(_sum_file(0.5, 20.0, "25")))
    assert isinstance(turn.intruders[0].motion, Track)
    assert turn.intruders[0].spec["model"] == "track"
    # noise stated as 0 (or not at all, or the test off): the RMS tolerance alone
    quiet = parse_daa(_sum_file(0.0, 20.0, "0"))
    noisy = parse_daa(_sum_file(0.0, 20.0, "25"))
    for s in (daa_scenario(quiet), daa_scenario(noisy, noise_significance=None)):
        assert isinstance(s.intruders[0].motion, Track)
    # a stated deviation below 0, or not finite, is an error of that column and line
    with pytest.raises(DaaFormatError, match="position uncertainty") as err:
        daa_scenario(parse_daa(_sum_file(0.0, 20.0, "-25"), source="n.xyz"))
    assert (err.value.field, err.value.line) == ("s_EW_std", 4)
    for bad in (0.0, 1.0, -0.1, math.nan):
        with pytest.raises(ScenarioError) as serr:
            daa_scenario(parse_daa(_sum_file(0.0, 20.0, "25")), noise_significance=bad)
        assert serr.value.field == "noise_significance"


def test_a_file_of_one_time_flies_straight() -> None:
    s = daa_scenario(parse_daa(ONE_STEP, source=None), goal_after=100.0)
    assert s.name == "daa" and s.heading == pytest.approx(90.0 * DEG)
    np.testing.assert_allclose(s.goal, [0.0, 100.0 * 120.0 * KT], atol=1e-9)
    (intruder,) = s.intruders
    assert isinstance(intruder.motion, Straight)
    np.testing.assert_allclose(intruder.motion.position(10.0)[0],
                               [0.0, 4.0 * NMI - 10.0 * 150.0 * KT], atol=1e-9)  # fmt: skip
    assert intruder.spec == {
        "model": "straight",
        "records": 1,
        "line": 4,
        "least_vertical_separation_m": 0.0,
    }


LAYERED = """NAME sx sy sz trk gs vs time
[none] [nmi] [nmi] [ft] [deg] [knot] [fpm] [s]
Ownship 0.0 0.0 5000 0 120 0 0
High 0.0 6.0 5460 180 120 0 0
Climber 0.5 6.0 3000 180 120 1000 0
Ownship 0.0 0.04 5000 0 120 0 1.2
High 0.0 5.96 5460 180 120 0 1.2
Climber 0.5 5.96 3020 180 120 1000 1.2
"""


def test_traffic_vertically_clear_all_flight_long_is_left_out() -> None:
    # High stays 460 ft above; Climber, 2000 ft below at first, climbs through 5000 ft
    # after 120 s (its last record's 1000 fpm flown on): only Climber is an intruder
    assert DAA_VERTICAL_THRESHOLD == pytest.approx(450.0 * FT)
    s = daa_scenario(parse_daa(LAYERED))
    assert [i.name for i in s.intruders] == ["Climber"]
    assert "left out" in s.description and "'High'" in s.description
    assert s.intruders[0].spec["least_vertical_separation_m"] == pytest.approx(0.0, abs=1e-9)
    # 10 ft higher a threshold, or none, and High is traffic too
    for kept in (daa_scenario(parse_daa(LAYERED), vertical_threshold=470 * FT),
                 daa_scenario(parse_daa(LAYERED), vertical_threshold=None)):  # fmt: skip
        assert [i.name for i in kept.intruders] == ["High", "Climber"]
        assert kept.intruders[0].spec["least_vertical_separation_m"] == pytest.approx(460 * FT)
    # with the goal 100 s after the last record, the flight ends with Climber still 313 ft
    # below the ownship: left out under a 250 ft threshold
    soon = daa_scenario(parse_daa(LAYERED), goal_after=100.0, vertical_threshold=250 * FT)
    assert [i.name for i in soon.intruders] == []
    assert "'Climber'" in soon.description
    res = simulate(soon, "near-optimal", record=False)  # no traffic: straight to the goal
    assert res.arrived[0] and res.turn_rate_sign_changes[0] == 0
    # altitudes are part of the records: another altitude, another content hash
    other = daa_scenario(parse_daa(LAYERED.replace("5460", "5470")), vertical_threshold=None)
    assert other.content_hash() != kept.content_hash()
    with pytest.raises(ScenarioError) as err:
        daa_scenario(parse_daa(LAYERED), vertical_threshold=-1.0)
    assert err.value.field == "vertical_threshold"


def test_vertical_filter_is_exact_and_does_not_grow_with_the_time_span() -> None:
    # Diver, 500 ft above, descends through the ownship's altitude at 0.25 s after 1 s
    # records: least separation exactly 0 (a grid of seconds read 1000 fpm x 0.25 s)
    diver = """NAME sx sy sz trk gs vs time
[none] [nmi] [nmi] [ft] [deg] [knot] [fpm] [s]
Ownship 0.0 0.0 5000 0 120 0 0
Diver 0.0 6.0 5500 180 120 -120000 0
Ownship 0.0 0.04 5000 0 120 0 1
Diver 0.0 5.96 3500 180 120 -120000 1
"""
    s = daa_scenario(parse_daa(diver), vertical_threshold=1.0)
    assert s.intruders[0].spec["least_vertical_separation_m"] == 0.0
    # records 1e9 s apart: the filter used to sample every second in between (8 GB)
    far = LAYERED.replace(" 1.2\n", " 1e9\n")
    s = daa_scenario(parse_daa(far), vertical_threshold=None)
    assert [i.name for i in s.intruders] == ["High", "Climber"]
    assert s.intruders[0].spec["least_vertical_separation_m"] == pytest.approx(460 * FT)


def test_cli_zthr(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = tmp_path / "layered.xyz"
    path.write_text(LAYERED)
    assert main(["run", str(path), "--dt", "0.5 s"]) == 0
    assert main(["run", str(path), "--dt", "0.5 s", "--zthr", "none"]) == 0
    assert main(["scenarios", str(path)]) == 0
    out = capsys.readouterr().out
    assert "left out" in out and "'High'" in out


def test_errors_name_the_line_or_the_parameter() -> None:
    with pytest.raises(DaaFormatError, match="only the ownship") as err:
        daa_scenario(parse_daa(ONE_STEP.rsplit("\n", 2)[0], source="x.daa"))
    assert err.value.line == 3
    still = ONE_STEP.replace("0 120 0", "0 0 0")
    with pytest.raises(DaaFormatError, match="must move") as err:
        daa_scenario(parse_daa(still, source="x.daa"))
    assert (err.value.field, err.value.line) == ("gs", 3)
    for key, value in (("goal_after", -1.0), ("goal_after", math.nan), ("safety_radius", 0.0),
                       ("max_turn_rate", -1.0)):  # fmt: skip
        with pytest.raises(ScenarioError) as serr:
            daa_scenario(parse_daa(ONE_STEP), **{key: value})
        assert serr.value.field == key


@pytest.mark.parametrize("name", ["H1.daa", "C0_0_120.daa"])
def test_recordings_of_straight_traffic_are_flown_without_chattering(name: str) -> None:
    s = load_daa(SCENARIOS / name)
    res = simulate(s, "near-optimal", record=False)
    assert res.arrived[0]
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    assert res.turn_rate_sign_changes[0] <= 1


def test_cli_flies_noisy_straight_traffic_straight(capsys: pytest.CaptureFixture[str]) -> None:
    # by the noise the file states (the default), or ignoring it by a looser RMS tolerance
    base = ["run", str(SCENARIOS / "H1_SUM.daa"), "--dt", "0.5 s"]
    for extra in ([], ["--noise-test", "none", "--straight-tol", "30 m"],
                  ["--straight-tol", "none"]):  # fmt: skip
        assert main(base + extra) == 0
        out = capsys.readouterr().out
        assert "(kept)" in out and "u sign changes        1" in out


def test_every_command_reads_a_daa_file_by_its_suffix(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    s = load_scenario(str(SCENARIOS / "H0_0_120.daa"))
    assert s.content_hash() == load_daa(SCENARIOS / "H0_0_120.daa").content_hash()
    files = f"{SCENARIOS / 'H0_0_120.xyz'},{SCENARIOS / 'C1_0_120.daa'}"
    argv = ["compare", "--scenarios", files, "--laws", "near-optimal", "--out", str(tmp_path)]
    assert main(argv) == 0
    assert "2/2" in capsys.readouterr().out
    with pytest.raises(DaaFormatError):
        load_scenario(str(tmp_path / "campaign.csv.daa"))


def test_cli_runs_a_daa_file(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["run", str(SCENARIOS / "H0_0_120.xyz"), "--rp", "4000 ft", "--turn-rate",
            "3 deg/s", "--goal-after", "120 s", "--dt", "0.5 s"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "H0_0_120" in out and "Rp = 0.6583 NM" in out and "(kept)" in out
    # and DO-365 horizontal well clear, flown and in the file's own flight
    assert main(["run", str(SCENARIOS / "H1.daa"), "--dt", "0.5 s"]) == 0
    line, alerts = capsys.readouterr().out.splitlines()[-2:]
    assert line.startswith("well clear            kept (DO-365 horizontal")
    assert line.endswith("the file's flight: lost at 39 of 230 records, 165-203 s")
    # and DAIDALUS's alert levels: the law turns before any is raised; the file's, its gold
    assert alerts.startswith("alerts                none (DAIDALUS's DO_365B alerting, horizontal")
    assert alerts.endswith("the file's flight: highest warning (from 142 s), alerted 112-205 s")


def test_cli_alert_times_are_in_the_files_clock(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # a file whose clock starts at 1000 s, flown straight on: the flight raises the file's
    # alerts, at the file's times
    lines = (SCENARIOS / "H0_0_120.xyz").read_text().splitlines()
    for i, line in enumerate(lines):
        if line.startswith(("Ownship", "Intruder")):
            cells = line.split(", ")
            cells[9] = f"{float(cells[9]) + 1000.0:g}"
            lines[i] = ", ".join(cells)
    path = tmp_path / "late.xyz"
    path.write_text("\n".join(lines) + "\n")
    assert main(["run", str(path), "--law", "goal", "--dt", "0.5 s"]) == 0
    alerts = capsys.readouterr().out.splitlines()[-1]
    flown, in_file = alerts.split("; the file's flight: ")
    assert in_file == "highest warning (from 1041 s), alerted 1011-1107 s"
    assert flown.startswith(f"alerts                {in_file} (DAIDALUS's DO_365B alerting")


def test_flown_well_clear_is_judged_on_the_recorded_flight() -> None:
    from uavoid.sim.well_clear import horizontal_wcv_time

    s = load_daa(SCENARIOS / "C1_0_120.daa")
    seconds, wcv = horizontal_wcv_time(simulate(s, "near-optimal", dt=0.5)[0], s)
    assert seconds == 0.0 and not wcv.any()
    # flying straight on (the goal law) is in violation from 68 s, as the file's flight
    straight = simulate(s, "goal", dt=0.5)[0]
    seconds, wcv = horizontal_wcv_time(straight, s)
    assert 40.0 < seconds < 50.0 and straight.t[wcv][0] == pytest.approx(68.0, abs=1.0)
    with pytest.raises(InputError, match="recorded"):
        horizontal_wcv_time(simulate(s, "goal", dt=0.5, record=False)[0], s)


def test_flown_alert_levels_of_straight_flight_are_daidalus_gold() -> None:
    """Flying H1.daa's ownship straight on raises, at each record, DAIDALUS's own levels."""
    from uavoid.sim.well_clear import horizontal_alert_levels

    gold = (SCENARIOS.parent / "gold" / "DaidalusqAlerting-no_sum.csv").read_text()
    want = [int(row.split(",")[4]) for row in gold.splitlines()[2:]]
    s = load_daa(SCENARIOS / "H1.daa")
    times, levels = horizontal_alert_levels(simulate(s, "goal", dt=0.5)[0], s)
    assert levels.shape == (times.size, 1) and levels.dtype == np.int64
    np.testing.assert_array_equal(times[: len(want)], np.arange(len(want)))
    np.testing.assert_array_equal(levels[: len(want), 0], want)
    assert not levels[len(want) :].any()  # (the flight goes on to its goal, past the file)
    # the law raises none
    _, levels = horizontal_alert_levels(simulate(s, "near-optimal", dt=0.5)[0], s)
    assert not levels.any()
    with pytest.raises(InputError, match="recorded"):
        horizontal_alert_levels(simulate(s, "goal", dt=0.5, record=False)[0], s)
    with pytest.raises(InputError) as err:
        horizontal_alert_levels(simulate(s, "goal", dt=0.5)[0], s, period=0.0)
    assert err.value.field == "period"


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["run", "paper-head-on", "--rp", "1 nmi"], "--rp"),
        (["run", str(SCENARIOS / "H1.daa"), "--rp", "-1 ft"], "--rp"),
        (["run", str(SCENARIOS / "H1.daa"), "--turn-rate", "3 ft"], "--turn-rate"),
        (["run", str(SCENARIOS / "H1.daa"), "--goal-after", "-5 s"], "--goal-after"),
        (["run", str(SCENARIOS / "H1.daa"), "--straight-tol", "-1 m"], "--straight-tol"),
        (["run", str(SCENARIOS / "H1.daa"), "--zthr", "-1 ft"], "--zthr"),
        (["run", str(SCENARIOS / "H1.daa"), "--zthr", "3 kt"], "--zthr"),
        (["run", "paper-head-on", "--zthr", "none"], "--zthr"),
        (["run", str(SCENARIOS / "H1_SUM.daa"), "--noise-test", "1.5"], "--noise-test"),
        (["run", str(SCENARIOS / "H1_SUM.daa"), "--noise-test", "3 ft"], "--noise-test"),
        (["run", "no-such-file.daa"], "no-such-file.daa"),
    ],
)
def test_cli_errors_are_one_line(
    argv: list[str], needle: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def test_noisy_turning_traffic_is_smoothed_to_the_stated_noise() -> None:
    # a 0.5 deg/s turn under 20 m of noise stated as 25 m: smoothed to that noise, its
    # lateral acceleration is the turn's (0.52 m/s^2) nearly; cross-validated, 1.5
    noisy = parse_daa(_sum_file(0.5, 20.0, "25"))
    told = daa_scenario(noisy)
    cv = daa_scenario(noisy, stated_noise=False)
    assert told.intruders[0].spec["smoothed_by"] == "stated noise"
    assert cv.intruders[0].spec["smoothed_by"] == "cross-validation"
    t = np.arange(20.0, 100.0, 0.5)
    a_told = np.abs(told.intruders[0].motion.lateral_acceleration(t)).max()
    a_cv = np.abs(cv.intruders[0].motion.lateral_acceleration(t)).max()
    assert a_told < 0.7 < a_cv
    # the choice is part of the scenario (for a file that states noise; not otherwise)
    assert told.content_hash() != cv.content_hash()
    assert (
        told.content["stated_noise"] is True
        and "stated_noise" not in load_daa(SCENARIOS / "H1.daa").content
    )
    # H1_SUM's intruder as a track smoothed to its stated noise is its line again
    s = load_daa(SCENARIOS / "H1_SUM.daa", straight_tol=None, noise_significance=None)
    assert np.abs(s.intruders[0].motion.lateral_acceleration(t)).max() < 1e-6


def test_the_unmitigated_flight_written_as_xyz_gives_daidalus_own_alerts(tmp_path: Path) -> None:
    """H1.daa flown straight to its goal ('goal' law), written and read back: DAIDALUS's levels."""
    out = tmp_path / "h1.xyz"
    assert main(["run", str(SCENARIOS / "H1.daa"), "--law", "goal", "--xyz", str(out)]) == 0
    enc = read_daa(out)
    assert not enc.geodetic and enc.names == ("Ownship", "Intruder")
    assert enc.time[0] == 0.0 and np.all(np.diff(enc.time) == 1.0)
    original = read_daa(SCENARIOS / "H1.daa")
    assert np.allclose(enc.position[:2, 2], original.position[:2, 2], atol=1e-4)  # (17000 ft)
    table = tmp_path / "h1.csv"
    assert main(["conflicts", str(out), "--csv", str(table)]) == 0
    gold = SCENARIOS.parent / "gold" / "DaidalusqAlerting-no_sum.csv"
    want = {float(r.split(",")[0]): r.split(",")[4] for r in gold.read_text().splitlines()[2:]}
    got = {float(r.split(",")[0]): r.split(",")[4] for r in table.read_text().splitlines()[2:]}
    assert len(want) == 230 and all(got[t] == level for t, level in want.items())
    # the law's flight, written the same way, raises no alert at all
    mitigated = tmp_path / "h1_flown.xyz"
    assert main(["run", str(SCENARIOS / "H1.daa"), "--xyz", str(mitigated)]) == 0
    assert main(["conflicts", str(mitigated), "--csv", str(table)]) == 0
    assert {r.split(",")[4] for r in table.read_text().splitlines()[2:]} == {" 0"}


def test_flown_states_of_a_synthetic_scenario_are_co_altitude() -> None:
    s = load_scenario("paper-crossing")
    result = simulate(s, "near-optimal")[0]
    names, times, position, velocity, _ = flown_states(result, s, period=2.0)
    assert names == ["ownship", "intruder"] and times[1] - times[0] == pytest.approx(2.0)
    np.testing.assert_allclose(position[0, 0, :2], s.position)
    np.testing.assert_allclose(np.hypot(velocity[:, 0, 0], velocity[:, 0, 1]), s.speed)
    np.testing.assert_allclose(position[:, 1, :2], s.intruders[0].motion.position(times))
    assert not np.any(position[..., 2]) and not np.any(velocity[..., 2])
    text = format_xyz(names, times, position, velocity)
    back = parse_daa(text)
    own, traffic = back.traffic_rows()
    np.testing.assert_allclose(back.position[traffic, :2], position[:, 1, :2], atol=2e-3)
    np.testing.assert_allclose(back.velocity[own, :2], velocity[:, 0, :2], atol=1e-3)
    with pytest.raises(InputError) as err:
        format_xyz(["own ship", "x"], times, position, velocity)
    assert err.value.field == "names"
    with pytest.raises(InputError) as err:
        format_xyz(names, times[::-1], position, velocity)
    assert err.value.field == "times"
    with pytest.raises(InputError) as err:
        format_xyz(names, times, position[:, :1], velocity)
    assert err.value.field == "position"
    with pytest.raises(InputError):
        flown_states(simulate(s, "goal", record=False)[0], s)


def test_run_config_judges_the_flight_in_3d(capsys) -> None:
    """uavoid run --config: the flight as DAIDALUS reads it, and the file's, under a .conf."""
    configurations = SCENARIOS.parent / "Configurations"
    h1 = str(SCENARIOS / "H1.daa")

    def line(*argv: str) -> str:
        assert main(["run", *argv]) == 0
        return capsys.readouterr().out.splitlines()[-1]

    no_sum = str(configurations / "DO_365B_no_SUM.conf")
    # flown straight on, the flight reads as the file does (DAIDALUS's gold levels)
    straight = line(h1, "--law", "goal", "--config", no_sum)
    assert straight.startswith(
        "alerts, DO_365B_no_SUM highest warning (from 142 s), alerted 112-205 s"
    )
    assert straight.endswith("the file's flight: highest warning (from 142 s), alerted 112-205 s")
    # near-optimal keeps DO-365's well clear, but at 17000 ft TCAS II's RA (DMOD 0.8 nmi >
    # DTHR 0.66 nmi) still fires; with Rp = 0.9 nmi only a TA is left
    assert line(h1, "--config", no_sum).startswith("alerts, DO_365B_no_SUM none (3-D")
    tcas = str(configurations / "TCAS3D.conf")
    assert line(h1, "--config", tcas).startswith("alerts, TCAS3D        highest level 2")
    assert line(h1, "--config", tcas, "--rp", "0.9 nmi").startswith(
        "alerts, TCAS3D        highest level 1"
    )
    # any scenario, co-altitude, and no file's flight to compare
    crossing = line("paper-crossing", "--config", no_sum)
    assert crossing.startswith("alerts, DO_365B_no_SUM highest corrective (from 0 s)")
    assert "file's flight" not in crossing
    assert main(["run", "paper-crossing", "--config", str(SCENARIOS / "missing.conf")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot read" in err


def test_the_uncertainty_columns_are_written_back(tmp_path: Path) -> None:
    out = tmp_path / "h1_sum.xyz"
    assert main(["run", str(SCENARIOS / "H1_SUM.daa"), "--dt", "0.5 s", "--xyz", str(out)]) == 0
    original, written = read_daa(SCENARIOS / "H1_SUM.daa"), read_daa(out)
    assert written.extras["alerter"].tolist() == [1.0] * written.n_rows
    # at a record's time, the aircraft's own record's
    std, back = uncertainty(original), uncertainty(written)
    assert std is not None and back is not None
    assert written.names == original.names
    times = original.time[original.step]
    where = {(a, t): row for row, (a, t) in enumerate(zip(original.aircraft, times, strict=True))}
    pairs = [
        (row, where[key])
        for row, key in enumerate(zip(written.aircraft, written.time[written.step], strict=True))
        if key in where
    ]
    assert len(pairs) == original.n_rows
    mine, theirs = np.array(pairs).T
    np.testing.assert_allclose(back[mine], std[theirs], rtol=1e-9, atol=1e-9)


def test_format_xyz_extras() -> None:
    names, times = ["own", "other"], [0.0, 1.0]
    position = np.zeros((2, 2, 3))
    position[:, 1, 0] = 1852.0
    velocity = np.zeros((2, 2, 3))
    extras = {"alerter": (np.ones((2, 2)), "none"), "s_EW_std": (np.full((2, 2), 3.5), "m")}
    back = parse_daa(format_xyz(names, times, position, velocity, extras))
    assert back.extras["alerter"].tolist() == [1.0] * 4
    assert back.extras["s_EW_std"].tolist() == [3.5] * 4
    for bad, field in (
        ({"sx": (np.ones((2, 2)), "m")}, "extras"),
        ({"bad name": (np.ones((2, 2)), "m")}, "extras"),
        ({"x_std": (np.ones((2, 3)), "m")}, "x_std"),
        ({"x_std": (np.full((2, 2), np.nan), "m")}, "x_std"),
        ({"x_std": (np.ones((2, 2)), "m s")}, "x_std"),
    ):
        with pytest.raises(InputError) as err:
            format_xyz(names, times, position, velocity, bad)
        assert err.value.field == field
