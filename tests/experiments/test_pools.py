"""Executors: local processes for a generation's individuals, and a real Dask cluster."""

from __future__ import annotations

import hashlib
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from cga.experiments.comparison import compare
from cga.experiments.study import load_study
from cga.methods.registry import method_entry
from cga.scoring.evaluator import PooledEvaluator
from cga.experiments.experiment import ExperimentConfig, RunTask, evolve_run, replace_config, reproduce
from cga.scoring.fast import FastEvaluator
from cga.methods.ga import random_population
from cga.randomness import draw_keys
from cga.world.arena import load_layout

SMALL = replace_config(ExperimentConfig(), runs=2, layouts=("1", "3"), generations=3, population=12,
                       baseline_programs=64, seed=11)


def _hashes(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_pooled_evaluator_equals_the_whole_population() -> None:
    rng = np.random.default_rng(4)
    pop = random_population(rng, 50)
    keys = draw_keys(rng, 50)
    inner = FastEvaluator(load_layout(2))
    with ProcessPoolExecutor(max_workers=2) as pool:
        pooled = PooledEvaluator(inner, pool, parts=7)(pop, keys)
    whole = inner(pop, keys)
    for a, b in zip(pooled, whole):
        assert np.array_equal(a, b, equal_nan=True)


def test_one_run_over_worker_processes_is_byte_identical(tmp_path) -> None:
    cfg = replace_config(SMALL, generations=4)
    one = evolve_run(RunTask("2", 1, 1, cfg, str(tmp_path / "one")))
    two = evolve_run(RunTask("2", 1, 1, cfg, str(tmp_path / "two")), workers=2)
    assert one.files == two.files


def test_dask_local_cluster_gives_byte_identical_results(tmp_path) -> None:
    distributed = pytest.importorskip("distributed")
    reproduce(SMALL, tmp_path / "serial")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            reproduce(SMALL, tmp_path / "dask", executor=client.get_executor())
    assert _hashes(tmp_path / "serial") == _hashes(tmp_path / "dask")


#: A study of a GA, random search and a network method (when its extra is installed), two runs each.
STUDY = ('seed = 5\nruns = 2\nbudget = 192\ntasks = ["paper-3"]\ncheckpoint_every = 1\n'
         'methods = ["cyclic-ga", "random-search", "cma-es"]\n')


def test_a_study_on_a_dask_cluster_is_byte_identical_to_a_serial_one(tmp_path) -> None:
    """``cga compare --scheduler``: every cell sent to the cluster's worker processes, the
    folder the same bytes as a serial run's but the wall times (``docs/cluster.md``)."""
    distributed = pytest.importorskip("distributed")
    text = STUDY if not method_entry("cma-es").missing() else STUDY.replace(', "cma-es"', "")
    (tmp_path / "study.toml").write_text(text)
    config = load_study(tmp_path / "study.toml")
    compare(config, tmp_path / "serial")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client, distributed.get_task_stream(client) as stream:
            compare(config, tmp_path / "dask", executor=client.get_executor())
    serial, dask = _hashes(tmp_path / "serial"), _hashes(tmp_path / "dask")
    assert len(serial) > 20 and any("cyclic-ga/run-02" in name for name in serial)
    assert len(stream.data) >= 2 * len(config.methods)  # every cell ran on the cluster, not in this process
    serial.pop("timing.csv")
    dask.pop("timing.csv")
    assert serial == dask
