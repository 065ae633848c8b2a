"""Run folders, the protocol, workers, and never overwriting a finished run."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from cga.errors import InputError
from cga.experiment import ExperimentConfig, load_settings, replace_config, reproduce
from cga.config import to_toml

SMALL = replace_config(ExperimentConfig(), runs=2, layouts=("1", "2"), generations=3, population=12,
                       baseline_programs=100, seed=7)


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
    for name in ("log.csv", "best_programs.scm", "best.scm", "best.json", "best.txt", "trajectory.csv",
                 "trajectory.png", "run.json"):
        assert (run / name).is_file(), name
    assert len((run / "log.csv").read_text().splitlines()) == 1 + 4      # header + generations 0..3
    assert (run / "best_programs.scm").read_text().count("((") == 4
    assert "seed 7" in (run / "best.txt").read_text().splitlines()[0]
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
    (part / "config1" / "run-1" / "run.json").unlink()
    reproduce(SMALL, part)
    assert _hashes(part) == _hashes(tmp_path / "full")


def test_other_settings_in_an_unfinished_folder_are_refused(tmp_path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "settings.toml").write_text(to_toml(replace_config(SMALL, seed=8)))
    with pytest.raises(InputError, match="other settings"):
        reproduce(SMALL, out)


def test_different_seeds_give_different_results(tmp_path) -> None:
    a, _ = reproduce(replace_config(SMALL, baseline_programs=0), tmp_path / "a")
    b, _ = reproduce(replace_config(SMALL, baseline_programs=0, seed=8), tmp_path / "b")
    assert [r.best_curve for r in a] != [r.best_curve for r in b]
