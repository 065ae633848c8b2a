"""Shared fixtures: Figure 1's chromosome, arenas, a seeded generator."""

from __future__ import annotations

import gc
from pathlib import Path

import numpy as np
import pytest

from cga.machine.programfile import load_program
from cga.machine.program import Program
from cga.world.arena import Arena, load_layout

DATA = Path(__file__).parent / "data"


def pytest_collection_finish(session: pytest.Session) -> None:
    """Move what the session holds once collected (modules, numba's compiled kernels, the
    test items) out of the garbage collector's sight: its full collections then walk only
    what the tests make.  The differential tests make millions of short-lived event tuples,
    and each full collection walked everything: the plain light test alone took 35.6 s
    before and 26.6 s after (means of 2; ``benchmarks/suite.py`` measures whole files).
    Nothing a test checks depends on when garbage is collected."""
    gc.collect()
    gc.freeze()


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
