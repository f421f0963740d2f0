"""``uavoid compare``: files written, the printed table, exit codes and one-line errors."""

from __future__ import annotations

import csv
import importlib.util
import json
import sys
from pathlib import Path

import pytest

from uavoid.cli import main


def _one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str], needle: str) -> None:
    try:
        status = main(argv)
    except SystemExit as exit_:  # argparse's usage errors
        status = exit_.code
    assert status == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def test_random_suite_files_and_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cmp"
    argv = ["compare", "--n", "3", "--seed", "2", "--laws", "goal", "--out", str(out)]
    assert main(argv) == 0
    cap = capsys.readouterr()
    assert cap.out.splitlines()[0].split()[:2] == ["law", "arrived"]
    assert "goal" in cap.out and "3/3" in cap.out
    with (out / "campaign.csv").open(newline="") as fh:
        rows = list(csv.reader(fh))
    assert len(rows) == 2 + 3 and rows[1][0] == "[none]"
    doc = json.loads((out / "summary.json").read_text())
    assert doc["meta"] == {"suite": "random", "n": 3, "seed": 2}
    assert doc["command"].startswith("uavoid compare --n 3 --seed 2 --laws goal")
    assert doc["summary"]["goal"]["encounters"] == 3
    assert "| goal | 3/3 |" in (out / "summary.md").read_text()
    figures = sorted(p.name for p in (out / "figures").iterdir())
    assert figures == ["min-separation.png", "sign-changes.png", "time-over-straight.png"]


def test_scenarios_with_the_exact_optimum(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("UAVOID_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setitem(sys.modules, "tqdm", None)  # plain progress lines
    out = tmp_path / "cmp"
    argv = ["compare", "--scenarios", "paper-static-single", "--laws", "goal", "--optimal"]
    assert main([*argv, "--out", str(out)]) == 0
    cap = capsys.readouterr()
    assert "simulate 1/1 goal" in cap.err and "optimal 1/1 paper-static-single" in cap.err
    doc = json.loads((out / "summary.json").read_text())
    assert doc["optimal"] and doc["meta"] == {"scenarios": ["paper-static-single"]}
    assert doc["summary"]["goal"]["solvable"] == 1
    assert (out / "figures" / "time-over-optimal.png").is_file()


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--n", "0"], "--n = 0"),
        (["--n", "two"], "invalid int value"),
        (["--laws", "goal,nope"], "unknown guidance law"),
        (["--suite", "nope"], "unknown suite"),
        (["--scenarios", "paper-head-on", "--seed", "3"], "drop --seed"),
        (["--scenarios", "no-such-scenario"], "no-such-scenario"),
        (["--jobs", "-1"], "--jobs = -1"),
        (["--seed", "-1"], "--seed = -1"),
        (["--jobs", "two"], "invalid int value"),
    ],
)
def test_errors_exit_2(
    extra: list[str], needle: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _one_line_error(capsys, ["compare", "--out", str(tmp_path / "o"), *extra], needle)


def test_optimal_without_casadi(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "casadi" else real(name, *a)
    )
    argv = ["compare", "--n", "2", "--laws", "goal", "--optimal", "--out", str(tmp_path / "o")]
    _one_line_error(capsys, argv, "CasADi")
    assert not (tmp_path / "o").exists()  # failed before any work
