"""Reactive controllers as a study's controller kind: evaluation, files, replay from the folder."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cga.controllers.reactive import Sensing, policy_arrays, recurrent_arrays
from cga.controllers.recurrent import pack
from cga.kinds.reactive_kind import ReactiveKind, load_reactive, same_networks
from cga.controllers.segments import SEGMENT_PER_STATE
from cga.errors import InputError
from cga.randomness import draw_keys
from cga.tasks.robustness import assess
from cga.tasks import load_task
from cga.scoring.trials import Trials, run_trials
from cga.world.arena import load_layout
from cga.world.robot import RobotModel

KIND = ReactiveKind("segment-cga", Sensing.BRIGHTER, SEGMENT_PER_STATE.decode)


def _tables(batch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return policy_arrays(batch, 20)


def test_both_evaluators_score_a_batch_alike() -> None:
    rng = np.random.default_rng(1)
    batch, keys = SEGMENT_PER_STATE.random(rng, 30), draw_keys(rng, 30)
    trials = load_task("unseen").trials(RobotModel(timer_ticks=3000.0))
    fast, ref = KIND.evaluator(trials)(batch, keys), KIND.evaluator(trials, evaluator="reference")(batch, keys)
    assert all(np.array_equal(a, b, equal_nan=True) for a, b in zip(fast, ref))
    assert fast.fitness[4] == KIND.reference_fitness(batch[4], trials, int(keys[4]))
    with pytest.raises(ValueError, match="unknown evaluator"):
        KIND.evaluator(trials, evaluator="quick")


def test_the_folder_files_replay_the_best_exactly(tmp_path: Path) -> None:
    rng = np.random.default_rng(2)
    genome, key = SEGMENT_PER_STATE.random(rng, 1)[0], 77
    trials = Trials((load_layout(3),), RobotModel())
    files = KIND.files(genome, {"seed": 1, "generation": 5, "fitness": 1.5, "key": key}, trials=trials, key=key,
                       title="t", label="run 1")
    assert {"best.json", "best.txt", "trajectory.csv", "trajectory.png", "replay.html"} <= set(files)
    assert "policy.png" not in files
    (tmp_path / "best.json").write_bytes(files["best.json"])
    controller, record = load_reactive(tmp_path / "best.json")
    assert controller == SEGMENT_PER_STATE.controller(genome) and record["key"] == key
    assert np.array_equal(np.array(record["genome"], dtype=record["dtype"]), genome)
    again = run_trials(controller, trials, record["key"])[0]
    assert again.fitness == KIND.reference_fitness(genome, trials, key)
    assert files["trajectory.csv"].decode().count("\n") > 3


def test_a_policy_kind_draws_its_table_and_keeps_it_in_best_json(tmp_path: Path) -> None:
    kind = ReactiveKind("table", Sensing.READING, _tables)
    table = np.random.default_rng(3).integers(0, 9, 20402).astype(np.int8)
    trials = Trials((load_layout(2),), RobotModel(timer_ticks=2000.0))
    files = kind.files(table, {"key": 1}, trials=trials, key=1, title="t", label="l")
    assert files["policy.png"][:4] == b"\x89PNG"
    (tmp_path / "best.json").write_bytes(files["best.json"])
    controller, record = load_reactive(tmp_path / "best.json")
    assert controller == kind.controller(table) and record["period"] == 20 and "actions" not in record
    assert run_trials(controller, trials, 1)[0].fitness == kind.reference_fitness(table, trials, 1)


def _networks(batch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return recurrent_arrays(len(batch), 20)


#: Recurrent networks of a run: a latch on the bumper, and one that steers by the light sensors.
NETWORKS = np.stack([pack([(5, "tanh", "sum", -1.0, 1.0, [(5, 3.0), (2, 8.0)]), (3, "tanh", "sum", 0.5, 1.0, [(5, -2.0)]),
                           (4, "identity", "sum", 1.0, 1.0, [])], 6),
                     pack([(3, "tanh", "sum", 0.2, 1.0, [(1, 2.0), (0, -1.0), (3, 0.5)]),
                           (4, "tanh", "max", 0.2, 1.0, [(0, 2.0), (1, -1.0), (4, 0.5)])], 5)])


def test_a_recurrent_kind_scores_its_networks_alike_and_keeps_them_in_best_json(tmp_path: Path) -> None:
    kind = ReactiveKind("recurrent-network", Sensing.RECURRENT, _networks, same_networks)
    trials = load_task("unseen").trials(RobotModel(timer_ticks=3000.0))
    keys = np.array([3, 4], dtype=np.uint64)
    fast, ref = kind.evaluator(trials)(NETWORKS, keys), kind.evaluator(trials, evaluator="reference")(NETWORKS, keys)
    assert all(np.array_equal(a, b, equal_nan=True) for a, b in zip(fast, ref))
    one = Trials((load_layout(3),), RobotModel(timer_ticks=3000.0))
    files = kind.files(NETWORKS[1], {"key": 5, "fitness": 1.0}, trials=one, key=5, title="t", label="l")
    assert "policy.png" not in files and "h1" not in files["best.txt"].decode()
    (tmp_path / "best.json").write_bytes(files["best.json"])
    controller, record = load_reactive(tmp_path / "best.json")
    assert controller == kind.controller(NETWORKS[1]) and record["period"] == 20 and "table" not in record
    assert run_trials(controller, one, 5)[0].fitness == kind.reference_fitness(NETWORKS[1], one, 5)
    rates = kind.test_success(NETWORKS[1], load_task("unseen"), RobotModel(timer_ticks=3000.0), [9])
    assert rates == [assess(controller, load_task("unseen"), RobotModel(timer_ticks=3000.0), 200, seed=9,
                            evaluator="reference")[0].success.rate]
    record["network"][1] = 7.0  # more evaluated nodes than the network holds
    (tmp_path / "best.json").write_text(json.dumps(record))
    with pytest.raises(InputError, match="key 'network'"):
        load_reactive(tmp_path / "best.json")


def test_test_success_is_the_assessment_on_the_hidden_layouts() -> None:
    genome = SEGMENT_PER_STATE.random(np.random.default_rng(4), 1)[0]
    task = load_task("unseen")
    rates = KIND.test_success(genome, task, RobotModel(), [9, 11])
    assert rates == [assess(SEGMENT_PER_STATE.controller(genome), task, RobotModel(), 200, seed=s)[0].success.rate
                     for s in (9, 11)]
    assert KIND.test_success(genome, load_task("paper-2"), RobotModel(), [9]) is None


@pytest.mark.parametrize(("text", "words"), [
    ("{", "not a readable"),
    (json.dumps({"format": "cga-program", "version": 1}), "key 'format'"),
    (json.dumps({"format": "cga-reactive", "version": 1, "sensing": "SMELL"}), "key 'sensing'"),
    (json.dumps({"format": "cga-reactive", "version": 1, "sensing": "NONE", "actions": [[[1, 1, 0]]],
                 "lengths": [1]}), "key 'actions'"),
])
def test_a_bad_best_json_is_refused_naming_the_key(tmp_path: Path, text: str, words: str) -> None:
    path = tmp_path / "best.json"
    path.write_text(text)
    with pytest.raises(InputError, match=words):
        load_reactive(path)
