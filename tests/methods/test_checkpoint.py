"""Checkpoints: kill -9 at random moments, resume, and end byte-identical."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cga.methods.checkpoint import MANIFEST, load_checkpoint, save_checkpoint
from cga.errors import InputError
from cga.experiments.experiment import ExperimentConfig, RunTask, evolve_run, replace_config, run_identity
from cga.scoring.fast import FastEvaluator
from cga.methods.ga import CyclicGA, GAConfig
from cga.world.arena import load_layout
from tests.helpers import CliProcess, kill_after_progress, run_cli, stop_in_write

SETTINGS = """seed = 5
baseline_programs = 0
checkpoint_every = 2
[ga]
generations = 100
population = 24
"""


def _hashes(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _cga(*args: str) -> list[str]:
    """The arguments of a ``cga`` command, as :class:`tests.helpers.CliProcess` takes them."""
    return list(args)


def _kill_and_resume(first: list[str], resume: list[str], out: Path, kills: int, seed: int,
                     wait: tuple[float, float] = (0.0, 0.3)) -> tuple[int, int]:
    """Start ``first``; SIGKILL it, by a seeded coin, inside one of its first three atomic
    writes (which one also drawn) or a random ``wait`` after it next wrote a checkpoint;
    go on with ``resume`` until ``kills`` kills are done, then let it finish.  Each command
    runs in a forked process (:class:`tests.helpers.CliProcess`), so a kill costs no
    interpreter start-up, and stops itself inside the write it is to be killed in
    (:func:`tests.helpers.stop_in_write`), so no command waits for a kill.
    Returns (kills, kills that interrupted a write, as the temporary file they left shows)."""
    rng = np.random.default_rng(seed)
    done = in_write = 0
    cmd = first
    for _ in range(80):
        inside_write = done < kills and bool(rng.random() < 0.5)
        proc = CliProcess(cmd, env=stop_in_write(int(rng.integers(1, 4)) if inside_write else 0))
        if done < kills:
            if kill_after_progress(proc, out, inside_write, float(rng.uniform(*wait))):
                done += 1
                in_write += any(out.rglob(".*.tmp"))
                if any((out / name).exists() for name in ("settings.toml", "sweep.toml", "study.toml")):
                    cmd = resume
                continue
        else:
            proc.wait()
        assert proc.returncode == 0, proc.stderr.read().decode()
        return done, in_write
    raise AssertionError("did not finish")


def test_kill_9_at_random_moments_then_resume_is_byte_identical(tmp_path) -> None:
    settings = tmp_path / "settings.toml"
    settings.write_text(SETTINGS)
    ref = tmp_path / "ref"
    first = ["evolve", "--config", "2", "--settings", str(settings), "--quiet", "--workers", "1"]
    run_cli(_cga(*first, "--out", str(ref)), check=True)
    out = tmp_path / "killed"
    kills, in_write = _kill_and_resume(_cga(*first, "--out", str(out)),
                                       _cga("evolve", "--resume", str(out), "--quiet", "--workers", "1"),
                                       out, 12, 2026, wait=(0.0, 0.05))
    assert kills == 12
    assert in_write >= 2, "fewer than two kills landed inside a checkpoint write"
    assert kills - in_write >= 2, "fewer than two kills landed between writes"
    assert not list(out.glob(".*.tmp"))
    assert _hashes(out) == _hashes(ref)
    print(f"kills survived: {kills} of {kills}; {in_write} during a write")


def _ga(seed: int = 3) -> CyclicGA:
    return CyclicGA(GAConfig(population=16, generations=6), FastEvaluator(load_layout(1)), np.random.SeedSequence(seed))


def test_checkpoint_round_trip_continues_identically(tmp_path) -> None:
    whole = _ga()
    whole.run()
    half = _ga()
    for _ in range(4):
        half.step()
    save_checkpoint(tmp_path, half, "s")
    resumed = _ga()
    assert load_checkpoint(tmp_path, resumed, "s")
    resumed.run()
    assert resumed.population.tobytes() == whole.population.tobytes()
    assert [r.best for r in resumed.history] == [r.best for r in whole.history]


def test_tampered_or_foreign_checkpoints_are_refused(tmp_path) -> None:
    ga = _ga()
    ga.step()
    save_checkpoint(tmp_path, ga, "s")
    with pytest.raises(InputError, match="other settings"):
        load_checkpoint(tmp_path, _ga(), "other")
    manifest = json.loads((tmp_path / MANIFEST).read_text())
    arrays = tmp_path / manifest["arrays"]
    data = bytearray(arrays.read_bytes())
    data[len(data) // 2] ^= 1
    arrays.write_bytes(bytes(data))
    with pytest.raises(InputError, match="checksum"):
        load_checkpoint(tmp_path, _ga(), "s")
    manifest["version"] = 99
    (tmp_path / MANIFEST).write_text(json.dumps(manifest))
    with pytest.raises(InputError, match="version 99"):
        load_checkpoint(tmp_path, _ga(), "s")


@pytest.mark.parametrize("errno_name", ["ENOSPC", "EROFS"])
def test_full_or_read_only_disk_keeps_the_last_checkpoint(tmp_path, monkeypatch, errno_name) -> None:
    import errno

    from cga import files

    cfg = replace_config(ExperimentConfig(), generations=12, population=16, checkpoint_every=2, baseline_programs=0)
    task = RunTask("1", 0, 1, cfg, str(tmp_path / "run"))
    real = files.os.fsync
    calls = {"n": 0}

    def failing_fsync(fd: int) -> None:
        calls["n"] += 1
        if calls["n"] > 8:  # the first checkpoints are written, then the disk fails
            raise OSError(getattr(errno, errno_name), os.strerror(getattr(errno, errno_name)))
        real(fd)

    monkeypatch.setattr(files.os, "fsync", failing_fsync)
    with pytest.raises(OSError) as err:
        evolve_run(task)
    assert str(tmp_path / "run") in err.value.filename
    monkeypatch.setattr(files.os, "fsync", real)
    assert not list((tmp_path / "run").glob(".*.tmp"))
    ga = CyclicGA(cfg.ga, FastEvaluator(load_layout(1)), np.random.SeedSequence(1))
    assert load_checkpoint(tmp_path / "run", ga, run_identity(task)) and ga.generation >= 2


def test_cli_reports_a_full_disk_with_the_path(tmp_path) -> None:
    code = (
        "import errno, os, sys\n"
        "from cga import files\n"
        "real = files.os.fsync\n"
        "n = [0]\n"
        "def f(fd):\n"
        "    n[0] += 1\n"
        "    if n[0] > 6: raise OSError(errno.ENOSPC, 'No space left on device')\n"
        "    real(fd)\n"
        "files.os.fsync = f\n"
        "from cga.cli import main\n"
        f"sys.exit(main(['evolve', '--generations', '20', '--out', {str(tmp_path / 'o')!r}, '--quiet', '--workers', '1']))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert "No space left on device" in r.stderr and str(tmp_path / "o") in r.stderr


def test_reproduce_and_sweep_resume_after_kill_9(tmp_path) -> None:
    settings = tmp_path / "settings.toml"
    settings.write_text("seed = 3\nruns = 2\nlayouts = ['1', '2']\nbaseline_programs = 640\ncheckpoint_every = 5\n"
                        "[ga]\ngenerations = 80\npopulation = 24\n")
    common = ["--workers", "2", "--quiet"]
    run_cli(_cga("reproduce", "--settings", str(settings), "--out", str(tmp_path / "ref"), *common), check=True)
    out = tmp_path / "killed"
    kills, _ = _kill_and_resume(_cga("reproduce", "--settings", str(settings), "--out", str(out), *common),
                                _cga("reproduce", "--resume", str(out), *common), out, 3, 1)
    assert kills == 3 and _hashes(out) == _hashes(tmp_path / "ref")

    sweep = tmp_path / "sweep.toml"
    sweep.write_text("[base]\nruns = 1\nbaseline_programs = 0\ncheckpoint_every = 5\n[base.ga]\ngenerations = 80\n"
                     "population = 24\n[grid]\nseed = [1, 2]\nlayouts = [['1'], ['3']]\n")
    run_cli(_cga("sweep", str(sweep), "--out", str(tmp_path / "sref"), *common), check=True)
    sout = tmp_path / "skilled"
    kills, _ = _kill_and_resume(_cga("sweep", str(sweep), "--out", str(sout), *common),
                                _cga("sweep", str(sweep), "--out", str(sout), "--resume", *common), sout, 2, 2)
    assert kills == 2 and _hashes(sout) == _hashes(tmp_path / "sref")


def test_the_manifest_holds_the_settings(tmp_path) -> None:
    ga = _ga()
    ga.step()
    save_checkpoint(tmp_path, ga, "seed = 3\n")
    assert json.loads((tmp_path / MANIFEST).read_text())["settings"] == "seed = 3\n"


def test_a_task_run_killed_and_resumed_is_byte_identical(tmp_path) -> None:
    """A run on the noisy robot over generated layouts: its evaluator is the task's
    trials, rebuilt from settings.toml on resume."""
    settings = tmp_path / "settings.toml"
    settings.write_text(SETTINGS.replace("generations = 100", "generations = 12").replace("population = 24",
                                                                                         "population = 12"))
    task = tmp_path / "mixed.toml"
    task.write_text('name = "mixed"\n[generator]\nseed = 5\ncount = 2\ntest_count = 6\n'
                    '[noise]\nlight_noise = 2.0\nmotor_mismatch = 0.05\n')
    first = ["evolve", "--task", str(task), "--settings", str(settings), "--quiet", "--workers", "1"]
    ref = tmp_path / "ref"
    run_cli(_cga(*first, "--out", str(ref)), check=True)
    out = tmp_path / "killed"
    kills, _ = _kill_and_resume(_cga(*first, "--out", str(out)),
                                _cga("evolve", "--resume", str(out), "--quiet", "--workers", "1"), out, 3, 11)
    assert kills == 3
    assert _hashes(out) == _hashes(ref)
    assert json.loads((out / "task.json").read_text())["test"]["trials"] == 6


def _methods(seed: int) -> dict[str, object]:
    from cga.methods import CyclicGAMethod, OnePlusLambda, OnePlusLambdaConfig, RandomSearch, RandomSearchConfig

    from cga.methods.map_elites import MapElites, MapElitesConfig
    from cga.methods.novelty_search import NoveltySearch, NoveltySearchConfig

    s = np.random.SeedSequence(seed)
    return {"cga": CyclicGAMethod(GAConfig(population=16, generations=6), s),
            "random": RandomSearch(RandomSearchConfig(batch=16, budget=112), s),
            "es": OnePlusLambda(OnePlusLambdaConfig(children=15, initial=16, budget=112), s),
            "novelty": NoveltySearch(NoveltySearchConfig(population=16, window=2, budget=112), s),
            "map-elites": MapElites(MapElitesConfig(batch=16, budget=112), s)}


@pytest.mark.parametrize("name", ["cga", "random", "es", "novelty", "map-elites"])
def test_a_methods_checkpoint_resumes_to_the_uninterrupted_run(tmp_path, name) -> None:
    from cga.methods.checkpoint import Checkpointer, history_arrays
    from cga.methods import run

    evaluate = FastEvaluator(load_layout(1))
    whole = _methods(3)[name]
    run(whole, evaluate)

    class KillAt3:
        def on_generation(self, method, record) -> None:
            if record.generation == 3:
                method.request_stop()

    first = _methods(3)[name]
    run(first, evaluate, [Checkpointer(tmp_path, "s", 2), KillAt3()])   # checkpoints after 0 and 2
    assert json.loads((tmp_path / MANIFEST).read_text())["generation"] == 2
    resumed = _methods(3)[name]
    assert load_checkpoint(tmp_path, resumed, "s")
    assert (resumed.generation, resumed.evaluations) == (2, 48)
    run(resumed, evaluate)
    hist = [history_arrays(m.history) for m in (resumed, whole)]
    assert all(hist[0][k].tobytes() == hist[1][k].tobytes() for k in hist[1])
    with pytest.raises(InputError, match="array .*missing"):
        load_checkpoint(tmp_path, _methods(3)["random" if name == "cga" else "cga"], "s")


def test_the_gas_checkpoint_is_the_same_file_behind_the_method_interface(tmp_path) -> None:
    from cga.methods import CyclicGAMethod

    evaluate = FastEvaluator(load_layout(1))
    ga = _ga()
    method = CyclicGAMethod(ga.config, ga.seed)
    for _ in range(3):
        ga.step()
        method.tell(evaluate(*method.ask()))
    for folder, run in (("ga", ga), ("method", method)):
        (tmp_path / folder).mkdir()
        save_checkpoint(tmp_path / folder, run, "s")
    assert _hashes(tmp_path / "ga") == _hashes(tmp_path / "method")
