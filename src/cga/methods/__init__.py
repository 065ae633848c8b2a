"""Optimizers behind one ask/tell interface (issue 12): the paper's GA and the methods a
study compares with it, over the machine code or a reactive controller's chromosome.

* :mod:`cga.methods.ga`: the cyclic GA itself, its operators and observers (§IV.B);

* :mod:`cga.methods.method`: the interface (:class:`Method`), the loop (:func:`run`),
  the shared budget (:data:`PAPER_BUDGET`, 64 x 351 = 22,464 evaluations);
* :mod:`cga.methods.cyclic_ga`: the paper's multi-loop CGA (§IV.B), unchanged;
* :mod:`cga.methods.random_search`: random programs drawn as generation 0 is;
* :mod:`cga.methods.evolution_strategy`: a (1+lambda) ES, mutation only;
* :mod:`cga.methods.novelty_search`: the GA selecting on novelty (issue 24);
* :mod:`cga.methods.map_elites`: MAP-Elites with pyribs (issue 24, the `[qd]` extra),
  and :mod:`cga.methods.mutation_emitter`, the paper's mutation as its emitter;
* :mod:`cga.methods.cma_es` and :mod:`cga.methods.neat_method`: a reactive network's
  weights by CMA-ES, a policy table by NEAT (the ``[neuro]`` extra);
* :mod:`cga.methods.replayed`: the searches driven by a library, resumed by replay;
* :mod:`cga.methods.registry`: the methods a study can name.

A method's checkpoints are :mod:`cga.methods.checkpoint`'s.
"""

from cga.methods.cyclic_ga import CyclicGAMethod
from cga.methods.evolution_strategy import OnePlusLambda, OnePlusLambdaConfig
from cga.methods.method import PAPER_BUDGET, Incumbent, IncumbentSearch, Method, State, budget_of, run
from cga.methods.random_search import RandomSearch, RandomSearchConfig

__all__ = ["PAPER_BUDGET", "State", "Method", "Incumbent", "IncumbentSearch", "budget_of", "run",
           "CyclicGAMethod", "RandomSearch", "RandomSearchConfig", "OnePlusLambda", "OnePlusLambdaConfig"]
