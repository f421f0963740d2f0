"""Scenario files: built-ins, units, errors naming file/line/key/value, content hashes."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from uavoid.errors import ScenarioError
from uavoid.io.scenario_file import (
    FILE_HASH_KEY,
    builtin_ids,
    builtin_path,
    load_scenario,
    load_scenario_text,
    scenario_to_toml,
)
from uavoid.scenario import Intruder, Scenario
from uavoid.scenarios import PAPER_SCENARIOS
from uavoid.units import FT

BASE = builtin_path("paper-turning").read_text()


def test_builtin_ids_are_the_paper_cases() -> None:
    assert builtin_ids()[: len(PAPER_SCENARIOS)] == list(PAPER_SCENARIOS)
    assert set(PAPER_SCENARIOS) <= set(builtin_ids())


@pytest.mark.parametrize("scenario_id", PAPER_SCENARIOS)
def test_every_builtin_loads_with_the_paper_values(scenario_id: str) -> None:
    s = load_scenario(scenario_id)
    assert s.name == scenario_id
    assert s.display_units == "ft"
    assert s.speed == pytest.approx(337 * FT, rel=1e-15)
    assert s.safety_radius == pytest.approx(6000 * FT, rel=1e-15)
    assert s.goal == pytest.approx([0.0, 60760 * FT], rel=1e-15)
    assert s.position.tolist() == [0.0, 0.0]
    assert s.heading == pytest.approx(np.pi / 2)
    assert (s.max_turn_rate, s.dt, s.max_time) == (0.1, 0.1, 600.0)
    assert s.goal_tolerance == pytest.approx(100 * FT)
    assert "project" in s.description  # placements are ours, and say so
    assert s.intruders
    assert Path(s.source or "").name == f"{scenario_id}.toml"
    # every moving intruder flies at V
    for intruder in s.intruders:
        v = intruder.motion.velocity(0.0)[0]
        assert np.hypot(*v) in (0.0, pytest.approx(337 * FT))
    # versioned alias
    assert load_scenario(f"{scenario_id}-v1").content_hash() == s.content_hash()


def test_builtin_intruders_in_the_library_frame() -> None:
    head_on = load_scenario("paper-head-on").intruders[0].motion
    assert head_on.velocity(0.0)[0] == pytest.approx([0.0, -337 * FT], abs=1e-12)
    crossing = load_scenario("paper-crossing").intruders[0].motion
    assert crossing.velocity(0.0)[0] == pytest.approx([-337 * FT, 0.0], abs=1e-12)
    turning = load_scenario("paper-turning").intruders[0].motion
    # positive lateral acceleration in the file is a right turn: negative inside
    assert turning.lateral_acceleration(0.0)[0] == pytest.approx(-3.37 * FT)
    multi = load_scenario("paper-static-multi")
    assert [i.name for i in multi.intruders] == ["obstacle-1", "obstacle-2", "obstacle-3"]
    assert multi.traffic.position(0.0)[1] == pytest.approx([4000 * FT, 31000 * FT])


def test_units_and_bare_si_numbers_agree() -> None:
    a = load_scenario_text(BASE)
    b = load_scenario_text(
        BASE.replace('speed = "337 ft/s"\nmax', f"speed = {337 * FT!r}\nmax").replace(
            'radius = "6000 ft"', 'radius = "0.9874730021598272 nmi"'
        )
    )
    assert b.speed == a.speed
    assert b.safety_radius == pytest.approx(a.safety_radius, rel=1e-14)


def _error(text: str, tmp_path: Path) -> ScenarioError:
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    err = info.value
    assert err.source == str(path)
    return err


def _line_of(text: str, fragment: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), start=1) if fragment in line)


@pytest.mark.parametrize(
    ("old", "new", "field", "value"),
    [
        ('speed = "337 ft/s"\nmax', 'speed = "337 ft"\nmax', "ownship.speed", "337 ft"),
        ('speed = "337 ft/s"\nmax', 'speed = "-337 ft/s"\nmax', "ownship.speed", "-337 ft/s"),
        ('dt = "0.1 s"', 'dt = "0 s"', "simulation.dt", "0 s"),
        ('dt = "0.1 s"', 'dt = "601 s"', "simulation.dt", "601 s"),
        ('dt = "0.1 s"', 'dt = "1e-9 s"', "simulation.dt", "1e-9 s"),  # (too many steps)
        # (beyond MAX_SPEED and MAX_LENGTH: squares overflowed, and NaN was reported)
        ('speed = "337 ft/s"\nmax', 'speed = "1e300 ft/s"\nmax', "ownship.speed",
         "1e300 ft/s"),
        ('goal = ["0 ft", "60760 ft"]', 'goal = ["0 ft", "1e300 ft"]', "ownship.goal",
         ["0 ft", "1e300 ft"]),
        ('position = ["-26430 ft", "17590 ft"]', 'position = ["-1e300 ft", "17590 ft"]',
         "intruders[0].position", ["-1e300 ft", "17590 ft"]),
        ('speed = "337 ft/s"\nlateral', 'speed = "1e300 ft/s"\nlateral', "intruders[0].speed",
         "1e300 ft/s"),
        ('max_time = "600 s"', 'max_time = "-1 s"', "simulation.max_time", "-1 s"),
        ('"0.1 rad/s"', '"0 deg/s"', "ownship.max_turn_rate", "0 deg/s"),
        # (a turn of a year: the law's predictions at its end took hours a step)
        ('"0.1 rad/s"', '"1e-6 rad/s"', "ownship.max_turn_rate", "1e-6 rad/s"),
        ('radius = "6000 ft"', 'radius = "0 ft"', "separation.radius", "0 ft"),
        # (a micrometre: near-optimal flew straight through the paper's crossing intruder)
        ('radius = "6000 ft"', 'radius = "1e-6 m"', "separation.radius", "1e-6 m"),
        ('goal_tolerance = "100 ft"', 'goal_tolerance = "-1 ft"', "ownship.goal_tolerance",
         "-1 ft"),
        ('display_units = "ft"', 'display_units = "yd"', "display_units", "yd"),
        ('motion = "turn"', 'motion = "spiral"', "intruders[0].motion", "spiral"),
        ('course = "38.35 deg"', 'course = "38.35 ft"', "intruders[0].course", "38.35 ft"),
        ('course = "0 deg"', 'course = "north"', "ownship.course", "north"),
        ('dt = "0.1 s"', 'step = "0.1 s"', "simulation.step", "0.1 s"),
        ('display_units = "ft"', 'units = "ft"', "units", "ft"),
        ('course = "38.35 deg"', 'heading = "38.35 deg"', "intruders[0].heading", "38.35 deg"),
        ('goal = ["0 ft", "60760 ft"]', 'goal = ["0 ft", "50 ft"]', "ownship.goal",
         ["0 ft", "50 ft"]),
        ('goal = ["0 ft", "60760 ft"]', 'goal = ["0 ft", "x"]', "ownship.goal[1]", "x"),
        ('position = ["-26430 ft", "17590 ft"]', 'position = ["-2000 ft", "1000 ft"]',
         "intruders[0].position", ["-2000 ft", "1000 ft"]),
        ('name = "intruder"', 'name = 7', "intruders[0].name", 7),
    ],
)  # fmt: skip
def test_errors_name_file_line_key_and_value(
    old: str, new: str, field: str, value: object, tmp_path: Path
) -> None:
    assert old in BASE
    text = BASE.replace(old, new, 1)
    err = _error(text, tmp_path)
    assert err.field == field
    assert err.has_value and err.value == value
    assert err.line == _line_of(text, new.split("\n")[0])
    assert field in str(err) and str(err).startswith(f"{err.source}:{err.line}: ")


@pytest.mark.parametrize(
    ("old", "field", "header"),
    [
        ('dt = "0.1 s"\n', "simulation.dt", "[simulation]"),
        ('speed = "337 ft/s"\nmax', "ownship.speed", "[ownship]"),
        ('lateral_acceleration = "3.37 ft/s^2"  # positive = right turn\n',
         "intruders[0].lateral_acceleration", "[[intruders]]"),
        ('motion = "turn"\n', "intruders[0].motion", "[[intruders]]"),
    ],
)  # fmt: skip
def test_missing_keys_name_the_key_and_the_table_line(
    old: str, field: str, header: str, tmp_path: Path
) -> None:
    text = BASE.replace(old, "max" if old.endswith("max") else "", 1)
    err = _error(text, tmp_path)
    assert err.field == field
    assert "missing" in err.message
    assert err.line == _line_of(text, header)


def test_missing_table(tmp_path: Path) -> None:
    text = BASE.replace('[separation]\nradius = "6000 ft"\n', "")
    err = _error(text, tmp_path)
    assert err.field == "separation" and "missing" in err.message


def test_intruder_index_counts_tables_from_zero(tmp_path: Path) -> None:
    text = builtin_path("paper-static-multi").read_text()
    text = text.replace('["4000 ft", "31000 ft"]', '["4000 ft", "31000 s"]')
    err = _error(text, tmp_path)
    assert err.field == "intruders[1].position[1]"
    assert err.value == "31000 s"
    assert err.line == _line_of(text, "31000 s")


def test_toml_syntax_error_gives_the_line(tmp_path: Path) -> None:
    text = BASE.replace('radius = "6000 ft"', "radius = 6000 ft")
    err = _error(text, tmp_path)
    assert "TOML" in err.message
    assert err.line == _line_of(text, "radius = 6000 ft")


def test_unknown_builtin_or_missing_file() -> None:
    with pytest.raises(ScenarioError, match="paper-head-on"):
        load_scenario("no-such-scenario")
    with pytest.raises(ScenarioError, match="built-in"):
        builtin_path("nope")
    for bad in (5, None):  # (os.fspath's TypeError before)
        with pytest.raises(ScenarioError, match="expected a scenario id or a file path"):
            load_scenario(bad)  # type: ignore[arg-type]


def test_random_suite_encounters_load_by_the_name_compare_prints(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from uavoid.suite import random_suite

    wanted = random_suite(8, seed=3)[7]
    got = load_scenario("random-s3-0007")
    assert got.name == wanted.name == "random-s3-0007"
    assert got.content_hash() == wanted.content_hash()
    # a file of that name is read instead
    monkeypatch.chdir(tmp_path)
    Path("random-s3-0007").write_text(BASE)
    assert load_scenario("random-s3-0007").name == "paper-turning"


def test_goal_inside_a_static_obstacle_is_an_error(tmp_path: Path) -> None:
    text = builtin_path("paper-static-single").read_text()
    text = text.replace('["500 ft", "30380 ft"]', '["500 ft", "58000 ft"]')
    err = _error(text, tmp_path)
    assert err.field == "intruders[0].position" and "goal" in err.message


def test_no_intruders_is_allowed() -> None:
    text = BASE[: BASE.index("[[intruders]]")]
    assert load_scenario_text(text).intruders == ()


def test_content_hash_ignores_comments_and_whitespace_only() -> None:
    s = load_scenario_text(BASE)
    assert s.content["ownship"]["speed"] == "337 ft/s"
    noisy = "# a comment\n\n" + BASE.replace(" = ", "   =   ").replace("\n[", "\n\n  # x\n[")
    assert load_scenario_text(noisy).content_hash() == s.content_hash()
    changed = {
        "speed": BASE.replace('speed = "337 ft/s"\nmax', 'speed = "338 ft/s"\nmax'),
        "tolerance": BASE.replace('"100 ft"', '"101 ft"'),
        "course": BASE.replace('"38.35 deg"', '"38.36 deg"'),
        "description": BASE.replace("Paper case 3", "Paper case three"),
    }
    hashes = {k: load_scenario_text(v).content_hash() for k, v in changed.items()}
    assert s.content_hash() not in hashes.values()
    assert len(set(hashes.values())) == len(hashes)


def test_relative_files_resolve_against_the_scenario_folder_and_are_hashed(
    tmp_path: Path,
) -> None:
    folder = tmp_path / "enc"
    folder.mkdir()
    table = folder / "accel.csv"
    table.write_text("time,lateral_acceleration\n[s],[ft/s^2]\n0,0\n30,3.37\n")
    text = BASE.replace('motion = "turn"', 'motion = "table-turn"\nfile = "accel.csv"').replace(
        'lateral_acceleration = "3.37 ft/s^2"  # positive = right turn\n', ""
    )
    path = folder / "s.toml"
    path.write_text(text)
    first = load_scenario(path)
    assert set(first.content[FILE_HASH_KEY]) == {"intruders[0].file"}
    assert first.intruders[0].motion.name == "table-turn"
    table.write_text("time,lateral_acceleration\n[s],[ft/s^2]\n0,0\n30,3.38\n")
    assert load_scenario(path).content_hash() != first.content_hash()
    table.unlink()
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.field == "intruders[0].file"


def test_scenario_validation_in_code() -> None:
    s = load_scenario("paper-head-on")
    with pytest.raises(ScenarioError) as info:
        dataclasses.replace(s, dt=-1.0)
    assert info.value.field == "dt"
    with pytest.raises(ScenarioError):
        dataclasses.replace(s, intruders=(s.intruders[0], s.intruders[0]))  # same name
    assert not s.position.flags.writeable


def test_scenario_to_toml_round_trips() -> None:
    for scenario_id in PAPER_SCENARIOS:
        s = load_scenario(scenario_id)
        again = load_scenario_text(scenario_to_toml(s))
        assert again.content_hash() == s.content_hash()
    # a scenario built in code is written in SI
    s = load_scenario("paper-turning")
    built = Scenario(
        name="code",
        description="",
        display_units="m",
        dt=s.dt,
        max_time=s.max_time,
        position=s.position,
        heading=s.heading,
        speed=s.speed,
        max_turn_rate=s.max_turn_rate,
        goal=s.goal,
        goal_tolerance=s.goal_tolerance,
        safety_radius=s.safety_radius,
        intruders=(Intruder("t", s.intruders[0].motion),),
    )
    again = load_scenario_text(scenario_to_toml(built))
    for t in (0.0, 50.0, 123.4):
        assert again.traffic.position(t) == pytest.approx(s.traffic.position(t), rel=1e-12)
    assert again.heading == pytest.approx(s.heading, abs=1e-15)
    # a random-suite encounter (static, straight and cosine-turn intruders; its spec was
    # written as a file table, and could not be read back)
    s = load_scenario("random-s1-0168")
    again = load_scenario_text(scenario_to_toml(s))
    assert [i.motion.name for i in again.intruders] == ["static", "cosine-turn", "cosine-turn"]
    for t in (0.0, 50.0, 123.4, 300.0):
        assert again.traffic.position(t) == pytest.approx(s.traffic.position(t), abs=1e-6)
