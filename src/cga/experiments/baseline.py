"""The random baseline of ``cga reproduce``: the best of many random programs made as
generation 0 is (§IV.B), the evaluation budget of one run, to show what evolution adds
beyond chance.  The baseline of slot ``s`` uses spawn key ``(s, 10000)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from cga.scoring.evaluator import make_evaluator
from cga.methods.ga import random_population
from cga.randomness import draw_keys
from cga.experiments.settings import ExperimentConfig
from cga.tasks import Task
from cga.scoring.trials import Trials
from cga.world.arena import Arena, load_layout

__all__ = ["BaselineResult", "BASELINE_PARTS", "random_baseline", "merge_baselines"]

_BASELINE_KEY = 10_000


@dataclass(frozen=True, slots=True)
class BaselineResult:
    """The best of many random programs in one layout."""

    layout: str
    programs: int
    best: float
    reached: int
    best_min_distance: float



def random_baseline(layout: str, slot: int, config: ExperimentConfig, arena: Arena | None = None,
                    part: tuple[int, int] = (0, 1), task: Task | None = None,
                    tick: Callable[[int], None] | None = None, batch: int = 64) -> BaselineResult:
    """Evaluate ``config.baseline_programs`` random programs made as generation 0 is
    (in ``arena``, the results folder's copy of ``layout``; None: load ``layout``).

    ``part = (i, n)`` evaluates only the ``i``-th of ``n`` equal runs of batches; the
    batches before it are drawn and dropped, so every program is the one the whole
    baseline has there, and :func:`merge_baselines` of the ``n`` parts is the whole.
    Parts balance the work of several worker processes at the end of a protocol.

    Random programs rarely agree on the slots they read, so the memo is off here.
    With ``task``, each program is scored as the task's runs are (``layout``: its name)."""
    index, parts = part
    if not 0 <= index < parts:
        raise ValueError(f"part {index} of {parts} does not exist")
    trials = task.trials(config.robot) if task is not None else Trials((arena or load_layout(layout),), config.robot)
    evaluate = make_evaluator(config.evaluator, trials, memo=False)
    rng = np.random.default_rng(np.random.SeedSequence(config.seed, spawn_key=(slot, _BASELINE_KEY)))
    batches = math.ceil(config.baseline_programs / batch)
    first, stop = index * batches // parts, (index + 1) * batches // parts
    best, best_d, reached, evaluated = 0.0, math.inf, 0, 0
    for b in range(stop):
        n = min(batch, config.baseline_programs - b * batch)
        pop = random_population(rng, n)
        keys = draw_keys(rng, n)
        if b < first:
            continue
        scores = evaluate(pop, keys)
        best = max(best, float(scores.fitness.max()))
        best_d = min(best_d, float(scores.min_distance.min()))
        reached += int(np.count_nonzero(~np.isnan(scores.time_to_light)))
        evaluated += n
        if tick is not None:
            tick(1)
    return BaselineResult(layout, evaluated, best, reached, best_d)


def merge_baselines(parts: Sequence[BaselineResult]) -> list[BaselineResult]:
    """One result per layout (in first-seen order) from the parts of its baseline."""
    merged: dict[str, BaselineResult] = {}
    for p in parts:
        m = merged.get(p.layout)
        merged[p.layout] = p if m is None else BaselineResult(
            p.layout, m.programs + p.programs, max(m.best, p.best), m.reached + p.reached,
            min(m.best_min_distance, p.best_min_distance))
    return list(merged.values())


#: Parts each random baseline is cut into (:func:`random_baseline`): small jobs last
#: keep every worker busy to the end.
BASELINE_PARTS = 8


