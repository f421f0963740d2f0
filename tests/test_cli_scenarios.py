"""``uavoid scenarios``: the list, a summary, --show, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from uavoid.cli import main
from uavoid.io.daa_scenario import load_daa
from uavoid.io.scenario_file import builtin_path, load_scenario_text
from uavoid.scenarios import PAPER_SCENARIOS


def test_list(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines[: len(PAPER_SCENARIOS)]] == list(PAPER_SCENARIOS)
    kinds = {line.split()[0]: line for line in lines}
    assert "3 static" in kinds["paper-static-multi"]
    assert " cosine-turn " in kinds["paper-cosine"]
    assert "Paper case 2 (head-on)" in kinds["paper-head-on"]


def test_summary(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios", "paper-turning"]) == 0
    out = capsys.readouterr().out
    assert "Rp = 6000 ft" in out
    assert "intruder: turn, start (-26430, 17590) ft, course 38.35 deg, 337 ft/s" in out


def test_show_prints_the_toml(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios", "paper-head-on", "--show"]) == 0
    out = capsys.readouterr().out
    assert out == builtin_path("paper-head-on").read_text()
    assert load_scenario_text(out).name == "paper-head-on"


def test_show_a_random_suite_encounter(capsys: pytest.CaptureFixture[str]) -> None:
    # (it has no file: --show was a traceback, FileNotFoundError)
    assert main(["scenarios", "random-s1-0168", "--show"]) == 0
    again = load_scenario_text(capsys.readouterr().out)
    assert again.name == "random-s1-0168" and len(again.intruders) == 3


def test_show_a_daidalus_file_as_the_scenario_flown(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # (it printed the .daa file itself: now the scenario made of it, as TOML)
    daa = Path(__file__).resolve().parents[2] / "shared" / "daidalus" / "Scenarios" / "H1_SUM.daa"
    assert main(["scenarios", str(daa), "--show"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("# the scenario uavoid makes of")
    again, flown = load_scenario_text(text), load_daa(daa)
    np.testing.assert_allclose(again.goal, flown.goal, rtol=1e-12)
    assert again.safety_radius == flown.safety_radius and again.speed == flown.speed
    ((a,), (b,)) = ([i.motion for i in again.intruders], [i.motion for i in flown.intruders])
    np.testing.assert_allclose(a.position(100.0), b.position(100.0), rtol=1e-12)
    # a recorded track (two records) is replayed, and TOML cannot hold it: one line, status 2
    two = tmp_path / "two.xyz"
    two.write_text("NAME sx sy sz trk gs vs time\nOwn 0 0 5000 0 120 0 0\nT 1 5 5000 180 "
                   "120 0 0\nOwn 0 0.03 5000 0 120 0 1\nT 1 4.96 5000 185 120 0 1\n")  # fmt: skip
    assert main(["scenarios", str(two), "--show"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "'T' replays its records" in err


def test_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "mine.toml"
    path.write_text(builtin_path("paper-crossing").read_text().replace('"ft"', '"nmi"', 1))
    assert main(["scenarios", str(path)]) == 0
    out = capsys.readouterr().out
    assert str(path) in out and "kt" in out and "nmi" in out


def test_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios", "no-such-id"]) == 2
    assert "built-in" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text(builtin_path("paper-crossing").read_text().replace('"0.1 s"', '"-1 s"'))
    assert main(["scenarios", str(bad), "--show"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:6: simulation.dt = '-1 s'" in err
    assert main(["scenarios", "--show"]) == 2


class _ClosedPipe:
    """A stdout whose reader has gone (``uavoid scenarios | head -1`` after the line)."""

    def write(self, text: str) -> int:
        raise BrokenPipeError(32, "Broken pipe")

    def flush(self) -> None:
        pass


def test_a_closed_pipe_ends_quietly(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr("sys.stdout", _ClosedPipe())
    assert main(["scenarios"]) == 141  # (128 + SIGPIPE), and no traceback
    assert capsys.readouterr().err == ""
