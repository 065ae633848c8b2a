"""NEAT on reactive networks (issue 12, "Methods" item 6), with `neat-python`.

Stanley and Miikkulainen's NEAT evolves the topology and the weights of a
network together.  This module drives the library's own :class:`neat.Population`
one generation per step (its ``run(fitness, 1)``: evaluation, reproduction,
speciation) from a :class:`neat.Config` that it writes from
:class:`NEATConfig`:

* 3 inputs (``S1 / 100``, ``S3 / 100``, bumper, as :mod:`cga.controllers.network`),
  2 outputs (left and right motor, thresholded at -1/3 and 1/3 as there), no hidden
  node at the start, every input connected to every output (``initial_connection
  = full``), feed-forward; nodes and connections are added and deleted by mutation;
* one activation for every node (default ``tanh``: neat-python's ``tanh(2.5 z)``),
  aggregation ``sum``; activations and aggregations do not mutate;
* population 64 and 351 generations (64 x 351 = 22,464, the paper's budget);
  the other values are neat-python's example configuration for XOR
  (``config-feedforward``) except where :class:`NEATConfig` says why.

Each genome's network (:meth:`neat.nn.FeedForwardNetwork.create`) is packed
(:func:`pack_network`, :mod:`cga.controllers.recurrent`), so a batch is ``(n,
NETWORK_SIZE)`` float64, and its policy table over the 20,402 sensor states is the
packed network tabulated, vectorized (:func:`tabulate_network`, proven equal to the
library's ``activate`` on every state of sample genomes).  The compiled evaluator reads
each network at a state's first visit instead of tabulating it (issue 24, "the study in
half the time"; :func:`policies`), wherever :func:`cga.controllers.recurrent.forward_error`
proves that the C library's ``tanh`` and ``exp`` give the table's actions (the rest run
from their tables), so every result is the table's.  The best so far is kept as its
table, which is what a run folder records.

Randomness: neat-python draws from Python's global :mod:`random`.  This module
never lets it: for building the first population and for each step's
reproduction, every ``neat`` module's reference to :mod:`random` (the module, or
its functions imported by name) is pointed at a private :class:`random.Random`
seeded from the run's seed sequence (the step's generator,
:func:`cga.methods.ga.generation_rng`), and put back afterwards (:func:`private_random`).
So two runs interleaved give the bytes of the two run one after the other (tested).

Resume: :class:`cga.methods.replayed.ReplayedSearch` (replay with the recorded
scores); a replayed step packs only the genome that becomes the best so far,
the one the log keeps, so a resume costs the library's steps, not 22,464 packings.

**Recurrent NEAT** (issue 24, :class:`RecurrentNEATMethod`, ``neat-recurrent``): the
same settings and library with ``feed_forward = False``, so connections may form
cycles and a network carries values from one decision to the next
(:class:`neat.nn.RecurrentNetwork`).  Such a network is not a function of the reading
and cannot be tabulated: each genome's network is packed
(:func:`pack_network`, :mod:`cga.controllers.recurrent`) and the evaluators run one
step of it at each decision.  Aggregation ``mean`` is not offered there
(:mod:`cga.controllers.recurrent` says why).
"""

from __future__ import annotations

import random
import sys
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from cga.controllers.network import GUARD, INPUTS, OUTPUTS, READINGS, actions_of
from cga.controllers.reactive import CONTROL_PERIOD_TICKS, STATES, Sensing, check_period, policy_arrays
from cga.controllers.recurrent import ACTIVATIONS as PACKED_ACTIVATIONS
from cga.controllers.recurrent import AGGREGATIONS as PACKED_AGGREGATIONS
from cga.controllers.recurrent import EVAL_FIELDS, HEADER, INPUT_VALUES, NETWORK_SIZE, OUTPUT_VALUES, forward_error, pack
from cga.methods.method import PAPER_BUDGET, check_budget
from cga.methods.replayed import ReplayedSearch, decode_recurrent

