"""Reactive controllers as a controller kind of a study (issue 12).

:class:`ReactiveKind` is what a study needs of a method whose batches decode to
reactive controllers (:mod:`cga.controllers.reactive`): the single-loop and the
segment-per-sensor-state CGAs (:mod:`cga.controllers.segments`) and the
neuroevolution methods.  A batch ``(n, *shape)`` of the method's arrays becomes
the evaluators' ``actions`` and ``lengths`` through the kind's ``decode``; the
compiled evaluator (:class:`cga.scoring.fast.evaluator.ReactiveEvaluator`) or the
reference (:class:`cga.scoring.evaluator.ReactiveReferenceEvaluator`) scores them.

A run folder holds the final best as:

* ``best.json``: the method's array as given (``"genome"``), the kind, the stamp
  (seed, generation, fitness, key) and the decoded controller (``"sensing"``, and
  ``"actions"`` and ``"lengths"``, or for a policy ``"table"`` and ``"period"``, or
  for a recurrent network ``"network"``, its packed vector, and ``"period"``):
  :func:`load_reactive` reads it back, so the run's fitness can be recomputed from
  the folder (tested);
* ``best.txt``: the listing (each state's segment; a policy's share of each action);
* ``policy.png`` for a policy over the whole reading (a map over S1 and S3);
* ``trajectory.csv``, ``trajectory.png`` and the replay page, from the reference
  runner in trial 0 with the evaluation's key.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cga.controllers.reactive import ReactiveController, Sensing, action_index, listing
from cga.controllers.segments import SEGMENT_PER_STATE, SINGLE_LOOP
from cga.errors import InputError
from cga.scoring.evaluator import ReactiveReferenceEvaluator
from cga.files import read_record
from cga.view.report import render_policy, render_trajectory, trajectory_csv
from cga.tasks.robustness import hidden_success
from cga.tasks import Task
from cga.machine.trace import Trace
from cga.scoring.trials import Evaluate, Scores, Trials, run_trials
from cga.view.frontpage import RUN_REPLAY
from cga.view.replay import Replay, replay_page, task_words
from cga.world.robot import RobotModel

__all__ = ["ReactiveKind", "Decode", "Networks", "same_networks", "load_reactive", "REACTIVE_FORMAT", "REACTIVE_VERSION", "SINGLE_LOOP_KIND",
           "SEGMENT_KIND"]

#: ``best.json``'s format and version.
REACTIVE_FORMAT = "cga-reactive"
REACTIVE_VERSION = 1

#: A method's batch ``(n, *shape)`` -> the evaluators' ``actions`` ``(n, states, longest, 3)``
#: and ``lengths`` ``(n, states)``.
Decode = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
#: A recurrent method's batch ``(n, *shape)`` -> its packed networks ``(n, NETWORK_SIZE)``
#: (:mod:`cga.controllers.recurrent`).
Networks = Callable[[np.ndarray], np.ndarray]
#: A policy method's batch ``(n, *shape)`` -> its policies as networks read at each decision
#: (:func:`cga.controllers.network.policy_networks`: the packed networks ``(n, NETWORK_SIZE)`` and
#: which may be read so) and the period (ticks) each action is held; None for a batch that
#: runs as tables (feed-forward NEAT's best so far, kept as its table).
Policies = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, int] | None]


def same_networks(batch: np.ndarray) -> np.ndarray:
    """A batch that is packed networks already (recurrent NEAT's)."""
    return batch


@dataclass(frozen=True, slots=True)
class _Decoded:
    """An evaluator of a method's batches: decode, then score (picklable, for workers);
    recurrent networks go beside the decoded arrays."""

    inner: Any
    decode: Decode
    networks: Networks | None = None
    policies: Policies | None = None

    def __call__(self, batch: np.ndarray, keys: np.ndarray) -> Scores:
        batch = np.asarray(batch)
        read = None if self.policies is None else self.policies(batch)
        if read is not None:  # the compiled evaluator reads the policies at each decision
            policy, usable, period = read
            return self.inner.policy_scores(policy, usable, period, keys,  # type: ignore[no-any-return]
                                            lambda rows: self.decode(batch[rows]))
        actions, lengths = self.decode(batch)
        nets = None if self.networks is None else self.networks(batch)
        return self.inner(actions, lengths, keys, nets)  # type: ignore[no-any-return]


@dataclass(frozen=True, slots=True)
class ReactiveKind:
    """A controller kind whose arrays decode to reactive controllers.

    Attributes:
        name: the kind's name, recorded in each run's ``run.json``.
        sensing: what the decoded controllers read.
        decode: a batch of the method's arrays -> the evaluators' arrays (module-level
            or a frozen dataclass's method, so that it goes to worker processes).
        networks: for ``Sensing.RECURRENT``, a batch -> its packed networks (likewise
            picklable); None otherwise.
        policies: for a ``Sensing.READING`` kind whose tables come from networks, a batch
            -> the networks the compiled evaluator reads at each decision instead of the
            tables (the same results, without tabulating; issue 24); None: the tables.

    Raises:
        ValueError: for recurrent sensing without ``networks``, or ``networks`` without it.
    """

    name: str
    sensing: Sensing
    decode: Decode
    networks: Networks | None = None
    policies: Policies | None = None

    def __post_init__(self) -> None:
        if (self.networks is None) == (self.sensing is Sensing.RECURRENT):
            raise ValueError("a recurrent kind, and only one, says how its batches become networks")
        if self.policies is not None and self.sensing is not Sensing.READING:
            raise ValueError("only a policy table's kind reads its policies as networks")

    def controller(self, array: np.ndarray) -> ReactiveController:
        """One of the method's arrays as a :class:`ReactiveController`."""
        actions, lengths = self.decode(np.asarray(array)[None])
        network = None if self.networks is None else self.networks(np.asarray(array)[None])[0]
        return ReactiveController(self.sensing, actions[0], lengths[0], network)

    def evaluator(self, trials: Trials, *, evaluator: str = "fast", threads: int = 1,
                  memo: bool = True) -> Evaluate:
        """The compiled evaluator (``"fast"``; there is no memo for these) or the reference."""
        if evaluator == "fast":
            from cga.scoring.fast.evaluator import ReactiveEvaluator

            return _Decoded(ReactiveEvaluator(trials, self.sensing, threads=threads), self.decode, self.networks,
                            self.policies)
        if evaluator == "reference":
            return _Decoded(ReactiveReferenceEvaluator(trials, self.sensing), self.decode, self.networks)
        raise ValueError(f"unknown evaluator {evaluator!r} (choose from fast, reference)")

    def reference_fitness(self, controller: np.ndarray, trials: Trials, key: int) -> float:
        """The task's fitness from the reference runner."""
        scores = ReactiveReferenceEvaluator(trials, self.sensing).scores([self.controller(controller)],
                                                                         np.array([key], dtype=np.uint64))
        return float(scores.fitness[0])

    def files(self, controller: np.ndarray, meta: Mapping[str, Any], *, trials: Trials, key: int,
              title: str, label: str, task: str = "") -> dict[str, bytes]:
        """``best.json``, ``best.txt``, ``policy.png`` (a policy table), the trajectory and the replay page."""
        array = np.asarray(controller)
        decoded = self.controller(array)
        record = {"format": REACTIVE_FORMAT, "version": REACTIVE_VERSION, "kind": self.name,
                  **{k: v for k, v in meta.items()}, "dtype": str(array.dtype), "genome": array.tolist(),
                  "sensing": decoded.sensing.name}
        if decoded.sensing is Sensing.READING:  # a policy: its table and period (a third of the actions' size)
            record |= {"table": _table(decoded).tolist(), "period": int(decoded.actions[0, 0, 2])}
        elif decoded.network is not None:  # a recurrent network: the genome is its packed vector
            record |= {"network": decoded.network.tolist(), "period": int(decoded.actions[0, 0, 2])}
        else:
            record |= {"actions": decoded.actions.tolist(), "lengths": decoded.lengths.tolist()}
        trace = Trace()
        evaluation = run_trials(decoded, trials, key, trace=trace, only=0)[0]
        arena, robot = trials.arenas[0], trials.robot
        words = task_words(task, trials, float(meta["fitness"])) if task else ""
        files = {"best.json": (json.dumps(record) + "\n").encode(), "best.txt": listing(decoded).encode(),
                 "trajectory.csv": trajectory_csv(evaluation).encode(),
                 "trajectory.png": render_trajectory(evaluation, arena, robot, title,
                                                     caption=trials.trial_words(evaluation)),
                 RUN_REPLAY: replay_page(title, arena, robot, [Replay(label, decoded, evaluation, trace, task=words)]).encode()}
        if decoded.sensing is Sensing.READING:
            files["policy.png"] = render_policy(_table(decoded), title)
        return files

    def test_success(self, controller: np.ndarray, task: Task, robot: RobotModel,
                     keys: Sequence[int]) -> list[float] | None:
        """Per key, :func:`cga.tasks.robustness.assess`'s rate on the task's first 200 hidden test
        layouts (fewer if it has fewer) with the key as seed; None for a task without a generator."""
        return hidden_success(self.controller(controller), task, robot, keys)


def _table(controller: ReactiveController) -> np.ndarray:
    """A policy's table: each state's action index (:data:`cga.controllers.reactive.MOTOR_SIGNS`)."""
    return action_index(controller.actions[:, 0, 0], controller.actions[:, 0, 1])


def load_reactive(path: str | Path) -> tuple[ReactiveController, dict[str, Any]]:
    """The controller a ``best.json`` holds, and the record (its stamp: seed, key, fitness...).

    Raises:
        InputError: naming the file and the key, for a file that is not such a record.
    """
    record = read_record(Path(path), REACTIVE_FORMAT, REACTIVE_VERSION, "reactive controller")
    if record.get("sensing") not in Sensing.__members__:
        raise InputError(str(path), "key 'sensing'", f"must be one of {', '.join(Sensing.__members__)}")
    try:
        if record["sensing"] == Sensing.READING.name:
            controller = ReactiveController.policy(np.array(record["table"], dtype=np.int16), int(record["period"]))
        elif record["sensing"] == Sensing.RECURRENT.name:
            controller = ReactiveController.recurrent(np.array(record["network"], dtype=np.float64),
                                                      int(record["period"]))
        else:
            controller = ReactiveController(Sensing[record["sensing"]], np.array(record["actions"], dtype=np.int16),
                                            np.array(record["lengths"], dtype=np.int16))
    except KeyError as exc:
        raise InputError(str(path), f"key {exc.args[0]!r}", "missing or unknown") from None
    except (ValueError, TypeError) as exc:
        key = {Sensing.READING.name: "table", Sensing.RECURRENT.name: "network"}.get(record["sensing"], "actions")
        raise InputError(str(path), f"key {key!r}", str(exc)) from None
    return controller, record


#: The single-loop CGA's chromosome as a kind (:data:`cga.controllers.segments.SINGLE_LOOP`).
SINGLE_LOOP_KIND = ReactiveKind("single-loop", SINGLE_LOOP.sensing, SINGLE_LOOP.decode)
#: The segment-per-sensor-state CGA's (:data:`cga.controllers.segments.SEGMENT_PER_STATE`).
SEGMENT_KIND = ReactiveKind("segment-per-state", SEGMENT_PER_STATE.sensing, SEGMENT_PER_STATE.decode)
