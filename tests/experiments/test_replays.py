"""Every recorded result replays, from every folder kind (issue 20, items 2, 3, 7, 8, 10).

A quick study of every method of the shipped study file, a task's runs with another
fitness and several trials, and runs started in one folder and replayed from another:
``simulate``, ``verify``, ``export``, ``view``, ``robustness`` and ``show`` take each
folder as its ``run.json`` records it.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from cga.cli import main
from cga.methods.registry import method_entry
from cga.experiments.study import load_study

SHIPPED = Path(__file__).parents[2] / "examples" / "compare" / "future-work.toml"


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    capsys.readouterr()
    status = main(argv)
    out, err = capsys.readouterr()
    return status, out, err


def _simulate(target: Path | str, capsys: pytest.CaptureFixture[str], *extra: str) -> dict:  # type: ignore[type-arg]
    status, out, err = _run(["simulate", str(target), "--json", *extra], capsys)
    assert status == 0, err
    return json.loads(out)  # type: ignore[no-any-return]


@pytest.fixture(scope="module")
def quick_study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``cga compare future-work.toml --quick`` with every method of the shipped
    study, on a paper layout (one trial) and ``unseen`` (five), one run each."""
    missing = [m for m in load_study(SHIPPED).methods if method_entry(m).missing()]
    if missing:
        pytest.skip(f"needs the packages of {', '.join(missing)} (the [neuro] and [qd] extras)")
    work = tmp_path_factory.mktemp("study")
    text = SHIPPED.read_text().replace('tasks = ["paper-1", "paper-2", "paper-3", "unseen", "trap"]',
                                       'tasks = ["paper-2", "unseen"]').replace("runs = 15", "runs = 1")
    assert 'tasks = ["paper-2", "unseen"]' in text
    (work / "study.toml").write_text(text)
    assert main(["compare", str(work / "study.toml"), "--quick", "--quiet", "--workers", "1",
                 "--out", str(work / "fwq")]) == 0
    return work / "fwq"


def _cells(study: Path) -> list[Path]:
    cells = sorted(p.parent for p in study.glob("*/*/run-*/run.json"))
    methods = load_study(SHIPPED).methods  # every method of the shipped study, on both tasks
    assert sorted(c.parent.name for c in cells) == sorted(2 * list(methods))
    return cells


def test_every_cell_of_every_method_replays_its_recorded_fitness(quick_study, capsys, tmp_path) -> None:
    """Item 7: simulate of each cell (folder, and each best file) gives run.json's fitness,
    from another working directory too; machine-code cells also through best.scm (item 2:
    its stamp says ``layout paper-2`` or ``unseen``)."""
    for cell in _cells(quick_study):
        record = json.loads((cell / "run.json").read_text())
        targets = [cell] + ([cell / "best.scm", cell / "best.txt"] if record["kind"] == "machine-code" else [])
        for target in targets:
            got = _simulate(target, capsys)
            assert got["fitness"] == pytest.approx(record["fitness"], abs=1e-6), (target, got["fitness"])
            assert got["task"] == record["task"]
        os.chdir(tmp_path)
        try:
            assert _simulate(cell.resolve(), capsys)["fitness"] == pytest.approx(record["fitness"], abs=1e-6)
        finally:
            os.chdir(Path(__file__).parents[2])


def test_a_copied_cell_program_replays_in_its_stamped_task(quick_study, capsys, tmp_path) -> None:
    """Item 2: best.scm alone, away from its cell, still runs in paper-2 (not layout 1)."""
    cell = quick_study / "paper-2" / "one-plus-lambda" / "run-01"
    lone = tmp_path / "lone.scm"
    shutil.copy(cell / "best.scm", lone)
    assert "layout paper-2" in lone.read_text().split("\n", 1)[0]
    got = _simulate(lone, capsys)
    assert got["fitness"] == pytest.approx(json.loads((cell / "run.json").read_text())["fitness"], abs=1e-6)


def test_every_cell_works_with_verify_export_view_and_robustness(quick_study, capsys, tmp_path) -> None:
    """Item 7: machine code and the single-loop and segment controllers verify and export
    (issue 23); a network's cell exports to NXC, and its NQC export and verify say in
    one line why not (exit 2); a recurrent network's cell (issue 24) says so for every
    target; every cell's replay page is written and robustness runs on each."""
    for cell in _cells(quick_study):
        record = json.loads((cell / "run.json").read_text())
        if record["kind"] in ("machine-code", "single-loop", "segment-per-state"):
            status, out, err = _run(["verify", str(cell), "--trial", "1"], capsys)
            assert status == 0 and "agree" in out, (cell, out, err)
            status, out, err = _run(["export", str(cell)], capsys)
            assert status == 0 and "task main()" in out, (cell, err)
        elif record["kind"].startswith("recurrent-"):   # issue 24: no brick runs a recurrent network yet
            for args in (["export"], ["verify"], ["export", "--target", "nxc"], ["export", "--target", "pybricks"]):
                status, out, err = _run([args[0], str(cell), *args[1:]], capsys)
                assert status == 2 and err.count("\n") == 1 and "recurrent network has no export" in err, (cell, err)
                assert "Traceback" not in err and out == ""
        else:
            for command in ("export", "verify"):
                status, out, err = _run([command, str(cell)], capsys)
                assert status == 2 and err.count("\n") == 1 and "reactive controller" in err, (cell, err)
                assert "Traceback" not in err and "unknown key" not in err
            status, out, err = _run(["export", str(cell), "--target", "nxc"], capsys)
            assert status == 0 and "byte POLICY[]" in out, (cell, err)
        page = tmp_path / f"{record['method']}-{record['task']}.html"
        status, out, err = _run(["view", str(cell), "-o", str(page)], capsys)
        assert status == 0, (cell, err)
        assert f"task {record['task']}: fitness {record['fitness']:.1f}" in page.read_text()
        status, out, err = _run(["robustness", str(cell), "--task", "unseen", "--trials", "2", "--json"], capsys)
        assert status == 0, (cell, err)
        assert json.loads(out)["trials"] == 2


