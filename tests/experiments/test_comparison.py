"""The report of a study: every number of comparison.csv recomputed from the run folders,
by hand or with scipy directly (issue 24: the judgement, the tests, ERT)."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from cga.kinds.machine_code import MACHINE_CODE_KIND
from cga.machine.programfile import load_program
from cga.tasks.robustness import assess
from cga.experiments.comparison import compare
from cga.experiments.study import judge_keys, load_study
from cga.tasks import load_task
from cga.world.robot import RobotModel

STUDY = ('seed = 5\nruns = 3\nbudget = 192\ntasks = ["paper-1", "unseen"]\ncheckpoint_every = 0\njudge_keys = 3\n'
         'methods = ["cyclic-ga", "random-search", "one-plus-lambda"]\n')
METHODS = ("cyclic-ga", "random-search", "one-plus-lambda")
TASKS = ("paper-1", "unseen")


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("comparison")
    (folder / "study.toml").write_text(STUDY)
    compare(load_study(folder / "study.toml"), folder / "out")
    return folder / "out"


def _quartiles(values: list[float]) -> list[float]:
    return [float(np.percentile(values, q)) for q in (50, 25, 75)]


def _runs(study: Path, task: str, method: str) -> list[dict]:  # type: ignore[type-arg]
    return [json.loads((study / task / method / f"run-{r:02d}" / "run.json").read_text()) for r in (1, 2, 3)]


def _holm(raw: list[float]) -> list[float]:
    order = np.argsort(raw, kind="stable")
    out = [0.0] * len(raw)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(raw) - rank) * raw[i]))
        out[i] = running
    return out


def _a12(a: list[float], b: list[float]) -> float:
    return sum((x > y) + 0.5 * (x == y) for x in a for y in b) / (len(a) * len(b))


def _num(text: str) -> float:
    return math.inf if text == "inf" else float(text)


def test_every_number_of_the_report_comes_from_the_run_folders(study: Path) -> None:
    with open(study / "comparison.csv", newline="") as f:
        table = {(r["task"], r["method"]): r for r in csv.DictReader(f)}
    assert set(table) == {(t, m) for t in TASKS for m in METHODS}
    runs = {(t, m): _runs(study, t, m) for t in TASKS for m in METHODS}
    for (task, method), row in table.items():
        rs = runs[task, method]
        judged = [sum(r["judgement"]["success"]) / 3 for r in rs]
        assert [r["success_probability"] for r in rs] == pytest.approx(judged)
        assert [float(row[f"judged_success_{c}"]) for c in ("median", "q1", "q3")] == pytest.approx(_quartiles(judged))
        assert float(row["mean_fitness_median"]) == pytest.approx(np.mean([np.mean(r["judgement"]["fitness"])
                                                                          for r in rs]))
        firsts = [r["first_success"] for r in rs]
        assert int(row["search_successes"]) == sum(f is not None for f in firsts)
        hits = [f for f in firsts if f is not None]
        p = len(hits) / 3
        assert _num(row["ert"]) == (math.inf if not hits else pytest.approx(np.mean(hits) + (1 - p) / p * 192))
        assert _num(row["ert_low"]) <= _num(row["ert"]) <= _num(row["ert_high"])
        if task == "unseen":
            tests = [float(np.mean(r["judgement"]["test_success"])) for r in rs]
            assert [float(row[f"test_success_{c}"]) for c in ("median", "q1", "q3")] == pytest.approx(
                _quartiles(tests))
        else:
            assert row["test_success_median"] == "" and rs[0]["judgement"]["test_success"] is None
    # the unpaired family (Holm over every comparison with the CGA) and the paired one
    unpaired: dict[tuple[str, str, str], float] = {}
    paired: dict[tuple[str, str, str], float] = {}
    for task in TASKS:
        ours = runs[task, "cyclic-ga"]
        for method in METHODS[1:]:
            mine = runs[task, method]
            a, b = [r["success_probability"] for r in mine], [r["success_probability"] for r in ours]
            unpaired[task, method, "judged_success"] = stats.mannwhitneyu(a, b, alternative="two-sided").pvalue
            paired[task, method, "judged_success"] = 1.0 if a == b else stats.wilcoxon(a, b).pvalue
            assert float(table[task, method]["judged_success_a12"]) == pytest.approx(_a12(a, b))
            x, y = [r["first_success"] is not None for r in mine], [r["first_success"] is not None for r in ours]
            unpaired[task, method, "search_success"] = stats.fisher_exact(
                [[sum(x), 3 - sum(x)], [sum(y), 3 - sum(y)]]).pvalue
            b10 = sum(i and not j for i, j in zip(x, y))
            b01 = sum(j and not i for i, j in zip(x, y))
            paired[task, method, "search_success"] = 1.0 if b10 + b01 == 0 else \
                stats.binomtest(b10, b10 + b01, 0.5).pvalue
            assert (int(table[task, method]["search_success_mcnemar_b10"]),
                    int(table[task, method]["search_success_mcnemar_b01"])) == (b10, b01)
            if task == "unseen":
                a = [float(np.mean(r["judgement"]["test_success"])) for r in mine]
                b = [float(np.mean(r["judgement"]["test_success"])) for r in ours]
                unpaired[task, method, "test_success"] = stats.mannwhitneyu(a, b, alternative="two-sided").pvalue
                paired[task, method, "test_success"] = 1.0 if a == b else stats.wilcoxon(a, b).pvalue
                assert float(table[task, method]["test_success_a12"]) == pytest.approx(_a12(a, b))
            f_a, f_b = [r["fitness"] for r in mine], [r["fitness"] for r in ours]
            assert float(table[task, method]["fitness_p"]) == pytest.approx(
                stats.mannwhitneyu(f_a, f_b, alternative="two-sided").pvalue)
    for family, suffix in ((unpaired, ("_p", "_holm")), (paired, ("_wilcoxon_p", "_wilcoxon_holm"))):
        for (task, method, endpoint), p_raw, p_holm in zip(family, family.values(), _holm(list(family.values()))):
            names = {"_p": "_fisher_p", "_wilcoxon_p": "_mcnemar_p", "_holm": "_holm",
                     "_wilcoxon_holm": "_mcnemar_holm"} if endpoint == "search_success" else {}
            row = table[task, method]
            assert float(row[endpoint + names.get(suffix[0], suffix[0])]) == pytest.approx(p_raw), (endpoint, suffix)
            assert float(row[endpoint + names.get(suffix[1], suffix[1])]) == pytest.approx(p_holm), (endpoint, suffix)
    assert table["paper-1", "cyclic-ga"]["judged_success_holm"] == "" and table["paper-1", "cyclic-ga"]["fitness_p"] == ""


def test_the_judgement_replays_from_the_run_folder_with_the_same_keys_for_every_method(study: Path) -> None:
    task = load_task("unseen")
    trials = task.trials()
    for r in (1, 2):
        keys = judge_keys(5, "unseen", r, 3).tolist()
        for method in METHODS:
            folder = study / "unseen" / method / f"run-{r:02d}"
            record = json.loads((folder / "run.json").read_text())
            assert record["judgement"]["keys"] == keys           # common to the methods of a run index
            program = load_program(folder / "best.json")
            scores = MACHINE_CODE_KIND.evaluator(trials, evaluator="reference")(
                np.repeat(program.to_array()[None], 3, axis=0), np.array(keys, dtype=np.uint64))
            assert scores.fitness.tolist() == pytest.approx(record["judgement"]["fitness"], abs=1e-6)
            assert (~np.isnan(scores.time_to_light)).tolist() == record["judgement"]["success"]
            first = assess(program, task, RobotModel(), 200, seed=keys[0])[0].success.rate
            assert record["judgement"]["test_success"][0] == first
    assert judge_keys(5, "unseen", 1, 3).tolist() != judge_keys(5, "unseen", 2, 3).tolist()
    assert judge_keys(5, "unseen", 1, 3).tolist() != judge_keys(5, "paper-1", 1, 3).tolist()


def test_the_first_success_is_the_exact_evaluation_of_the_search(study: Path) -> None:
    from cga.methods import run
    from cga.methods.registry import method_entry
    from cga.experiments.study import cell_seed, success_flags

    trials = load_task("paper-1").trials()
    evaluate = MACHINE_CODE_KIND.evaluator(trials)
    for method in METHODS:
        for r in (1, 2, 3):
            flags: list[bool] = []

            def seen(batch: np.ndarray, keys: np.ndarray) -> object:
                scores = evaluate(batch, keys)
                flags.extend(success_flags(scores, trials).tolist())
                return scores

            entry = method_entry(method)
            run(entry.factory(entry.settings(), cell_seed(5, "paper-1", r), 192), seen)
            expected = flags.index(True) + 1 if True in flags else None
            folder = study / "paper-1" / method / f"run-{r:02d}"
            assert json.loads((folder / "run.json").read_text())["first_success"] == expected
            assert json.loads((folder / "search.json").read_text()) == {"first_success": expected}


def test_the_markdown_report_says_it_in_words_with_the_settings_seeds_and_versions(study: Path) -> None:
    text = (study / "comparison.md").read_text()
    with open(study / "comparison.csv", newline="") as f:
        rows = {(r["task"], r["method"]): r for r in csv.DictReader(f)}
    row = rows["unseen", "random-search"]
    assert (f"- random-search on unseen: judged success median {float(row['judged_success_median']):.0%}, "
            f"search success {row['search_successes']}/3") in text
    assert f"A12={float(row['judged_success_a12']):.2f}, " in text
    assert "0.56" in text and "0.64" in text and "0.71" in text and "McNemar" in text and "Wilcoxon" in text
    assert "Power: Fisher's exact test" in text and "with 3 runs a method" in text
    assert "ecdf_unseen.png" in text and (study / "ecdf_unseen.png").is_file()
    assert "## Seeds" in text and "spawn_key=" in text and "numba" in text and "scipy" in text
    assert "[settings.one-plus-lambda]" in text and "budget = 192" in text and "judge_keys = 3" in text
    assert "timing.csv" in text and "wall_s" not in text      # the wall time is kept apart


def test_the_tests_and_both_holm_families_on_runs_whose_p_values_differ() -> None:
    from cga.experiments.comparison import CellResult, rows
    from cga.experiments.study import StudyConfig

    config = StudyConfig(runs=8, budget=640, tasks=TASKS)
    rng = np.random.default_rng(24)
    results = []
    for task in TASKS:
        for shift, method in enumerate(METHODS):
            for r in range(1, 9):
                judged = float(min(20, rng.integers(0, 12) + 4 * shift)) / 20
                first = None if rng.random() < 0.2 + 0.25 * shift else int(rng.integers(1, 641))
                test = float(rng.integers(0, 201)) / 200 if task == "unseen" else None
                results.append(CellResult(task, method, r, 179_000.0 + rng.random(), judged, 0.0, test, first, 640,
                                          np.array([640]), np.array([0.0])))
    table = {(row.task, row.method): row for row in rows(config, results)}
    by = {(c.task, c.method): sorted((x for x in results if (x.task, x.method) == (c.task, c.method)),
                                     key=lambda x: x.run) for c in results}
    unpaired, paired, keys = [], [], []
    for task in TASKS:
        ours = by[task, "cyclic-ga"]
        for method in METHODS[1:]:
            mine = by[task, method]
            for endpoint in ("judged_success", "search_success", "test_success"):
                if endpoint == "test_success" and task != "unseen":
                    continue
                if endpoint == "search_success":
                    x = [m.first_success is not None for m in mine]
                    y = [o.first_success is not None for o in ours]
                    unpaired.append(stats.fisher_exact([[sum(x), 8 - sum(x)], [sum(y), 8 - sum(y)]]).pvalue)
                    b10 = sum(i and not j for i, j in zip(x, y))
                    b01 = sum(j and not i for i, j in zip(x, y))
                    paired.append(1.0 if b10 + b01 == 0 else stats.binomtest(b10, b10 + b01, 0.5).pvalue)
                else:
                    a = [getattr(m, endpoint) for m in mine]
                    b = [getattr(o, endpoint) for o in ours]
                    unpaired.append(stats.mannwhitneyu(a, b, alternative="two-sided").pvalue)
                    paired.append(stats.wilcoxon(a, b).pvalue)
                    assert table[task, method].versus[endpoint].effect == pytest.approx(_a12(a, b))
                keys.append((task, method, endpoint))
    assert len(set(np.round(unpaired, 6))) > 4 and unpaired != paired    # p-values that tell the families apart
    for key, p, adj, q, q_adj in zip(keys, unpaired, _holm(unpaired), paired, _holm(paired)):
        c = table[key[0], key[1]].versus[key[2]]
        assert (c.p, c.holm_p, c.paired_p, c.paired_holm_p) == pytest.approx((p, adj, q, q_adj)), key
    firsts = [x.first_success for x in by["unseen", "random-search"]]
    hits = [f for f in firsts if f is not None]
    assert table["unseen", "random-search"].ert == pytest.approx(np.mean(hits) + (8 - len(hits)) / len(hits) * 640)
