"""NEAT through neat-python: its networks tabulated, or stepped when recurrent, as the library computes them;
private randomness."""

from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cga.config import build
from cga.controllers.network import GUARD, READINGS, action_index, motor_sign
from cga.errors import InputError
from cga.controllers.reactive_executor import NetworkStep
from cga.controllers.recurrent import NETWORK_SIZE, activate, forward, forward_error, pack
from cga.methods.neat_method import (NEATConfig, NEATMethod, RecurrentNEATConfig, RecurrentNEATMethod, config_text,
                                     neat_method, private_random, readable, table_outputs, tabulate_network)
from tests.methods.helpers import fingerprint
from tests.methods.neuro import drive, evaluator_of, reactive_evaluate


def _library_table(method: NEATMethod, genome: object) -> np.ndarray:
    import neat.nn

    net = neat.nn.FeedForwardNetwork.create(genome, method.neat_config)
    out = []
    for s1, s3, bumped in READINGS.tolist():
        left, right = net.activate([s1, s3, bumped])
        out.append(action_index(motor_sign(left), motor_sign(right)))
    return np.array(out, dtype=np.int8)


@pytest.mark.parametrize(("activation", "aggregation"), [("tanh", "sum"), ("sigmoid", "max"),
                                                         ("relu", "mean"), ("identity", "sum")])
def test_tables_equal_the_librarys_activate_on_every_state(activation: str, aggregation: str) -> None:
    """On genomes that have grown hidden nodes, and on a first-generation one."""
    method = NEATMethod(NEATConfig(pop_size=16, budget=16 * 6, activation=activation, aggregation=aggregation,
                                   node_add_prob=0.9, conn_add_prob=0.9), np.random.SeedSequence(3))
    drive(method, evaluator_of(method, reactive_evaluate()), steps=5)
    genomes = sorted(method.population.population.values(), key=lambda g: (-len(g.nodes), g.key))[:2]
    assert len(genomes[0].nodes) > 2                    # at least one hidden node besides the 2 outputs
    first = NEATMethod(NEATConfig(pop_size=2, activation=activation, aggregation=aggregation),
                       np.random.SeedSequence(0))
    for m, genome in [(method, genomes[0]), (method, genomes[1]),
                      (first, next(iter(first.population.population.values())))]:
        table = tabulate_network(m.encode([genome])[0])
        assert np.array_equal(table, _library_table(m, genome))
    assert len(np.unique([tabulate_network(net) for net in method.encode(genomes)])) > 1


def test_two_runs_interleaved_give_the_bytes_of_the_two_in_turn() -> None:
    reactive = reactive_evaluate()
    seeds = [np.random.SeedSequence(7, spawn_key=(0, r)) for r in range(2)]
    alone = []
    for seed in seeds:
        method = neat_method(NEATConfig(pop_size=16), seed, 96)
        alone.append(b"".join(drive(method, evaluator_of(method, reactive))) + fingerprint(method.history))
    a, b = (neat_method(NEATConfig(pop_size=16), seed, 96) for seed in seeds)
    asked: list[list[bytes]] = [[], []]
    while not (a.done and b.done):
        for i, m in enumerate((a, b)):
            if not m.done:
                asked[i] += drive(m, evaluator_of(m, reactive), steps=1)
    together = [b"".join(asked[i]) + fingerprint(m.history) for i, m in enumerate((a, b))]
    assert together == alone and alone[0] != alone[1]


def test_the_library_config_carries_the_settings() -> None:
    text = config_text(NEATConfig(pop_size=40, conn_add_prob=0.25, activation="sigmoid"))
    assert "pop_size = 40\n" in text and "conn_add_prob = 0.25\n" in text
    assert "activation_options = sigmoid\n" in text and "num_inputs = 3\n" in text and "num_outputs = 2\n" in text
    method = NEATMethod(NEATConfig(pop_size=40), np.random.SeedSequence(0))
    assert method.neat_config.pop_size == 40 and method.neat_config.genome_config.feed_forward
    assert len(method.population.population) == 40
    assert method.ask()[0].shape == (40, NETWORK_SIZE)


@pytest.mark.parametrize("bad", [{"activation": "sin"}, {"aggregation": "product"}, {"pop_size": 1},
                                 {"conn_add_prob": 1.5}, {"period": 0}])
def test_bad_settings_are_refused(bad: dict[str, object]) -> None:
    with pytest.raises(ValueError):
        NEATConfig(**bad)  # type: ignore[arg-type]


_RUN = """
import hashlib, sys
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from cga.methods.neat_method import NEATConfig, NEATMethod
from tests.methods.helpers import fingerprint
from tests.methods.neuro import drive, evaluator_of, reactive_evaluate
m = NEATMethod(NEATConfig(pop_size=16, budget=80, node_add_prob=0.9, conn_add_prob=0.9), np.random.SeedSequence(3))
asked = b"".join(drive(m, evaluator_of(m, reactive_evaluate())))
sys.stdout.write(hashlib.sha256(asked + fingerprint(m.history)).hexdigest())
"""


def test_a_run_does_not_depend_on_pythons_hash_seed() -> None:
    """Workers are other processes, each with its own string-hash seed: the run must not see it."""
    root = Path(__file__).resolve().parents[2]
    digests = {subprocess.run([sys.executable, "-c", _RUN], cwd=root, capture_output=True, text=True, check=True,
                              env={**os.environ, "PYTHONHASHSEED": str(h), "PYTHONPATH": str(root)}).stdout
               for h in (1, 2)}
    assert len(digests) == 1 and len(digests.pop()) == 64


