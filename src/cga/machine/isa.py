"""The 9-bit machine code of the multi-loop CGA (Parker & Georgescu, §IV.A, §IV.B).

Every instruction of a chromosome is a 9-bit number.  The paper fixes six codes
(Figure 2) and the shape of the branch instructions; the rest of the table is our
choice and is documented in ``docs/model.md``.  The whole instruction set is the
single table :data:`TABLE` below; everything else (decoding, the pool that the
initial population draws from, mnemonics, the assembler) is derived from it.

=========  ===========  ==========================================================
bits       mnemonic     meaning
=========  ===========  ==========================================================
000000000  Null         does nothing (Figure 2)
000000001  Wait(10)     let the motors run for 10 ticks (1 tick = 10 ms)
000000010  Wait(20)
000000011  Wait(50)     (Figure 2)
000000100  Wait(Random(50))  wait 0..50 ticks, drawn from the evaluation's stream
000000101  OnFwd(OUT_A) left motor forward (§IV.A)
000000110  OnFwd(OUT_C) right motor forward (Figure 2)
000000111  Wait(100)
000011000  Wait(200)
000011001  OnRev(OUT_A) left motor reverse (Figure 2)
000011010  OnRev(OUT_C) right motor reverse (Figure 2)
000011101  Off(OUT_A)   left motor off (brake)
000011110  Off(OUT_C)   right motor off (brake)
000011111  Wait(500)
000111ttt  goto gene t  unconditional jump (fixed 6-bit part, §IV.B)
001tttfff  S1<S3        light comparison with turn; true -> gene t, false -> f
010tttfff  BUMPED       front bumper pressed -> gene t, else f
100tttfff  BUMPED&&S1<S3  pressed and the light is brighter on the right
101tttfff  BUMPED&&S1>S3  pressed and the light is brighter on the left
=========  ===========  ==========================================================

Codes that match no row (bit-flip mutation makes them) are *unassigned*: they do
nothing and cost no time, like ``Null``.  A branch target of 7 names the eighth
loop slot, which a 7-gene chromosome leaves empty: control goes past the last gene
and the program halts, exactly as when execution falls off gene 6.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from functools import lru_cache

import numpy as np

__all__ = [
    "CODE_BITS",
    "N_CODES",
    "HALT_TARGET",
    "Op",
    "Motor",
    "MotorMode",
    "InstructionSpec",
    "Instruction",
    "TABLE",
    "POOL",
    "decode",
    "decode_table",
    "format_bits",
    "mnemonic",
    "CONDITION_TEXT",
    "MOTOR_TEXT",
    "target_text",
    "parse_bits",
]

CODE_BITS = 9
N_CODES = 1 << CODE_BITS
#: A branch target past the last gene: the program halts (see module docstring).
HALT_TARGET = 7


class Op(IntEnum):
    """What an instruction does.  The integer values are used by the fast evaluator."""

    NULL = 0
    WAIT = 1
    WAIT_RANDOM = 2
    MOTOR = 3
    IF_LIGHT = 4
    IF_BUMPED = 5
    IF_BUMPED_LIGHT_RIGHT = 6
    IF_BUMPED_LIGHT_LEFT = 7
    JUMP = 8


class Motor(IntEnum):
    """Output ports used by the paper's robot: OUT_A drives the left wheel, OUT_C the right."""

    A = 0
    C = 1


class MotorMode(IntEnum):
    """Motor state as a signed wheel direction: reverse, off (brake), forward."""

    REV = -1
    OFF = 0
    FWD = 1


