"""The methods a study can name, by name (issue 12, "Methods (each behind one interface)").

Each entry says which settings a method takes (a frozen dataclass that
:func:`cga.config.build` reads from a study's ``[settings.NAME]`` table, unknown
keys rejected), how to make the method from its settings, a run's seed sequence and
the study's evaluation budget, and on which controller kind
(:class:`cga.kinds.kind.ControllerKind`) it searches.  The study code
(:mod:`cga.experiments.study`) knows methods only through this table, so a method on another
chromosome joins a study by one :func:`register_method` call in this module (or in
a module this one imports: worker processes see what importing it registers).

Built in, on the machine code: ``cyclic-ga`` (the paper's GA, §IV.B,
:class:`cga.methods.ga.GAConfig`; the budget sets its generations, ``budget / population - 1``,
so the budget must be a multiple of its population), ``random-search``,
``one-plus-lambda``, ``novelty-search`` and ``map-elites``; the paper's GA on the
chromosomes of Parker's earlier CGAs, ``single-loop-cga`` and ``segment-cga``
(:mod:`cga.controllers.segments`); and on reactive controllers, ``cma-es`` (a network's
weights), ``neat`` (a policy table's topology and weights), and ``cma-es-recurrent`` and
``neat-recurrent`` (a recurrent network's, run a step at each decision).  The ``budget`` of
every method but the GAs' is the study's.  A method whose library is an optional
extra names it, and a study that names the method says how to install it.
"""

from __future__ import annotations

import dataclasses
import importlib.util
from functools import partial
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from cga.config import build
from cga.kinds.kind import ControllerKind
from cga.kinds.machine_code import MACHINE_CODE_KIND
from cga.controllers.reactive import Sensing
from cga.kinds.reactive_kind import SEGMENT_KIND, SINGLE_LOOP_KIND, ReactiveKind, same_networks
from cga.controllers.segments import SEGMENT_PER_STATE, SINGLE_LOOP
from cga.errors import InputError
from cga.methods.ga import GAConfig
from cga.methods.cma_es import CMAESConfig, CMAESMethod, RecurrentCMAESMethod
from cga.methods.cma_es import decode as decode_weights
from cga.methods.cma_es import policies as weight_policies
from cga.methods.cma_es import networks as recurrent_weights
from cga.methods.cyclic_ga import CyclicGAMethod
from cga.methods.evolution_strategy import OnePlusLambda, OnePlusLambdaConfig
from cga.methods.map_elites import MapElites, MapElitesConfig
from cga.methods.method import Method
from cga.methods.neat_method import NEATConfig, NEATMethod, RecurrentNEATConfig, RecurrentNEATMethod
from cga.methods.neat_method import decode as decode_tables
from cga.methods.neat_method import policies as neat_policies
from cga.methods.novelty_search import NoveltySearch, NoveltySearchConfig
from cga.methods.random_search import RandomSearch, RandomSearchConfig
from cga.methods.replayed import decode_recurrent

__all__ = ["MethodEntry", "METHODS", "register_method", "method_entry", "method_settings", "PAPER_METHOD"]

#: The paper's method, which a study compares every other method against.
PAPER_METHOD = "cyclic-ga"


@dataclass(frozen=True, slots=True)
class MethodEntry:
    """One method of the registry.

    Attributes:
        name: what a study file calls it (``"one-plus-lambda"``).
        settings: its settings dataclass (frozen; defaults documented there).
        with_budget: the settings that spend exactly ``budget`` evaluations
            (ValueError, naming the key, where they cannot).
        make: the method from budgeted settings and a run's seed sequence.
        kind: the controller kind it searches, or a function of its settings that
            gives it (a network's size and control period decide how its batches decode).
        budget_keys: settings keys the study's budget sets; a study may not set them.
        requires: the optional packages it imports.
        extra: the extra of ``pyproject.toml`` that installs them.
    """

    name: str
    settings: type
    with_budget: Callable[[Any, int], Any]
    make: Callable[[Any, np.random.SeedSequence], Method]
    kind: ControllerKind | Callable[[Any], ControllerKind]
    budget_keys: tuple[str, ...]
    requires: tuple[str, ...] = ()
    extra: str = "neuro"

    def factory(self, settings: Any, seed: np.random.SeedSequence, budget: int) -> Method:
        """The method of one run: ``settings`` with the study's ``budget``, seeded by ``seed``."""
        return self.make(self.with_budget(settings, budget), seed)

    def controller_kind(self, settings: Any) -> ControllerKind:
        """The controller kind of a run with ``settings``."""
        return self.kind if isinstance(self.kind, ControllerKind) else self.kind(settings)

    def missing(self) -> list[str]:
        """The packages of :attr:`requires` that are not installed."""
        return [name for name in self.requires if importlib.util.find_spec(name) is None]


#: Every method a study can name.
METHODS: dict[str, MethodEntry] = {}


