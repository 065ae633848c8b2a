"""The controller kind protocol: what a study needs of a chromosome (issue 12).

A method (:mod:`cga.methods`) asks for batches of arrays of one shape; the
controller kind says how to score such a batch (a compiled evaluator, as
:func:`cga.scoring.evaluator.make_evaluator` does for the machine code), what the readable
reference implementation scores one of them (the final check every run makes),
which ``best.*`` files a run folder holds of the final best, and how it does on a
task's hidden test trials.  A new chromosome joins a study by implementing this
protocol and registering its methods (:mod:`cga.methods.registry`); the study code
does not change.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np

from cga.scoring.trials import Evaluate
from cga.tasks import Task
from cga.scoring.trials import Trials
from cga.world.robot import RobotModel

__all__ = ["ControllerKind"]


@runtime_checkable
class ControllerKind(Protocol):
    """A kind of controller: its arrays, their evaluation, their files.

    Attributes:
        name: the kind's name (``"machine-code"``), recorded in each run's ``run.json``.
    """

    @property
    def name(self) -> str:
        """The kind's name."""
        ...

    def evaluator(self, trials: Trials, *, evaluator: str = "fast", threads: int = 1,
                  memo: bool = True) -> Evaluate:
        """A scorer of batches ``(n, *shape)`` of this kind's arrays with keys ``(n,)``
        uint64 on ``trials``: ``evaluator`` is ``"fast"`` (compiled) or ``"reference"``."""
        ...

    def reference_fitness(self, controller: np.ndarray, trials: Trials, key: int) -> float:
        """The reference implementation's fitness of one controller with ``key``."""
        ...

    def files(self, controller: np.ndarray, meta: Mapping[str, Any], *, trials: Trials, key: int,
              title: str, label: str, task: str = "") -> dict[str, bytes]:
        """The ``best.*`` files of a run folder for the final best ``controller``
        (``meta``: the stamp its program files carry; ``title`` and ``label``: of
        its plots and replay; ``task``: the task's name, which its replay names
        with the task's fitness), its trajectory recorded in trial 0 of ``trials``
        with ``key``."""
        ...

    def test_success(self, controller: np.ndarray, task: Task, robot: RobotModel,
                     keys: Sequence[int]) -> list[float] | None:
        """Per key, the share of ``task``'s hidden test trials in which ``controller``
        succeeds (assessed with the key as seed); None for a task without hidden test trials."""
        ...
