"""``uavoid optimal``: summary, JSON, plot, cache, exit statuses."""

from __future__ import annotations

import json
import sys

import pytest

from uavoid.cli import main
from uavoid.optimal.cache import CACHE_ENV

KEYS = [
    "scenario",
    "method",
    "optimal_time_s",
    "min_separation_m",
    "solve_time_s",
    "starts_tried",
    "starts_converged",
]

TWO_OBSTACLES = """
name = "two-obstacles"
[simulation]
dt = "0.1 s"
max_time = "{max_time} s"
[ownship]
position = [0, 0]
course = "0 deg"
speed = "100 m/s"
max_turn_rate = "0.1 rad/s"
goal = [0, "5000 m"]
goal_tolerance = "1 m"
[separation]
radius = "500 m"
[[intruders]]
name = "a"
motion = "static"
position = ["100 m", "1500 m"]
[[intruders]]
name = "b"
motion = "static"
position = ["-200 m", "3500 m"]
"""


@pytest.fixture(autouse=True)
def cache_env(tmp_path, monkeypatch):
    path = tmp_path / "cache"
    monkeypatch.setenv(CACHE_ENV, str(path))
    return path


@pytest.fixture
def two_obstacles(tmp_path):
    path = tmp_path / "two.toml"
    path.write_text(TWO_OBSTACLES.format(max_time=100))
    return path


def test_exact_static_summary_json_and_plot(tmp_path, capsys):
    pytest.importorskip("uavoid.optimal.exact_static")
    out_json, out_png = tmp_path / "r.json", tmp_path / "r.png"
    code = main(["optimal", "paper-static-single", "--json", str(out_json), "--plot", str(out_png)])
    assert code == 0
    text = capsys.readouterr().out
    assert "paper-static-single: minimum time 183.273 s (exact-static" in text
    data = json.loads(out_json.read_text())
    assert list(data) == KEYS
    assert data["method"] == "exact-static" and data["scenario"] == "paper-static-single"
    assert data["optimal_time_s"] == pytest.approx(183.2728, abs=1e-3)
    assert data["starts_tried"] == 1 == data["starts_converged"]
    assert out_png.stat().st_size > 1000


@pytest.mark.optimal
def test_numerical_with_progress_and_cache(two_obstacles, capsys):
    pytest.importorskip("casadi")
    code = main(["optimal", str(two_obstacles), "--nodes", "30", "--json", "-"])
    assert code == 0
    captured = capsys.readouterr()
    assert "start" in captured.err  # progress over the starts (tqdm or one line each)
    summary, _, rest = captured.out.partition("{")
    data = json.loads("{" + rest)
    assert list(data) == KEYS and data["method"] == "numerical"
    assert data["starts_tried"] >= 3 and data["starts_converged"] >= 1
    assert data["min_separation_m"] >= 500.0 - 0.1
    assert data["optimal_time_s"] > 50.0
    assert "N = 30" in summary and "(cached)" not in summary
    assert main(["optimal", str(two_obstacles), "--nodes", "30"]) == 0
    assert "(cached)" in capsys.readouterr().out


def test_missing_casadi_is_one_line_and_status_2(two_obstacles, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "casadi", None)
    code = main(["optimal", str(two_obstacles), "--no-cache"])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "install uavoid[optimal]" in err[0]


def test_no_solution_is_status_1_and_null_time(tmp_path, capsys):
    path = tmp_path / "late.toml"
    path.write_text(TWO_OBSTACLES.format(max_time=40))  # 5000 m at 100 m/s needs 50 s
    out_json = tmp_path / "r.json"
    code = main(["optimal", str(path), "--json", str(out_json), "--plot", str(tmp_path / "p.png")])
    assert code == 1
    assert "max_time" in capsys.readouterr().err
    data = json.loads(out_json.read_text())
    assert data["optimal_time_s"] is None and list(data) == KEYS
    assert not (tmp_path / "p.png").exists()


def test_bad_arguments(capsys):
    for nodes in ("0", "10001"):  # (an NLP of 1e8 intervals ran for ever)
        with pytest.raises(SystemExit) as err:
            main(["optimal", "paper-head-on", "--nodes", nodes])
        assert err.value.code == 2
    assert "--nodes: must be at most 10,000" in capsys.readouterr().err
    assert main(["optimal", "no-such-scenario"]) == 2
    assert "no-such-scenario" in capsys.readouterr().err


def test_an_output_that_is_a_folder_is_refused_before_the_solve(tmp_path, capsys):
    assert main(["optimal", "paper-head-on", "--json", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--json" in err and "is a directory" in err


@pytest.mark.optimal
def test_progress_without_tqdm_is_a_line_per_start(two_obstacles, capsys, monkeypatch):
    pytest.importorskip("casadi")
    monkeypatch.setitem(sys.modules, "tqdm", None)
    assert main(["optimal", str(two_obstacles), "--nodes", "20", "--no-cache"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("two-obstacles: solving from ")
    n = int(err[0].split()[3])
    assert len(err) == n + 1 and err[-1].startswith(f"two-obstacles: start {n}/{n} ")
