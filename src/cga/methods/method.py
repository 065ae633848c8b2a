"""The optimizer interface of the comparison (issue 12; the paper's future work, §VII).

A *method* searches the space of the 7 x 7 machine-code chromosomes (§IV.B) by
ask and tell, as the `cma`, pyribs and evosax optimizers do:

* :meth:`Method.ask` gives the next batch, ``(n, 7, 7)`` int16, with one 64-bit
  evaluation key per program, ``(n,)`` uint64 (the ``Wait(Random(50))`` draws of
  an evaluation come from its key, :mod:`cga.randomness`);
* the caller scores the batch with any evaluator (:mod:`cga.scoring.evaluator`);
* :meth:`Method.tell` takes the :class:`cga.methods.ga.Scores` and returns the step's
  :class:`cga.methods.ga.GenerationRecord`, the very record the GA logs, so ``log.csv``
  has the same columns for every method.

:func:`run` is the loop, with observers (``on_generation(method, record)``) as
:class:`cga.methods.ga.CyclicGA` calls them.  A method's :meth:`Method.state` is plain
arrays and ints, so it goes into an ``.npz`` (loaded with
``allow_pickle=False``) and :meth:`Method.restore` resumes the run to the same
bytes.

Randomness: one :class:`numpy.random.SeedSequence` per run; step ``g`` draws
from :func:`cga.methods.ga.generation_rng` ``(seed, g)``, first the programs, then their
keys, as a GA generation does.  So a step depends on the seed, the step number
and the state, never on global random state, and with the same run seed every
method's step 0 that draws 64 random programs is the GA's generation 0, program
for program and key for key (common random numbers across methods).

Budget: every method of a comparison gets the same number of evaluations,
``population * (generations + 1)``, the paper's 64 x 351 = 22,464
(:data:`PAPER_BUDGET`).  A step never asks for more than the budget has left, so
a run spends it exactly.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Generic, Protocol, TypeVar, runtime_checkable

import numpy as np

from cga.methods.checkpoint import Resumable, State, history_arrays, history_records, scores_arrays, scores_from_arrays
from cga.methods.ga import Evaluate, GAConfig, GenerationRecord, Scores, generation_rng, notify
from cga.machine.program import GENE_LENGTH, N_GENES
from cga.randomness import draw_keys
from cga.scoring.trials import Trials

__all__ = ["PAPER_BUDGET", "State", "Method", "Reporting", "Budgeted", "Incumbent", "IncumbentSearch", "best_so_far",
           "check_budget", "budget_of", "run"]

def budget_of(config: GAConfig) -> int:
    """The evaluations of a GA run: ``population * (generations + 1)`` (generation 0 included)."""
    return config.population * (config.generations + 1)


#: The paper's evaluation budget: population 64, generation 0 and 350 more (§IV.B): 22,464.
PAPER_BUDGET = budget_of(GAConfig())


@runtime_checkable
class Method(Resumable, Protocol):
    """An optimizer over the ``(7, 7)`` chromosome, driven by ask and tell; its
    seed, counters, ``state()`` and ``restore()`` are :class:`cga.methods.checkpoint.Resumable`'s.

    Attributes:
        budget: evaluations the run may spend.
        history: the record of every step told, in order.
    """

    @property
    def budget(self) -> int: ...

    @property
    def history(self) -> list[GenerationRecord]: ...

    def ask(self) -> tuple[np.ndarray, np.ndarray]:
        """The next batch, ``(n, 7, 7)`` int16, and its keys, ``(n,)`` uint64."""
        ...

    def tell(self, scores: Scores) -> GenerationRecord:
        """The scores of the batch last asked for; the step's record."""
        ...

    def request_stop(self) -> None:
        """Make :attr:`done` true after the current step (for observers)."""
        ...


