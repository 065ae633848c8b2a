"""The translation is faithful: 540 programs, exported, compiled by nqc, run in the
virtual RCX, each match the reference executor motion by motion (§VI).

Per configuration: a third of the evolved programs (``tests/data/evolved.scm``, the
best programs of a default ``cga reproduce`` run, every 10th generation: 148 in
all), 20 of them with the paper's 25,000-tick timer and the rest with 5,000 ticks;
random programs (§IV.B's initial population) to make 170, 10 of them with the full
timer and the rest with 5,000; and 10 adversarial ones
(loops without a wait, jumps to self, the light instruction in a loop, every
code).  The shorter timer is a robot-model parameter like any other, so each
run still covers the programs' start, their turns, waits and branches.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cga.methods.ga import random_population
from cga.machine.program import Program
from cga.machine.programfile import parse_scheme_many
from cga.robot.rcx.verification import TOLERANCE, verify
from cga.world.arena import load_layout
from cga.world.robot import RobotModel
from cga.machine.executor import run_program
from tests.helpers import asm, require_tool

EVOLVED = parse_scheme_many((Path(__file__).parents[2] / "data" / "evolved.scm").read_text())
PAPER = RobotModel()
SHORT = RobotModel(timer_ticks=5000.0)
ADVERSARIAL = [
    asm("gene 0: repeat (1) {\n goto gene_0;\n}"),
    asm("gene 0: forever {\n Null;\n}"),
    asm("gene 0: forever {\n OnFwd(OUT_A);\n OnRev(OUT_A);\n}"),
    asm("gene 0: forever {\n if (S1 < S3) goto gene_0; else goto gene_0;\n}"),
    asm("gene 0: forever {\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n if (BUMPED) goto gene_1; else goto gene_0;\n}\n"
        "gene 1: forever {\n OnRev(OUT_A);\n Wait(Random(50));\n if (S1 < S3) goto gene_0; else goto gene_1;\n}"),
    asm("gene 0: forever {\n OnFwd(OUT_A);\n if (BUMPED && S1 > S3) goto gene_2; else goto gene_0;\n}\n"
        "gene 1: repeat (2) {\n Wait(500);\n}\n"
        "gene 2: repeat (3) {\n OnRev(OUT_C);\n Wait(10);\n if (BUMPED && S1 < S3) goto end; else goto gene_1;\n}"),
    asm("gene 0: repeat (3) {\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n Wait(200);\n Off(OUT_A);\n Wait(20);\n Off(OUT_C);\n}"),
    *[Program.from_array(np.array([[r] + [c] * 6 for r in (0, 1, 2, 3, 0, 1, 2)])) for c in (0b001000001, 0b010011100, 0b000111011)],
]


def _programs(config: int) -> list[tuple[Program, RobotModel]]:
    evolved = EVOLVED[config - 1::3]
    assert len(evolved) >= 45
    rng = np.random.default_rng(1000 + config)
    rand = [Program.from_array(a) for a in random_population(rng, 170 - len(evolved))]
    return ([(p, PAPER) for p in evolved[:20]] + [(p, SHORT) for p in evolved[20:]]
            + [(p, PAPER) for p in rand[:10]] + [(p, SHORT) for p in rand[10:]]
            + [(p, SHORT) for p in ADVERSARIAL])


@pytest.mark.parametrize("config", [1, 2, 3])
def test_every_program_matches_the_reference_executor(config: int) -> None:
    require_tool("nqc")
    arena = load_layout(str(config))
    programs = _programs(config)
    assert len(programs) == 180
    worst = 0.0
    motions = 0
    for i, (program, robot) in enumerate(programs):
        v = verify(program, arena, robot, key=(config << 32) + i)
        assert v.ok, f"configuration {config}, program {i}: {v.divergence}, {v.max_position}, {v.max_heading_deg}"
        worst = max(worst, v.max_position, v.max_heading_deg)
        motions += v.motions
    assert worst <= TOLERANCE
    assert motions > 180 * 10  # the comparison had something to compare
    print(f"configuration {config}: 180 programs, {motions} motions, max deviation {worst}")


def test_on_a_noisy_robot_the_virtual_rcx_meets_the_same_noise() -> None:
    """The noise is drawn per opcode, motion and reading (docs/model.md item 37); the
    virtual RCX runs the bytecode nqc emits, so it meets the noise in the same order
    only if the executor's opcode accounting is the bytecode's: checked here."""
    from cga.world.noise import Noise

    require_tool("nqc")
    noise = Noise(motor_mismatch=0.05, speed_noise=0.02, light_noise=2.0, opcode_jitter=0.1, start_position=5.0,
                  start_heading_deg=5.0)
    programs = _programs(2)[::6]
    for i, (program, robot) in enumerate(programs):
        v = verify(program, load_layout("2"), robot, key=7000 + i, noise=noise)
        assert v.ok and v.divergence is None, f"program {i}: {v.divergence}, {v.max_position}"
        assert v.reference == run_program(program, load_layout("2"), robot, 7000 + i, record=True, noise=noise)
    assert len(programs) == 30


def test_the_plain_light_test_matches_the_reference_executor() -> None:
    """Issue 19: with ``light_test = "plain"`` the export writes the bare comparison, and the
    compiled bytecode does what the executor does (deviation 0), on 60 programs."""
    require_tool("nqc")
    plain = RobotModel(timer_ticks=5000.0, light_test="plain")
    rng = np.random.default_rng(1019)
    programs = [Program.from_array(a) for a in random_population(rng, 45)] + ADVERSARIAL + EVOLVED[::30]
    motions = 0
    for config in (1, 2, 3):
        arena = load_layout(str(config))
        for i, program in enumerate(programs[config - 1::3]):
            v = verify(program, arena, plain, key=(config << 32) + i)
            assert v.ok, f"configuration {config}, program {i}: {v.divergence}, {v.max_position}"
            assert v.reference == run_program(program, arena, plain, (config << 32) + i, record=True)
            motions += v.motions
    assert motions > len(programs) * 5
