"""Run folders, the protocol, workers, and never overwriting a finished run."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from cga.errors import InputError
from cga.experiments.experiment import load_settings, replace_config, reproduce

from tests.helpers import small_experiment

SMALL = small_experiment()


def _hashes(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_reproduce_writes_the_documented_folder(tmp_path) -> None:
    runs, baselines = reproduce(SMALL, tmp_path / "out")
    out = tmp_path / "out"
    for name in ("settings.toml", "summary.md", "summary.csv", "configurations.md", "configurations.csv",
                 "fitness_config1.png", "fitness_config2.png"):
        assert (out / name).is_file(), name
    run = out / "config2" / "run-2"
    for name in ("log.csv", "best_programs.scm", "best.scm", "best.json", "best.txt", "best.nqc", "trajectory.csv",
                 "trajectory.png", "run.json"):
        assert (run / name).is_file(), name
    assert len((run / "log.csv").read_text().splitlines()) == 1 + 4      # header + generations 0..3
    assert (run / "best_programs.scm").read_text().count("((") == 4
    assert "seed 7" in (run / "best.txt").read_text().splitlines()[0]
    assert "seed 7" in (run / "best.nqc").read_text().splitlines()[1]
    assert len(runs) == 4 and len(baselines) == 2 and all(b.programs == 100 for b in baselines)
    assert len((out / "summary.csv").read_text().splitlines()) == 1 + 4
    assert not list(out.rglob("*.tmp"))
    assert load_settings(out / "settings.toml") == SMALL


def test_a_finished_experiment_is_never_overwritten(tmp_path) -> None:
    reproduce(SMALL, tmp_path / "out")
    before = _hashes(tmp_path / "out")
    with pytest.raises(InputError, match="finished"):
        reproduce(SMALL, tmp_path / "out")
    assert _hashes(tmp_path / "out") == before


def test_workers_give_byte_identical_results(tmp_path) -> None:
    reproduce(SMALL, tmp_path / "serial", workers=1)
    reproduce(SMALL, tmp_path / "pool", workers=2)
    assert _hashes(tmp_path / "serial") == _hashes(tmp_path / "pool")


def test_an_interrupted_experiment_reuses_finished_runs(tmp_path) -> None:
    reproduce(SMALL, tmp_path / "full")
    reproduce(SMALL, tmp_path / "part")
    part = tmp_path / "part"
    (part / "summary.csv").unlink()
    (part / "index.html").unlink()                      # the front page marks it finished
    (part / "config1" / "run-1" / "run.json").unlink()
    reproduce(SMALL, part)
    assert _hashes(part) == _hashes(tmp_path / "full")


def test_other_settings_in_an_unfinished_folder_are_refused(tmp_path) -> None:
    out = tmp_path / "out"
    reproduce(replace_config(SMALL, seed=8), out)
    (out / "summary.csv").unlink()
    (out / "index.html").unlink()                       # unfinished again
    before = _hashes(out)
    with pytest.raises(InputError, match="other settings"):
        reproduce(SMALL, out)
    assert _hashes(out) == before


def test_different_seeds_give_different_results(tmp_path) -> None:
    a, _ = reproduce(replace_config(SMALL, baseline_programs=0), tmp_path / "a")
    b, _ = reproduce(replace_config(SMALL, baseline_programs=0, seed=8), tmp_path / "b")
    assert [r.best_curve for r in a] != [r.best_curve for r in b]


# ---------------------------------------------------------------- worker faults

def test_a_finished_experiment_is_refused_on_the_command_line_and_a_foreign_folder_untouched(tmp_path) -> None:
    from cga.cli import main

    out = tmp_path / "out"
    args = ["reproduce", "--runs", "1", "--layouts", "1", "--generations", "1", "--population", "8",
            "--baseline", "0", "--out", str(out), "--quiet", "--workers", "1"]
    assert main(args) == 0
    before = _hashes(out)
    assert main(args) == 2                     # never overwritten
    with pytest.raises(SystemExit) as exc:
        main(args + ["--force"])               # there is no --force
    assert exc.value.code == 2
    assert _hashes(out) == before
    other = tmp_path / "notours"
    other.mkdir()
    (other / "summary.csv").write_text("x")
    assert main(args[:-5] + ["--out", str(other), "--quiet", "--workers", "1"]) == 2
    assert (other / "summary.csv").read_text() == "x"    # a folder cga did not write is never touched


def test_output_paths_stay_inside_the_results_folder(tmp_path) -> None:
    evil = tmp_path / "a" / "b"
    evil.mkdir(parents=True)
    layout = evil / "maze.toml"
    layout.write_text('name = "maze"\n[[obstacles]]\ncenter = [100.0, 100.0]\n')
    sneaky = str(evil / ".." / ".." / "a" / "b" / "maze.toml")
    out = tmp_path / "results"
    runs, _ = reproduce(replace_config(SMALL, layouts=(sneaky,), runs=1, baseline_programs=0), out)
    written = [p.resolve() for p in out.rglob("*") if p.is_file()]
    assert written and all(out.resolve() in p.parents for p in written)
    assert Path(runs[0].folder) == out / "maze" / "run-1"
    assert not (tmp_path / "a" / "b" / "run-1").exists()


def test_headers_read_as_words_for_one_generation_and_no_baseline(tmp_path) -> None:
    one = replace_config(SMALL, runs=1, layouts=("1",), generations=1, baseline_programs=0)
    reproduce(one, tmp_path / "out")
    summary = (tmp_path / "out" / "summary.md").read_text()
    configurations = (tmp_path / "out" / "configurations.md").read_text()
    assert "1 generation," in summary and "1 generations" not in summary
    assert "best of 0 random" not in configurations and "no random baseline" in configurations
    reproduce(replace_config(SMALL, runs=1, layouts=("1",), baseline_programs=1), tmp_path / "one")
    assert "best of 1 random program " in (tmp_path / "one" / "configurations.md").read_text()



BEFORE_TASKS = Path(__file__).parents[1] / "data" / "before_tasks"
#: The command that made ``tests/data/before_tasks`` at commit 4bdce57, before tasks
#: (issue 11) reached the experiment: the paper's tasks must still give these bytes.
BEFORE_TASKS_ARGS = ["reproduce", "--seed", "7", "--generations", "40", "--runs", "2", "--baseline", "640",
                     "--quiet", "--workers", "2"]


def _tables_match(old: str, new: str) -> None:
    """``new`` is the table ``old`` with columns added at the end, nothing else changed."""
    old_rows = [r.split(",") for r in old.splitlines()]
    new_rows = [r.split(",") for r in new.splitlines()]
    assert len(old_rows) == len(new_rows)
    for a, b in zip(old_rows, new_rows):
        assert b[: len(a)] == a


def test_the_paper_tasks_give_the_bytes_of_a_folder_made_before_tasks(tmp_path) -> None:
    import json

    from cga.cli import main

    out = tmp_path / "now"
    assert main([*BEFORE_TASKS_ARGS, "--out", str(out)]) == 0
    expected = json.loads((BEFORE_TASKS / "sha256.json").read_text())
    now = {k: v for k, v in _hashes(out).items() if not k.endswith((".png", ".html"))}
    tables = ("summary.csv", "configurations.csv", "summary.md", "configurations.md")
    changed = sorted(k for k in expected if k not in tables and now.get(k) != expected[k])
    assert not changed, changed
    assert sorted(set(now) - set(expected)) == []
    for name in ("summary.csv", "configurations.csv"):
        _tables_match((BEFORE_TASKS / name).read_text(), (out / name).read_text())

