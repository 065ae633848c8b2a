"""What of each gene can run: the shape every translation writes (§IV.B, §VI).

A branch instruction always leaves its gene, so in a gene that holds one, only the
instructions up to and including the first branch can ever run, and only once:
the loop count never comes into play.  A gene without a branch runs its body
``repeat`` times (1, 2 or 3), or forever.  The translations write a counted gene's
body out ``repeat`` times (so that a jump out of a loop leaves no loop counter
behind on the RCX, whose loop-counter stack is small) and a forever gene as a
label and a ``goto`` back to it.
"""

from __future__ import annotations

from dataclasses import dataclass

from cga.errors import LimitError
from cga.machine.isa import HALT_TARGET, Instruction, decode, format_bits
from cga.machine.program import Program
from cga.world.robot import RobotModel

__all__ = ["GeneBlock", "blocks", "code_comment", "label", "turn_ticks", "REPEAT_WORDS"]

#: The paper's words for a loop count (§IV.B).
REPEAT_WORDS = {1: "once", 2: "twice", 3: "three times", 0: "forever"}


@dataclass(frozen=True, slots=True)
class GeneBlock:
    """One gene as a translation writes it.

    Attributes:
        index: the gene's number, 0..6.
        repeat: its loop count: 1, 2, 3, or 0 for forever.
        body: the instructions that can run, up to and including the first branch.
        dead: the instructions after the first branch, which never run.
    """

    index: int
    repeat: int
    body: tuple[Instruction, ...]
    dead: tuple[Instruction, ...]

    @property
    def leaves(self) -> bool:
        """True if the body ends in a branch: the gene runs at most once and never loops."""
        return bool(self.body) and self.body[-1].branches

    @property
    def passes_written(self) -> int:
        """How many times the translation writes the body out."""
        return 1 if self.leaves or self.repeat == 0 else self.repeat

    @property
    def loops_back(self) -> bool:
        """True for a forever gene without a branch: its body ends with a jump to its start."""
        return self.repeat == 0 and not self.leaves

    @property
    def loop_words(self) -> str:
        """The loop count in the paper's bits and words, e.g. ``loop count 10 (twice)``."""
        return f"loop count {format_bits(self.repeat, 2)} ({REPEAT_WORDS[self.repeat]})"


def blocks(program: Program) -> list[GeneBlock]:
    """The seven genes of ``program`` as :class:`GeneBlock`."""
    out = []
    for i, gene in enumerate(program.genes):
        decoded = [decode(c) for c in gene.codes]
        cut = next((k + 1 for k, ins in enumerate(decoded) if ins.branches), len(decoded))
        out.append(GeneBlock(i, gene.repeat, tuple(decoded[:cut]), tuple(decoded[cut:])))
    return out


def label(target: int) -> str:
    """The label of a branch target: ``gene_3``, or ``end`` for target 7 (halt)."""
    return "end" if target == HALT_TARGET else f"gene_{target}"


def code_comment(ins: Instruction) -> str:
    """An instruction's machine code and chromosome mnemonic, for a comment."""
    if not ins.assigned:
        return f"{format_bits(ins.code)} unassigned: does nothing"
    return f"{format_bits(ins.code)} {ins.mnemonic}"


def turn_ticks(robot: RobotModel, most: int, target: str) -> int:
    """The light instruction's turn, ticks of 10 ms (``robot.turn_ticks``), checked
    against the longest wait the target can write (``most`` ticks).

    Raises:
        LimitError: naming ``spin_deg_per_tick``, the turn it gives and the limit.
    """
    turn = robot.turn_ticks
    if turn > most:
        raise LimitError("spin_deg_per_tick", f"{robot.spin_deg_per_tick:g} deg per tick makes the light "
                                              f"instruction's {robot.beam_angle_deg}-degree turn {turn} ticks; "
                                              f"{target} waits at most {most} ticks")
    return turn
