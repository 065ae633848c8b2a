"""Searches driven by a library optimizer, resumed by replay (issue 12, "Methods" item 6).

CMA-ES (:mod:`cga.methods.cma_es`) and NEAT (:mod:`cga.methods.neat_method`)
keep their state in the `cma` and `neat-python` objects, which are not plain
arrays.  So a checkpoint does not save those objects: it saves the scores of
every step told (a few floats per evaluation), and :meth:`ReplayedSearch.restore`
builds the optimizer again from the run's seed and replays ask and tell with the
recorded scores, without evaluating anything.  Every random draw of a step comes
from the step's generator (:func:`cga.methods.ga.generation_rng`), so the replayed
optimizer is the very one that was checkpointed, bit for bit (tested).

The record of a step reports the best controller so far (as random search's),
so ``best`` never decreases over steps; ``mean`` and ``min`` are the batch's.

Budget: a step asks for the optimizer's whole batch, or what the budget has left;
a clipped last step is evaluated and counted (its controllers can become the best
so far), but not told to the optimizer, which the run leaves there.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

import numpy as np

from cga.controllers.reactive import recurrent_arrays
from cga.methods.checkpoint import State, scores_arrays, scores_from_arrays
from cga.methods.ga import GenerationRecord, Scores
from cga.methods.method import C, IncumbentSearch, best_so_far

__all__ = ["ReplayedSearch", "decode_recurrent"]


class ReplayedSearch(IncumbentSearch[C]):
    """A method around a library optimizer: subclasses say how it is built
    (:meth:`_start`), asked (:meth:`_propose`, :meth:`_size`) and told (:meth:`_learn`).

    Args:
        config: the method's settings (a frozen dataclass with a ``budget``).
        seed: the run's seed sequence.
    """

    def __init__(self, config: C, seed: np.random.SeedSequence) -> None:
        super().__init__(config, seed)
        self._told: list[Scores] = []
        #: While :meth:`restore` replays a step: the batch index that becomes the best so
        #: far (None: none does); a subclass may compute only that controller of the batch,
        #: the one the log keeps.  -1 outside a replay: every controller is needed.
        self._needed: int | None = -1
        self._start()

    @abstractmethod
    def _start(self) -> None:
        """Build the optimizer afresh from :attr:`seed` and :attr:`config` (no evaluations)."""

    @abstractmethod
    def _learn(self, batch: np.ndarray, fitness: np.ndarray) -> None:
        """Tell the optimizer the fitness (to maximize, Equation (1), §IV.B) of the whole batch it proposed."""

    def _choose(self, population: np.ndarray, scores: Scores) -> int | None:
        return best_so_far(self.incumbent, scores)

    def tell(self, scores: Scores) -> GenerationRecord:
        """Take the scores of the batch asked for; keep the best so far; tell the
        optimizer, unless the budget clipped the batch."""
        batch = None if self._pending is None else self._pending[0]
        whole = batch is not None and len(batch) == self._size()
        record = super().tell(scores)
        self._told.append(Scores(*(np.array(v, dtype=np.float64) for v in scores)))
        if whole:
            assert batch is not None
            self._learn(batch, np.asarray(scores.fitness, dtype=np.float64))
        return record

    def state(self) -> dict[str, np.ndarray | int]:
        """The step, the evaluations, and the scores of every step told (``told_sizes``,
        ``told_<field>`` concatenated), after a tell."""
        if self._pending is not None or not self._told:
            raise RuntimeError("a state exists between steps, after the first tell()")
        told = Scores(*(np.concatenate(column) for column in zip(*self._told)))
        return {"generation": self.generation, "evaluations": self.evaluations,
                "told_sizes": np.array([len(s.fitness) for s in self._told], dtype=np.int64),
                **scores_arrays(told, "told_")}

    def restore(self, state: State) -> None:
        """Build the optimizer again and replay the steps of :meth:`state` with their scores.

        Raises:
            ValueError: when the replayed steps do not fit the state (other settings or seed).
        """
        arrays = {k: np.asarray(v) for k, v in state.items()}
        told = scores_from_arrays(arrays, "told_")
        ReplayedSearch.__init__(self, self.config, self.seed)
        start = 0
        for size in arrays["told_sizes"].tolist():
            step = Scores(*(np.asarray(v)[start:start + size] for v in told))
            self._needed = best_so_far(self.incumbent, step)
            try:
                batch, _ = self.ask()
            finally:
                self._needed = -1
            if len(batch) != size:
                raise ValueError(f"step {self.generation} asks for {len(batch)} evaluations, "
                                 f"the checkpoint has {size}: other settings or seed")
            self.tell(step)
            start += size
        if (self.generation, self.evaluations) != (int(arrays["generation"]), int(arrays["evaluations"])):
            raise ValueError("the replayed run does not end where the checkpoint does")


def decode_recurrent(settings: Any, batch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A batch of ``n`` recurrent networks (recurrent NEAT's packed vectors, or recurrent
    CMA-ES's weights) as the reactive evaluator's ``(actions, lengths)``: the 9 actions,
    each held ``settings.period``; the networks themselves go beside them."""
    return recurrent_arrays(len(batch), settings.period)
