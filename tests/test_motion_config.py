"""Tests of the motion models' from_config: scenario-file tables in aviation units."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from uavoid.errors import InputError, ScenarioError, UnitError
from uavoid.motion import (
    MOTION_MODELS,
    CosineTurn,
    Static,
    Straight,
    TableTurn,
    Track,
    Turn,
    motion_from_config,
)
from uavoid.units import DEG, DIMENSIONS, FT

FIELD = "intruders[2]"
BASE = {"position": ["500 ft", "30380 ft"], "course": "38.35 deg", "speed": "337 ft/s"}
P0 = np.array([[500.0 * FT, 30380.0 * FT]])
PSI0 = np.pi / 2 - 38.35 * DEG


def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture
def files(tmp_path: Path) -> Path:
    _write(tmp_path / "accel.csv", "time,lateral_acceleration\n[s],[ft/s^2]\n0,3.37\n60,3.37\n")
    _write(
        tmp_path / "track.csv",
        "# a straight track to the north-east\ntime,east,north\n[s],[ft],[ft]\n"
        "0,500,30380\n10,600,30480\n\n30,800,30680\n",
    )
    return tmp_path


def _sample_config(name: str) -> dict[str, Any]:
    cfg = {
        "static": {"position": BASE["position"]},
        "straight": dict(BASE),
        "turn": {**BASE, "lateral_acceleration": "3.37 ft/s^2"},
        "cosine-turn": {**BASE, "amplitude": "3.37 ft/s^2", "period": "120 s"},
        "table-turn": {**BASE, "file": "accel.csv"},
        "track": {"file": "track.csv"},
    }
    return dict(cfg[name])


@pytest.mark.parametrize("name", sorted(MOTION_MODELS))
def test_every_model_has_the_config_contract(name: str, files: Path) -> None:
    cls: Any = MOTION_MODELS[name]
    assert cls.required_keys <= set(cls.config_keys)
    assert all(k in DIMENSIONS or k in ("position", "path") for k in cls.config_keys.values())
    cfg = _sample_config(name)
    assert cls.required_keys <= set(cfg) <= set(cls.config_keys)
    model = cls.from_config(cfg, field=FIELD, base_dir=files)
    assert isinstance(model, cls) and model.n == 1
    assert motion_from_config(name, cfg, field=FIELD, base_dir=files).n == 1
    np.testing.assert_allclose(model.position(0.0), P0, atol=1e-9)
    for key in cls.required_keys:
        with pytest.raises(ScenarioError, match="missing") as info:
            cls.from_config({k: v for k, v in cfg.items() if k != key}, field=FIELD, base_dir=files)
        assert info.value.field == f"{FIELD}.{key}"
    with pytest.raises(ScenarioError, match="unknown key") as info:
        cls.from_config({**cfg, "sped": "3 kt"}, field=FIELD, base_dir=files)
    assert info.value.field == f"{FIELD}.sped"


def test_static_and_straight() -> None:
    s = Static.from_config({"position": ["1 nmi", "-2 km"]}, field=FIELD, base_dir=None)
    np.testing.assert_allclose(s.position0, [[1852.0, -2000.0]])
    m = Straight.from_config(BASE, field=FIELD, base_dir=None)
    assert isinstance(m, Straight)
    np.testing.assert_allclose(m.heading0, [PSI0])
    np.testing.assert_allclose(m.speed, [337.0 * FT])
    east = Straight.from_config({**BASE, "course": "90 deg"}, field=FIELD, base_dir=None)
    np.testing.assert_allclose(east.position(10.0) - P0, [[3370.0 * FT, 0.0]], atol=1e-9)


def test_turn_positive_lateral_acceleration_is_right() -> None:
    cfg = {"position": [0, 0], "course": "0 deg", "speed": "100 m/s"}
    m = Turn.from_config({**cfg, "lateral_acceleration": "1 m/s^2"}, field=FIELD, base_dir=None)
    np.testing.assert_allclose(m.accel, [-1.0])
    np.testing.assert_allclose(m.turn_center, [[1e4, 0.0]], atol=1e-9)  # east of a northbound
    assert m.heading(10.0)[0] < np.pi / 2  # the course increases: a right turn
    left = Turn.from_config({**cfg, "lateral_acceleration": "-1 m/s^2"}, field=FIELD, base_dir=None)
    np.testing.assert_allclose(left.turn_center, [[-1e4, 0.0]], atol=1e-9)


def test_cosine_turn_signs_units_and_default_phase() -> None:
    cfg = {**BASE, "amplitude": "3.37 ft/s^2", "period": "2 min"}
    m = CosineTurn.from_config(cfg, field=FIELD, base_dir=None)
    np.testing.assert_allclose(m.amplitude, [-3.37 * FT])
    np.testing.assert_allclose(m.period, [120.0])
    np.testing.assert_allclose(m.phase, [0.0])
    np.testing.assert_allclose(m.heading0, [PSI0])
    shifted = CosineTurn.from_config({**cfg, "phase": "90 deg"}, field=FIELD, base_dir=None)
    np.testing.assert_allclose(shifted.lateral_acceleration(0.0), [0.0], atol=1e-15)
    np.testing.assert_allclose(shifted.lateral_acceleration(90.0), [-3.37 * FT])


def test_table_turn_file_equals_turn(files: Path) -> None:
    m = TableTurn.from_config(_sample_config("table-turn"), field=FIELD, base_dir=files)
    ref = Turn.from_config(_sample_config("turn"), field=FIELD, base_dir=None)
    np.testing.assert_allclose(m.times, [0.0, 60.0])
    np.testing.assert_allclose(m.accelerations, [[-3.37 * FT] * 2])
    t = np.linspace(-100.0, 600.0, 15)[:, None]
    np.testing.assert_allclose(m.position(t), ref.position(t), rtol=0, atol=1e-7)
    absolute = {**_sample_config("table-turn"), "file": str(files / "accel.csv")}
    assert TableTurn.from_config(absolute, field=FIELD, base_dir=None).n == 1


def test_track_file_units_and_comments(files: Path) -> None:
    m = Track.from_config({"file": "track.csv"}, field=FIELD, base_dir=files)
    np.testing.assert_allclose(m.times, [0.0, 10.0, 30.0])
    np.testing.assert_allclose(m.velocity(5.0), [[10.0 * FT, 10.0 * FT]], atol=1e-12)
    np.testing.assert_allclose(m.heading(5.0), [np.pi / 4])


def test_unknown_motion_and_not_a_table() -> None:
    with pytest.raises(ScenarioError, match="unknown motion") as info:
        motion_from_config("wobble", {}, field=FIELD)
    assert info.value.field == f"{FIELD}.motion" and info.value.value == "wobble"
    with pytest.raises(ScenarioError) as info:
        Static.from_config(["1 ft", "2 ft"], field=FIELD, base_dir=None)  # type: ignore[arg-type]
    assert info.value.field == FIELD


@pytest.mark.parametrize(
    ("cls", "change", "error", "field", "value"),
    [
        (Straight, {"speed": "-337 ft/s"}, ScenarioError, "speed", "-337 ft/s"),
        (Straight, {"speed": "337 ft"}, UnitError, "speed", "337 ft"),
        (Straight, {"speed": "fast"}, UnitError, "speed", "fast"),
        (Straight, {"speed": True}, UnitError, "speed", True),
        (Straight, {"course": "38 ft"}, UnitError, "course", "38 ft"),
        (Straight, {"position": ["1 ft"]}, ScenarioError, "position", ["1 ft"]),
        (Straight, {"position": "1 ft, 2 ft"}, ScenarioError, "position", "1 ft, 2 ft"),
        (Straight, {"position": ["1 ft", "2 s"]}, UnitError, "position[1]", "2 s"),
        (Turn, {"lateral_acceleration": "nan ft/s^2"}, UnitError, "lateral_acceleration", None),
        (Turn, {"speed": "0 m/s"}, ScenarioError, "lateral_acceleration", "3.37 ft/s^2"),
        (CosineTurn, {"period": "0 s"}, ScenarioError, "period", "0 s"),
        (CosineTurn, {"period": "-1 min"}, ScenarioError, "period", "-1 min"),
        (CosineTurn, {"phase": "1 s"}, UnitError, "phase", "1 s"),
        (CosineTurn, {"speed": "-1 kt"}, ScenarioError, "speed", "-1 kt"),
    ],
)
def test_bad_values_name_the_key(
    cls: Any, change: dict[str, Any], error: type[InputError], field: str, value: Any
) -> None:
    name = cls.name
    cfg = {**_sample_config(name), **change}
    with pytest.raises(error) as info:
        cls.from_config(cfg, field=FIELD, base_dir=None)
    assert info.value.field == f"{FIELD}.{field}"
    if value is not None:
        assert info.value.value == value
    assert f"{FIELD}.{field}" in str(info.value)


@pytest.mark.parametrize(
    ("text", "error", "line", "match"),
    [
        ("time,lateral_acceleration\n0,1\n1,2\n", ScenarioError, 2, "unit"),
        ("time,lateral_acceleration\n[s],[ft]\n0,1\n", UnitError, 2, "not a acceleration"),
        ("time,lateral_acceleration\n[s],[ft/s^2]\n0,1\n1,x\n", ScenarioError, 4, "not a number"),
        ("time,lateral_acceleration\n[s],[ft/s^2]\n0,1\n1\n", ScenarioError, 4, "expected 2"),
        ("time,lateral_acceleration\n[s],[ft/s^2]\n0,inf\n", ScenarioError, 3, "finite"),
        ("time,accel\n[s],[ft/s^2]\n0,1\n", ScenarioError, 1, "unknown column"),
        ("time\n[s]\n0\n", ScenarioError, 1, "missing column"),
        ("# nothing\n", ScenarioError, None, "empty"),
    ],
)
def test_bad_csv_tables_name_file_and_line(
    tmp_path: Path, text: str, error: type[InputError], line: int | None, match: str
) -> None:
    _write(tmp_path / "a.csv", text)
    cfg = {**BASE, "file": "a.csv"}
    with pytest.raises(error, match=match) as info:
        TableTurn.from_config(cfg, field=FIELD, base_dir=tmp_path)
    assert info.value.line == line
    if line is not None:
        assert info.value.source == str(tmp_path / "a.csv")


def test_file_errors_name_the_file_key(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="cannot read") as info:
        Track.from_config({"file": "missing.csv"}, field=FIELD, base_dir=tmp_path)
    assert info.value.field == f"{FIELD}.file"
    _write(tmp_path / "t.csv", "time,east,north\n[s],[m],[m]\n0,0,0\n")
    with pytest.raises(ScenarioError, match="at least 2") as info:
        Track.from_config({"file": "t.csv"}, field=FIELD, base_dir=tmp_path)
    assert info.value.field == f"{FIELD}.file" and info.value.value == "t.csv"
    _write(tmp_path / "a.csv", "time,lateral_acceleration\n[s],[g]\n0,0.1\n0,0.2\n")
    with pytest.raises(ScenarioError, match="strictly increasing") as info:
        TableTurn.from_config({**BASE, "file": "a.csv"}, field=FIELD, base_dir=tmp_path)
    assert info.value.field == f"{FIELD}.file"
    with pytest.raises(ScenarioError, match="file name") as info:
        Track.from_config({"file": 3}, field=FIELD, base_dir=tmp_path)
    assert info.value.field == f"{FIELD}.file"
