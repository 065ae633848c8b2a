"""The machine code (§IV.A, Figures 1-2)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

from hypothesis import given, strategies as st

from cga.machine.isa import HALT_TARGET, N_CODES, POOL, TABLE, Motor, MotorMode, Op, decode, decode_table, parse_bits


def test_figure2_codes_decode_as_the_paper_says() -> None:
    # Figure 2: the gene ("01" "000000110" "000000011" "001010100" "000011010" "000011001" "000000000")
    assert decode(parse_bits("000000110")) == decode(6)
    on_fwd_c = decode(parse_bits("000000110"))
    assert (on_fwd_c.op, on_fwd_c.arg, on_fwd_c.mode) == (Op.MOTOR, Motor.C, MotorMode.FWD)
    wait = decode(parse_bits("000000011"))
    assert (wait.op, wait.arg) == (Op.WAIT, 50)
    light = decode(parse_bits("001010100"))
    assert (light.op, light.true_target, light.false_target) == (Op.IF_LIGHT, 2, 4)
    rev_c = decode(parse_bits("000011010"))
    assert (rev_c.op, rev_c.arg, rev_c.mode) == (Op.MOTOR, Motor.C, MotorMode.REV)
    rev_a = decode(parse_bits("000011001"))
    assert (rev_a.op, rev_a.arg, rev_a.mode) == (Op.MOTOR, Motor.A, MotorMode.REV)
    assert decode(0).op is Op.NULL and decode(0).assigned


def test_section_iv_a_examples() -> None:
    # "the machine code equivalent of the instruction OnFwd(OUT_A) ... is 00000101"
    fwd_a = decode(0b000000101)
    assert (fwd_a.op, fwd_a.arg, fwd_a.mode) == (Op.MOTOR, Motor.A, MotorMode.FWD)
    # "if 001 010 000 was encountered ... S1<S3 ... loop number 2 ... loop number 0"
    ins = decode(0b001010000)
    assert (ins.op, ins.true_target, ins.false_target) == (Op.IF_LIGHT, 2, 0)


def test_every_code_of_figure1_decodes_to_an_assigned_instruction(figure1) -> None:
    for gene in figure1.genes:
        for code in gene.codes:
            assert decode(code).assigned, format(code, "09b")


def test_pool_has_nineteen_distinct_instructions() -> None:
    assert len(POOL) == 19
    assert len({(s.op, s.arg, s.mode) for s in POOL}) == 19


def test_table_patterns_do_not_overlap() -> None:
    for code in range(N_CODES):
        assert sum(spec.matches(code) for spec in TABLE) <= 1


@given(st.integers(0, N_CODES - 1))
def test_every_9_bit_code_decodes(code: int) -> None:
    ins = decode(code)
    assert ins.code == code
    if ins.branches:
        assert 0 <= ins.true_target <= HALT_TARGET
    if not ins.assigned:
        assert ins.op is Op.NULL


def test_unassigned_codes_exist_and_are_null() -> None:
    unassigned = [c for c in range(N_CODES) if not decode(c).assigned]
    assert 0 < len(unassigned) < N_CODES
    assert decode(0b111111111).assigned is False


def test_decode_table_matches_decode() -> None:
    table = decode_table()
    for code in range(N_CODES):
        ins = decode(code)
        assert tuple(table[code]) == (int(ins.op), ins.arg, ins.mode, ins.true_target, ins.false_target, int(ins.assigned))


# ---------------------------------------------------------------- the package's import graph
_SRC = Path(__file__).resolve().parents[2] / "src"


def _import_graph() -> dict[str, set[str]]:
    """Module -> the package modules it imports, at the top or inside a function."""
    names = {}
    for path in (_SRC / "cga").rglob("*.py"):
        parts = list(path.relative_to(_SRC).with_suffix("").parts)
        names[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph: dict[str, set[str]] = {}
    for name, path in names.items():
        found: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                found.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                found.add(node.module)
                found.update(f"{node.module}.{alias.name}" for alias in node.names)
        # the package itself (cga/__init__) re-exports everything; importing a module loads it
        # first in any case, so an edge to it is no circle of the modules' own making
        graph[name] = {m for m in found if m in names and m != "cga"}
    return graph


def _circles_through(module: str, graph: dict[str, set[str]]) -> list[list[str]]:
    """Every simple import path that leaves ``module`` and comes back to it."""
    circles: list[list[str]] = []

    def walk(path: list[str]) -> None:
        for nxt in sorted(graph[path[-1]]):
            if nxt == module:
                circles.append([*path, module])
            elif nxt not in path:
                walk([*path, nxt])

    walk([module])
    return circles


def test_the_machine_code_modules_are_in_no_import_circle() -> None:
    # issue 12: isa imported assembly.mnemonic while assembly imports isa
    graph = _import_graph()
    assert "cga.machine.assembly" in graph["cga.machine.programfile"]  # the graph sees real imports
    for module in ("cga.machine.isa", "cga.machine.program", "cga.machine.assembly"):
        assert _circles_through(module, graph) == [], module


def test_isa_works_alone_with_every_other_cga_module_unimportable() -> None:
    # Load isa.py by its file in a fresh interpreter in which importing any cga module fails,
    # and write every code's mnemonic: isa needs nothing of the package.
    script = f"""
import importlib.abc, importlib.util, sys
class Refuse(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "cga" or name.startswith("cga."):
            raise ImportError("blocked: " + name)
        return None
sys.meta_path.insert(0, Refuse())
spec = importlib.util.spec_from_file_location("isa_alone", {str(_SRC / "cga" / "machine" / "isa.py")!r})
isa = importlib.util.module_from_spec(spec)
sys.modules["isa_alone"] = isa
spec.loader.exec_module(isa)
print("\\n".join(isa.decode(code).mnemonic for code in range(isa.N_CODES)))
print(sorted(m for m in sys.modules if m == "cga" or m.startswith("cga.")))
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[-1] == "[]"
    assert lines[:-1] == [decode(code).mnemonic for code in range(N_CODES)]


def test_mnemonics_are_the_assembler_text() -> None:
    # the public name cga.machine.assembly.mnemonic keeps working, and is the property's text
    from cga.machine.assembly import mnemonic, parse_text

    for code in range(N_CODES):
        ins = decode(code)
        assert mnemonic(ins) == ins.mnemonic
    assert decode(0b001010100).mnemonic == "if (S1 < S3) goto gene_2; else goto gene_4"
    assert decode(0b000111111).mnemonic == "goto end"
    assert decode(0b000011001).mnemonic == "OnRev(OUT_A)"
    assert decode(0b000000100).mnemonic == "Wait(Random(50))"
    text = "gene 0: forever {\n" + "".join(f"    {decode(c).mnemonic};\n" for c in (5, 0b010011110, 0b011000101)) + "}\n"
    assert parse_text(text).genes[0].codes[:3] == (5, 0b010011110, 0b011000101)