@runtime_checkable
class Reporting(Protocol):
    """A method with results of its own beside its final controller (MAP-Elites' and
    novelty search's archives): a study puts :meth:`summary` in a run's ``run.json``
    (key ``archive``) and :meth:`files` in its folder."""

    def summary(self) -> dict[str, float | int]:
        """Numbers that describe the search's own results, by name."""
        ...

    def files(self, trials: Trials, title: str = "") -> dict[str, bytes]:
        """Files for the run's folder, by name (``title``: of its figures)."""
        ...


def run(method: Method, evaluate: Evaluate, observers: Sequence[object] = ()) -> list[GenerationRecord]:
    """Ask, evaluate and tell until ``method`` is done; call each observer's
    ``on_generation(method, record)`` after every step, as :meth:`cga.methods.ga.CyclicGA.run`
    does.  Returns the method's history."""
    while not method.done:
        record = method.tell(evaluate(*method.ask()))
        notify(observers, method, record)
    return method.history


@dataclass(frozen=True, slots=True)
class Incumbent:
    """The one program a search keeps, with the key and the scores of its evaluation.

    Attributes:
        program: the controller kept: ``(7, 7)`` int16 for machine code, a method's own
            array otherwise (feed-forward NEAT's: its policy table).
        key: the key it was evaluated with.
        scores: its scores, arrays of length 1 (fitness as Equation (1), §IV.B).
    """

    program: np.ndarray
    key: int
    scores: Scores

    @property
    def fitness(self) -> float:
        return float(self.scores.fitness[0])

    @classmethod
    def of(cls, population: np.ndarray, keys: np.ndarray, scores: Scores, index: int,
           keep: Callable[[np.ndarray], np.ndarray] = np.copy) -> Incumbent:
        """Program ``index`` of an evaluated batch (``keep`` of it: a copy, unless a method keeps
        another form of it)."""
        return cls(keep(population[index]), int(keys[index]),
                   Scores(*(np.asarray(v)[index:index + 1].copy() for v in scores)))


def check_budget(budget: int) -> None:
    """Refuse a run's evaluation budget outside 1..10,000,000,000."""
    if not 1 <= budget <= 10_000_000_000:
        raise ValueError("budget must be between 1 and 10,000,000,000")


def best_so_far(incumbent: Incumbent | None, scores: Scores) -> int | None:
    """The batch index of the best of ``scores`` if it beats ``incumbent`` (or there is
    none yet), else None: the incumbent of a search that keeps the best so far
    (ties keep the earlier program)."""
    best = int(np.argmax(scores.fitness))
    if incumbent is None or float(scores.fitness[best]) > incumbent.fitness:
        return best
    return None


class Budgeted(Protocol):
    """Settings that name the run's evaluation budget."""

    @property
    def budget(self) -> int: ...


C = TypeVar("C", bound=Budgeted)


