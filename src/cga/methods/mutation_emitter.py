"""The paper's mutation as a pyribs emitter (issue 24; used by :mod:`cga.methods.map_elites`).

:class:`PaperMutation` follows ribs's emitter interface (:class:`ribs.emitters.EmitterBase`:
``ask()`` for a batch of solutions, ``tell()`` for their results), so a ribs
:class:`ribs.schedulers.Scheduler` drives it.  Its solutions are ``(7, 7)`` int16
machine-code chromosomes (§IV.B).  This module imports ``ribs``: import it only
where the ``[qd]`` extra is installed.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from ribs.emitters import EmitterBase

from cga.methods.ga import mutate, random_population
from cga.machine.isa import CODE_BITS
from cga.machine.program import GENE_LENGTH, N_GENES, REPEAT_BITS

__all__ = ["PaperMutation"]

_SHAPE = (N_GENES, 1 + GENE_LENGTH)


class PaperMutation(EmitterBase):
    """Random programs while the archive is empty (drawn as the GA's generation 0),
    then elites drawn uniformly from the archive, each mutated with the paper's operator
    (:func:`cga.methods.ga.mutate`: every bit flips with ``bit_flip_rate``, then every
    instruction is replaced from the pool with ``replace_rate``).

    Args:
        archive: the ribs archive (its solutions ``(7, 7)`` int16).
        batch_size: solutions per ask (the caller may change it before an ask).
        bit_flip_rate: probability that each bit flips (the paper's 1/300).
        replace_rate: probability that each instruction is replaced (the paper's 1/5000).

    Attributes:
        rng: the generator of the present step; the caller sets it before ``ask()``
            (every draw comes from it), and an ask without one is refused.
    """

    def __init__(self, archive: Any, batch_size: int, bit_flip_rate: float, replace_rate: float) -> None:
        upper = np.full(_SHAPE, (1 << CODE_BITS) - 1, dtype=np.int16)
        upper[:, 0] = (1 << REPEAT_BITS) - 1
        super().__init__(archive, solution_dim=_SHAPE, bounds=None, lower_bounds=np.zeros(_SHAPE, dtype=np.int16),
                         upper_bounds=upper)
        self.batch_size = batch_size
        self.bit_flip_rate = bit_flip_rate
        self.replace_rate = replace_rate
        self.rng: np.random.Generator | None = None

    def ask(self) -> np.ndarray:
        """``batch_size`` programs, ``(n, 7, 7)`` int16."""
        if self.rng is None:
            raise RuntimeError("the emitter was asked without a step's generator")
        if self.archive.empty:
            return random_population(self.rng, self.batch_size)
        elites = np.asarray(self.archive.data("solution"), dtype=np.int16)
        parents = elites[self.rng.integers(0, len(elites), size=self.batch_size)]
        return mutate(self.rng, parents, self.bit_flip_rate, self.replace_rate)

    def tell(self, solution: ArrayLike, objective: ArrayLike, measures: ArrayLike,
             add_info: Mapping[str, Any], **fields: ArrayLike) -> None:
        """Nothing to adapt: the next ask draws from the archive as the scheduler left it."""
