"""The machine code as a controller kind: its evaluator, its reference, its files, its test success."""

from __future__ import annotations

import numpy as np

from cga.kinds.kind import ControllerKind
from cga.kinds.machine_code import MACHINE_CODE_KIND
from cga.experiments.experiment import replace_config
from cga.methods.ga import random_population
from cga.machine.program import Program
from cga.machine.programfile import load_program_meta
from cga.randomness import draw_keys
from cga.tasks.robustness import assess
from cga.experiments.run import RunTask, evolve_run
from cga.tasks import load_task
from cga.view.replay import run_title
from cga.world.arena import load_layout
from cga.world.robot import RobotModel
from tests.helpers import small_experiment


def test_it_is_a_controller_kind() -> None:
    assert isinstance(MACHINE_CODE_KIND, ControllerKind) and MACHINE_CODE_KIND.name == "machine-code"


def test_the_fast_evaluator_and_the_reference_fitness_agree() -> None:
    trials = load_task("paper-2").trials(RobotModel(timer_ticks=2500.0))
    rng = np.random.default_rng(11)
    pop, keys = random_population(rng, 12), draw_keys(rng, 12)
    fast = MACHINE_CODE_KIND.evaluator(trials, memo=False)(pop, keys).fitness
    reference = [MACHINE_CODE_KIND.reference_fitness(p, trials, int(k)) for p, k in zip(pop, keys)]
    assert len(set(reference)) > 1
    assert np.array_equal(fast, np.array(reference))


def test_its_files_are_the_best_files_of_a_reproduce_run(tmp_path) -> None:
    config = replace_config(small_experiment(), generations=2)
    out = evolve_run(RunTask("2", 1, 1, config, str(tmp_path / "run")))
    (tmp_path / "best.json").write_bytes(out.files["best.json"])
    program, stamp = load_program_meta(tmp_path / "best.json")
    meta = {k: stamp[k] for k in ("seed", "spawn_key", "layout", "generation", "fitness", "key")}  # the run's order
    files = MACHINE_CODE_KIND.files(program.to_array(), meta, trials=RunTask("2", 1, 1, config, "").trials(),
                               key=int(meta["key"]), title=run_title(load_layout("2"), 1, 2), label="run 1")
    assert set(files) == {"best.scm", "best.json", "best.txt", "best.nqc", "trajectory.csv", "trajectory.png",
                          "replay.html"}
    for name, data in files.items():
        assert data == out.files[name], name


def test_test_success_is_the_assessment_on_hidden_layouts_and_none_without_them() -> None:
    rng = np.random.default_rng(2)
    program = random_population(rng, 1)[0]
    unseen = load_task("unseen")
    rates = MACHINE_CODE_KIND.test_success(program, unseen, RobotModel(), [9, 10, 9])
    assert rates == [assess(Program.from_array(program), unseen, RobotModel(), 200, seed=s)[0].success.rate
                     for s in (9, 10, 9)]
    assert MACHINE_CODE_KIND.test_success(program, load_task("paper-2"), RobotModel(), [9]) is None
