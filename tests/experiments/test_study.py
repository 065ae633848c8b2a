"""Studies (cga compare): the study file, common random numbers, the folder, kill -9 and resume."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from cga.cli import main
from cga.errors import InputError
from cga.experiments.comparison import compare
from cga.methods.registry import method_entry
from cga.progress import Forecast, Progress
from cga.experiments.timing import timed_cells
from cga.experiments.study import QUICK_BUDGET, QUICK_JUDGE_KEYS, QUICK_RUNS, StudyConfig, cell_seed, load_study, study_cells, task_key
from tests.helpers import run_cli
from tests.methods.test_checkpoint import _cga, _hashes, _kill_and_resume

EXAMPLE = Path(__file__).parents[2] / "examples" / "compare" / "future-work.toml"
#: The issue's three methods: a study file names its methods (issue 20, item 16).
METHODS = 'methods = ["cyclic-ga", "random-search", "one-plus-lambda"]\n'


def _study(tmp_path: Path, text: str, name: str = "study.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_study_file_is_read_with_its_method_settings(tmp_path) -> None:
    config = load_study(_study(tmp_path, 'seed = 4\nruns = 3\nbudget = 640\ntasks = ["paper-2", "unseen"]\n' + METHODS +
                                         '[settings.one-plus-lambda]\nchildren = 31\n'))
    assert (config.seed, config.runs, config.budget, config.tasks) == (4, 3, 640, ("paper-2", "unseen"))
    assert config.methods == ("cyclic-ga", "random-search", "one-plus-lambda")
    assert config.method_settings("one-plus-lambda").children == 31
    assert config.method_settings("random-search") == method_entry("random-search").settings()


def test_the_shipped_study_is_the_issues_study() -> None:
    config = load_study(EXAMPLE)
    assert config.runs == 15 and config.budget == 22_464
    assert set(config.tasks) == {"paper-1", "paper-2", "paper-3", "unseen", "trap"}
    from cga.methods.registry import METHODS

    assert set(config.methods) == set(METHODS)  # every method there is


@pytest.mark.parametrize("text, key, words", [
    ("runz = 3\n", "key 'runz'", "unknown key"),
    ('methods = ["cyclic-ga", "neet"]\n', "key 'methods'", "unknown method 'neet'"),
    ('methods = ["random-search"]\ntasks = ["paper-2"]\n[settings.cyclic-ga]\npopulation = 32\n',
     "key 'settings.cyclic-ga'", "not one of the study's methods"),
    (METHODS + 'tasks = ["paper-2"]\n[settings.random-search]\nbatchsize = 3\n',
     "key 'settings.random-search.batchsize'", "unknown key"),
    (METHODS + 'tasks = ["paper-2"]\n[settings.cyclic-ga]\ngenerations = 3\n', "key 'settings.cyclic-ga.generations'",
     "study's budget"),
    (METHODS + 'tasks = ["paper-2"]\nbudget = 100\n', "key 'budget'", "multiple of the GA's population"),
    (METHODS + 'tasks = ["paper-2", "nosuch"]\n', "key 'tasks'", "'nosuch': no such task file"),
    # issue 20, item 16: an empty study file never starts the default study (135 runs)
    ("", "key 'methods'", "missing: a study file names its methods"),
    (METHODS, "key 'tasks'", "missing: a study file names its tasks"),
    ("runs = 0\n", "key 'runs'", "between 1 and"),
    ('methods = ["random-search"]\n[methods.x]\n', "line 2", "not valid TOML"),
])


def test_a_bad_study_file_is_one_line_naming_the_file_and_key_exit_2(tmp_path, capsys, text: str, key: str,
                                                                     words: str) -> None:
    path = _study(tmp_path, text)
    with pytest.raises(InputError, match=key):
        load_study(path)
    assert main(["compare", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("cga: ") and "Traceback" not in err
    assert str(path) in err and words in err
    assert not (tmp_path / "out").exists()


def test_every_method_of_a_run_has_the_same_seed_whatever_the_order() -> None:
    one = StudyConfig(runs=2, budget=128, tasks=("paper-2", "trap"))
    other = dataclasses.replace(one, methods=tuple(reversed(one.methods)), tasks=("trap", "paper-2"))
    seeds = {(c.task_name, c.method, c.run): cell_seed(c.seed, c.task_name, c.run).spawn_key
             for c in study_cells(one, Path("x"))}
    assert seeds == {(c.task_name, c.method, c.run): cell_seed(c.seed, c.task_name, c.run).spawn_key
                     for c in study_cells(other, Path("x"))}
    assert len(set(seeds.values())) == 4       # per task and run, not per method
    assert task_key("paper-2") != task_key("trap") and task_key("tasks/paper-2.toml") == task_key("paper-2")


def test_common_random_numbers_the_gas_generation_0_is_the_first_batch_of_the_others() -> None:
    seed = cell_seed(1, "paper-2", 3)
    asked = {}
    for name in ("cyclic-ga", "random-search", "one-plus-lambda"):
        entry = method_entry(name)
        asked[name] = entry.factory(entry.settings(), np.random.SeedSequence(seed.entropy, spawn_key=seed.spawn_key),
                                    640).ask()
    ga_pop, ga_keys = asked["cyclic-ga"]
    assert ga_pop.shape == (64, 7, 7)
    for name in ("random-search", "one-plus-lambda"):
        assert np.array_equal(asked[name][0], ga_pop) and np.array_equal(asked[name][1], ga_keys)
    other = method_entry("cyclic-ga").factory(method_entry("cyclic-ga").settings(), cell_seed(1, "paper-2", 4), 640)
    assert not np.array_equal(other.ask()[0], ga_pop)


TINY = 'seed = 2\nruns = 2\nbudget = 192\ntasks = ["paper-3"]\ncheckpoint_every = 1\n' + METHODS


class _Bars:
    """A progress factory that keeps what the study handed it (the bar itself draws nothing)."""

    def __init__(self) -> None:
        self.made: list[tuple[int, int, Forecast | None, Progress]] = []

    def __call__(self, total: int, runs: int, forecast: Forecast | None = None) -> Progress:
        bar = Progress(total, "compare", enabled=False, forecast=forecast)
        self.made.append((total, runs, forecast, bar))
        return bar


TINY_BARS = _Bars()


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> tuple[StudyConfig, Path]:
    folder = tmp_path_factory.mktemp("tiny")
    config = load_study(_study(folder, TINY))
    compare(config, folder / "out", progress=TINY_BARS)
    return config, folder / "out"


def test_the_progress_bar_is_told_each_cells_method_and_wall_time(tiny) -> None:
    # (the bar's forecast of the time left is by method: issue 24's study read "~4 h left"
    # early in a 95-minute study when it counted evaluations alone)
    config, out = tiny
    [(total, runs, forecast, bar)] = TINY_BARS.made
    cells = study_cells(config, out)
    assert (total, runs) == (config.budget * len(cells), len(cells)) and bar.done == total
    # run by run: run 1 of every method, then run 2 (the order of the timing.csv's lines)
    assert forecast is not None and forecast.kinds == tuple(f"paper-3/{m}" for m in config.methods) * 2
    assert forecast.units == (config.budget,) * len(cells) and forecast.workers == 1 and forecast.noun == "method"
    timed = timed_cells(out / "timing.csv")
    assert [m for m, _ in timed] == list(forecast.kinds)
    assert sorted(round(w, 3) for w in forecast.wall.values()) == sorted(w for _, w in timed)
    assert forecast.seconds_left(total) == (0.0, 0)


def test_a_study_writes_a_run_folder_per_cell_and_the_report(tiny) -> None:
    config, out = tiny
    for method in config.methods:
        for r in (1, 2):
            run = out / "paper-3" / method / f"run-{r:02d}"
            for name in ("log.csv", "best.scm", "best.json", "best.nqc", "trajectory.csv", "trajectory.png",
                         "replay.html", "search.json", "run.json"):
                assert (run / name).is_file(), (run, name)
            assert not list(run.glob("checkpoint*"))
            assert (run / "log.csv").read_text().splitlines()[0] == (
                out / "paper-3" / "cyclic-ga" / "run-01" / "log.csv").read_text().splitlines()[0]
    for name in ("comparison.md", "comparison.csv", "convergence_paper-3.png", "ecdf_paper-3.png", "final_fitness.png",
                 "success.png",
                 "study.toml", "timing.csv"):
        assert (out / name).is_file(), name
    assert "children = 63" in (out / "study.toml").read_text()       # resolved settings are recorded


def test_a_finished_study_is_never_overwritten_nor_resumed(tiny, tmp_path, capsys) -> None:
    config, out = tiny
    before = _hashes(out)
    study = _study(tmp_path, TINY)
    assert main(["compare", str(study), "--out", str(out), "--quiet"]) == 2
    assert "finished" in capsys.readouterr().err
    assert main(["compare", str(study), "--out", str(out), "--resume", "--quiet"]) == 2
    assert "nothing to resume" in capsys.readouterr().err
    assert _hashes(out) == before


def test_other_settings_in_an_unfinished_study_are_refused(tmp_path) -> None:
    config = load_study(_study(tmp_path, TINY))
    (tmp_path / "out").mkdir()
    from cga.experiments.folder import claim
    from cga.experiments.study import STUDY, study_text

    claim(tmp_path / "out", STUDY, study_text(config)).take()
    with pytest.raises(InputError, match="other settings"):
        compare(dataclasses.replace(config, seed=3), tmp_path / "out")


def test_quick_via_the_cli(tmp_path, capsys) -> None:
    study = _study(tmp_path, 'runs = 5\nmethods = ["cyclic-ga", "random-search"]\ntasks = ["wall-following"]\n')
    assert main(["compare", str(study), "--out", str(tmp_path / "q"), "--quick", "--quiet", "--workers", "1"]) == 0
    text = (tmp_path / "q" / "study.toml").read_text()
    assert f"runs = {QUICK_RUNS}\n" in text and f"budget = {QUICK_BUDGET}\n" in text
    assert sorted(p.name for p in (tmp_path / "q" / "wall-following" / "random-search").iterdir()) == [
        "run-01", "run-02"]
    out = capsys.readouterr().out
    assert "- random-search on wall-following: judged success median" in out
    assert f"judge_keys = {QUICK_JUDGE_KEYS}\n" in text


def test_kill_9_mid_study_then_resume_is_byte_identical(tmp_path) -> None:
    study = _study(tmp_path, 'seed = 6\nruns = 1\nbudget = 3200\ntasks = ["paper-1"]\ncheckpoint_every = 2\n' + METHODS)
    common = ["--workers", "2", "--quiet"]
    run_cli(_cga("compare", str(study), "--out", str(tmp_path / "ref"), *common), check=True)
    out = tmp_path / "killed"
    kills, _ = _kill_and_resume(_cga("compare", str(study), "--out", str(out), *common),
                                _cga("compare", str(study), "--out", str(out), "--resume", *common), out, 3, 2)
    assert kills == 3
    ref, got = _hashes(tmp_path / "ref"), _hashes(out)
    ref.pop("timing.csv")
    got.pop("timing.csv")
    assert got == ref


def test_novelty_search_and_map_elites_cells_hand_over_a_final_controller_and_their_archives(tmp_path) -> None:
    from cga.methods.map_elites import read_archive

    study = _study(tmp_path, 'seed = 3\nruns = 1\nbudget = 128\ntasks = ["paper-1"]\n'
                             'methods = ["novelty-search", "map-elites"]\n[settings.map-elites]\ncells = 12\n')
    compare(load_study(study), tmp_path / "out")
    novelty = json.loads((tmp_path / "out" / "paper-1" / "novelty-search" / "run-01" / "run.json").read_text())
    assert novelty["evaluations"] == 128 and novelty["reference_fitness"] == novelty["fitness"]
    assert novelty["archive"]["archive"] >= 1 and novelty["archive"]["threshold"] > 0
    folder = tmp_path / "out" / "paper-1" / "map-elites" / "run-01"
    record = json.loads((folder / "run.json").read_text())
    assert record["evaluations"] == 128 and record["reference_fitness"] == record["fitness"]
    grid = read_archive(folder)
    assert grid.shape == (12, 12) and record["archive"]["cells"] == 144
    assert record["archive"]["coverage"] == pytest.approx(np.isfinite(grid).sum() / 144)
    assert record["archive"]["qd_score"] == pytest.approx(np.nansum(grid))
    assert np.nanmax(grid) == pytest.approx(record["fitness"])     # the final controller is the best elite
    assert (folder / "archive.png").read_bytes().startswith(b"\x89PNG")
    assert (tmp_path / "out" / "paper-1" / "novelty-search" / "run-01" / "novelty.png").exists()
    report = (tmp_path / "out" / "comparison.md").read_text()
    assert "## MAP-Elites archives" in report and "(archives_paper-1.png)" in report
    assert (tmp_path / "out" / "archives_paper-1.png").read_bytes().startswith(b"\x89PNG")
    (folder / "archive.csv").write_text("cell_x,cell_y,fitness,x,y,program\n3,x,1.0\n")
    with pytest.raises(InputError, match="archive.csv.*line 2"):
        read_archive(folder)


def test_show_says_what_a_study_folder_holds(tiny, capsys) -> None:
    config, out = tiny
    assert main(["show", str(out)]) == 0
    text = capsys.readouterr().out
    assert f"{out}: study, finished" in text and "6 cell folders begun, 6 finished" in text
    assert "paper-3/random-search/run-02: finished, fitness" in text
    for method in config.methods:   # a line per task and method, from its run.json files and timing.csv
        found = [json.loads((out / "paper-3" / method / f"run-0{r}" / "run.json").read_text()) for r in (1, 2)]
        searched = sum(d["search_success"] for d in found)
        judged = sorted(d["success_probability"] for d in found)
        line = next(x for x in text.splitlines() if x.startswith(f"paper-3/{method}: "))
        assert line.startswith(f"paper-3/{method}: 2 of 2 runs finished, search success {searched} of 2, "
                               f"judged success median {(judged[0] + judged[1]) / 2:.0%}, a cell takes "), line


def test_show_reads_a_studys_results_copied_without_the_marker(tiny, tmp_path, capsys) -> None:
    # (docs/results/ holds studies so, committed without cga-folder.json)
    import shutil

    from cga.experiments.folder import MARKER

    config, out = tiny
    copy = tmp_path / "copy"
    shutil.copytree(out, copy, ignore=shutil.ignore_patterns(MARKER))
    assert main(["show", str(copy)]) == 0
    text = capsys.readouterr().out
    assert f"{copy}: a study's results without its {MARKER}" in text and "6 finished cells" in text
    assert all(f"paper-3/{m}: 2 of 2 runs finished" in text for m in config.methods)
    (copy / "study.toml").unlink()   # no study: still refused, one line, exit 2
    assert main(["show", str(copy)]) == 2 and "holds no" in capsys.readouterr().err


def test_the_first_success_counts_evaluations_across_batches_and_survives_a_resume(tmp_path) -> None:
    from cga.methods.ga import Scores
    from cga.experiments.study import SEARCH_FILE, _FirstSuccess
    from cga.tasks import load_task

    trials = load_task("paper-2").trials()

    def fake(successes: set[int]):
        seen = [0]

        def evaluate(batch: np.ndarray, keys: np.ndarray) -> Scores:
            n = len(keys)
            ttl = np.array([1.0 if seen[0] + i in successes else np.nan for i in range(n)])
            seen[0] += n
            zero = np.zeros(n)
            return Scores(zero, zero, ttl, zero, zero)
        return evaluate

    counter = _FirstSuccess(fake({18, 30}), trials, tmp_path / "a")
    for _ in range(3):
        counter(np.zeros((13, 7, 7), np.int16), np.zeros(13, np.uint64))
    assert counter.first == 19                           # evaluation 19 (the 6th of the 2nd batch of 13), not 26
    assert (tmp_path / "a" / SEARCH_FILE).read_text() == '{"first_success": 19}\n'
    resumed = _FirstSuccess(fake(set()), trials, tmp_path / "a")   # a resume reads it back
    assert resumed.first == 19
    none = _FirstSuccess(fake(set()), trials, tmp_path / "b")
    none(np.zeros((64, 7, 7), np.int16), np.zeros(64, np.uint64))
    assert none.first is None and not (tmp_path / "b").exists()


def test_task_files_are_found_from_the_study_file_and_layouts_from_the_task_file(tmp_path, monkeypatch) -> None:
    """Issue 20 item 9: a study file names its task files relative to itself, a task
    file its layout relative to itself, whatever the working directory; the task's
    layout is recorded with it."""
    where = tmp_path / "studies"
    (where / "tasks").mkdir(parents=True)
    (where / "tasks" / "maze.toml").write_text('name = "maze"\n[[obstacles]]\ncenter = [100.0, 100.0]\n')
    (where / "tasks" / "t.toml").write_text('name = "t"\nlayout = "maze.toml"\n')
    (where / "s.toml").write_text('runs = 1\nbudget = 64\nmethods = ["random-search"]\ntasks = ["tasks/t.toml"]\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    config = load_study(where / "s.toml")
    assert config.tasks == ("tasks/t.toml",)
    (cell,) = study_cells(config, tmp_path / "out")
    assert cell.task.arenas()[0].rects == load_layout_rects(where / "tasks" / "maze.toml")
    assert cell.task.layout_text == (where / "tasks" / "maze.toml").read_text()


def load_layout_rects(path: Path) -> tuple:  # type: ignore[type-arg]
    from cga.world.arena import load_layout

    return load_layout(path).rects


def test_the_sensing_study_names_issue_19s_tasks_and_methods_at_the_papers_budget() -> None:
    from cga.tasks import load_task

    config = load_study(EXAMPLE.parent / "sensing.toml")
    assert config.budget == 22_464 and config.runs == 30
    assert {"cyclic-ga", "random-search", "single-loop-cga"} <= set(config.methods)
    tasks = [load_task(name) for name in config.tasks]
    assert any(t.light_test == "plain" and len(t.starts) == 4 and t.combine == "min" for t in tasks)
    assert any(t.timer_ticks is not None and t.timer_ticks < 25_000 for t in tasks)


# ------------------------------------------------------------------ issue 20, items 13 and 16
def test_an_empty_file_never_starts_the_default_study(tmp_path, capsys) -> None:
    assert main(["compare", "/dev/null", "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert "/dev/null: key 'methods': missing" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_study_resumes_from_its_own_record(tmp_path, capsys) -> None:
    from cga.experiments.folder import claim
    from cga.experiments.study import STUDY, study_text

    config = load_study(_study(tmp_path, 'runs = 1\nbudget = 16\nmethods = ["cyclic-ga"]\ntasks = ["paper-2"]\n'
                                         '[settings.cyclic-ga]\npopulation = 8\n'))
    out = tmp_path / "out"
    claim(out, STUDY, study_text(config)).take()           # a study stopped before its first cell
    (out / "study.toml").write_text(study_text(config))
    assert load_study(out / "study.toml") == config        # its generations are the ones its budget sets
    assert main(["compare", str(out / "study.toml"), "--out", str(out), "--resume", "--quiet", "--workers", "1"]) == 0
    assert (out / "index.html").is_file()
    bad = _study(tmp_path, (out / "study.toml").read_text().replace("generations = 1\n", "generations = 2\n"), "b.toml")
    with pytest.raises(InputError, match="settings.cyclic-ga.generations.*16 evaluations make it 1, not 2"):
        load_study(bad)


def test_quick_takes_the_fewest_evaluations_every_method_can_spend(tmp_path, capsys) -> None:
    # Issue 20, item 6: a GA population that does not divide 128 gave a traceback.
    from cga.experiments.study import quick

    study = _study(tmp_path, 'runs = 1\nmethods = ["cyclic-ga", "random-search"]\ntasks = ["paper-2"]\n'
                             'budget = 500\n[settings.cyclic-ga]\npopulation = 50\n')
    assert quick(load_study(study)).budget == 150           # 128 is not a multiple of 50: three generations
    assert main(["compare", str(study), "--out", str(tmp_path / "q"), "--quick", "--quiet", "--workers", "1"]) == 0
    assert "budget = 150\n" in (tmp_path / "q" / "study.toml").read_text()
    odd = _study(tmp_path, 'methods = ["cyclic-ga", "segment-cga"]\ntasks = ["paper-2"]\nbudget = 8633\n'
                           '[settings.cyclic-ga]\npopulation = 97\n[settings.segment-cga]\npopulation = 89\n', "odd.toml")
    assert main(["compare", str(odd), "--out", str(tmp_path / "o"), "--quick", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{odd}: key 'settings': --quick: no budget" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()
