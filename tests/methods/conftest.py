"""Fixtures of the method tests: a small evaluator and small runs of each method."""

from __future__ import annotations

import numpy as np
import pytest

from cga.scoring.fast import FastEvaluator
from cga.methods.ga import Evaluate
from cga.world.arena import load_layout
from cga.world.robot import RobotModel
from tests.methods.helpers import SMALL, MakeMethod


@pytest.fixture(scope="session")
def evaluate() -> Evaluate:
    """The paper's evaluation in configuration 2 with a timer of 2,500 ticks (a tenth)."""
    return FastEvaluator(load_layout(2), RobotModel(timer_ticks=2500.0))


@pytest.fixture
def noise_free(evaluate: Evaluate) -> Evaluate:
    """``evaluate`` with every key 0: the fitness is a function of the program alone."""
    return lambda population, keys: evaluate(population, np.zeros_like(keys))


@pytest.fixture(params=sorted(SMALL))
def make_method(request: pytest.FixtureRequest) -> MakeMethod:
    return SMALL[request.param]
