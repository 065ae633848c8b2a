"""The cyclic genetic algorithm (§IV.B).

* Population 64 (``GAConfig.population``), 350 generations after the random
  generation 0.
* Initial population: each loop count is 2 random bits; each instruction is one
  of the 19 pool instructions with probability 1/19, and a branch instruction's
  free target bits are random.
* Selection: roulette wheel on Equation (1) fitness (never negative).
* Crossover: one point at a gene boundary; ``index`` uniform in 0..6, the child
  is genes ``[0, index]`` of the first parent and ``(index, 6]`` of the second.
* Mutation: each of the 392 bits flips with probability 1/300; then each of the
  42 instructions is replaced by a pool instruction with probability 1/5000.
* Elitism: the best chromosome of a generation is copied into the next one and
  evaluated again (``Wait(Random(50))`` makes fitness noisy).

The loop is :meth:`CyclicGA.step` (:meth:`CyclicGA.ask` for the next
generation and its keys, the evaluator, :meth:`CyclicGA.tell` for the record)
plus a thin :meth:`CyclicGA.run`, with observers (logging, progress, stopping).  All randomness comes from the
:class:`numpy.random.SeedSequence` of the run: generation ``g`` uses the
generator of spawn key ``(g,)``, so any generation can be redone on its own.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from cga.machine.isa import CODE_BITS, POOL
from cga.machine.program import GENE_LENGTH, N_GENES, REPEAT_BITS
from cga.randomness import draw_keys
from cga.scoring.trials import Evaluate, Scores

__all__ = [
    "GAConfig",
    "Scores",
    "Evaluate",
    "GenerationRecord",
    "Observer",
    "CyclicGA",
    "Chromosome",
    "MachineCodeChromosome",
    "MACHINE_CODE_CHROMOSOME",
    "random_population",
    "random_instructions",
    "roulette",
    "crossover",
    "mutate",
    "breed",
    "generation_rng",
    "notify",
]

_POOL_FIXED = np.array([s.fixed_value for s in POOL], dtype=np.int16)
_POOL_FREE = np.array([(1 << (9 - s.fixed_bits)) for s in POOL], dtype=np.int16)


@dataclass(frozen=True, slots=True)
class GAConfig:
    """Parameters of the cyclic GA; defaults are the paper's (§IV.B).

    Attributes:
        population: chromosomes per generation.
        generations: generations evolved after generation 0.
        bit_flip_rate: probability that each bit flips.
        replace_rate: probability that each instruction is replaced from the pool.
        elites: best chromosomes copied into the next generation (the paper: 1).
    """

    population: int = 64
    generations: int = 350
    bit_flip_rate: float = 1.0 / 300.0
    replace_rate: float = 1.0 / 5000.0
    elites: int = 1

    def __post_init__(self) -> None:
        if not 2 <= self.population <= 1_000_000:
            raise ValueError("population must be between 2 and 1,000,000")
        if not 0 <= self.generations <= 10_000_000:
            raise ValueError("generations must be between 0 and 10,000,000")
        for name in ("bit_flip_rate", "replace_rate"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be a probability in [0, 1]")
        if not 0 <= self.elites < self.population:
            raise ValueError("elites must be at least 0 and less than the population")


@dataclass(frozen=True, slots=True)
class GenerationRecord:
    """One row of the log: a generation (or a method's step, :mod:`cga.methods`) after evaluation.

    ``best`` and the ``best_*`` fields are the generation's best (for random search,
    the best so far; for the (1+lambda) ES, the parent after the step); ``mean`` and
    ``worst`` are over the programs evaluated in this step; ``best_index`` is the
    best's place among them, -1 when a method kept it from an earlier step;
    ``evaluations`` counts the evaluations of the run so far.
    """

    generation: int
    best: float
    mean: float
    worst: float
    best_index: int
    best_program: np.ndarray
    best_min_distance: float
    best_time_to_light: float
    best_key: int
    evaluations: int

    def row(self) -> dict[str, object]:
        """The CSV row (no program)."""
        ttl = self.best_time_to_light
        return {
            "generation": self.generation,
            "best": repr(float(self.best)),
            "mean": repr(float(self.mean)),
            "min": repr(float(self.worst)),
            "best_min_distance": repr(float(self.best_min_distance)),
            "best_reached": int(not np.isnan(ttl)),
            "best_time_to_light_s": "" if np.isnan(ttl) else repr(float(ttl) / 100.0),
            "evaluations": self.evaluations,
        }


class Observer(Protocol):
    """Hooks the GA calls; implement any subset (missing ones are skipped)."""

    def on_generation(self, ga: CyclicGA, record: GenerationRecord) -> None: ...


def notify(observers: Sequence[object], source: object, record: GenerationRecord) -> None:
    """Call ``on_generation(source, record)`` on each observer that has it, in order."""
    for obs in observers:
        hook = getattr(obs, "on_generation", None)
        if hook is not None:
            hook(source, record)


def generation_rng(seed: np.random.SeedSequence, generation: int) -> np.random.Generator:
    """The generator of one generation: spawn key ``(*seed.spawn_key, generation)``."""
    child = np.random.SeedSequence(seed.entropy, spawn_key=(*seed.spawn_key, generation))
    return np.random.default_rng(child)


def random_instructions(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """Pool instructions, each with probability 1/19, free bits random (§IV.B)."""
    pick = rng.integers(0, len(POOL), size=shape)
    free = rng.integers(0, 1 << 6, size=shape).astype(np.int16) % _POOL_FREE[pick]
    return (_POOL_FIXED[pick] | free).astype(np.int16)


def random_population(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` random chromosomes, ``(n, 7, 7)`` int16 (§IV.B)."""
    pop = np.empty((n, N_GENES, 1 + GENE_LENGTH), dtype=np.int16)
    pop[:, :, 0] = rng.integers(0, 4, size=(n, N_GENES))
    pop[:, :, 1:] = random_instructions(rng, (n, N_GENES, GENE_LENGTH))
    return pop


