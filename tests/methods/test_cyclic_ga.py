"""The cyclic GA behind the method interface: the very run of CyclicGA.run()."""

from __future__ import annotations


import numpy as np

from cga.methods.checkpoint import ga_arrays, save_checkpoint
from cga.methods.ga import CyclicGA, GAConfig
from cga.methods import CyclicGAMethod, run
from tests.methods.helpers import fingerprint


def test_the_adapters_history_is_cyclic_gas_bit_for_bit(evaluate) -> None:
    config = GAConfig(population=24, generations=12)
    seed = np.random.SeedSequence(21, spawn_key=(0, 1))
    ga = CyclicGA(config, evaluate, seed)
    ga.run()
    method = CyclicGAMethod(config, seed)
    history = run(method, evaluate)
    assert fingerprint(history) == fingerprint(ga.history)
    assert [r.row() for r in history] == [r.row() for r in ga.history]
    assert method.ga.population.tobytes() == ga.population.tobytes()
    assert method.evaluations == ga.evaluations == method.budget == 24 * 13


def test_the_adapters_state_is_the_checkpoints(tmp_path, evaluate) -> None:
    config = GAConfig(population=16, generations=5)
    method = CyclicGAMethod(config, np.random.SeedSequence(2))
    for _ in range(3):
        method.tell(evaluate(*method.ask()))
    save_checkpoint(tmp_path, method.ga, "s")
    with np.load(next(tmp_path.glob("checkpoint-*.npz")), allow_pickle=False) as z:
        saved = {k: z[k] for k in z.files}
    state = method.state()
    assert (state["generation"], state["evaluations"]) == (2, 48)
    assert sorted(saved) == sorted(set(state) - {"generation", "evaluations"}) == sorted(ga_arrays(method.ga))
    for name, array in saved.items():
        assert np.asarray(state[name]).tobytes() == array.tobytes(), name
