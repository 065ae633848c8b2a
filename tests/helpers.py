"""Small helpers for tests: programs from assembler text."""

from __future__ import annotations

from cga.assembly import parse_text
from cga.program import Program


def asm(text: str) -> Program:
    """Assemble ``text`` (genes not given are once-through Null genes)."""
    return parse_text(text, "<test>")


def require_tool(name: str) -> str:
    """The path of an external tool (nqc, nbc); skip the test if it is missing, unless
    ``CGA_REQUIRE_TOOLS=1`` (as CI sets it), which makes a missing tool a failure."""
    import os
    import shutil

    import pytest

    path = shutil.which(name)
    if path is None:
        if os.environ.get("CGA_REQUIRE_TOOLS") == "1":
            pytest.fail(f"{name} is not installed, and CGA_REQUIRE_TOOLS=1")
        pytest.skip(f"{name} is not installed (apt-get install {name})")
    return path


def listed_opcodes(source: str, target: str = "RCX") -> list[str]:
    """The opcode names of ``nqc -L``'s listing of NQC ``source``, in address order."""
    from cga.rcx.compiler import list_nqc

    return [line.split()[1] for line in list_nqc(source, target).splitlines() if line[:3].isdigit()]


def small_experiment():  # type: ignore[no-untyped-def]
    """A tiny experiment (2 runs of 2 layouts, 3 generations of 12, 100 random programs, seed 7)."""
    from cga.experiment import ExperimentConfig, replace_config

    return replace_config(ExperimentConfig(), runs=2, layouts=("1", "2"), generations=3, population=12,
                          baseline_programs=100, seed=7)
