"""Optimizers over the machine-code chromosome behind one ask/tell interface (issue 12).

* :mod:`cga.methods.method`: the interface (:class:`Method`), the loop (:func:`run`),
  the shared budget (:data:`PAPER_BUDGET`, 64 x 351 = 22,464 evaluations);
* :mod:`cga.methods.cyclic_ga`: the paper's multi-loop CGA (§IV.B), unchanged;
* :mod:`cga.methods.random_search`: random programs drawn as generation 0 is;
* :mod:`cga.methods.evolution_strategy`: a (1+lambda) ES, mutation only;
* :mod:`cga.methods.novelty_search`: the GA selecting on novelty (issue 24);
* :mod:`cga.methods.map_elites`: MAP-Elites with pyribs (issue 24, the `[qd]` extra).
"""

from cga.methods.cyclic_ga import CyclicGAMethod
from cga.methods.evolution_strategy import OnePlusLambda, OnePlusLambdaConfig
from cga.methods.method import PAPER_BUDGET, Incumbent, IncumbentSearch, Method, State, budget_of, run
from cga.methods.random_search import RandomSearch, RandomSearchConfig

__all__ = ["PAPER_BUDGET", "State", "Method", "Incumbent", "IncumbentSearch", "budget_of", "run",
           "CyclicGAMethod", "RandomSearch", "RandomSearchConfig", "OnePlusLambda", "OnePlusLambdaConfig"]