class IncumbentSearch(ABC, Generic[C]):
    """A method that keeps one program, its *incumbent*, and proposes batches around it
    (random search: the best so far; the (1+lambda) ES: the parent).

    Each step is :meth:`_propose` (the batch, from the step's generator), the keys,
    the caller's evaluation, and :meth:`_choose` (which program of the batch, if
    any, becomes the incumbent).  The step's record reports the incumbent as the
    best (its program, key, fitness, least distance and time to the light; the
    ``best_index`` is its place in this batch, -1 if it was kept from an earlier
    step) and the batch's mean and least fitness.

    Args:
        config: the method's settings (a frozen dataclass); ``config.budget`` is the
            evaluations the run may spend.
        seed: the run's seed sequence.
    """

    #: The shape of one controller of a batch, and its dtype (the machine code's by default).
    shape: tuple[int, ...] = (N_GENES, 1 + GENE_LENGTH)
    dtype: type = np.int16

    def __init__(self, config: C, seed: np.random.SeedSequence) -> None:
        if config.budget < 1:
            raise ValueError("budget must be at least 1")
        self.config = config
        self.seed = seed
        self.budget = config.budget
        self.generation = -1
        self.evaluations = 0
        self.history: list[GenerationRecord] = []
        self.incumbent: Incumbent | None = None
        self._pending: tuple[np.ndarray, np.ndarray] | None = None
        self._stop = False

    @abstractmethod
    def _size(self) -> int:
        """Programs the next step would evaluate, before the budget clips it."""

    @abstractmethod
    def _propose(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """The next batch of ``n`` programs, ``(n, *shape)`` of ``dtype``, from the step's generator."""

    @abstractmethod
    def _choose(self, population: np.ndarray, scores: Scores) -> int | None:
        """The batch index of the next incumbent, or None to keep the present one."""

    def _kept(self, controller: np.ndarray) -> np.ndarray:
        """What the incumbent holds of the batch's ``controller`` it becomes: a copy (feed-forward
        NEAT keeps its network's policy table, :class:`cga.methods.neat_method.NEATMethod`)."""
        return controller.copy()

    @property
    def done(self) -> bool:
        """True once the budget is spent or a stop was requested."""
        return self._stop or self.evaluations >= self.budget

    def request_stop(self) -> None:
        """Make :attr:`done` true after the current step."""
        self._stop = True

    def ask(self) -> tuple[np.ndarray, np.ndarray]:
        """The next batch and its keys; at most what the budget has left."""
        if self._pending is not None:
            raise RuntimeError("ask() again before tell() of the batch asked for")
        if self.evaluations >= self.budget:
            raise RuntimeError("the evaluation budget is spent")
        self.generation += 1
        rng = generation_rng(self.seed, self.generation)
        n = min(self._size(), self.budget - self.evaluations)
        population = self._propose(rng, n)
        assert population.shape == (n, *self.shape) and population.dtype == self.dtype
        self._pending = population, draw_keys(rng, n)
        return self._pending

    def tell(self, scores: Scores) -> GenerationRecord:
        """Take the scores of the batch asked for; choose the incumbent; log the step."""
        if self._pending is None:
            raise RuntimeError("tell() without a batch asked for")
        population, keys = self._pending
        f = np.asarray(scores.fitness, dtype=np.float64)
        if f.shape != (len(population),):
            raise ValueError(f"expected {len(population)} scores, got shape {f.shape}")
        chosen = self._choose(population, scores)
        if chosen is not None:
            self.incumbent = Incumbent.of(population, keys, scores, chosen, self._kept)
        assert self.incumbent is not None
        self._pending = None
        self.evaluations += len(population)
        inc = self.incumbent
        record = GenerationRecord(
            generation=self.generation, best=inc.fitness, mean=float(f.mean()), worst=float(f.min()),
            best_index=-1 if chosen is None else chosen, best_program=inc.program.copy(),
            best_min_distance=float(inc.scores.min_distance[0]),
            best_time_to_light=float(inc.scores.time_to_light[0]), best_key=inc.key,
            evaluations=self.evaluations,
        )
        self.history.append(record)
        return record

    def state(self) -> dict[str, np.ndarray | int]:
        """The step, the evaluations, the incumbent and the log, after a tell."""
        if self._pending is not None or self.incumbent is None:
            raise RuntimeError("a state exists between steps, after the first tell()")
        inc = self.incumbent
        return {"generation": self.generation, "evaluations": self.evaluations,
                "incumbent_program": inc.program, "incumbent_key": np.array([inc.key], dtype=np.uint64),
                **scores_arrays(inc.scores, "incumbent_"), **history_arrays(self.history)}

    def restore(self, state: State) -> None:
        """Resume from :meth:`state` (its values as given, or as loaded from an ``.npz``)."""
        arrays = {k: np.asarray(v) for k, v in state.items()}
        self.generation = int(arrays["generation"])
        self.evaluations = int(arrays["evaluations"])
        self.incumbent = Incumbent(arrays["incumbent_program"].astype(np.int16),
                                   int(arrays["incumbent_key"][0]), scores_from_arrays(arrays, "incumbent_"))
        self.history = history_records(arrays)
        self._pending = None
