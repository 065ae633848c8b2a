"""``tools/task_bar.py``: issue 19's bar per task, counted from the cells' run.json files."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

from tests.helpers import load_tool

ROOT = Path(__file__).parents[1]


def _tool() -> ModuleType:
    return load_tool("task_bar")


def _study(root: Path, name: str, cells: dict[tuple[str, str], list[tuple[bool, float]]]) -> Path:
    """A study folder whose cells say (search success, judged success) per run."""
    study = root / name
    study.mkdir()
    (study / "study.toml").write_text("seed = 1\n")
    for (task, method), outcomes in cells.items():
        for r, (search, judged) in enumerate(outcomes, start=1):
            cell = study / task / method / f"run-{r:02d}"
            cell.mkdir(parents=True)
            cell.joinpath("run.json").write_text(json.dumps({
                "format": "cga-study-run", "run": r, "search_success": search, "success_probability": judged}))
    return study


def _row(text: str, task: str) -> list[str]:
    line = next(x for x in text.splitlines() if x.startswith(f"| {task} |"))
    return [c.strip() for c in line.strip("|").split("|")]


def test_the_bar_needs_chance_at_most_half_and_someone_in_most(tmp_path: Path) -> None:
    tool = _tool()
    five = [(True, 1.0)] * 5 + [(False, 0.0)] * 5           # 5 of 10: at most half
    six = [(True, 1.0)] * 5 + [(True, 0.5)] + [(False, 0.0)] * 4  # 6 of 10: most; 5 on all keys
    study = _study(tmp_path, "s", {("held", "random-search"): five, ("held", "cyclic-ga"): six,
                                   ("lucky", "random-search"): six, ("lucky", "cyclic-ga"): six,
                                   ("shut", "random-search"): five, ("shut", "cyclic-ga"): five})
    text = tool.report(tool.records([study]), [study])
    assert _row(text, "held") == ["held", "10", "5", "6", "cyclic-ga 6", "5 / 5", "yes / yes", "**met**"]
    assert _row(text, "lucky") == ["lucky", "10", "6", "6", "cyclic-ga, random-search 6", "5 / 5", "no / yes",
                                   "not met"]
    assert _row(text, "shut")[-2:] == ["yes / no", "not met"]


def test_a_method_in_two_studies_must_agree_and_counts_once(tmp_path: Path) -> None:
    tool = _tool()
    runs = [(True, 1.0), (False, 0.0)]
    a = _study(tmp_path, "a", {("t", "cyclic-ga"): runs, ("t", "random-search"): runs})
    b = _study(tmp_path, "b", {("t", "cyclic-ga"): runs, ("t", "neat"): [(True, 1.0), (True, 1.0)]})
    found = tool.records([a, b])
    assert sorted(found["t"]) == ["cyclic-ga", "neat", "random-search"] and len(found["t"]["cyclic-ga"]) == 2
    assert _row(tool.report(found, [a, b]), "t")[4] == "neat 2"
    c = _study(tmp_path, "c", {("t", "cyclic-ga"): [(False, 0.0), (False, 0.0)]})
    with pytest.raises(SystemExit) as stop:
        tool.records([a, c])
    assert stop.value.code == 2


def test_bad_folders_get_one_line_and_exit_2(tmp_path: Path) -> None:
    (tmp_path / "nostudy").mkdir()
    bad = _study(tmp_path, "bad", {("t", "cyclic-ga"): [(True, 1.0)]})
    (bad / "t" / "cyclic-ga" / "run-01" / "run.json").write_text("{not json")
    for folder in (tmp_path / "nostudy", bad):
        out = subprocess.run([sys.executable, str(ROOT / "tools" / "task_bar.py"), str(folder)],
                             capture_output=True, text=True, cwd=ROOT)
        assert out.returncode == 2 and out.stderr.count("\n") == 1 and str(folder) in out.stderr, out.stderr


def test_the_committed_table_is_the_tools_output() -> None:
    committed = (ROOT / "docs" / "results" / "task-bar.md").read_text()
    studies = [ROOT / s.strip("`") for s in committed.split("run.json` of ")[1].split(". Search")[0].split(", ")]
    tool = _tool()
    assert tool.report(tool.records(studies), [s.relative_to(ROOT) for s in studies]) == committed