__all__ = ["NEATConfig", "NEATMethod", "neat_method", "decode", "policies", "readable", "config_text", "tabulate_network", "table_outputs",
           "private_random", "ACTIVATIONS", "AGGREGATIONS", "FORWARD_AGGREGATIONS", "RecurrentNEATConfig",
           "RecurrentNEATMethod", "recurrent_neat_method", "pack_network"]

_Array = np.ndarray

#: The activations a network may use, as neat-python defines them, vectorized.
ACTIVATIONS: dict[str, Callable[[_Array], _Array]] = {
    # the library clamps at +-60 first; tanh is exactly +-1.0 beyond +-19.1 in float64, so the clamp changes nothing
    "tanh": lambda z: np.tanh(2.5 * z),
    "sigmoid": lambda z: 1.0 / (1.0 + np.exp(-np.clip(5.0 * z, -60.0, 60.0))),
    "relu": lambda z: np.where(z > 0.0, z, 0.0),
    "identity": lambda z: z,
}


def _sum(inputs: list[_Array], size: int) -> _Array:
    total: _Array = np.zeros(size)            # Python's sum() starts at 0 and adds left to right
    for x in inputs:
        total = total + x
    return total


def _max(inputs: list[_Array], size: int) -> _Array:
    if not inputs:
        return np.zeros(size)
    best = inputs[0]
    for x in inputs[1:]:
        best = np.where(x > best, x, best)      # max() keeps the first of equals
    return best


def _mean(inputs: list[_Array], size: int) -> _Array:
    return _sum(inputs, size) / len(inputs) if inputs else np.zeros(size)


#: The aggregations a network may use, as neat-python defines them, vectorized.
AGGREGATIONS: dict[str, Callable[[list[_Array], int], _Array]] = {"sum": _sum, "max": _max, "mean": _mean}
#: Each aggregation of a feed-forward network packed as its table computes it
#: (:data:`cga.controllers.recurrent.AGGREGATIONS`: never compensated).
FORWARD_AGGREGATIONS = {"sum": "plain-sum", "max": "max", "mean": "plain-mean"}
#: The vectorized aggregation of each packed one a feed-forward network may use.
_TABLE_AGGREGATIONS = {packed: AGGREGATIONS[name] for name, packed in FORWARD_AGGREGATIONS.items()}


