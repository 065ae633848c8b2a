"""CMA-ES on the weights of a reactive network (issue 12, "Methods" item 6).

The `cma` package's :class:`cma.CMAEvolutionStrategy` (Hansen's reference
implementation) searches the ``6 * hidden + 2`` weights of the network of
:mod:`cga.controllers.network`, by its own ask and tell:

* the batch of a step is the library's ``popsize`` weight vectors, ``(n, W)``
  float64 (fixed shape, so the log's best stacks); :meth:`CMAESMethod.decode`
  tabulates them into policy tables and the evaluator's arrays;
* ``x0`` = 0 (every weight 0: the "off, off" network, no bias toward any
  behaviour); ``sigma0`` = 1 (the initial samples are N(0, 1) weights: with
  inputs in 0..1 and tanh units that gives networks whose outputs cross the
  motor thresholds, so every action appears in the first batch);
  ``popsize``: the library's default ``4 + floor(3 ln W)`` (13 for W = 26,
  and 22,464 = 13 x 1,728, so the paper's budget is whole steps);
* fitness is maximized (Equation (1), §IV.B); cma minimizes, so it is told ``-fitness``;
* randomness: cma draws its normal samples through its ``randn`` option, which
  is given the step's generator (:func:`cga.methods.ga.generation_rng`); its ``seed``
  option is NaN, so it never seeds or reads NumPy's global state (tested);
* restarts (issue 24, ``docs/model.md`` item 88): with ``restarts = "ipop"`` (the
  default), when the library's own stop conditions (``es.stop()``, its default
  tolerances) end a descent, a new one starts from x0 with sigma0 and ``incpopsize``
  times the population (Auger and Hansen's IPOP-CMA-ES, as ``cma.fmin``'s
  ``restarts``/``incpopsize`` do it), until the budget is spent; ``"none"`` runs one
  descent with the stop conditions off (tolfun = tolx = 0), the method before restarts.
  Either way the run spends the whole budget, as every method of a comparison does.
  Its log files and messages are turned off.

Resume: :class:`cga.methods.replayed.ReplayedSearch` (replay of ask and tell
with the recorded scores).

**Recurrent** (issue 24, :class:`RecurrentCMAESMethod`, ``cma-es-recurrent``): the same
search on the weights of the recurrent network of
:func:`cga.controllers.network.recurrent_network` (each hidden unit also reads every
hidden unit's previous value: ``6 * hidden + 2 + hidden ** 2`` weights, 42 for 4 units,
and the library's default population 4 + floor(3 ln 42) = 15); a batch of weights becomes
packed networks (:func:`networks`), which the evaluators step at each decision.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from cga.controllers.network import policy_networks, recurrent_networks, recurrent_weight_count, tabulate, weight_count
from cga.controllers.reactive import CONTROL_PERIOD_TICKS, check_period
from cga.controllers.reactive import policy_arrays
from cga.methods.method import PAPER_BUDGET, check_budget
from cga.methods.replayed import ReplayedSearch, decode_recurrent

__all__ = ["CMAESConfig", "CMAESMethod", "cma_es", "decode", "policies", "RecurrentCMAESMethod", "recurrent_cma_es",
           "networks"]


@dataclass(frozen=True, slots=True)
class CMAESConfig:
    """Settings of CMA-ES on a reactive network.

    Attributes:
        hidden: hidden tanh units (default 4: 26 weights; enough for "turn toward
            the brighter side, back off after a bump", small enough for CMA-ES's
            full covariance to learn in the budget).
        period: the control period, ticks of 10 ms: the network's action is held
            this long before the next reading (default 20 = 0.2 s: 2 cm of travel
            at 10.6 cm/s or 20 degrees of spin, finer than the paper's 30-tick
            turn; see :mod:`cga.methods.neat_method`).
        sigma0: the initial step size (default 1.0; see the module docstring).
        popsize: the batch; 0 is the library's default ``4 + floor(3 ln W)``.
        budget: evaluations of the run (default 22,464 = 64 x 351, the paper's).
        restarts: ``"ipop"`` (default): a new descent, ``incpopsize`` times the
            population, whenever the library's stop conditions end one; ``"none"``:
            one descent with the stop conditions off.
        incpopsize: the population's factor at each restart (default 2, IPOP's).
    """

    hidden: int = 4
    period: int = CONTROL_PERIOD_TICKS
    sigma0: float = 1.0
    popsize: int = 0
    budget: int = PAPER_BUDGET
    restarts: str = "ipop"
    incpopsize: int = 2

    def __post_init__(self) -> None:
        if not 1 <= self.hidden <= 64:
            raise ValueError("hidden must be between 1 and 64")
        check_period(self.period)
        if not 0.0 < self.sigma0 < 1e6:
            raise ValueError("sigma0 must be positive")
        if self.popsize != 0 and not 2 <= self.popsize <= 100_000:
            raise ValueError("popsize must be 0 (the library's default) or between 2 and 100,000")
        check_budget(self.budget)
        if self.restarts not in RESTARTS:
            raise ValueError(f"restarts must be one of {', '.join(RESTARTS)}")
        if not 1 <= self.incpopsize <= 10:
            raise ValueError("incpopsize must be between 1 and 10")


#: The restart strategies: IPOP's increasing population, or one descent.
RESTARTS = ("ipop", "none")


class CMAESMethod(ReplayedSearch[CMAESConfig]):
    """CMA-ES over network weights, behind the method interface.

    Args:
        config: the settings.
        seed: the run's seed sequence.
    """

    dtype = np.float64
    #: Whether the network has hidden-to-hidden links (:class:`RecurrentCMAESMethod`).
    recurrent = False

    def _start(self) -> None:
        import cma  # type: ignore[import-untyped]

        self.shape = ((recurrent_weight_count if self.recurrent else weight_count)(self.config.hidden),)
        self._rng: np.random.Generator | None = None
        self._asked: list[np.ndarray] = []
        #: The descents so far (1 + the restarts), and the population of each.
        self.descents: list[int] = []
        self._cma = cma
        self._descend(self.config.popsize)

    def _descend(self, popsize: int) -> None:
        """Start a descent from x0 = 0 and sigma0 with ``popsize`` (0: the library's default)."""
        options: dict[str, Any] = {"seed": np.nan, "randn": self._randn, "verbose": -9, "verb_log": 0,
                                   "verb_disp": 0, "maxiter": np.inf, "maxfevals": np.inf}
        if self.config.restarts == "none":
            options.update(tolfun=0.0, tolx=0.0)
        if popsize:
            options["popsize"] = popsize
        self.es = self._cma.CMAEvolutionStrategy(np.zeros(self.shape[0]), self.config.sigma0, options)
        self.descents.append(int(self.es.popsize))

    def _randn(self, *shape: int) -> np.ndarray:
        if self._rng is None:
            raise RuntimeError("cma drew a random number outside a step")
        return self._rng.standard_normal(shape)

    def _size(self) -> int:
        return int(self.es.popsize)

    def _propose(self, rng: np.random.Generator, n: int) -> np.ndarray:
        self._rng = rng
        try:
            self._asked = self.es.ask()
        finally:
            self._rng = None
        return np.array(self._asked[:n], dtype=np.float64)

    def _learn(self, batch: np.ndarray, fitness: np.ndarray) -> None:
        self.es.tell(self._asked, (-fitness).tolist())
        if self.config.restarts == "ipop" and self.es.stop():
            self._descend(int(self.es.popsize) * self.config.incpopsize)

    def decode(self, batch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A batch of weights ``(n, W)`` as the reactive evaluator's ``(actions, lengths)``."""
        return decode(self.config, batch)


def decode(settings: CMAESConfig, batch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weights ``(n, W)`` of networks with ``settings.hidden`` units as the reactive
    evaluator's ``(actions, lengths)``: their policy tables, each action held ``settings.period``."""
    return policy_arrays(tabulate(batch, settings.hidden), settings.period)


def policies(settings: CMAESConfig, batch: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """Weights ``(n, W)`` as the networks the compiled evaluator reads at each decision
    instead of their tables (:func:`cga.controllers.network.policy_networks`), with the period."""
    nets, usable = policy_networks(batch, settings.hidden)
    return nets, usable, settings.period


def cma_es(settings: CMAESConfig, seed: np.random.SeedSequence, budget: int) -> CMAESMethod:
    """The registry's factory: CMA-ES with ``settings`` and ``budget`` evaluations."""
    from dataclasses import replace

    return CMAESMethod(replace(settings, budget=budget), seed)


class RecurrentCMAESMethod(CMAESMethod):
    """CMA-ES over the weights of a recurrent network (:func:`cga.controllers.network.recurrent_network`)."""

    recurrent = True

    def decode(self, batch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A batch of weights as the reactive evaluator's ``(actions, lengths)`` (its networks,
        :func:`networks`, go beside them)."""
        return decode_recurrent(self.config, batch)


def networks(settings: CMAESConfig, batch: np.ndarray) -> np.ndarray:
    """Weights ``(n, W)`` of recurrent networks with ``settings.hidden`` units, packed:
    ``(n, NETWORK_SIZE)``."""
    return recurrent_networks(np.asarray(batch, dtype=np.float64), settings.hidden)


def recurrent_cma_es(settings: CMAESConfig, seed: np.random.SeedSequence, budget: int) -> RecurrentCMAESMethod:
    """The registry's factory: CMA-ES on a recurrent network with ``settings`` and ``budget`` evaluations."""
    from dataclasses import replace

    return RecurrentCMAESMethod(replace(settings, budget=budget), seed)