@dataclass(frozen=True, slots=True)
class InstructionSpec:
    """One row of the instruction table.

    Attributes:
        pattern: 9 characters, ``0``/``1`` for fixed bits, ``t`` and ``f`` for the
            3-bit branch targets (``t`` alone for the unconditional jump).
        op: what the instruction does.
        arg: ticks for ``WAIT``, the bound ``n`` of ``Random(n)`` for
            ``WAIT_RANDOM``, the :class:`Motor` for ``MOTOR``; otherwise 0.
        mode: the :class:`MotorMode` for ``MOTOR``; otherwise 0.
    """

    pattern: str
    op: Op
    arg: int = 0
    mode: int = 0

    @property
    def fixed_bits(self) -> int:
        """Number of bits the pattern fixes (9, 6 or 3)."""
        return sum(ch in "01" for ch in self.pattern)

    @property
    def fixed_value(self) -> int:
        """The code with every free bit zero."""
        return int("".join(ch if ch in "01" else "0" for ch in self.pattern), 2)

    def matches(self, code: int) -> bool:
        """True if ``code`` agrees with the pattern's fixed bits."""
        bits = format_bits(code)
        return all(p == b for p, b in zip(self.pattern, bits) if p in "01")


#: The 19 implemented instructions (§IV.B: "the pool of implemented instructions").
TABLE: tuple[InstructionSpec, ...] = (
    InstructionSpec("000000000", Op.NULL),
    InstructionSpec("000000001", Op.WAIT, 10),
    InstructionSpec("000000010", Op.WAIT, 20),
    InstructionSpec("000000011", Op.WAIT, 50),
    InstructionSpec("000000100", Op.WAIT_RANDOM, 50),
    InstructionSpec("000000101", Op.MOTOR, Motor.A, MotorMode.FWD),
    InstructionSpec("000000110", Op.MOTOR, Motor.C, MotorMode.FWD),
    InstructionSpec("000000111", Op.WAIT, 100),
    InstructionSpec("000011000", Op.WAIT, 200),
    InstructionSpec("000011001", Op.MOTOR, Motor.A, MotorMode.REV),
    InstructionSpec("000011010", Op.MOTOR, Motor.C, MotorMode.REV),
    InstructionSpec("000011101", Op.MOTOR, Motor.A, MotorMode.OFF),
    InstructionSpec("000011110", Op.MOTOR, Motor.C, MotorMode.OFF),
    InstructionSpec("000011111", Op.WAIT, 500),
    InstructionSpec("000111ttt", Op.JUMP),
    InstructionSpec("001tttfff", Op.IF_LIGHT),
    InstructionSpec("010tttfff", Op.IF_BUMPED),
    InstructionSpec("100tttfff", Op.IF_BUMPED_LIGHT_RIGHT),
    InstructionSpec("101tttfff", Op.IF_BUMPED_LIGHT_LEFT),
)

#: The pool the initial population and instruction-replacement mutation draw from,
#: each entry with probability 1/19 (§IV.B).
POOL: tuple[InstructionSpec, ...] = TABLE


@dataclass(frozen=True, slots=True)
class Instruction:
    """A decoded 9-bit code.

    Attributes:
        code: the 9-bit code, 0..511.
        op: what it does; ``Op.NULL`` for unassigned codes.
        arg: see :class:`InstructionSpec`.
        mode: see :class:`InstructionSpec`.
        true_target: gene run next when a branch condition holds (or the jump
            target); -1 when the instruction does not branch.
        false_target: gene run next when a condition fails; -1 otherwise.
        assigned: False for codes that match no row of :data:`TABLE`.
    """

    code: int
    op: Op
    arg: int = 0
    mode: int = 0
    true_target: int = -1
    false_target: int = -1
    assigned: bool = True

    @property
    def branches(self) -> bool:
        """True for the instructions that leave the current gene (§IV.B)."""
        return self.op in (
            Op.JUMP,
            Op.IF_LIGHT,
            Op.IF_BUMPED,
            Op.IF_BUMPED_LIGHT_RIGHT,
            Op.IF_BUMPED_LIGHT_LEFT,
        )

    @property
    def mnemonic(self) -> str:
        """NQC-like text (:func:`mnemonic`); the assembler in :mod:`cga.machine.assembly` reads it back."""
        return mnemonic(self)