def register_method(entry: MethodEntry) -> MethodEntry:
    """Add ``entry`` to :data:`METHODS` (a name can be registered once)."""
    if entry.name in METHODS and METHODS[entry.name] != entry:
        raise ValueError(f"method {entry.name!r} is registered already")
    METHODS[entry.name] = entry
    return entry


def method_entry(name: str) -> MethodEntry:
    """The entry called ``name``.

    Raises:
        ValueError: for a name not registered, listing the known ones.
    """
    if name not in METHODS:
        raise ValueError(f"unknown method {name!r} (known: {', '.join(sorted(METHODS))})")
    return METHODS[name]


def method_settings(name: str, data: Mapping[str, Any], path: str = "<study>", prefix: str = "") -> Any:
    """The settings of method ``name`` from a table (its defaults where keys are missing).

    Raises:
        InputError: naming ``path`` and the dotted key (``prefix`` + key): an unknown
            key, a wrong type, a bad value, or a key the study's budget sets.
    """
    entry = method_entry(name)
    for key in entry.budget_keys:
        if key in data:
            raise InputError(path, f"key {prefix + key!r}", "set by the study's budget (key 'budget'), "
                                                            "the same for every method")
    return build(entry.settings, dict(data), path, prefix)


def _ga_budget(config: GAConfig, budget: int) -> GAConfig:
    if budget % config.population or budget < 2 * config.population:
        raise ValueError(f"budget must be a multiple of the GA's population ({config.population}), at least "
                         f"two generations, so that the GA spends exactly the budget; got {budget}")
    return dataclasses.replace(config, generations=budget // config.population - 1)


def _own_budget(config: Any, budget: int) -> Any:
    return dataclasses.replace(config, budget=budget)


register_method(MethodEntry("cyclic-ga", GAConfig, _ga_budget, CyclicGAMethod, MACHINE_CODE_KIND, ("generations",)))
register_method(MethodEntry("random-search", RandomSearchConfig, _own_budget, RandomSearch, MACHINE_CODE_KIND,
                            ("budget",)))
register_method(MethodEntry("one-plus-lambda", OnePlusLambdaConfig, _own_budget, OnePlusLambda, MACHINE_CODE_KIND,
                            ("budget",)))
# The paper's GA, operators and rates unchanged, on the chromosomes of Parker's earlier CGAs (seed §II).
register_method(MethodEntry("single-loop-cga", GAConfig, _ga_budget, partial(CyclicGAMethod, chromosome=SINGLE_LOOP),
                            SINGLE_LOOP_KIND, ("generations",)))
register_method(MethodEntry("segment-cga", GAConfig, _ga_budget, partial(CyclicGAMethod, chromosome=SEGMENT_PER_STATE),
                            SEGMENT_KIND, ("generations",)))


def _network_kind(settings: CMAESConfig) -> ReactiveKind:
    return ReactiveKind("network", Sensing.READING, partial(decode_weights, settings),
                        policies=partial(weight_policies, settings))


def _table_kind(settings: NEATConfig) -> ReactiveKind:
    return ReactiveKind("policy-table", Sensing.READING, partial(decode_tables, settings),
                        policies=partial(neat_policies, settings))


def _recurrent_network_kind(settings: CMAESConfig) -> ReactiveKind:
    return ReactiveKind("recurrent-weights", Sensing.RECURRENT, partial(decode_recurrent, settings),
                        partial(recurrent_weights, settings))


def _recurrent_kind(settings: RecurrentNEATConfig) -> ReactiveKind:
    return ReactiveKind("recurrent-network", Sensing.RECURRENT, partial(decode_recurrent, settings), same_networks)


# Neuroevolution (§I): a reactive network's weights by CMA-ES, its topology and weights by NEAT,
# and a recurrent network's by either (issue 24: a network with memory).
register_method(MethodEntry("cma-es", CMAESConfig, _own_budget, CMAESMethod, _network_kind, ("budget",), ("cma",)))
register_method(MethodEntry("neat", NEATConfig, _own_budget, NEATMethod, _table_kind, ("budget",), ("neat",)))
register_method(MethodEntry("cma-es-recurrent", CMAESConfig, _own_budget, RecurrentCMAESMethod, _recurrent_network_kind,
                            ("budget",), ("cma",)))
register_method(MethodEntry("neat-recurrent", RecurrentNEATConfig, _own_budget, RecurrentNEATMethod, _recurrent_kind,
                            ("budget",), ("neat",)))
# Methods of the field for deceptive tasks (issue 24): the paper's GA selecting on novelty
# (Lehman and Stanley), and MAP-Elites over the final position with pyribs.
register_method(MethodEntry("novelty-search", NoveltySearchConfig, _own_budget, NoveltySearch, MACHINE_CODE_KIND,
                            ("budget",)))
register_method(MethodEntry("map-elites", MapElitesConfig, _own_budget, MapElites, MACHINE_CODE_KIND, ("budget",),
                            ("ribs",), "qd"))
