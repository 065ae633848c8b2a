"""The NXC translation for the NXT: golden for Figure 1, compiled by nbc."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

from cga.robot.export.nxc import to_nxc
from cga.methods.ga import random_population
from cga.machine.program import Program
from tests.helpers import asm, require_tool

GOLDEN = Path(__file__).parents[2] / "data" / "golden"


def test_figure1_export_is_the_golden_file_byte_for_byte(figure1: Program) -> None:
    # regenerate: cga export tests/data/figure1.scm --target nxc -o tests/data/golden/figure1.nxc
    assert to_nxc(figure1) == (GOLDEN / "figure1.nxc").read_text()


def test_waits_are_milliseconds_and_random_covers_0_to_n() -> None:
    text = to_nxc(asm("gene 0: repeat (1) {\n Wait(50);\n Wait(Random(50));\n OnRev(OUT_C);\n}"))
    assert "Wait(500);" in text and "Wait(10 * Random(51));" in text and "OnRev(OUT_C, 100);" in text
    assert "SetSensorTouch(IN_2);" in text


def test_exports_compile_with_nbc(figure1: Program, tmp_path: Path) -> None:
    nbc = require_tool("nbc")
    programs = [figure1] + [Program.from_array(a) for a in random_population(np.random.default_rng(8), 9)]
    for i, program in enumerate(programs):
        src = tmp_path / f"p{i}.nxc"
        src.write_text(to_nxc(program))
        proc = subprocess.run([nbc, "-q", "-sm-", f"-O={tmp_path / f'p{i}.rxe'}", str(src)],
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 0, f"program {i}: {proc.stdout} {proc.stderr}"
        assert (tmp_path / f"p{i}.rxe").stat().st_size > 0


def test_nbc_rejects_a_broken_file(tmp_path: Path) -> None:
    # the compile check above can fail: nbc exits non-zero on an error
    nbc = require_tool("nbc")
    src = tmp_path / "bad.nxc"
    src.write_text("task main() { goto nowhere; }\n")
    proc = subprocess.run([nbc, "-q", "-sm-", f"-O={tmp_path / 'bad.rxe'}", str(src)], capture_output=True)
    assert proc.returncode != 0
