"""``tools/timer_cut.py``: a study's final programs judged again with the timer cut."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from types import ModuleType

import pytest

from tests.helpers import load_tool

ROOT = Path(__file__).parents[1]
STUDY = ROOT / "docs" / "results" / "sensing-starts"
TASK = "paper-2-starts-plain"


def _tool() -> ModuleType:
    return load_tool("timer_cut")


def _copy(tmp_path: Path, runs: list[str]) -> Path:
    study = tmp_path / "study"
    study.mkdir()
    shutil.copy(STUDY / "study.toml", study / "study.toml")
    for run in runs:
        shutil.copytree(STUDY / TASK / run, study / TASK / run)
    return study


def test_cut_timers_never_raise_success_and_the_task_timer_gives_the_studys(tmp_path: Path) -> None:
    # both programs succeed on every key at 250 s (their run.json, which the script checks);
    # the CGA's run 8 from 75 s on, random search's run 21 only after 200 s
    study = _copy(tmp_path, ["cyclic-ga/run-08", "random-search/run-21", "single-loop-cga/run-03"])
    rows = _tool().measure(study, (30, 75, 200))
    methods = rows["tasks"][TASK]
    assert set(methods) == {"cyclic-ga", "random-search"}  # the single-loop cell is not machine code
    assert methods["cyclic-ga"] == [{"run": 8, "success": [0.0, 1.0, 1.0]}]
    assert methods["random-search"] == [{"run": 21, "success": [0.0, 0.0, 0.0]}]


def test_a_run_json_that_disagrees_with_the_replay_stops_the_script(tmp_path: Path) -> None:
    study = _copy(tmp_path, ["cyclic-ga/run-08"])
    path = study / TASK / "cyclic-ga" / "run-08" / "run.json"
    record = json.loads(path.read_text())
    record["success_probability"] = 1.0 - record["success_probability"]
    path.write_text(json.dumps(record))
    with pytest.raises(SystemExit, match="run.json says"):
        _tool().measure(study, (100,))
