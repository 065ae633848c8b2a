"""Helpers of the neuroevolution tests: small CMA-ES and NEAT runs and their evaluator."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cga.controllers.reactive import Sensing
from cga.scoring.fast.evaluator import ReactiveEvaluator
from cga.methods.ga import Evaluate, Scores
from cga.methods.cma_es import CMAESConfig, CMAESMethod, RecurrentCMAESMethod, networks
from cga.methods.neat_method import NEATConfig, NEATMethod, RecurrentNEATConfig, RecurrentNEATMethod
from cga.methods.replayed import ReplayedSearch
from cga.world.arena import load_layout
from cga.world.robot import RobotModel

MakeNeuro = Callable[[np.random.SeedSequence], CMAESMethod | NEATMethod]

#: Each neuroevolution method with a budget of 100 evaluations, not a whole number of steps.
NEURO: dict[str, MakeNeuro] = {
    "cma-es": lambda seed: CMAESMethod(CMAESConfig(budget=100), seed),           # 7 x 13 + 9
    "neat": lambda seed: NEATMethod(NEATConfig(pop_size=16, budget=100), seed),   # ~6 x 16 + the rest
    "neat-recurrent": lambda seed: RecurrentNEATMethod(RecurrentNEATConfig(pop_size=16, budget=100), seed),
    "cma-es-recurrent": lambda seed: RecurrentCMAESMethod(CMAESConfig(budget=100), seed),   # 6 x 15 + 10
}


def sensing_of(method: CMAESMethod | NEATMethod) -> Sensing:
    """What the method's controllers read: a recurrent network, or a policy over the reading."""
    return Sensing.RECURRENT if isinstance(method, (RecurrentNEATMethod, RecurrentCMAESMethod)) else Sensing.READING


def networks_of(method: CMAESMethod | NEATMethod, batch: np.ndarray) -> np.ndarray | None:
    """The packed networks that go beside a decoded batch (recurrent NEAT's batch itself,
    recurrent CMA-ES's weights packed)."""
    if isinstance(method, RecurrentCMAESMethod):
        return networks(method.config, batch)
    return batch if sensing_of(method) is Sensing.RECURRENT else None


def reactive_evaluate(timer_ticks: float = 2000.0) -> ReactiveEvaluator:
    """Configuration 2 with a short timer (a twelfth of the paper's), for reactive policies."""
    return ReactiveEvaluator(load_layout(2), Sensing.READING, RobotModel(timer_ticks=timer_ticks))


def evaluator_of(method: CMAESMethod | NEATMethod, reactive: ReactiveEvaluator) -> Evaluate:
    """Scores ``method``'s batches: decode, then the compiled evaluator (``reactive``'s
    trials, for what the method's controllers read)."""
    fast = reactive if reactive.sensing is sensing_of(method) else ReactiveEvaluator(reactive.trials, sensing_of(method))

    def evaluate(batch: np.ndarray, keys: np.ndarray) -> Scores:
        return fast(*method.decode(batch), keys, networks_of(method, batch))

    return evaluate


def drive(method: ReplayedSearch, evaluate: Evaluate, steps: int | None = None) -> list[bytes]:
    """Ask, evaluate and tell until done (or ``steps`` steps); the bytes asked each step."""
    asked = []
    while not method.done and (steps is None or len(asked) < steps):
        batch, keys = method.ask()
        asked.append(batch.tobytes() + keys.tobytes())
        method.tell(evaluate(batch, keys))
    return asked
