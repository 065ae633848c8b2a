"""The NQC translation (§VI): readable, golden for Figure 1, compiled by the real nqc."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from cga.robot.export.nqc import to_nqc
from cga.methods.ga import random_population
from cga.machine.program import Program
from cga.machine.programfile import parse_scheme_many
from cga.robot.rcx.compiler import CompileError, compile_nqc, list_nqc
from cga.robot.rcx.image import parse_rcx
from cga.world.robot import RobotModel
from tests.helpers import asm, listed_opcodes, require_tool

DATA = Path(__file__).parents[2] / "data"
GOLDEN = DATA / "golden"


def test_figure1_export_is_the_golden_file_byte_for_byte(figure1: Program) -> None:
    # regenerate after an intended change: cga export tests/data/figure1.scm -o tests/data/golden/figure1.nqc
    assert to_nqc(figure1) == (GOLDEN / "figure1.nqc").read_text()


def test_header_names_format_seed_generation_and_fitness(figure1: Program) -> None:
    text = to_nqc(figure1, {"seed": 3, "spawn_key": [0, 1], "layout": "2", "generation": 350, "fitness": 179999.5})
    head = text.splitlines()[:2]
    assert head[0].startswith("// cga export, format 1: NQC")
    assert head[1] == "// seed 3, layout 2, generation 350, fitness 179999.5"


def test_wiring_and_sensor_setup(figure1: Program) -> None:
    text = to_nqc(figure1)
    setup = text[text.index("task main()"):text.index("gene_0:")]
    assert "SetSensor(SENSOR_1, SENSOR_LIGHT);" in setup and "SetSensor(SENSOR_3, SENSOR_LIGHT);" in setup
    assert "SetSensor(SENSOR_2, SENSOR_TOUCH);" in setup
    assert "OUT_B" not in text


def test_every_instruction_carries_its_machine_code_and_every_gene_its_loop_count(figure1: Program) -> None:
    text = to_nqc(figure1)
    for i, gene in enumerate(figure1.genes):
        assert f"// gene {i}: loop count {gene.repeat:02b}" in text
        for code in gene.codes:
            assert f"// {code:09b}" in text


def test_a_counted_gene_is_written_out_and_a_forever_gene_loops_back() -> None:
    prog = asm("gene 0: repeat (3) {\n OnFwd(OUT_A);\n Wait(10);\n}\ngene 1: forever {\n Wait(20);\n}")
    text = to_nqc(prog)
    assert text.count("Wait(10);") == 3 and text.count("// pass ") == 3
    assert re.search(r"gene_1:\n\s*Wait\(20\);[^\n]*\n(\s*//[^\n]*\n)*\s*goto gene_1;", text)


def test_the_light_turn_uses_the_robot_models_turn_time() -> None:
    prog = asm("gene 0: repeat (1) {\n if (S1 < S3) goto gene_1; else goto end;\n}")
    assert "Wait(30); Fwd(OUT_C)" in to_nqc(prog)
    assert "Wait(15); Fwd(OUT_C)" in to_nqc(prog, robot=RobotModel(spin_deg_per_tick=2.0))
    assert "SPIN_RIGHT" not in to_nqc(asm("gene 0: repeat (1) {\n Wait(10);\n}"))


def _programs() -> list[Program]:
    evolved = parse_scheme_many((DATA / "evolved.scm").read_text())[::5]
    rng = np.random.default_rng(41)
    rand = [Program.from_array(a) for a in random_population(rng, 40)]
    every_code = [Program.from_array(np.array([[r] + [c] * 6 for r in range(4)] + [[1] + [c] * 6] * 3))
                  for c in range(0, 512, 7)]
    return evolved + rand + every_code


@pytest.mark.parametrize("target", ["RCX", "RCX2"])
def test_exports_compile_with_nqc_within_the_rcx_limits(target: str) -> None:
    require_tool("nqc")
    programs = _programs()
    assert len(programs) > 100
    for i, program in enumerate(programs):
        image = parse_rcx(compile_nqc(to_nqc(program), target), f"program {i}")
        assert image.target_name == target
        # one task, no subroutines, no variables (the RCX allows 10, 8 and 32)
        assert [(f.kind, f.number) for f in image.fragments] == [(0, 0)]
        assert [s.kind for s in image.symbols] == [0]
        assert len(image.task().code) < 6000, "beyond the RCX's user memory"


def test_rcx_and_rcx2_listings_are_the_same_bytecode(figure1: Program) -> None:
    require_tool("nqc")
    assert list_nqc(to_nqc(figure1), "RCX") == list_nqc(to_nqc(figure1), "RCX2")


def test_a_compile_error_comes_back_with_nqcs_message() -> None:
    require_tool("nqc")
    with pytest.raises(CompileError, match="undefined label"):
        compile_nqc("task main() { goto nowhere; }\n")


@pytest.mark.parametrize(("text", "opcodes"), [
    ("Null;", 0),
    ("Code(011000101);", 0),
    ("Wait(50);", 1),
    ("Wait(Random(50));", 1),
    ("OnFwd(OUT_A);", 2),
    ("OnRev(OUT_C);", 2),
    ("Off(OUT_A);", 1),
    ("goto gene_1;", 1),
])
def test_straight_line_instructions_compile_to_the_executors_opcode_counts(text: str, opcodes: int) -> None:
    # the executor's table (src/cga/machine/executor.py): program start 8, program end 1
    require_tool("nqc")
    from cga.machine.executor import STARTUP_OPCODES

    names = listed_opcodes(to_nqc(asm(f"gene 0: repeat (1) {{\n {text}\n}}")))
    assert len(names) == STARTUP_OPCODES + opcodes + 1
    assert names[-1] == "out"  # Off(OUT_A+OUT_C) at end:


@pytest.mark.parametrize("light", ["S1 < S3", "BUMPED"])
def test_the_plain_light_test_compiles_to_a_chk_and_a_jump_as_the_bumper(light: str) -> None:
    # issue 19: ``if (SENSOR_1 < SENSOR_3) goto t; goto f;``, the executor's 2 opcodes
    require_tool("nqc")
    plain = RobotModel(light_test="plain")
    source = to_nqc(asm(f"gene 0: repeat (1) {{\n if ({light}) goto gene_1; else goto gene_2;\n}}"), robot=plain)
    assert "SPIN" not in source and "Wait" not in source
    assert listed_opcodes(source)[8:] == ["chk", "jmp", "jmp", "out"]  # chk, then one of the two jumps


def test_a_forever_pass_costs_one_jump_back() -> None:
    require_tool("nqc")
    names = listed_opcodes(to_nqc(asm("gene 0: forever {\n Wait(10);\n}")))
    assert names[8:] == ["wait", "jmp", "out"]


# ------------------------------------------------------------------ issue 9: values within the target's limits
def _spinning(turn_ticks: float) -> RobotModel:
    """A robot whose light instruction turns for ``turn_ticks`` ticks (30 degrees)."""
    return RobotModel(spin_deg_per_tick=30.0 / turn_ticks)


@pytest.mark.parametrize("spin", [1e-9, 0.0005])
def test_a_turn_past_nqcs_wait_is_refused_naming_the_key(figure1: Program, spin: float) -> None:
    from cga.errors import LimitError

    with pytest.raises(LimitError) as err:
        to_nqc(figure1, robot=RobotModel(spin_deg_per_tick=spin))
    assert err.value.key == "spin_deg_per_tick" and "32767" in err.value.message


def test_the_longest_turn_nqc_takes_compiles(figure1: Program) -> None:
    from cga.errors import LimitError

    require_tool("nqc")
    text = to_nqc(figure1, robot=_spinning(32767))
    assert "Wait(32767)" in text
    compile_nqc(text, "RCX")
    with pytest.raises(LimitError):
        to_nqc(figure1, robot=_spinning(32768))


def test_the_other_targets_refuse_an_absurd_turn(figure1: Program) -> None:
    from cga.errors import LimitError
    from cga.robot.export.nxc import to_nxc
    from cga.robot.export.pybricks import to_pybricks

    for write in (to_nxc, to_pybricks):
        with pytest.raises(LimitError, match="spin_deg_per_tick"):
            write(figure1, None, RobotModel(spin_deg_per_tick=1e-9))


@pytest.mark.parametrize("command", ["export", "verify"])
def test_cli_names_the_robot_file_and_key(tmp_path, figure1: Program, capsys, command: str) -> None:
    from cga.cli import main

    robot = tmp_path / "robot.toml"
    robot.write_text("spin_deg_per_tick = 0.0005\n")
    assert main([command, str(DATA / "figure1.scm"), "--robot", str(robot)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{robot}: key 'spin_deg_per_tick'" in err and "32767" in err


def test_header_values_that_would_break_the_code_are_refused(figure1: Program) -> None:
    from cga.errors import InputError

    for meta, key in (({"layout": "2\ntask main() {}"}, "meta.layout"), ({"fitness": "x"}, "meta.fitness"),
                      ({"colour": 1}, "meta.colour")):
        with pytest.raises(InputError) as err:
            to_nqc(figure1, meta)
        assert err.value.where == f"key {key!r}"
