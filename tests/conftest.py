"""Shared fixtures: Figure 1's chromosome, arenas, a seeded generator."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cga.machine.programfile import load_program
from cga.machine.program import Program
from cga.world.arena import Arena, load_layout

DATA = Path(__file__).parent / "data"


@pytest.fixture
def figure1_text() -> str:
    return (DATA / "figure1.scm").read_text()


@pytest.fixture
def figure1() -> Program:
    return load_program(DATA / "figure1.scm")


@pytest.fixture
def empty_arena() -> Arena:
    return Arena("empty", ())


@pytest.fixture(params=["1", "2", "3"])
def paper_arena(request: pytest.FixtureRequest) -> Arena:
    return load_layout(request.param)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
