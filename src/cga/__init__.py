"""cga: cyclic genetic algorithms that evolve multi-loop robot programs.

An implementation of Parker and Georgescu, "Using Cyclic Genetic Algorithms to
Evolve Multi-Loop Control Programs".  The public API:

* machine code and programs: :mod:`cga.machine.isa`, :class:`Program`, :class:`Gene`,
  :func:`load_program`;
* the world: :class:`Arena`, :func:`load_layout`, :class:`RobotModel`;
* evaluation: :func:`run_program` (the reference), :class:`Evaluation`;
* evolution: :class:`CyclicGA`, :class:`GAConfig`;
* the experiment: :class:`ExperimentConfig`, :func:`reproduce`.
"""

import os

# cga spreads work over processes and its kernel's own threads; BLAS threads on top of
# those only contend.  CMA-ES's eigendecomposition of a 26 x 26 covariance took 33 ms a
# step with OpenBLAS's threads in a study's workers on 2 cores, 1.8 ms with one
# (benchmarks/neuro.py).  This takes effect when cga is imported before NumPy, as by the
# ``cga`` command and its workers; a value the user set is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import importlib
from typing import TYPE_CHECKING, Any

#: Where each public name lives.  They are imported on first use (PEP 562), so that
#: ``import cga`` and ``cga --help`` load no NumPy-heavy module, matplotlib, numba
#: or scipy until a command needs them.
_NAMES = {
    "Arena": "cga.world.arena",
    "CyclicGA": "cga.methods.ga",
    "Evaluation": "cga.world.evaluation",
    "ExperimentConfig": "cga.experiments.experiment",
    "GAConfig": "cga.methods.ga",
    "Gene": "cga.machine.program",
    "Program": "cga.machine.program",
    "RobotModel": "cga.world.robot",
    "fitness": "cga.world.evaluation",
    "load_layout": "cga.world.arena",
    "load_program": "cga.machine.programfile",
    "reproduce": "cga.experiments.experiment",
    "run_program": "cga.machine.executor",
}

if TYPE_CHECKING:
    from cga.world.evaluation import Evaluation, fitness
    from cga.machine.executor import run_program
    from cga.experiments.experiment import ExperimentConfig, reproduce
    from cga.methods.ga import CyclicGA, GAConfig
    from cga.machine.program import Gene, Program
    from cga.machine.programfile import load_program
    from cga.world.arena import Arena, load_layout
    from cga.world.robot import RobotModel


def __getattr__(name: str) -> Any:
    module = _NAMES.get(name)
    if module is None:
        raise AttributeError(f"module 'cga' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_NAMES))


__all__ = [
    "Arena",
    "CyclicGA",
    "Evaluation",
    "ExperimentConfig",
    "GAConfig",
    "Gene",
    "Program",
    "RobotModel",
    "fitness",
    "load_layout",
    "load_program",
    "reproduce",
    "run_program",
]
__version__ = "0.1.0"
