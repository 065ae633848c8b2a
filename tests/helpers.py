"""Small helpers for tests: programs from assembler text."""

from __future__ import annotations

from cga.assembly import parse_text
from cga.program import Program


def asm(text: str) -> Program:
    """Assemble ``text`` (genes not given are once-through Null genes)."""
    return parse_text(text, "<test>")
