"""Helpers of the method tests: small runs of each method, a cheap evaluator, a record's bytes."""

from __future__ import annotations

import io
from collections.abc import Callable, Mapping

import numpy as np

from cga.methods.checkpoint import history_arrays
from cga.methods.ga import GAConfig, GenerationRecord, Scores
from cga.methods import CyclicGAMethod, Method, OnePlusLambda, OnePlusLambdaConfig, RandomSearch, RandomSearchConfig
from cga.methods.map_elites import MapElites, MapElitesConfig
from cga.methods.novelty_search import NoveltySearch, NoveltySearchConfig

MakeMethod = Callable[[np.random.SeedSequence], Method]

#: Each method with a budget of 128 evaluations in batches of 16.
SMALL: dict[str, MakeMethod] = {
    "cga": lambda seed: CyclicGAMethod(GAConfig(population=16, generations=7), seed),
    "random": lambda seed: RandomSearch(RandomSearchConfig(batch=16, budget=128), seed),
    "es": lambda seed: OnePlusLambda(OnePlusLambdaConfig(children=15, initial=16, budget=128), seed),
    "es-no-reevaluation": lambda seed: OnePlusLambda(
        OnePlusLambdaConfig(children=16, initial=16, budget=128, reevaluate_parent=False), seed),
    "novelty": lambda seed: NoveltySearch(NoveltySearchConfig(population=16, window=2, budget=128), seed),
    "map-elites": lambda seed: MapElites(MapElitesConfig(batch=16, budget=128), seed),
}


def toy_evaluate(population: np.ndarray, keys: np.ndarray) -> Scores:
    """A cheap evaluator for budget counting: forward-motor instructions plus a key term."""
    f = (population[:, :, 1:] == 0b000000101).sum(axis=(1, 2)).astype(float) + (keys % 7) / 10.0
    zeros = np.zeros(len(population))
    return Scores(f, zeros, np.full(len(population), np.nan), zeros, zeros)


def fingerprint(history: list[GenerationRecord]) -> bytes:
    """Every field of every record, as bytes."""
    return b"".join(name.encode() + a.tobytes() for name, a in history_arrays(history).items())


def through_npz(state: Mapping[str, np.ndarray | int]) -> dict[str, np.ndarray]:
    """A method's state written to an ``.npz`` and read back as a checkpoint reads it (no pickle)."""
    buf = io.BytesIO()
    np.savez(buf, **state)
    with np.load(io.BytesIO(buf.getvalue()), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def assert_same_state(after: Mapping[str, np.ndarray | int], expected: Mapping[str, np.ndarray | int]) -> None:
    """The two states have the same names and the same bytes under each."""
    assert sorted(after) == sorted(expected)
    for name in expected:
        assert np.asarray(after[name]).tobytes() == np.asarray(expected[name]).tobytes(), name
