"""The chromosomes of the single-loop and the segment-per-sensor-state CGAs (issue 12, seed §II).

Both are rows of 9-bit *action genes*, like the machine code's instructions
(§IV.B), so the paper's GA operators apply to them unchanged: bit flips at
1/300, replacement by a random gene at 1/5000, one-point crossover at gene
boundaries (:class:`cga.methods.ga.CyclicGA` with :class:`SegmentChromosome`).

An action gene, bit 0 the lowest:

* bits 0-1: OUT_A (left), bits 2-3: OUT_C (right): 0 off, 1 forward, 2 reverse,
  3 off (off is the code of half the values, so forward and reverse are equally
  likely, as the GA's pool gives OnFwd and OnRev the same chance);
* bits 4-8: repetitions - 1: the action is held for 1 to 32 repetitions of
  :data:`REPETITION_TICKS` (0.1 to 3.2 s; the ISA's Waits span 0.1 to 2 s).

:data:`SINGLE_LOOP` is Parker's single-loop CGA (one cycle of 16 genes, no
sensors: open loop); :data:`SEGMENT_PER_STATE` gives each of the 4 sensor states
of :attr:`cga.controllers.reactive.Sensing.BRIGHTER` (bumper x which light
sensor is brighter) a segment of 4 genes (``docs/model.md`` item 47).  Both have
16 genes, 144 bits; the machine code has 392.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cga.controllers.reactive import ACTION_FIELDS, STATES, ReactiveController, Sensing

__all__ = ["GENE_BITS", "REPETITION_TICKS", "SegmentChromosome", "SINGLE_LOOP", "SEGMENT_PER_STATE",
           "decode_gene"]

#: Bits of an action gene, as of a machine-code instruction (§IV.B).
GENE_BITS = 9
#: Ticks (10 ms) of one repetition of an action.
REPETITION_TICKS = 10
_SIGN = np.array([0, 1, -1, 0], dtype=np.int16)


def decode_gene(code: int) -> tuple[int, int, int]:
    """An action gene's ``(left, right, ticks)``."""
    return int(_SIGN[code & 3]), int(_SIGN[(code >> 2) & 3]), ((code >> 4) + 1) * REPETITION_TICKS


@dataclass(frozen=True, slots=True)
class SegmentChromosome:
    """Genes in segments, one segment per sensor state.

    Attributes:
        name: what the method is called.
        sensing: the sensor states (:class:`cga.controllers.reactive.Sensing`).
        genes_per_segment: the segment length; the chromosome has ``states * genes_per_segment`` genes.
    """

    name: str
    sensing: Sensing
    genes_per_segment: int

    @property
    def shape(self) -> tuple[int, int]:
        """A chromosome's array shape: ``(genes, 1)`` 9-bit codes."""
        return STATES[self.sensing] * self.genes_per_segment, 1

    def random(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` chromosomes of uniform random genes, ``(n, genes, 1)`` int16."""
        return rng.integers(0, 1 << GENE_BITS, size=(n, *self.shape)).astype(np.int16)

    def mutate(self, rng: np.random.Generator, pop: np.ndarray, bit_flip_rate: float,
               replace_rate: float) -> np.ndarray:
        """The paper's mutation (§IV.B): each bit flips, then each gene is replaced by a random one."""
        flips = rng.random((*pop.shape, GENE_BITS)) < bit_flip_rate
        out = (pop ^ (flips * (1 << np.arange(GENE_BITS))).sum(axis=-1)).astype(np.int16)
        replace = rng.random(pop.shape) < replace_rate
        if replace.any():
            out[replace] = rng.integers(0, 1 << GENE_BITS, size=int(replace.sum()))
        return out

    def decode(self, genomes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(n, genes, 1)`` chromosomes as the reactive evaluators take them:
        ``actions`` ``(n, states, genes_per_segment, 3)`` and ``lengths`` ``(n, states)``."""
        codes = np.asarray(genomes, dtype=np.int16).reshape(len(genomes), STATES[self.sensing], self.genes_per_segment)
        actions = np.empty((*codes.shape, ACTION_FIELDS), dtype=np.int16)
        actions[..., 0] = _SIGN[codes & 3]
        actions[..., 1] = _SIGN[(codes >> 2) & 3]
        actions[..., 2] = ((codes >> 4) + 1) * REPETITION_TICKS
        return actions, np.full(codes.shape[:2], self.genes_per_segment, dtype=np.int16)

    def controller(self, genome: np.ndarray) -> ReactiveController:
        """One chromosome as a :class:`ReactiveController`."""
        actions, lengths = self.decode(np.asarray(genome)[None])
        return ReactiveController(self.sensing, actions[0], lengths[0])


#: Parker's single-loop CGA (§II): one cycle of 16 action genes, no sensors.
SINGLE_LOOP = SegmentChromosome("single-loop-cga", Sensing.NONE, 16)
#: A segment of 4 genes for each of bumper x (S1 < S3) (§II; ``docs/model.md`` item 47).
SEGMENT_PER_STATE = SegmentChromosome("segment-cga", Sensing.BRIGHTER, 4)
