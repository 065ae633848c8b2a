"""A chromosome as plain, immutable data (§IV.B, Figure 1).

A :class:`Program` has 7 genes.  Each :class:`Gene` is a 2-bit loop count
(``01`` once, ``10`` twice, ``11`` three times, ``00`` forever) followed by six
9-bit instructions.  Nothing here runs a program: see :mod:`cga.machine.executor`.

The GA works on whole populations as integer arrays of shape
``(population, 7, 7)``: column 0 holds the loop-count bits, columns 1..6 the
instruction codes.  :meth:`Program.to_array` and :meth:`Program.from_array`
convert.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cga.machine.isa import CODE_BITS, N_CODES, decode

__all__ = [
    "N_GENES",
    "GENE_LENGTH",
    "REPEAT_BITS",
    "CHROMOSOME_BITS",
    "Gene",
    "Program",
]

N_GENES = 7
GENE_LENGTH = 6
REPEAT_BITS = 2
#: Bits in one chromosome: 7 x (2 + 6 x 9) = 392.
CHROMOSOME_BITS = N_GENES * (REPEAT_BITS + GENE_LENGTH * CODE_BITS)


@dataclass(frozen=True, slots=True)
class Gene:
    """One loop of the program.

    Attributes:
        repeat: the 2-bit loop count as a number: 1, 2, 3, or 0 for forever.
        codes: the six 9-bit instruction codes, in execution order.
    """

    repeat: int
    codes: tuple[int, ...]

    def __post_init__(self) -> None:
        if not 0 <= self.repeat <= 3:
            raise ValueError(f"loop count {self.repeat} is not a 2-bit number")
        if len(self.codes) != GENE_LENGTH:
            raise ValueError(f"a gene holds {GENE_LENGTH} instructions, not {len(self.codes)}")
        for code in self.codes:
            if not 0 <= code < N_CODES:
                raise ValueError(f"instruction {code} is not a 9-bit number")

    @property
    def forever(self) -> bool:
        """True for loop count ``00``: the gene repeats until a jump or the timer."""
        return self.repeat == 0


@dataclass(frozen=True, slots=True)
class Program:
    """A whole chromosome: exactly :data:`N_GENES` genes."""

    genes: tuple[Gene, ...]

    def __post_init__(self) -> None:
        if len(self.genes) != N_GENES:
            raise ValueError(f"a program has {N_GENES} genes, not {len(self.genes)}")

    def to_array(self) -> np.ndarray:
        """The ``(7, 7)`` int16 array form (column 0 loop counts, then codes)."""
        return np.asarray([(g.repeat, *g.codes) for g in self.genes], dtype=np.int16)

    @classmethod
    def from_array(cls, array: np.ndarray | Sequence[Sequence[int]]) -> Program:
        """Build a program from the ``(7, 7)`` array form."""
        arr = np.asarray(array)
        if arr.shape != (N_GENES, 1 + GENE_LENGTH):
            raise ValueError(f"expected shape (7, 7), got {arr.shape}")
        return cls(tuple(Gene(int(r[0]), tuple(int(c) for c in r[1:])) for r in arr))

    def instructions(self) -> list[list[object]]:
        """Decoded instructions, a list per gene (for display and analysis)."""
        return [[decode(c) for c in g.codes] for g in self.genes]
