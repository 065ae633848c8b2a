"""The paper's controller: the 7 x 7 multi-loop machine-code chromosome (§IV.B, §IV.C).

:data:`MACHINE_CODE_KIND` is its :class:`cga.kinds.kind.ControllerKind`: the compiled
evaluator (:mod:`cga.scoring.fast`) or the reference executor (:mod:`cga.machine.executor`) score it;
a run folder holds the final best as Scheme, JSON and text (:mod:`cga.machine.programfile`),
as NQC for the RCX (:mod:`cga.robot.export.nqc`), and its trajectory (CSV, plot, replay
page) recorded by the reference executor.  :func:`best_files` is what ``cga
reproduce``'s runs write too, so both give the same bytes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from cga.world.evaluation import Evaluation
from cga.scoring.evaluator import ReferenceEvaluator, make_evaluator
from cga.robot.export.nqc import to_nqc
from cga.machine.program import Program
from cga.machine.programfile import save_formats
from cga.view.report import render_trajectory, trajectory_csv
from cga.tasks.robustness import hidden_success
from cga.tasks import Task
from cga.machine.trace import Trace
from cga.scoring.trials import Evaluate, Trials, run_trials
from cga.view.frontpage import RUN_REPLAY
from cga.view.replay import Replay, replay_page, task_words
from cga.world.robot import RobotModel

__all__ = ["MachineCodeKind", "MACHINE_CODE_KIND", "best_files", "recorded_best"]


def recorded_best(program: Program, trials: Trials, key: int) -> tuple[Evaluation, Trace]:
    """Trial 0 of ``trials`` run by the reference executor with ``key``, its events
    recorded and traced (for ``trajectory.csv`` and the replay page)."""
    trace = Trace()
    return run_trials(program, trials, key, trace=trace, only=0)[0], trace


def best_files(program: Program, meta: Mapping[str, Any], trials: Trials, evaluation: Evaluation, trace: Trace,
               title: str, label: str, task: str = "") -> dict[str, bytes]:
    """``best.scm``, ``best.json``, ``best.txt``, ``best.nqc``, ``trajectory.csv``,
    ``trajectory.png`` and the replay page of a run's final best ``program``
    (``evaluation``, ``trace``: :func:`recorded_best`'s; ``task``: the task's name,
    which the page names with its fitness, ``meta``'s)."""
    arena, robot = trials.arenas[0], trials.robot
    if robot.plain_light:  # the stamp records what the light instruction did
        meta = {**meta, "light_test": robot.light_test}
    files = {f"best{suffix}": text.encode() for suffix, text in save_formats(program, dict(meta)).items()}
    files["best.nqc"] = to_nqc(program, dict(meta), robot).encode()
    files["trajectory.csv"] = trajectory_csv(evaluation).encode()
    files["trajectory.png"] = render_trajectory(evaluation, arena, robot, title, caption=trials.trial_words(evaluation))
    words = task_words(task, trials, float(meta["fitness"])) if task else ""
    files[RUN_REPLAY] = replay_page(title, arena, robot, [Replay(label, program, evaluation, trace, task=words)]).encode()
    return files


class MachineCodeKind:
    """The machine code as a controller kind; arrays are ``(7, 7)`` int16 (§IV.B)."""

    name = "machine-code"

    def evaluator(self, trials: Trials, *, evaluator: str = "fast", threads: int = 1,
                  memo: bool = True) -> Evaluate:
        """:func:`cga.scoring.evaluator.make_evaluator`."""
        return make_evaluator(evaluator, trials, memo=memo, threads=threads)

    def reference_fitness(self, controller: np.ndarray, trials: Trials, key: int) -> float:
        """Equation (1) (or the task's fitness) from the reference executor."""
        scores = ReferenceEvaluator(trials)(np.asarray(controller)[None], np.array([key], dtype=np.uint64))
        return float(scores.fitness[0])

    def files(self, controller: np.ndarray, meta: Mapping[str, Any], *, trials: Trials, key: int,
              title: str, label: str, task: str = "") -> dict[str, bytes]:
        """:func:`best_files` of the program."""
        program = Program.from_array(np.asarray(controller))
        return best_files(program, meta, trials, *recorded_best(program, trials, key), title, label, task)

    def test_success(self, controller: np.ndarray, task: Task, robot: RobotModel,
                     keys: Sequence[int]) -> list[float] | None:
        """Per key, :func:`cga.tasks.robustness.assess`'s rate on the task's first 200 hidden test
        layouts (fewer if it has fewer) with the key as seed; None for a task without a generator."""
        return hidden_success(Program.from_array(np.asarray(controller)), task, robot, keys)


#: The machine code's kind.
MACHINE_CODE_KIND = MachineCodeKind()
