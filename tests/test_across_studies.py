"""``tools/across_studies.py``: methods of studies on the same seeds, tested against each other."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

from tests.helpers import load_tool

from cga.stats import fisher_exact, holm, mann_whitney

ROOT = Path(__file__).parents[1]
TOOL = ROOT / "tools" / "across_studies.py"


def _tool() -> ModuleType:
    return load_tool("across_studies")


def _study(root: Path, name: str, methods: dict[str, list[tuple[bool, float]]], seed: int = 1) -> Path:
    """A study folder whose cells' ``run.json`` say (search success, judged success) per run."""
    study = root / name
    study.mkdir()
    (study / "study.toml").write_text("seed = 1\n")
    for method, outcomes in methods.items():
        for r, (search, judged) in enumerate(outcomes, start=1):
            cell = study / "t" / method / f"run-{r:02d}"
            cell.mkdir(parents=True)
            cell.joinpath("run.json").write_text(json.dumps({
                "run": r, "seed": seed, "spawn_key": [7, r], "budget": 640, "search_success": search,
                "success_probability": judged, "judgement": {"keys": [r, r + 1]}}))
    return study


A = [(True, 1.0)] * 6 + [(False, 0.0)] * 4
B = [(True, 0.5)] + [(False, 0.0)] * 9
C = [(False, 0.0)] * 9 + [(True, 0.25)]


def test_the_counts_and_tests_are_the_reports_on_the_cells_of_both_studies(tmp_path: Path) -> None:
    tool = _tool()
    first, second = _study(tmp_path, "one", {"a": A, "b": B}), _study(tmp_path, "two", {"c": C})
    found = tool.cells([first, second], "t")
    assert sorted(found) == ["a", "b", "c"] and all(len(v) == 10 for v in found.values())
    text = tool.report(found, "t", [first, second], against="c")
    assert "| c | 10 | 1 | 1 | 2.5 % |" in text and "| a | 10 | 6 | 6 | 60.0 % |" in text
    ps = [fisher_exact(1, 10, 6, 10)[1], mann_whitney([0.0] * 9 + [0.25], [1.0] * 6 + [0.0] * 4),
          fisher_exact(1, 10, 1, 10)[1], mann_whitney([0.0] * 9 + [0.25], [0.5] + [0.0] * 9)]
    rows = [line for line in text.splitlines() if line.startswith("| c | ") and " success | " in line]
    assert [row.split(" | ")[1] for row in rows] == ["a", "a", "b", "b"]
    assert [row.split(" | ")[5] for row in rows] == [f"{q:.2g}" for q in holm(ps)]
    assert len(tool.report(found, "t", [first, second]).splitlines()) > len(text.splitlines())  # every pair


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True, cwd=ROOT)


@pytest.mark.parametrize(("second", "words"), [
    ({"c": C, "seed": 2}, "another seed, budget or judgement keys"),
    ({"a": A}, "method a is also in"),
    ({"c": C[:5]}, "different numbers of runs"),
])
def test_cells_that_do_not_pair_are_refused_in_one_line(tmp_path: Path, second: dict, words: str) -> None:
    first = _study(tmp_path, "one", {"a": A})
    seed = second.pop("seed", 1)
    other = _study(tmp_path, "two", second, seed=seed)
    out = _run(str(first), str(other), "--task", "t", "--out", str(tmp_path / "x.md"))
    assert out.returncode == 2 and words in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x.md").exists()


def test_a_folder_that_is_not_a_study_and_an_unknown_method_are_refused(tmp_path: Path) -> None:
    first = _study(tmp_path, "one", {"a": A})
    out = _run(str(first), str(tmp_path), "--task", "t", "--out", str(tmp_path / "x.md"))
    assert out.returncode == 2 and "not a study folder" in out.stderr
    out = _run(str(first), "--task", "t", "--against", "z", "--out", str(tmp_path / "x.md"))
    assert out.returncode == 2 and "no such method" in out.stderr
    out = _run(str(first), "--task", "t", "--out", str(tmp_path / "x.md"))
    assert out.returncode == 0 and (tmp_path / "x.md").read_text().startswith("# t: methods of 1 studies")
