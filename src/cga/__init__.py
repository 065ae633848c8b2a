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

from cga.evaluation import Evaluation, fitness
from cga.executor import run_program
from cga.experiment import ExperimentConfig, reproduce
from cga.ga import CyclicGA, GAConfig
from cga.program import Gene, Program
from cga.programfile import load_program
from cga.world.arena import Arena, load_layout
from cga.world.robot import RobotModel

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
