"""A recorded result replays exactly: program files and run folders (issue 9 item 5)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cga.cli import main
from cga.experiments.experiment import ExperimentConfig, reproduce
from cga.methods.ga import GAConfig


@pytest.fixture(scope="module")
def short_reproduce(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A short reproduce: 3 layouts x 2 runs x 3 generations, no baseline."""
    out = tmp_path_factory.mktemp("reproduce")
    config = ExperimentConfig(seed=7, runs=2, baseline_programs=0, checkpoint_every=0,
                              ga=GAConfig(generations=3, population=16))
    reproduce(config, out)
    return out


def _runs(folder: Path) -> list[Path]:
    runs = sorted(p.parent for p in folder.glob("config*/run-*/run.json"))
    assert len(runs) == 6
    return runs


def _simulate_json(argv: list[str], capsys: pytest.CaptureFixture[str]) -> dict[str, object]:
    assert main(["simulate", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_every_best_program_replays_its_recorded_figures(short_reproduce, capsys, tmp_path) -> None:
    for run in _runs(short_reproduce):
        record = json.loads((run / "run.json").read_text())
        for target in (run, run / "best.scm", run / "best.json", run / "best.txt"):
            out = _simulate_json([str(target), "--trajectory", str(tmp_path / "t.csv")], capsys)
            for key in ("fitness", "x", "y", "min_distance", "elapsed_s"):
                assert out[key] == record[key], (target, key)
            assert out["time_to_light"] == record["time_to_light_s"]
            assert (tmp_path / "t.csv").read_text() == (run / "trajectory.csv").read_text(), target


def test_the_files_record_the_key_and_layout(short_reproduce) -> None:
    run = short_reproduce / "config2" / "run-1"
    head = (run / "best.scm").read_text().splitlines()[0]
    meta = json.loads((run / "best.json").read_text())["meta"]
    assert meta["layout"] == "2" and isinstance(meta["key"], int)
    assert f"key {meta['key']}" in head and "layout 2" in head
    assert f"key {meta['key']}" in (run / "best.txt").read_text().splitlines()[0]
    # Every generation's best in best_programs.scm carries its key too.
    stamps = [ln for ln in (run / "best_programs.scm").read_text().splitlines() if ln.startswith(";")]
    assert len(stamps) == 4 and all(" key " in s for s in stamps)
    assert f"key {meta['key']}" in stamps[-1]


def test_the_recorded_layout_robot_and_key_are_used_unless_told_otherwise(short_reproduce) -> None:
    from cga.experiments.recorded import load_recorded

    run = short_reproduce / "config3" / "run-2"
    meta = json.loads((run / "best.json").read_text())["meta"]
    rec = load_recorded(run)
    assert rec.arena.name == load_recorded(run / "best.scm").arena.name
    assert rec.layout == "3" and rec.key == meta["key"] and rec.folder == run
    told = load_recorded(run / "best.scm", config="1", seed=5)
    assert told.layout == "1" and told.key != meta["key"]
    # A file with no record falls back to layout 1 and seed 0, as before.
    plain = load_recorded(Path(__file__).parents[1] / "data" / "figure1.scm")
    assert plain.layout == "1" and plain.folder is None


def test_the_robot_comes_from_the_runs_settings(tmp_path, capsys) -> None:
    from cga.config import to_toml
    from cga.world.robot import RobotModel

    from cga.experiments.recorded import load_recorded

    out = tmp_path / "exp"
    robot = RobotModel(timer_ticks=3000.0)
    config = ExperimentConfig(seed=3, runs=1, layouts=("1",), baseline_programs=0, checkpoint_every=0,
                              ga=GAConfig(generations=1, population=8), robot=robot)
    reproduce(config, out)
    run = out / "config1" / "run-1"
    assert load_recorded(run).robot == robot
    record = json.loads((run / "run.json").read_text())
    assert _simulate_json([str(run / "best.json")], capsys)["elapsed_s"] == record["elapsed_s"] <= 30.0
    assert "timer_ticks = 3000" in to_toml(robot)


def test_verify_and_export_take_a_run_folder(short_reproduce, capsys) -> None:
    from tests.helpers import require_tool

    run = short_reproduce / "config2" / "run-2"
    assert main(["export", str(run)]) == 0
    assert capsys.readouterr().out == (run / "best.nqc").read_text()
    require_tool("nqc")
    assert main(["verify", str(run)]) == 0
    out = capsys.readouterr().out
    record = json.loads((run / "run.json").read_text())
    assert f"({record['x']:.4f}, {record['y']:.4f})" in out and "configuration 2" in out


@pytest.mark.parametrize("make", [
    lambda p: p.mkdir(),                                         # a folder with no program
    lambda p: (p.mkdir(), (p / "best.json").write_text("{")),    # a broken program in it
])
def test_a_bad_run_folder_is_one_line_and_exit_2(tmp_path, capsys, make) -> None:
    folder = tmp_path / "run"
    make(folder)
    assert main(["simulate", str(folder)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(folder) in err


@pytest.mark.parametrize("key", ['"abc"', "-1", str(2**64), "true"])
def test_a_bad_recorded_key_is_one_line_and_exit_2(tmp_path, capsys, key) -> None:
    from cga.machine.programfile import load_program, to_json

    text = to_json(load_program(Path(__file__).parents[1] / "data" / "figure1.scm"), {"layout": "2"})
    bad = tmp_path / "p.json"
    bad.write_text(text.replace('"layout": "2"', f'"key": {key}, "layout": "2"'))
    assert main(["simulate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(bad) in err and "'meta.key'" in err
