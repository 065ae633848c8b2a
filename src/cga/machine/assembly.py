"""Readable NQC-like text for programs, and the assembler that reads it back.

``cga decode FILE`` prints this text; a person can edit it or write a program from
scratch and pass the ``.txt`` file to any command.  Example::

    // cga program, format 1
    gene 0: repeat (3) {
        OnFwd(OUT_A);                                  // 000000101
        Wait(200);                                     // 000011000
        if (S1 < S3) goto gene_2; else goto gene_4;    // 001010100
        goto end;                                      // 000111111
        Code(011000101);                               // unassigned: does nothing
        Null;                                          // 000000000
    }
    gene 1: forever {
        ...
    }

Rules of the assembler:

* ``//`` starts a comment; blank lines are ignored.
* Genes are numbered from 0 in order.  A gene with fewer than six instructions is
  padded with ``Null``; genes missing at the end are ``repeat (1)`` of six ``Null``.
* ``goto end`` is target 7: past the last gene, the program halts (§IV.C).
* ``Code(bbbbbbbbb)`` gives any 9-bit code literally (unassigned codes print so).

One instruction's text (:func:`cga.machine.isa.mnemonic`, re-exported here) belongs to the
machine code and lives in :mod:`cga.machine.isa`; this module writes and reads whole programs.
"""

from __future__ import annotations

import re

from cga.errors import InputError
from cga.machine.isa import CONDITION_TEXT, HALT_TARGET, MOTOR_TEXT, TABLE, Motor, Op, decode, format_bits, mnemonic
from cga.machine.program import GENE_LENGTH, N_GENES, Gene, Program

__all__ = ["mnemonic", "to_text", "parse_text", "REPEAT_TEXT"]

#: How the loop count of a gene is written.
REPEAT_TEXT = {1: "repeat (1)", 2: "repeat (2)", 3: "repeat (3)", 0: "forever"}


def to_text(program: Program, header: str = "") -> str:
    """The whole program as assembler text, a block per gene.

    Args:
        program: what to print.
        header: extra words for the first comment line (seed, fitness, ...).
    """
    lines = [f"// cga program, format 1{', ' + header if header else ''}"]
    for i, gene in enumerate(program.genes):
        lines.append(f"gene {i}: {REPEAT_TEXT[gene.repeat]} {{")
        for code in gene.codes:
            ins = decode(code)
            note = format_bits(code) if ins.assigned else "unassigned: does nothing"
            lines.append(f"    {mnemonic(ins) + ';':<46} // {note}")
        lines.append("}")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- assembler
_GENE_RE = re.compile(r"^gene\s+(\d+)\s*:\s*(?:repeat\s*\(\s*([123])\s*\)|(forever))\s*\{$")
_TARGET = r"(gene_?[0-6]|end)"
_INSTRUCTION_RES: list[tuple[re.Pattern[str], str]] = [
    (re.compile(r"^Null$"), "null"),
    (re.compile(r"^Wait\s*\(\s*Random\s*\(\s*(\d+)\s*\)\s*\)$"), "wait_random"),
    (re.compile(r"^Wait\s*\(\s*(\d+)\s*\)$"), "wait"),
    (re.compile(r"^(OnFwd|OnRev|Off)\s*\(\s*OUT_([AC])\s*\)$"), "motor"),
    (re.compile(r"^goto\s+" + _TARGET + r"$"), "jump"),
    (
        re.compile(
            r"^if\s*\(\s*(S1\s*<\s*S3|BUMPED|BUMPED\s*&&\s*S1\s*<\s*S3|BUMPED\s*&&\s*S1\s*>\s*S3)\s*\)"
            r"\s*goto\s+" + _TARGET + r"\s*;\s*else\s+goto\s+" + _TARGET + r"$"
        ),
        "branch",
    ),
    (re.compile(r"^Code\s*\(\s*([01]{9})\s*\)$"), "code"),
]


def _parse_target(word: str) -> int:
    return HALT_TARGET if word == "end" else int(word[-1])


def _spec_code(op: Op, arg: int = 0, mode: int = 0) -> int | None:
    for spec in TABLE:
        if spec.op is op and spec.arg == arg and spec.mode == mode:
            return spec.fixed_value
    return None


def _assemble(text: str, path: str, lineno: int) -> int:
    where = f"line {lineno}"
    for regex, kind in _INSTRUCTION_RES:
        m = regex.match(text)
        if not m:
            continue
        if kind == "null":
            return 0
        if kind in ("wait", "wait_random"):
            op = Op.WAIT if kind == "wait" else Op.WAIT_RANDOM
            value = int(m.group(1)) if len(m.group(1)) < 8 else -1
            code = _spec_code(op, value)
            if code is None:
                allowed = ", ".join(str(s.arg) for s in TABLE if s.op is op)
                raise InputError(path, where, f"{text} is not in the instruction set (allowed: {allowed})")
            return code
        if kind == "motor":
            mode = next(mode for mode, word in MOTOR_TEXT.items() if word == m.group(1))
            code = _spec_code(Op.MOTOR, Motor[m.group(2)], mode)
            assert code is not None
            return code
        if kind == "jump":
            base = _spec_code(Op.JUMP)
            assert base is not None
            return base | _parse_target(m.group(1))
        if kind == "branch":
            cond = re.sub(r"\s+", " ", m.group(1).replace("<", " < ").replace(">", " > "))
            cond = re.sub(r"\s+", " ", cond.replace("&&", " && ")).strip()
            op = next(o for o, c in CONDITION_TEXT.items() if c == cond)
            base = _spec_code(op)
            assert base is not None
            return base | (_parse_target(m.group(2)) << 3) | _parse_target(m.group(3))
        return int(m.group(1), 2)
    raise InputError(path, where, f"not an instruction: {text!r}")


def parse_text(text: str, path: str = "<text>") -> Program:
    """Assemble program text (see the module docstring for the rules).

    Raises:
        InputError: naming ``path`` and the line that is wrong.
    """
    genes: list[Gene] = []
    current: list[int] | None = None
    repeat = 1
    open_line = 0
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("//", 1)[0].strip()
        if not line:
            continue
        where = f"line {lineno}"
        if current is None:
            m = _GENE_RE.match(line)
            if not m:
                raise InputError(path, where, f"expected 'gene {len(genes)}: repeat (N) {{' or 'gene {len(genes)}: forever {{', got {line!r}")
            number = int(m.group(1)) if len(m.group(1)) < 4 else -1
            if number != len(genes):
                raise InputError(path, where, f"expected gene {len(genes)}, got gene {m.group(1)}")
            if number >= N_GENES:
                raise InputError(path, where, f"a program has at most {N_GENES} genes")
            repeat = 0 if m.group(3) else int(m.group(2))
            current, open_line = [], lineno
            continue
        if line == "}":
            current += [0] * (GENE_LENGTH - len(current))
            genes.append(Gene(repeat, tuple(current)))
            current = None
            continue
        if not line.endswith(";"):
            raise InputError(path, where, f"an instruction ends with ';': {line!r}")
        if len(current) == GENE_LENGTH:
            raise InputError(path, where, f"gene {len(genes)} has more than {GENE_LENGTH} instructions")
        current.append(_assemble(line[:-1].strip(), path, lineno))
    if current is not None:
        raise InputError(path, f"line {open_line}", f"gene {len(genes)} is not closed with '}}'")
    if not genes:
        raise InputError(path, "", "no genes found (expected 'gene 0: repeat (N) {')")
    while len(genes) < N_GENES:
        genes.append(Gene(1, (0,) * GENE_LENGTH))
    return Program(tuple(genes))