def test_view_and_show_of_a_study_and_of_its_cells(quick_study, capsys) -> None:
    """Item 10: the study has a front page with the report's table, plots and a link
    to every cell's replay; view rewrites it; show takes the study and a cell."""
    page = (quick_study / "index.html").read_text()
    for cell in _cells(quick_study):
        link = f'href="{cell.relative_to(quick_study)}/replay.html"'
        assert link in page, link
    assert "<table>" in page and ".png" in page
    status, out, err = _run(["view", str(quick_study)], capsys)
    assert status == 0 and "index.html" in out, err
    status, out, err = _run(["show", str(quick_study)], capsys)
    assert status == 0 and "study, finished" in out, err
    cell = quick_study / "unseen" / "neat" / "run-01"
    status, out, err = _run(["show", str(cell)], capsys)
    assert status == 0 and "a run folder of the study folder" in out and "method neat" in out, err


@pytest.fixture(scope="module")
def task_runs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``cga reproduce --tasks wall-following,unseen``: short runs."""
    out = tmp_path_factory.mktemp("tasks") / "R"
    assert main(["reproduce", "--tasks", "wall-following,unseen", "--runs", "1", "--generations", "2",
                 "--population", "8", "--baseline", "0", "--quiet", "--workers", "1", "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize("task", ["wall-following", "unseen"])
def test_a_tasks_run_replays_the_tasks_fitness_then_each_trial(task_runs, capsys, task: str) -> None:
    """Item 3: the task's fitness as recorded, then each trial; run.json keeps each
    trial's position apart from the combined fitness; the page names the task."""
    run = task_runs / task / "run-1"
    record = json.loads((run / "run.json").read_text())
    assert "x" not in record and "min_distance" not in record
    trials = record["trials"]
    assert len(trials) == (1 if task == "wall-following" else 5)
    got = _simulate(run, capsys)
    assert got["fitness"] == pytest.approx(record["fitness"], abs=1e-6)
    assert [t["fitness"] for t in got["trials"]] == pytest.approx([t["fitness"] for t in trials], abs=1e-6)
    assert [(t["x"], t["y"]) for t in got["trials"]] == [(t["x"], t["y"]) for t in trials]
    status, out, err = _run(["simulate", str(run)], capsys)
    first, *rest = out.splitlines()
    assert first.startswith(f"{task}: fitness {record['fitness']:.1f}"), first
    assert [line.split(" ")[1] for line in rest] == [str(t + 1) for t in range(len(trials))]
    page = (run / "replay.html").read_text()
    assert f"task {task}: fitness {record['fitness']:.1f}" in page
    status, out, err = _run(["verify", str(run)], capsys)
    assert status == 0 and out.count("motions compared") == len(trials), out + err
    status, out, err = _run(["simulate", str(run), "--trial", str(len(trials) + 1)], capsys)
    assert status == 2 and "--trial" in err


def test_a_layout_file_run_replays_from_any_folder_after_the_file_is_gone(tmp_path, capsys) -> None:
    """Item 8: an evolve --config FILE run and a task run whose task names a layout
    file replay from another working directory, with the file moved away."""
    work = tmp_path / "work"
    (work / "lay").mkdir(parents=True)
    (work / "lay" / "maze.toml").write_text('name = "maze"\n[[obstacles]]\ncenter = [100.0, 100.0]\n')
    (work / "lay" / "t.toml").write_text('name = "t"\nlayout = "maze.toml"\ntimer_ticks = 9000\n')
    small = ["--generations", "2", "--population", "8", "--quiet", "--workers", "1"]
    home = Path.cwd()
    os.chdir(work)
    try:
        assert main(["evolve", "--config", "lay/maze.toml", *small, "--out", "E"]) == 0
        assert main(["evolve", "--task", "lay/t.toml", *small, "--out", "T"]) == 0
    finally:
        os.chdir(home)
    shutil.rmtree(work / "lay")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    os.chdir(elsewhere)
    try:
        for run in (work / "E", work / "T"):
            record = json.loads((run / "run.json").read_text())
            for target in (run, run / "best.scm"):
                assert _simulate(target, capsys)["fitness"] == pytest.approx(record["fitness"], abs=1e-6), target
            status, out, err = _run(["view", str(run)], capsys)
            assert status == 0, err
            status, out, err = _run(["export", str(run)], capsys)
            assert status == 0, err
        status, out, err = _run(["show", str(work / "T")], capsys)
        assert status == 0 and "tasks lay/t.toml" in out and "layouts ," not in out, out
    finally:
        os.chdir(home)


def test_a_stamp_whose_layout_cannot_be_read_is_refused_naming_it(tmp_path, capsys, figure1) -> None:
    """Item 2: never a silent default."""
    from cga.machine.programfile import to_scheme

    p = tmp_path / "p.scm"
    p.write_text(to_scheme(figure1, {"seed": 1, "layout": "gone/maze.toml", "key": 5}))
    status, out, err = _run(["simulate", str(p)], capsys)
    assert status == 2 and err.count("\n") == 1 and "'gone/maze.toml' cannot be read" in err, err
    assert str(p) in err