def test_settings_come_from_toml_with_unknown_keys_and_bad_values_named() -> None:
    assert build(NEATConfig, {"pop_size": 32, "period": 10}) == NEATConfig(pop_size=32, period=10)
    with pytest.raises(InputError, match="'neat.pop_sise'.*unknown key"):
        build(NEATConfig, {"pop_sise": 32}, "study.toml", "neat.")
    with pytest.raises(InputError, match="'neat.compatibility_threshold'"):
        build(NEATConfig, {"compatibility_threshold": 0.0}, "study.toml", "neat.")


@pytest.mark.parametrize(("activation", "aggregation"), [("tanh", "sum"), ("sigmoid", "max"), ("tanh", "mean")])
def test_the_kernels_read_of_a_network_is_within_its_error_bound_of_the_table(activation: str,
                                                                             aggregation: str) -> None:
    """:func:`forward` with the C library's tanh and exp (what the kernel compiles) against
    the table's NumPy outputs on every sensor state of grown networks: many outputs differ
    in their last bits, none by more than :func:`forward_error`'s bound, and the bound lies
    far below the guard, so the kernel reads them all (issue 24)."""
    method, genomes = _grown_genomes(activation, aggregation, 21, 4, feed_forward=True)
    differ = 0
    for genome in genomes:
        net = method.encode([genome])[0]
        assert int(net[1]) > 2 and np.array_equal(tabulate_network(net), _library_table(method, genome))
        left, right = table_outputs(net)
        bounds = forward_error(net)
        assert max(bounds) < GUARD / 10 and readable(net)
        values = np.zeros(int(net[0]))
        for state in range(0, len(READINGS), 3):
            s1, s3, bumped = READINGS[state]
            read = forward(net, values, round(s1 * 100), round(s3 * 100), bumped > 0)
            for out, table, bound in zip(read, (left[state], right[state]), bounds):
                assert abs(out - table) <= bound
                differ += out != table
    assert differ > 100
    cma_like = pack([(3, "plain-tanh", "plain-sum", 0.0, 1.0, [(0, 1.0)])], 5)     # not a NEAT unit
    with pytest.raises(ValueError, match="does not use plain-tanh"):
        tabulate_network(cma_like)


# ------------------------------------------------------------ recurrent NEAT (issue 24)


def _grown_genomes(activation: str, aggregation: str, seed: int, count: int,
                   feed_forward: bool = False) -> tuple[NEATMethod, list[object]]:
    """The library's configuration with ``feed_forward = False`` (or True), and ``count``
    genomes mutated 40 times each (hidden nodes; cycles and self-loops where recurrent),
    from a private generator."""
    import neat
    import neat.nn

    kind, settings = (NEATMethod, NEATConfig) if feed_forward else (RecurrentNEATMethod, RecurrentNEATConfig)
    method = kind(settings(pop_size=2, activation=activation, aggregation=aggregation, node_add_prob=0.6,
                           conn_add_prob=0.9), np.random.SeedSequence(seed))
    config = method.neat_config
    genomes = []
    with private_random(random.Random(seed)):
        for key in range(count):
            genome = neat.DefaultGenome(key)
            genome.configure_new(config.genome_config)
            for _ in range(40):
                genome.mutate(config.genome_config)
            genomes.append(genome)
    return method, genomes


@pytest.mark.parametrize(("activation", "aggregation"), [("tanh", "sum"), ("sigmoid", "max"),
                                                         ("relu", "sum"), ("identity", "max")])
def test_a_recurrent_step_is_the_librarys_activate_bit_for_bit(activation: str, aggregation: str) -> None:
    """Over 200 steps of random readings, each output equal (nan included) and the action
    the runner picks from them; the genomes do hold cycles and hidden nodes."""
    import neat.nn

    method, genomes = _grown_genomes(activation, aggregation, 11, 12)
    rng = np.random.default_rng(12)
    loops = hidden = 0
    for genome in genomes:
        library = neat.nn.RecurrentNetwork.create(genome, method.neat_config)
        packed = method.encode([genome])[0]
        step = NetworkStep(packed)
        links = {(i, node) for node, *_, inputs in library.node_evals for i, _ in inputs}
        loops += any(i == o for i, o in links)
        hidden += any(node > 1 for node, *_ in library.node_evals)
        for s1, s3, bumped in zip(rng.integers(0, 101, 200), rng.integers(0, 101, 200), rng.random(200) < 0.2):
            left, right = library.activate([s1 / 100.0, s3 / 100.0, float(bumped)])
            ours = activate(packed, np.array(step.previous), np.array(step.current), int(s1), int(s3), bool(bumped))
            assert np.array_equal([left, right], ours, equal_nan=True)
            assert step(int(s1), int(s3), bool(bumped)) == action_index(motor_sign(left), motor_sign(right))
    assert loops >= 3 and hidden >= 3


def test_recurrent_neat_runs_the_library_with_cycles_allowed_and_packs_its_batch() -> None:
    method = RecurrentNEATMethod(RecurrentNEATConfig(pop_size=8), np.random.SeedSequence(0))
    assert not method.neat_config.genome_config.feed_forward
    assert "feed_forward = False\n" in config_text(RecurrentNEATConfig(), feed_forward=False)
    batch, _ = method.ask()
    assert batch.shape == (8, NETWORK_SIZE) and batch.dtype == np.float64
    # a first genome: every input to both outputs and each output to itself (the library's
    # "full" when recurrent), no hidden node
    assert batch[0, 0] == 5 and batch[0, 1] == 2 and batch[0, 2] == 8
    with pytest.raises(ValueError, match="aggregation must be one of sum, max"):
        RecurrentNEATConfig(aggregation="mean")
