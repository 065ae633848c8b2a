"""MAP-Elites with pyribs: the archive holds each cell's best, ribs's coverage and QD
score, the paper's mutation as an emitter, seeds, files, a missing package (issue 24)."""

from __future__ import annotations

import random

import numpy as np
import pytest

from cga.errors import InputError
from cga.methods.ga import GAConfig, Scores, generation_rng, mutate, random_population
from cga.methods import run
from cga.methods.map_elites import MapElites, MapElitesConfig, archive_grid
from cga.methods.registry import method_entry, method_settings
from cga.randomness import draw_keys
from cga.scoring.trials import Trials
from cga.world.arena import load_layout


class Recorder:
    """An evaluator that keeps every batch and its scores (to check the archive against)."""

    def __init__(self, inner) -> None:
        self.inner = inner
        self.seen: list[tuple[np.ndarray, Scores]] = []

    def __call__(self, population: np.ndarray, keys: np.ndarray) -> Scores:
        scores = self.inner(population, keys)
        self.seen.append((population.copy(), scores))
        return scores


def test_each_cell_holds_the_best_program_that_ended_in_it_and_ribs_stats_agree(evaluate) -> None:
    cfg = MapElitesConfig(batch=16, cells=10, budget=16 * 6)
    method = MapElites(cfg, np.random.SeedSequence(1))
    recorder = Recorder(evaluate)
    run(method, recorder)
    assert method.evaluations == 96
    best: dict[tuple[int, int], float] = {}
    programs: dict[tuple[int, int], set[bytes]] = {}
    for population, scores in recorder.seen:
        for p, f, x, y in zip(population, scores.fitness, scores.x, scores.y):
            cell = (min(int(x // 30.0), 9), min(int(y // 30.0), 9))
            if f > best.get(cell, -1.0):
                best[cell], programs[cell] = float(f), {p.tobytes()}
            elif f == best[cell]:
                programs[cell].add(p.tobytes())
    elites = method.elites()
    got = {(int(cx), int(cy)): float(f) for (cx, cy), f in zip(elites["cell"], elites["fitness"])}
    assert got == best
    assert all(p.tobytes() in programs[(int(c[0]), int(c[1]))] for c, p in zip(elites["cell"], elites["program"]))
    summary = method.summary()
    assert summary["elites"] == len(best) and summary["cells"] == 100
    assert summary["coverage"] == pytest.approx(len(best) / 100)
    assert summary["qd_score"] == pytest.approx(sum(best.values()))
    assert method.history[-1].best == max(best.values())      # the final controller: the best ever evaluated


def test_the_first_batch_is_the_gas_generation_0_then_mutated_elites() -> None:
    """With both rates 0 the emitter's programs are copies of archive elites; with the
    paper's rates, mutants of them (drawn from the step's generator)."""
    seed = np.random.SeedSequence(7)
    cfg = MapElitesConfig(batch=16, cells=4, bit_flip_rate=0.0, replace_rate=0.0, budget=64)
    method = MapElites(cfg, seed)
    population, keys = method.ask()
    rng = generation_rng(seed, 0)
    assert population.tobytes() == random_population(rng, 16).tobytes()
    assert keys.tobytes() == draw_keys(rng, 16).tobytes()
    xy = np.linspace(0.0, 299.0, 16)
    method.tell(Scores(np.arange(16.0), np.zeros(16), np.full(16, np.nan), xy, xy))
    elites = {p.tobytes() for p in method.elites()["program"]}
    assert len(elites) == 4                                   # the diagonal's four cells
    children, _ = method.ask()
    assert {c.tobytes() for c in children} <= elites
    paper = MapElites(MapElitesConfig(batch=16, cells=4, budget=64), seed)
    paper.ask()
    paper.tell(Scores(np.arange(16.0), np.zeros(16), np.full(16, np.nan), xy, xy))
    mutants, _ = paper.ask()
    rng = generation_rng(seed, 1)
    stored = np.asarray(paper.archive.data("solution"), dtype=np.int16)
    expected = mutate(rng, stored[rng.integers(0, len(stored), size=16)], GAConfig().bit_flip_rate,
                      GAConfig().replace_rate)
    assert mutants.tobytes() == expected.tobytes()


def test_no_global_random_state_and_another_seed_is_another_run(evaluate) -> None:
    np_state, py_state = np.random.get_state(), random.getstate()

    def bytes_of(seed: int) -> bytes:
        method = MapElites(MapElitesConfig(batch=16, budget=80), np.random.SeedSequence(seed))
        recorder = Recorder(evaluate)
        run(method, recorder)
        return b"".join(p.tobytes() for p, _ in recorder.seen) + repr(method.summary()).encode()

    assert bytes_of(2) == bytes_of(2) != bytes_of(3)
    after = np.random.get_state()
    assert random.getstate() == py_state
    assert after[0] == np_state[0] and np.array_equal(after[1], np_state[1]) and after[2:] == np_state[2:]


def test_the_files_are_the_archive_as_csv_and_its_heatmap(evaluate) -> None:
    method = MapElites(MapElitesConfig(batch=16, budget=48), np.random.SeedSequence(4))
    run(method, evaluate)
    files = method.files(Trials((load_layout(2),)), "map-elites run 1")
    lines = files["archive.csv"].decode().splitlines()
    elites = method.elites()
    assert lines[0] == "cell_x,cell_y,fitness,x,y,program" and len(lines) == 1 + len(elites["fitness"])
    first = lines[1].split(",")
    assert float(first[2]) == elites["fitness"][0]
    assert np.array(first[5].split(), dtype=np.int16).reshape(7, 7).tobytes() == elites["program"][0].tobytes()
    assert files["archive.png"].startswith(b"\x89PNG")
    assert files == method.files(Trials((load_layout(2),)), "map-elites run 1")   # the same bytes again
    grid = archive_grid(elites["cell"], elites["fitness"], 30)
    assert np.isfinite(grid).sum() == len(elites["fitness"]) and np.nansum(grid) == pytest.approx(
        method.summary()["qd_score"])


def test_settings_and_a_missing_ribs_named_with_its_extra(tmp_path, monkeypatch) -> None:
    import importlib.util

    from cga.experiments.study import load_study

    assert method_settings("map-elites", {"cells": 12}).cells == 12
    with pytest.raises(InputError, match="key 'cels'"):
        method_settings("map-elites", {"cels": 12})
    for bad in ({"cells": 0}, {"extent": -1.0}, {"batch": 0}, {"replace_rate": 1.5}):
        with pytest.raises(ValueError):
            MapElitesConfig(**bad)  # type: ignore[arg-type]
    assert method_entry("map-elites").requires == ("ribs",)
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "ribs" else real(name, *a))
    path = tmp_path / "s.toml"
    path.write_text('methods = ["cyclic-ga", "map-elites"]\ntasks = ["paper-2"]\n')
    with pytest.raises(InputError, match=r"s.toml.*key 'methods'.*map-elites needs the package ribs.*\[qd\]"):
        load_study(path)