@dataclass(frozen=True, slots=True)
class NEATConfig:
    """Settings of NEAT (the rest of neat-python's configuration is fixed in :func:`config_text`).

    Attributes:
        pop_size: genomes per generation (default 64, the GA's population, so a step
            costs what a GA generation costs and the budget is 351 generations).
        activation: every node's activation, one of :data:`ACTIVATIONS` (default tanh,
            as the CMA-ES network's units).
        aggregation: every node's aggregation, one of :data:`AGGREGATIONS` (default sum).
        conn_add_prob, conn_delete_prob, node_add_prob, node_delete_prob: structural
            mutation probabilities per genome (defaults 0.5, 0.5, 0.2, 0.2: the
            library's XOR example).
        weight_mutate_rate, weight_mutate_power, weight_replace_rate: weight mutation
            (0.8, 0.5, 0.1: the XOR example); biases mutate the same way.
        compatibility_threshold: the speciation distance (3.0: the XOR example).
        max_stagnation: generations without improvement before a species is removed
            (default 20, as the XOR example).
        species_elitism: species kept from stagnation (default 2, the XOR example).
        elitism: the best genomes of each species copied unchanged (default 2, the XOR example).
        survival_threshold: the fraction of each species that may reproduce (0.2).
        period: the control period in ticks of 10 ms (default 20 = 0.2 s: 2 cm of
            travel at 10.6 cm/s, or 20 degrees of spin, per decision; finer than the
            paper's 30-tick turn, and 1,250 decisions in the 25,000-tick timer).
        budget: evaluations of the run (default 22,464 = 64 x 351, the paper's).
    """

    pop_size: int = 64
    activation: str = "tanh"
    aggregation: str = "sum"
    conn_add_prob: float = 0.5
    conn_delete_prob: float = 0.5
    node_add_prob: float = 0.2
    node_delete_prob: float = 0.2
    weight_mutate_rate: float = 0.8
    weight_mutate_power: float = 0.5
    weight_replace_rate: float = 0.1
    compatibility_threshold: float = 3.0
    max_stagnation: int = 20
    species_elitism: int = 2
    elitism: int = 2
    survival_threshold: float = 0.2
    period: int = CONTROL_PERIOD_TICKS
    budget: int = PAPER_BUDGET

    def __post_init__(self) -> None:
        if not 2 <= self.pop_size <= 100_000:
            raise ValueError("pop_size must be between 2 and 100,000")
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {', '.join(ACTIVATIONS)}")
        if self.aggregation not in AGGREGATIONS:
            raise ValueError(f"aggregation must be one of {', '.join(AGGREGATIONS)}")
        for name in ("conn_add_prob", "conn_delete_prob", "node_add_prob", "node_delete_prob",
                     "weight_mutate_rate", "weight_replace_rate", "survival_threshold"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be a probability in [0, 1]")
        if not 0.0 <= self.weight_mutate_power <= 100.0:
            raise ValueError("weight_mutate_power must be between 0 and 100")
        if not 0.0 < self.compatibility_threshold <= 1000.0:
            raise ValueError("compatibility_threshold must be above 0 and at most 1000")
        for name in ("max_stagnation", "species_elitism", "elitism"):
            if not 0 <= getattr(self, name) <= 100_000:
                raise ValueError(f"{name} must be between 0 and 100,000")
        check_period(self.period)
        check_budget(self.budget)


@dataclass(frozen=True, slots=True)
class RecurrentNEATConfig(NEATConfig):
    """Settings of recurrent NEAT: :class:`NEATConfig`'s, the same defaults; ``aggregation``
    is ``sum`` or ``max`` (those of :data:`cga.controllers.recurrent.AGGREGATIONS`)."""

    def __post_init__(self) -> None:
        NEATConfig.__post_init__(self)
        offered = [name for name in AGGREGATIONS if name in PACKED_AGGREGATIONS]
        if self.aggregation not in offered:
            raise ValueError(f"a recurrent network's aggregation must be one of {', '.join(offered)}")


def config_text(cfg: NEATConfig, feed_forward: bool = True) -> str:
    """neat-python's configuration file for ``cfg`` (all four sections); ``feed_forward``
    False lets connections form cycles (recurrent NEAT)."""
    mutation = (f"mutate_power = {cfg.weight_mutate_power!r}\n"
                f"{{0}}_mutate_rate = {cfg.weight_mutate_rate!r}\n{{0}}_replace_rate = {cfg.weight_replace_rate!r}\n")
    floats = "".join(f"{name}_init_mean = 0.0\n{name}_init_stdev = 1.0\n{name}_max_value = 30.0\n"
                     f"{name}_min_value = -30.0\n{name}_" + mutation.format(name) for name in ("bias", "weight"))
    return f"""[NEAT]
fitness_criterion = max
fitness_threshold = 1e300
pop_size = {cfg.pop_size}
reset_on_extinction = True
no_fitness_termination = True

[DefaultGenome]
num_inputs = {INPUTS}
num_outputs = {OUTPUTS}
num_hidden = 0
feed_forward = {feed_forward}
initial_connection = full
activation_default = {cfg.activation}
activation_mutate_rate = 0.0
activation_options = {cfg.activation}
aggregation_default = {cfg.aggregation}
aggregation_mutate_rate = 0.0
aggregation_options = {cfg.aggregation}
{floats}response_init_mean = 1.0
response_init_stdev = 0.0
response_max_value = 30.0
response_min_value = -30.0
response_mutate_power = 0.0
response_mutate_rate = 0.0
response_replace_rate = 0.0
enabled_default = True
enabled_mutate_rate = 0.01
compatibility_disjoint_coefficient = 1.0
compatibility_weight_coefficient = 0.5
conn_add_prob = {cfg.conn_add_prob!r}
conn_delete_prob = {cfg.conn_delete_prob!r}
node_add_prob = {cfg.node_add_prob!r}
node_delete_prob = {cfg.node_delete_prob!r}

[DefaultSpeciesSet]
compatibility_threshold = {cfg.compatibility_threshold!r}

[DefaultStagnation]
species_fitness_func = max
max_stagnation = {cfg.max_stagnation}
species_elitism = {cfg.species_elitism}

[DefaultReproduction]
elitism = {cfg.elitism}
survival_threshold = {cfg.survival_threshold!r}
min_species_size = 2
"""


@contextmanager
def private_random(rnd: random.Random) -> Iterator[None]:
    """Point every loaded ``neat`` module's use of the global :mod:`random` at ``rnd`` meanwhile.

    A module attribute that is the :mod:`random` module becomes ``rnd``; one that is a
    function of the global generator imported by name (``from random import gauss``)
    becomes ``rnd``'s method of that name.  All are put back on leaving.
    """
    shared = getattr(random, "_inst")  # noqa: B009  (private: mypy knows no random._inst)
    saved: list[tuple[Any, str, Any]] = []
    try:
        for name, module in list(sys.modules.items()):
            if module is None or not (name == "neat" or name.startswith("neat.")):
                continue
            for attr, value in list(vars(module).items()):
                if value is random:
                    saved.append((module, attr, value))
                    setattr(module, attr, rnd)
                elif getattr(value, "__self__", None) is shared:
                    saved.append((module, attr, value))
                    setattr(module, attr, getattr(rnd, value.__name__))
        yield
    finally:
        for module, attr, value in reversed(saved):
            setattr(module, attr, value)


def tabulate_network(net: np.ndarray) -> np.ndarray:
    """A packed feed-forward network's policy table, ``(20402,)`` int8: its outputs on every
    sensor state (:func:`table_outputs`) thresholded (:func:`cga.controllers.network.actions_of`)."""
    return actions_of(*table_outputs(net))


def table_outputs(net: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A packed feed-forward network's two outputs (the left motor's, the right's) on every
    sensor state at once, ``(20402,)`` float64 each (the network of :func:`pack_network`, its
    aggregations :data:`FORWARD_AGGREGATIONS`).

    Each evaluated node, in order, is ``activation(bias + response * aggregation(value_i *
    weight_i))`` with :data:`ACTIVATIONS` and :data:`AGGREGATIONS` (NumPy's ``tanh`` and
    ``exp``); a value not yet set (an output no path reaches) is 0, as in the library's
    ``activate``.  The kernel's read of the same network (:func:`cga.controllers.recurrent.forward`)
    makes the same operations in the same order but for the C library's ``tanh`` and ``exp``.
    """
    size = STATES[Sensing.READING]
    values: dict[int, np.ndarray] = {k: READINGS[:, i] for i, k in enumerate(INPUT_VALUES)}
    evaluated = int(net[1])
    row, link = HEADER, HEADER + EVAL_FIELDS * evaluated
    for _ in range(evaluated):
        target, activation, aggregation, links = (int(v) for v in net[row:row + 4])
        bias, response = float(net[row + 4]), float(net[row + 5])
        inputs = [values.get(int(net[link + 2 * j]), np.zeros(size)) * float(net[link + 2 * j + 1])
                  for j in range(links)]
        try:
            s = _TABLE_AGGREGATIONS[PACKED_AGGREGATIONS[aggregation]](inputs, size)
            values[target] = ACTIVATIONS[PACKED_ACTIVATIONS[activation]](bias + response * s)
        except KeyError as exc:
            raise ValueError(f"a feed-forward NEAT network does not use {exc.args[0]}") from None
        row += EVAL_FIELDS
        link += 2 * links
    left, right = (values.get(k, np.zeros(size)) for k in OUTPUT_VALUES)
    return left, right


class NEATMethod(ReplayedSearch[NEATConfig]):
    """NEAT behind the method interface: a step is one neat-python generation.

    The batch is the population's genomes in the order of their keys, packed, ``(n,
    NETWORK_SIZE)`` float64 (:func:`pack_network`); the best so far is kept as its policy
    table ``(20402,)`` int8 (:func:`tabulate_network`).  The library may change the
    population's size a little from generation to generation (its spawn amounts are
    rounded), so a step asks for what the population has, or what the budget has left.

    Args:
        config: the settings.
        seed: the run's seed sequence.
    """

    shape: tuple[int, ...] = (NETWORK_SIZE,)
    dtype: type = np.float64
    #: Whether the library's networks are feed-forward (False: recurrent NEAT).
    feed_forward = True

    def _start(self) -> None:
        import neat  # type: ignore[import-untyped]
        import neat.nn  # type: ignore[import-untyped]

        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "neat.ini"
            path.write_text(config_text(self.config, self.feed_forward), encoding="utf-8")
            self.neat_config = neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                                           neat.DefaultStagnation, str(path))
        genome = self.neat_config.genome_config
        self._activations = {genome.activation_defs.get(n): n for n in ACTIVATIONS}
        self._aggregations = {genome.aggregation_function_defs.get(n): FORWARD_AGGREGATIONS[n] if self.feed_forward
                              else n for n in AGGREGATIONS}
        # The first population: from the run's seed itself (the steps use its children).
        first = int(self.seed.generate_state(1, np.uint64)[0])
        with private_random(random.Random(first)):
            self.population = neat.Population(self.neat_config)
        self._step_seed = 0
        self._genomes: list[Any] = []

    def _size(self) -> int:
        return len(self.population.population)

    def encode(self, genomes: list[Any]) -> np.ndarray:
        """The batch of ``genomes`` (neat-python genomes of this run's configuration): their
        networks packed (:func:`pack_network`)."""
        import neat.nn  # type: ignore[import-untyped]

        kind = neat.nn.FeedForwardNetwork if self.feed_forward else neat.nn.RecurrentNetwork
        out = np.empty((len(genomes), NETWORK_SIZE))
        for i, genome in enumerate(genomes):
            out[i] = pack_network(kind.create(genome, self.neat_config), self._activations, self._aggregations)
        return out

    def _kept(self, controller: np.ndarray) -> np.ndarray:
        """The best so far as the run's folder records it: a feed-forward network's policy
        table, a recurrent network as packed."""
        return tabulate_network(controller) if self.feed_forward else controller.copy()

    def _propose(self, rng: np.random.Generator, n: int) -> np.ndarray:
        self._step_seed = int(rng.integers(0, 2**63))
        self._genomes = [g for _, g in sorted(self.population.population.items())][:n]
        if self._needed == -1:
            return self.encode(self._genomes)
        batch: np.ndarray = np.zeros((n, *self.shape), dtype=self.dtype)   # a replay: only the best so far
        if self._needed is not None:
            batch[self._needed] = self.encode([self._genomes[self._needed]])[0]
        return batch

    def _learn(self, batch: np.ndarray, fitness: np.ndarray) -> None:
        for genome, f in zip(self._genomes, fitness.tolist()):
            genome.fitness = f

        def assigned(genomes: list[Any], config: Any) -> None:
            """The fitness was set from the batch's scores."""

        with private_random(random.Random(self._step_seed)):
            self.population.run(assigned, 1)

    def decode(self, batch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A batch (packed networks, or policy tables) as the reactive evaluator's ``(actions, lengths)``."""
        return decode(self.config, batch)


def decode(settings: NEATConfig, batch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A search's batch of packed feed-forward networks ``(n, NETWORK_SIZE)`` float64, or the
    policy tables ``(n, 20402)`` int8 of the best so far, as the reactive evaluator's
    ``(actions, lengths)``: the tables (:func:`tabulate_network` of each network), each
    action held ``settings.period``."""
    batch = np.asarray(batch)
    if batch.dtype == np.float64:
        batch = np.array([tabulate_network(net) for net in batch], dtype=np.int8).reshape(len(batch), -1)
    return policy_arrays(batch, settings.period)


def readable(net: np.ndarray) -> bool:
    """Whether the compiled evaluator may read the packed feed-forward network ``net`` at each
    decision and get its table's actions: both outputs provably within
    :data:`cga.controllers.network.GUARD` of the table's (:func:`cga.controllers.recurrent.forward_error`),
    so an output the kernel decides (not within the guard of a threshold) is on the table's side."""
    return max(forward_error(net)) < GUARD


def policies(settings: NEATConfig, batch: np.ndarray) -> tuple[np.ndarray, np.ndarray, int] | None:
    """A search's batch of packed networks as the networks the compiled evaluator reads at
    each decision instead of their tables, which of them it may read (:func:`readable`), and
    the period; None for policy tables (the best so far), which run as tables."""
    batch = np.asarray(batch)
    if batch.dtype != np.float64:
        return None
    return batch, np.array([readable(net) for net in batch], dtype=bool), settings.period


def neat_method(settings: NEATConfig, seed: np.random.SeedSequence, budget: int) -> NEATMethod:
    """The registry's factory: NEAT with ``settings`` and ``budget`` evaluations."""
    return NEATMethod(replace(settings, budget=budget), seed)


def pack_network(network: Any, activations: dict[Any, str], aggregations: dict[Any, str]) -> np.ndarray:
    """A :class:`neat.nn.FeedForwardNetwork`'s or :class:`neat.nn.RecurrentNetwork`'s packed
    vector (:func:`cga.controllers.recurrent.pack`):
    its inputs (S1/100, S3/100, bumper) are values 0-2, its outputs (left, right) 3 and 4,
    every other node the library names (evaluated, or a link's source) 5 on in the
    order of their keys; the evaluated nodes in the library's order.

    Args:
        network: the library's network.
        activations, aggregations: the packed name of each of the library's functions
            (:data:`cga.controllers.recurrent.ACTIVATIONS`, :data:`~cga.controllers.recurrent.AGGREGATIONS`).
    """
    index = {k: i for k, i in zip(network.input_nodes, INPUT_VALUES)} | dict(zip(network.output_nodes, OUTPUT_VALUES))
    others = {node for node, *_ in network.node_evals} | {i for *_, links in network.node_evals for i, _ in links}
    for k in sorted(others - set(index)):
        index[k] = len(index)
    evals = [(index[node], activations[act], aggregations[agg], float(bias), float(response),
              [(index[i], float(w)) for i, w in links])
             for node, act, agg, bias, response, links in network.node_evals]
    return pack(evals, len(index))


class RecurrentNEATMethod(NEATMethod):
    """Recurrent NEAT behind the method interface: :class:`NEATMethod` with the library's
    ``feed_forward = False``; the batch is the genomes' packed recurrent networks ``(n,
    NETWORK_SIZE)`` float64 (:func:`pack_network`), and the best so far is kept as its
    packed network."""

    feed_forward = False

    def decode(self, batch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A batch of packed networks as the reactive evaluator's ``(actions, lengths)`` (the
        networks themselves go beside them)."""
        return decode_recurrent(self.config, batch)


def recurrent_neat_method(settings: RecurrentNEATConfig, seed: np.random.SeedSequence, budget: int) -> RecurrentNEATMethod:
    """The registry's factory: recurrent NEAT with ``settings`` and ``budget`` evaluations."""
    return RecurrentNEATMethod(replace(settings, budget=budget), seed)
