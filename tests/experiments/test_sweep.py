"""Sweeps: a grid and points in one TOML file; a folder per point; one table."""

from __future__ import annotations

import pytest

from cga.errors import InputError
from cga.experiments.sweep import load_sweep, run_sweep

SWEEP = """
[base]
runs = 1
baseline_programs = 64
layouts = ["1"]
[base.ga]
generations = 2
population = 10

[grid]
seed = [1, 2]
"ga.bit_flip_rate" = [0.001, 0.01]

[[points]]
layouts = ["2"]
"ga.population" = 12
"""


def test_grid_and_points(tmp_path) -> None:
    p = tmp_path / "sweep.toml"
    p.write_text(SWEEP)
    sweep = load_sweep(p)
    assert len(sweep.points) == 5
    assert {(c.seed, c.ga.bit_flip_rate) for c in sweep.points[:4]} == {(1, 0.001), (1, 0.01), (2, 0.001), (2, 0.01)}
    assert sweep.points[4].ga.population == 12 and sweep.points[4].layouts == ("2",)
    assert all(c.ga.generations == 2 and c.runs == 1 for c in sweep.points)
    out = run_sweep(sweep, tmp_path / "out")
    rows = (out / "sweep.csv").read_text().splitlines()
    assert rows[0].startswith("point,seed,ga.bit_flip_rate,layouts,ga.population,configuration")
    assert len(rows) == 1 + 5
    for i in range(1, 6):
        assert (out / f"point-{i:03d}" / "summary.csv").is_file()
    with pytest.raises(InputError, match="finished results \\(kind 'sweep'\\)"):
        run_sweep(sweep, out)


@pytest.mark.parametrize(
    "text, words",
    [
        ("[grid]\n'ga.populaton' = [3]\n", "ga.populaton"),
        ("[grid]\nseed = 3\n", "grid.seed"),
        ("[base]\nruns = 1\n", "no points"),
        ("[grids]\nseed = [1]\n", "'grids'"),
        ("[[points]]\nseed = 'x'\n", "'seed'"),
    ],
)
def test_bad_sweep_names_the_key(tmp_path, text: str, words: str) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(InputError) as err:
        load_sweep(p)
    assert "bad.toml" in str(err.value) and words in str(err.value)


def test_a_huge_grid_is_refused_before_its_points_are_built(tmp_path) -> None:
    p = tmp_path / "huge.toml"
    keys = ["seed", "ga.population", "ga.generations", "ga.elites", "runs", "ga.bit_flip_rate",
            "ga.replace_rate", "ga.crossover_rate", "baseline_programs", "checkpoint_every"]
    p.write_text("[grid]\n" + "".join(f'"{k}" = [{", ".join(str(i + 2) for i in range(10))}]\n' for k in keys))
    assert p.stat().st_size < 1000
    with pytest.raises(InputError) as err:
        load_sweep(p)
    assert err.value.where == "key 'grid'" and "10000000000 points" in err.value.message


def test_a_bad_task_file_is_refused_before_any_folder_and_the_fixed_retry_runs(tmp_path, capsys) -> None:
    # Issue 20, item 11: the marker and the point folders were made before the task file was read.
    from cga.cli import main

    task = tmp_path / "t.toml"
    task.write_text('name = "t"\nlayout = "1"\nrepeats = 0\n')
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f"[base]\nruns = 1\nbaseline_programs = 0\nlayouts = []\n[base.ga]\ngenerations = 1\n"
                     f"population = 8\n[grid]\ntasks = [[{str(task)!r}]]\n")
    out = tmp_path / "out"
    argv = ["sweep", str(sweep), "--out", str(out), "--quiet", "--workers", "1"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{task}: key 'repeats'" in err
    assert not out.exists()
    task.write_text('name = "t"\nlayout = "1"\n')
    assert main(argv) == 0
    assert (out / "point-001" / "index.html").is_file()
