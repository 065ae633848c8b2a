"""cga: cyclic genetic algorithms that evolve multi-loop robot programs.

An implementation of Parker and Georgescu, "Using Cyclic Genetic Algorithms to
Evolve Multi-Loop Control Programs".  The public API:

* machine code and programs: :mod:`cga.isa`, :class:`Program`, :class:`Gene`,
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

from cga.evaluation import Evaluation, fitness  # noqa: E402
from cga.executor import run_program  # noqa: E402
from cga.experiment import ExperimentConfig, reproduce  # noqa: E402
from cga.ga import CyclicGA, GAConfig  # noqa: E402
from cga.program import Gene, Program  # noqa: E402
from cga.programfile import load_program  # noqa: E402
from cga.world.arena import Arena, load_layout  # noqa: E402
from cga.world.robot import RobotModel  # noqa: E402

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
