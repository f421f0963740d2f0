"""``uavoid run``: exit codes, the summary, and the files it writes."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
from PIL import Image

from uavoid.cli import main
from uavoid.cli.run import DEFAULT_LAW
from uavoid.sim import METRIC_KEYS


@pytest.fixture(scope="module")
def outputs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """One run writing every output (coarse step: this is about the plumbing)."""
    d = tmp_path_factory.mktemp("run")
    files = {k: d / f"out.{ext}" for k, ext in
             (("plot", "png"), ("json", "json"), ("csv", "csv"), ("animate", "gif"))}  # fmt: skip
    argv = ["run", "paper-cosine", "--law", "goal", "--dt", "0.5 s"]
    for k, p in files.items():
        argv += [f"--{k}", str(p)]
    assert main(argv) == 0
    return files


def test_json_has_exactly_the_metric_keys(outputs: dict[str, Path]) -> None:
    data = json.loads(outputs["json"].read_text())
    assert list(data) == list(METRIC_KEYS)
    assert data["scenario"] == "paper-cosine" and data["law"] == "goal"
    assert data["arrived"] is True


def test_csv_has_a_units_row(outputs: dict[str, Path]) -> None:
    with outputs["csv"].open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:5] == ["t", "x", "y", "psi", "u"]
    assert rows[1][:3] == ["[s]", "[ft]", "[ft]"]  # the scenario's display unit
    assert float(rows[3][0]) == pytest.approx(0.5)  # --dt "0.5 s"


def test_plot_and_animation(outputs: dict[str, Path]) -> None:
    with Image.open(outputs["plot"]) as im:
        assert im.format == "PNG" and im.size[0] > 500
    with Image.open(outputs["animate"]) as im:
        assert im.format == "GIF" and 2 <= im.n_frames <= 200


def test_summary_on_stdout(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "paper-static-single", "--law", "goal", "--dt", "1 s"]) == 0
    out = capsys.readouterr().out
    for word in ("paper-static-single", "arrived", "min separation", "Rp", "sign changes",
                 "decision time", " ft"):  # fmt: skip
        assert word in out
    assert len(out.splitlines()) <= 24  # one screen


def test_default_law() -> None:
    assert DEFAULT_LAW in ("paper", "near-optimal")
    from uavoid.cli import build_parser

    args = build_parser().parse_args(["run", "paper-head-on"])
    assert args.law == DEFAULT_LAW


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["run", "no-such-scenario"], "no-such-scenario"),
        (["run", "paper-head-on", "--law", "no-such-law"], "no-such-law"),
        (["run", "paper-head-on", "--dt", "3 ft"], "--dt"),
        (["run", "paper-head-on", "--dt", "-1 s"], "--dt"),
        (["run", "paper-head-on", "--animate", "a.mp4"], "--animate"),
        (["run", "paper-head-on", "--json", "/no/such/dir/x.json"], "--json"),
        (["run", "paper-head-on", "--plot", "x.xyz"], "--plot = 'x.xyz'"),
        (["run", "paper-head-on", "--plot", "x"], "--plot = 'x'"),
        (["run", "paper-head-on", "--dt", "1e-9"], "--dt = '1e-9'"),
        (["run", "paper-head-on", "--dt", "20 min"], "must not exceed max_time"),
        (["run", "random-s1-100000"], "at most 99,999"),
        (["optimal", "paper-head-on", "--plot", "x.xyz"], "--plot = 'x.xyz'"),
        (["run", "paper-head-on", "--json", "{tmp}"], "--json = "),
        (["run", "paper-head-on", "--csv", "{tmp}"], "--csv = "),
    ],
)
def test_errors_are_one_line_exit_2(
    argv: list[str], needle: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    # ("{tmp}": a directory where a file is to be written, refused before the flight)
    folder = "{tmp}" in argv
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert len(err.strip().splitlines()) == 1
    assert needle in err and "Traceback" not in err
    if folder:
        assert "is a directory" in err and not out
