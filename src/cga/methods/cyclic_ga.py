"""The paper's multi-loop cyclic GA (§IV.B) behind the method interface (issue 12, item 1).

:class:`CyclicGAMethod` hands :meth:`cga.methods.ga.CyclicGA.ask` and
:meth:`cga.methods.ga.CyclicGA.tell` through, so it makes exactly the generations,
keys and records of :meth:`cga.methods.ga.CyclicGA.run` (tested bit for bit).  Its
budget is the GA's evaluations, ``population * (generations + 1)``; its state
holds the arrays of a GA checkpoint (:func:`cga.methods.checkpoint.ga_arrays`) with the
generation and the evaluations.
"""

from __future__ import annotations

import numpy as np

from cga.methods.checkpoint import ga_arrays, restore_ga
from cga.methods.ga import MACHINE_CODE_CHROMOSOME, Chromosome, CyclicGA, GAConfig, GenerationRecord, Scores
from cga.methods.method import State, budget_of

__all__ = ["CyclicGAMethod"]


def _evaluated_by_the_caller(population: np.ndarray, keys: np.ndarray) -> Scores:
    raise RuntimeError("a method's batches are evaluated by its caller (cga.methods.run), not by step()")


class CyclicGAMethod:
    """The cyclic GA as a method.

    Args:
        config: the GA's parameters (the paper's by default).
        seed: the run's seed sequence.
        chromosome: what it evolves: the paper's machine code, or the chromosome of
            another CGA (:mod:`cga.controllers.segments`: single-loop, segment per sensor state).
    """

    def __init__(self, config: GAConfig, seed: np.random.SeedSequence,
                 chromosome: Chromosome = MACHINE_CODE_CHROMOSOME) -> None:
        self.config = config
        self.seed = seed
        #: The GA itself; its ``step()`` is not for use here (the caller evaluates).
        self.ga = CyclicGA(config, _evaluated_by_the_caller, seed, chromosome=chromosome)
        self._asked = False

    @property
    def budget(self) -> int:
        """``population * (generations + 1)`` evaluations."""
        return budget_of(self.config)

    @property
    def generation(self) -> int:
        return self.ga.generation

    @property
    def evaluations(self) -> int:
        return self.ga.evaluations

    @property
    def history(self) -> list[GenerationRecord]:
        return self.ga.history

    @property
    def done(self) -> bool:
        """True after the configured generations, or once a stop was requested."""
        return self.ga.done

    def request_stop(self) -> None:
        self.ga.request_stop()

    def ask(self) -> tuple[np.ndarray, np.ndarray]:
        """The GA's next generation and its keys."""
        if self._asked:
            raise RuntimeError("ask() again before tell() of the batch asked for")
        if self.ga.generation >= self.config.generations:
            raise RuntimeError("the evaluation budget is spent")
        self._asked = True
        return self.ga.ask()

    def tell(self, scores: Scores) -> GenerationRecord:
        """The scores of the generation asked for; the GA's record of it."""
        if not self._asked:
            raise RuntimeError("tell() without a batch asked for")
        if np.shape(scores.fitness) != (len(self.ga.population),):
            raise ValueError(f"expected {len(self.ga.population)} scores, got shape {np.shape(scores.fitness)}")
        self._asked = False
        return self.ga.tell(scores)

    def state(self) -> dict[str, np.ndarray | int]:
        """The GA's checkpoint arrays, the generation and the evaluations, after a tell."""
        if self._asked or self.ga.scores is None:
            raise RuntimeError("a state exists between steps, after the first tell()")
        return {"generation": self.ga.generation, "evaluations": self.ga.evaluations, **ga_arrays(self.ga)}

    def restore(self, state: State) -> None:
        """Resume from :meth:`state` (its values as given, or as loaded from an ``.npz``)."""
        arrays = {k: np.asarray(v) for k, v in state.items()}
        restore_ga(self.ga, arrays, int(arrays["generation"]), int(arrays["evaluations"]))
        self._asked = False
