"""``tools/transfer.py``: studies' final controllers judged on another task, run r on run r's trials."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

from tests.helpers import load_tool

from cga.stats import holm, mann_whitney, wilcoxon_signed_rank

ROOT = Path(__file__).parents[1]
STUDY = ROOT / "docs" / "results" / "future-work-paper-2"
TASK = "paper-2"


def _tool() -> ModuleType:
    return load_tool("transfer")


def _copy(tmp_path: Path, cells: dict[str, str], name: str = "study") -> Path:
    """A finished study folder holding ``cells`` (its cell path -> the committed cell it copies)."""
    study = tmp_path / name
    study.mkdir()
    for file in ("study.toml", "comparison.md"):
        shutil.copy(STUDY / file, study / file)
    for mine, theirs in cells.items():
        shutil.copytree(STUDY / TASK / theirs, study / TASK / mine)
    return study


def test_a_deterministic_controller_on_its_own_task_gives_its_judged_success_and_run_r_meets_run_rs_trials(
        tmp_path: Path) -> None:
    # the open-loop single-loop CGA draws nothing, so on the noise-free paper-2 every trial is
    # the same: its share is its run.json's judged success (1.0 for these runs)
    study = _copy(tmp_path, {"single-loop-cga/run-01": "single-loop-cga/run-01",
                             "cyclic-ga/run-01": "single-loop-cga/run-01",    # the same controller as run 1 ...
                             "cyclic-ga/run-02": "single-loop-cga/run-01"})   # ... under run 2's trials
    record = study / TASK / "cyclic-ga" / "run-02" / "run.json"
    record.write_text(json.dumps(json.loads(record.read_text()) | {"run": 2}))
    tool = _tool()
    own = tool.measure([study], TASK, 3)["cells"]
    assert {(c["method"], c["run"], c["successes"], c["trials"]) for c in own} == {
        ("single-loop-cga", 1, 3, 3), ("cyclic-ga", 1, 3, 3), ("cyclic-ga", 2, 3, 3)}
    noisy = {(c["method"], c["run"]): c["successes"] for c in tool.measure([study], "noisy", 200)["cells"]}
    # the same controller under the same run's noisy trials gives the same count, as every method
    # of a run index meets the same trials; run 2's trials are others, and they give another count
    assert noisy[("cyclic-ga", 1)] == noisy[("single-loop-cga", 1)]
    assert noisy[("cyclic-ga", 2)] != noisy[("cyclic-ga", 1)]
    assert 0 < noisy[("cyclic-ga", 1)] < 200  # 99 of 200: neither all nor none


def test_the_tests_pair_by_run_whatever_the_order_of_the_cells() -> None:
    shares = {"paper-2": [0.1, 0.5, 0.2, 0.0, 0.3, 0.05], "noisy": [0.4, 0.45, 0.6, 0.2, 0.9, 0.1]}
    cells = [{"study": "s", "evolved_on": task, "method": "m", "run": run + 1, "seed": run + 1,
              "successes": int(round(200 * share)), "trials": 200}
             for task, values in shares.items() for run, share in enumerate(values)]
    tool = _tool()
    forward = tool.tests({"on": "noisy", "trials": 200, "cells": cells})
    backward = tool.tests({"on": "noisy", "trials": 200, "cells": cells[::-1]})
    assert len(forward) == 1
    (t,) = forward
    a, b = [shares[t["a"]][i] for i in range(6)], [shares[t["b"]][i] for i in range(6)]
    assert t["wilcoxon_p"] == pytest.approx(wilcoxon_signed_rank(a, b))
    assert t["mann_whitney_p"] == pytest.approx(mann_whitney(a, b))
    assert [t["wilcoxon_holm"], t["mann_whitney_holm"]] == pytest.approx(holm([t["wilcoxon_p"], t["mann_whitney_p"]]))
    # reversed cells pair run i with run i still (a wrong pairing would change Wilcoxon's p)
    assert {backward[0]["a"], backward[0]["b"]} == {t["a"], t["b"]}
    assert backward[0]["wilcoxon_p"] == pytest.approx(t["wilcoxon_p"])
    shuffled = wilcoxon_signed_rank(a, b[::-1])
    assert shuffled != pytest.approx(t["wilcoxon_p"])


def test_bad_input_is_refused_in_one_line_and_nothing_is_overwritten(tmp_path: Path) -> None:
    study = _copy(tmp_path, {"single-loop-cga/run-01": "single-loop-cga/run-01"})
    unfinished = _copy(tmp_path, {"single-loop-cga/run-01": "single-loop-cga/run-01"}, "unfinished")
    (unfinished / "comparison.md").unlink()
    taken = tmp_path / "taken"
    taken.mkdir()
    (taken / "transfer.md").write_text("mine\n")
    script = str(ROOT / "tools" / "transfer.py")
    for args, says in (([str(study), "--on", "no-such-task", "--out", str(tmp_path / "a")], "no-such-task"),
                       ([str(unfinished), "--on", "noisy", "--out", str(tmp_path / "b")], "not a finished study"),
                       ([str(study), "--on", "noisy", "--out", str(taken)], "exists"),
                       ([str(study), "--on", "noisy", "--trials", "0", "--out", str(tmp_path / "c")], "at least 1")):
        done = subprocess.run([sys.executable, script, *args], capture_output=True, text=True)
        assert done.returncode == 2, done.stderr
        assert says in done.stderr and len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert (taken / "transfer.md").read_text() == "mine\n"
    assert not any((tmp_path / n).exists() for n in "abc")


def test_the_report_files_are_written(tmp_path: Path) -> None:
    study = _copy(tmp_path, {"cyclic-ga/run-03": "cyclic-ga/run-03", "random-search/run-03": "random-search/run-03"})
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, str(ROOT / "tools" / "transfer.py"), str(study), "--on", "noisy",
                           "--trials", "20", "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    rows = json.loads((out / "transfer.json").read_text())
    assert [(c["method"], c["run"], c["trials"]) for c in rows["cells"]] == [("cyclic-ga", 3, 20),
                                                                              ("random-search", 3, 20)]
    assert (out / "transfer.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = (out / "transfer.md").read_text()
    assert "| paper-2 | cyclic-ga | 1 |" in text and text == done.stdout