def roulette(rng: np.random.Generator, fitness: np.ndarray, k: int) -> np.ndarray:
    """``k`` indices drawn with probability proportional to fitness (>= 0)."""
    f = np.clip(np.asarray(fitness, dtype=np.float64), 0.0, None)
    total = f.sum()
    if not total > 0.0:
        return rng.integers(0, len(f), size=k)
    cum = np.cumsum(f)
    return np.minimum(np.searchsorted(cum, rng.random(k) * cum[-1], side="right"), len(f) - 1)


def crossover(rng: np.random.Generator, first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """One-point crossover at gene boundaries for each pair: ``(m, genes, fields)``
    children (``(m, 7, 7)`` for the machine code)."""
    genes = first.shape[1]
    index = rng.integers(0, genes, size=len(first))
    take_first = np.arange(genes)[None, :] <= index[:, None]
    return np.where(take_first[:, :, None], first, second).astype(np.int16)


def mutate(rng: np.random.Generator, pop: np.ndarray, bit_flip_rate: float,
           replace_rate: float) -> np.ndarray:
    """Bit flips (each bit) then instruction replacement (each instruction)."""
    out = pop.copy()
    m = len(out)
    rep_flips = rng.random((m, N_GENES, REPEAT_BITS)) < bit_flip_rate
    out[:, :, 0] ^= (rep_flips * (1 << np.arange(REPEAT_BITS))).sum(axis=-1).astype(np.int16)
    code_flips = rng.random((m, N_GENES, GENE_LENGTH, CODE_BITS)) < bit_flip_rate
    out[:, :, 1:] ^= (code_flips * (1 << np.arange(CODE_BITS))).sum(axis=-1).astype(np.int16)
    replace = rng.random((m, N_GENES, GENE_LENGTH)) < replace_rate
    if replace.any():
        fresh = random_instructions(rng, (int(replace.sum()),))
        out[:, :, 1:][replace] = fresh
    return out


class Chromosome(Protocol):
    """What the GA evolves: arrays of genes, made and mutated by these operators;
    crossover cuts at gene boundaries (axis 1)."""

    @property
    def shape(self) -> tuple[int, int]:
        """One chromosome's ``(genes, fields)``."""
        ...

    def random(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """Generation 0: ``(n, genes, fields)`` int16."""
        ...

    def mutate(self, rng: np.random.Generator, pop: np.ndarray, bit_flip_rate: float,
               replace_rate: float) -> np.ndarray:
        """Mutated copies of ``pop``."""
        ...


@dataclass(frozen=True, slots=True)
class MachineCodeChromosome:
    """The paper's chromosome (§IV.B): 7 genes of a loop count and 6 instructions."""

    @property
    def shape(self) -> tuple[int, int]:
        return N_GENES, 1 + GENE_LENGTH

    def random(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return random_population(rng, n)

    def mutate(self, rng: np.random.Generator, pop: np.ndarray, bit_flip_rate: float,
               replace_rate: float) -> np.ndarray:
        return mutate(rng, pop, bit_flip_rate, replace_rate)


#: The paper's chromosome.
MACHINE_CODE_CHROMOSOME = MachineCodeChromosome()


def breed(rng: np.random.Generator, population: np.ndarray, selection: np.ndarray, n: int,
          config: GAConfig, chromosome: Chromosome = MACHINE_CODE_CHROMOSOME) -> np.ndarray:
    """The next generation of ``n`` chromosomes from an evaluated one (§IV.B).

    The ``config.elites`` best by ``selection`` (the first of equals) are copied;
    the other ``n - elites`` are children: two parents each by roulette on
    ``selection`` (>= 0; the paper selects on Equation (1) fitness, novelty search
    on novelty, :mod:`cga.methods.novelty_search`), one-point crossover at a gene
    boundary, then mutation at ``config``'s rates.  The draws, in this order, come
    from ``rng``.
    """
    elites = min(config.elites, n)
    elite = np.argsort(-np.asarray(selection), kind="stable")[:elites]
    n_children = n - elites
    parents = roulette(rng, selection, 2 * n_children).reshape(2, n_children)
    children = crossover(rng, population[parents[0]], population[parents[1]])
    children = chromosome.mutate(rng, children, config.bit_flip_rate, config.replace_rate)
    return np.concatenate([population[elite], children]).astype(np.int16)


class CyclicGA:
    """The GA of one run.

    Args:
        config: GA parameters.
        evaluate: scores a population (reference or fast evaluator, local or remote).
        seed: the run's seed sequence; all randomness comes from it.
        observers: objects with an ``on_generation(ga, record)`` method.
        chromosome: what is evolved (the paper's machine code by default; the
            chromosomes of other CGAs, :mod:`cga.controllers.segments`).
    """

    def __init__(self, config: GAConfig, evaluate: Evaluate, seed: np.random.SeedSequence,
                 observers: Sequence[object] = (), chromosome: Chromosome = MACHINE_CODE_CHROMOSOME) -> None:
        self.config = config
        self.evaluate = evaluate
        self.seed = seed
        self.observers = list(observers)
        self.chromosome = chromosome
        self.generation = -1
        self.population = np.empty((0, *chromosome.shape), dtype=np.int16)
        self.scores: Scores | None = None
        self.keys = np.empty(0, dtype=np.uint64)
        self.evaluations = 0
        self.history: list[GenerationRecord] = []
        self._stop = False

    def request_stop(self) -> None:
        """Ask :meth:`run` to stop after the current generation (for observers)."""
        self._stop = True

    @property
    def done(self) -> bool:
        """True when the configured generations are complete or a stop was requested."""
        return self._stop or self.generation >= self.config.generations

    def ask(self) -> tuple[np.ndarray, np.ndarray]:
        """Make the next generation (generation 0 at the first call) and its evaluation keys.

        Returns:
            The population, ``(n, 7, 7)`` int16, and one key per chromosome, ``(n,)`` uint64.
        """
        self.generation += 1
        rng = generation_rng(self.seed, self.generation)
        cfg = self.config
        if self.generation == 0:
            self.population = self.chromosome.random(rng, cfg.population)
        else:
            assert self.scores is not None
            self.population = breed(rng, self.population, self.scores.fitness, cfg.population, cfg,
                                    self.chromosome)
        self.keys = draw_keys(rng, len(self.population))
        return self.population, self.keys

    def tell(self, scores: Scores) -> GenerationRecord:
        """Take the scores of the population :meth:`ask` made; log and report the generation."""
        self.scores = scores
        self.evaluations += len(self.population)
        f = scores.fitness
        best = int(np.argmax(f))
        record = GenerationRecord(
            generation=self.generation,
            best=float(f[best]),
            mean=float(f.mean()),
            worst=float(f.min()),
            best_index=best,
            best_program=self.population[best].copy(),
            best_min_distance=float(scores.min_distance[best]),
            best_time_to_light=float(scores.time_to_light[best]),
            best_key=int(self.keys[best]),
            evaluations=self.evaluations,
        )
        self.history.append(record)
        notify(self.observers, self, record)
        return record

    def step(self) -> GenerationRecord:
        """Make and evaluate the next generation (generation 0 at the first call)."""
        return self.tell(self.evaluate(*self.ask()))

    def run(self) -> list[GenerationRecord]:
        """Step until :attr:`done`; return the log."""
        while not self.done:
            self.step()
        return self.history
