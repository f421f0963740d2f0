"""``uavoid paper`` on a reduced set writes every artefact."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from uavoid.cli import main
from uavoid.sim import METRIC_KEYS
from uavoid.study import default_laws

SCENARIOS = "paper-static-single,paper-cosine"


@pytest.fixture(scope="module")
def out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("paper")
    argv = ["paper", "--out", str(d), "--no-optimal", "--scenarios", SCENARIOS, "--dt", "0.5 s"]
    assert main(argv) == 0
    return d


def test_every_artefact(out: Path) -> None:
    figs = sorted(p.name for p in (out / "figures").iterdir())
    for sid in SCENARIOS.split(","):
        for kind in ("plane", "separation", "turn-rate"):
            assert f"{sid}-{kind}.png" in figs
    assert "paper-cosine-intruder-acceleration.png" in figs  # Fig. 10
    assert "paper-static-single-intruder-acceleration.png" not in figs
    for p in (out / "figures").iterdir():
        assert p.stat().st_size > 1000


def test_summaries(out: Path) -> None:
    laws = default_laws()
    with (out / "summary.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * len(laws)
    assert list(rows[0]) == list(METRIC_KEYS)  # no optimum columns with --no-optimal
    assert {r["law"] for r in rows} == set(laws) and "goal" not in laws
    doc = json.loads((out / "summary.json").read_text())
    assert len(doc["results"]) == len(rows)
    assert doc["optimal"]["requested"] is False


def test_report(out: Path) -> None:
    text = (out / "report.md").read_text()
    assert "| scenario | law | arrived |" in text
    assert "paper-cosine" in text and "`paper`" in text
    assert "does not give" in text  # the parameters are ours, and it says so
    assert "(figures/paper-cosine-plane.png)" in text
    assert "not computed" in text


def test_progress_on_stderr(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["paper", "--out", str(tmp_path), "--no-optimal", "--laws", "goal",
            "--scenarios", "paper-head-on", "--dt", "1 s"]  # fmt: skip
    assert main(argv) == 0
    cap = capsys.readouterr()
    assert cap.out == ""
    assert "simulating" in cap.err and "report.md" in cap.err


def test_bad_out_dir_fails_at_once(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["paper", "--out", str(blocker / "sub"), "--no-optimal"]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "simulating" not in err


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--laws", "paper,nope"], "nope"),
        (["--scenarios", "nope"], "nope"),
        (["--dt", "1 m"], "--dt"),
        (["--laws", "paper,,goal"], "--laws"),
    ],
)
def test_errors(
    tmp_path: Path, extra: list[str], needle: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["paper", "--out", str(tmp_path), "--no-optimal", *extra]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1
