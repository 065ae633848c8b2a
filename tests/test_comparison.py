"""The report of a study: every number of comparison.csv recomputed from the run folders."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from cga.programfile import load_program
from cga.robustness import assess
from cga.study import compare, load_study
from cga.tasks import load_task
from cga.world.robot import RobotModel

STUDY = 'seed = 5\nruns = 3\nbudget = 192\ntasks = ["paper-1", "unseen"]\ncheckpoint_every = 0\n'


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("comparison")
    (folder / "study.toml").write_text(STUDY)
    compare(load_study(folder / "study.toml"), folder / "out")
    return folder / "out"


def _wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (0.0 if k == 0 else centre - half), (1.0 if k == n else centre + half)


def _quartiles(values: list[float]) -> list[float]:
    return [float(np.percentile(values, q)) for q in (50, 25, 75)]


def _log(run: Path) -> list[dict[str, str]]:
    with open(run / "log.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_every_number_of_the_report_comes_from_the_run_folders(study: Path) -> None:
    with open(study / "comparison.csv", newline="") as f:
        table = {(r["task"], r["method"]): r for r in csv.DictReader(f)}
    methods = ("cyclic-ga", "random-search", "one-plus-lambda")
    assert set(table) == {(t, m) for t in ("paper-1", "unseen") for m in methods}
    final: dict[tuple[str, str], list[float]] = {}
    for (task, method), row in table.items():
        runs = [study / task / method / f"run-{r:02d}" for r in (1, 2, 3)]
        logs = [_log(run) for run in runs]
        fitness = [float(log[-1]["best"]) for log in logs]
        final[task, method] = fitness
        reached = [log[-1]["best_reached"] == "1" for log in logs]
        firsts = sorted(next((int(r["evaluations"]) for r in log if r["best_reached"] == "1"), math.inf)
                        for log in logs)
        assert int(row["runs"]) == 3 and int(row["successes"]) == sum(reached)
        low, high = _wilson(sum(reached), 3)
        assert float(row["success_low"]) == pytest.approx(low, abs=1e-12)
        assert float(row["success_high"]) == pytest.approx(high, abs=1e-12)
        assert [float(row[f"fitness_{c}"]) for c in ("median", "q1", "q3")] == pytest.approx(_quartiles(fitness))
        assert row["first_success_median"] == ("never" if firsts[1] == math.inf else repr(float(firsts[1])))
        if task == "unseen":
            tests = [assess(load_program(run / "best.json"), load_task("unseen"), RobotModel(), 200,
                            seed=5)[0].success.rate for run in runs]
            assert [float(row[f"test_success_{c}"]) for c in ("median", "q1", "q3")] == pytest.approx(
                _quartiles(tests))
            assert json.loads((runs[0] / "run.json").read_text())["test_success"] == tests[0]
        else:
            assert row["test_success_median"] == ""
    pairs = [(t, m) for t in ("paper-1", "unseen") for m in methods[1:]]
    raw = [stats.mannwhitneyu(final[p], final[p[0], "cyclic-ga"], alternative="two-sided").pvalue for p in pairs]
    order = np.argsort(raw)
    holm = np.empty(len(raw))
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(raw) - rank) * raw[i]))
        holm[i] = running
    for p, p_raw, p_holm in zip(pairs, raw, holm):
        a, b = final[p], final[p[0], "cyclic-ga"]
        a12 = sum((x > y) + 0.5 * (x == y) for x in a for y in b) / (len(a) * len(b))
        assert float(table[p]["mann_whitney_p"]) == pytest.approx(p_raw)
        assert float(table[p]["holm_p"]) == pytest.approx(p_holm)
        assert float(table[p]["a12"]) == pytest.approx(a12)
    assert table["paper-1", "cyclic-ga"]["holm_p"] == "" and table["paper-1", "cyclic-ga"]["a12"] == ""


def test_the_markdown_report_says_it_in_words_with_the_settings_seeds_and_versions(study: Path) -> None:
    text = (study / "comparison.md").read_text()
    with open(study / "comparison.csv", newline="") as f:
        rows = {(r["task"], r["method"]): r for r in csv.DictReader(f)}
    row, ours = rows["unseen", "random-search"], rows["unseen", "cyclic-ga"]
    sentence = (f"- random-search succeeds in {row['successes']}/3 runs on unseen, the CGA in {ours['successes']}/3; ")
    assert sentence in text and f"A12={float(row['a12']):.2f})" in text
    assert "## Seeds" in text and "spawn_key=" in text and "numba" in text and "scipy" in text
    assert "[settings.one-plus-lambda]" in text and "budget = 192" in text
    assert "timing.csv" in text and "wall_s" not in text      # the wall time is kept apart