# ---------------------------------------------------------------- mnemonics
#: The condition of each branch instruction, as NQC-like text (§IV.B).
CONDITION_TEXT: dict[Op, str] = {
    Op.IF_LIGHT: "S1 < S3",
    Op.IF_BUMPED: "BUMPED",
    Op.IF_BUMPED_LIGHT_RIGHT: "BUMPED && S1 < S3",
    Op.IF_BUMPED_LIGHT_LEFT: "BUMPED && S1 > S3",
}
#: The NQC function of each motor mode (§IV.A: ``OnFwd(OUT_A)``).
MOTOR_TEXT: dict[MotorMode, str] = {MotorMode.FWD: "OnFwd", MotorMode.REV: "OnRev", MotorMode.OFF: "Off"}


def target_text(target: int) -> str:
    """A branch target as text: ``gene_3``, or ``end`` for :data:`HALT_TARGET`."""
    return "end" if target == HALT_TARGET else f"gene_{target}"


def mnemonic(ins: Instruction) -> str:
    """The NQC-like text of one instruction, without the trailing ``;``.

    The names of the table in this module's docstring: ``Wait(50)``,
    ``OnFwd(OUT_A)``, ``if (S1 < S3) goto gene_2; else goto gene_4``, ``goto end``;
    an unassigned code is ``Code(bbbbbbbbb)``.  :mod:`cga.machine.assembly` reads it back.
    """
    if not ins.assigned:
        return f"Code({format_bits(ins.code)})"
    if ins.op is Op.NULL:
        return "Null"
    if ins.op is Op.WAIT:
        return f"Wait({ins.arg})"
    if ins.op is Op.WAIT_RANDOM:
        return f"Wait(Random({ins.arg}))"
    if ins.op is Op.MOTOR:
        return f"{MOTOR_TEXT[MotorMode(ins.mode)]}(OUT_{Motor(ins.arg).name})"
    if ins.op is Op.JUMP:
        return f"goto {target_text(ins.true_target)}"
    return (
        f"if ({CONDITION_TEXT[ins.op]}) goto {target_text(ins.true_target)}; "
        f"else goto {target_text(ins.false_target)}"
    )


def format_bits(code: int, width: int = CODE_BITS) -> str:
    """Write ``code`` as a zero-padded binary string, e.g. ``5 -> '000000101'``."""
    if not 0 <= code < (1 << width):
        raise ValueError(f"code {code} does not fit in {width} bits")
    return format(code, f"0{width}b")


def parse_bits(text: str, width: int = CODE_BITS) -> int:
    """Read a binary string of exactly ``width`` characters of 0 and 1."""
    if len(text) != width or any(ch not in "01" for ch in text):
        raise ValueError(f"expected {width} binary digits, got {text!r}")
    return int(text, 2)


@lru_cache(maxsize=None)
def decode(code: int) -> Instruction:
    """Decode a 9-bit code.  Every one of the 512 codes decodes to something."""
    if not 0 <= code < N_CODES:
        raise ValueError(f"code {code} is not a 9-bit number")
    for spec in TABLE:
        if spec.matches(code):
            t = f = -1
            if spec.op is Op.JUMP:
                t = code & 0b111
            elif "t" in spec.pattern:
                t, f = (code >> 3) & 0b111, code & 0b111
            return Instruction(code, spec.op, int(spec.arg), int(spec.mode), t, f)
    return Instruction(code, Op.NULL, assigned=False)


def decode_table() -> np.ndarray:
    """All 512 decodings as an ``(512, 6)`` int64 array for compiled code.

    Columns: op, arg, mode, true_target, false_target, assigned (0/1).
    """
    rows = []
    for code in range(N_CODES):
        ins = decode(code)
        rows.append(
            (int(ins.op), ins.arg, ins.mode, ins.true_target, ins.false_target, int(ins.assigned))
        )
    return np.asarray(rows, dtype=np.int64)
