"""Calibration (§IV.A's method): the calibration programs, run in the virtual RCX on a
robot of known constants, give those constants back."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from cga.calibration import TIMING_OPCODES, UNIT_CM, Measurements, calibrate, calibration_programs
from cga.cli import main
from cga.config import build, load_toml
from cga.randomness import RandomStream
from cga.rcx.compiler import compile_nqc
from cga.rcx.image import parse_rcx
from cga.rcx.vm import VirtualRCX
from cga.world.arena import Arena
from cga.world.robot import RobotModel
from cga.world.simulation import Simulation
from tests.helpers import listed_opcodes, require_tool

TRUE = RobotModel(spin_deg_per_tick=1.3, wheel_track=12.5, opcode_ticks=0.41, beam_angle_deg=25)


def _measure(name: str, robot: RobotModel) -> tuple[float, float]:
    """Run a calibration program in the virtual RCX: (degrees turned, cm driven)."""
    image = parse_rcx(compile_nqc(calibration_programs(90, 200)[name]))
    sim = Simulation(Arena("empty", (), start=(150.0, 150.0, 90.0)), robot)
    assert VirtualRCX(image, sim, RandomStream(0)).run()
    sim.flush()
    turned = (math.degrees(sim.th) - 90.0) % 360.0
    return turned, math.dist((150.0, 150.0), (sim.x, sim.y)) * UNIT_CM


def test_the_programs_measured_in_the_virtual_rcx_give_the_robot_back() -> None:
    require_tool("nqc")
    spin_deg, _ = _measure("spin.nqc", TRUE)
    _, straight_cm = _measure("straight.nqc", TRUE)
    assert spin_deg > 90 * 1.3  # the opcodes add to the spin: the formula must account for them
    seconds = TIMING_OPCODES * TRUE.opcode_ticks / 100.0
    got = calibrate(Measurements(90, spin_deg, 200, straight_cm, 25.0, seconds))
    assert got.opcode_ticks == TRUE.opcode_ticks
    assert got.spin_deg_per_tick == pytest.approx(1.3, rel=1e-12)
    assert got.wheel_track == pytest.approx(12.5, rel=1e-12)
    assert got.beam_angle_deg == 25
    assert got.forward_speed_cm_s == pytest.approx(TRUE.forward_speed_cm_s, rel=1e-12)


def test_the_paper_robot_is_its_own_calibration() -> None:
    require_tool("nqc")
    paper = RobotModel()
    spin_deg, _ = _measure("spin.nqc", paper)
    _, cm = _measure("straight.nqc", paper)
    got = calibrate(Measurements(90, spin_deg, 200, cm))
    assert got.spin_deg_per_tick == pytest.approx(1.0, rel=1e-12) and got.wheel_track == pytest.approx(15.0, rel=1e-12)
    assert got.opcode_ticks == 0.32


def test_the_timing_program_has_the_opcodes_it_claims() -> None:
    require_tool("nqc")
    lines = listed_opcodes(calibration_programs()["timing.nqc"])
    first, last = lines.index("playt"), len(lines) - 1
    assert lines[last] == "playt" and last - first == TIMING_OPCODES


def test_cli_writes_the_programs_and_a_model_that_loads(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["calibrate", "--programs", str(tmp_path / "cal")]) == 0
    assert sorted(p.name for p in (tmp_path / "cal").iterdir()) == ["spin.nqc", "straight.nqc", "timing.nqc"]
    out = tmp_path / "robot.toml"
    assert main(["calibrate", "--spin-degrees", "95", "--straight-cm", "20", "--timing-seconds", "3.5",
                 "-o", str(out)]) == 0
    robot = build(RobotModel, load_toml(out), str(out))
    assert robot.opcode_ticks == 0.35 and robot.spin_deg_per_tick == pytest.approx(95 / (90 + 3 * 0.35))
    assert main(["simulate", "tests/data/figure1.scm", "--robot", str(out)]) == 0


@pytest.mark.parametrize("argv", [
    ["calibrate", "--spin-degrees", "95"],
    ["calibrate", "--spin-degrees", "-5", "--straight-cm", "20"],
    ["calibrate", "--spin-degrees", "95", "--straight-cm", "20", "--beam-angle", "120"],
])
def test_bad_measurements_are_one_line_and_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("cga: ") and err.count("\n") == 1


@pytest.mark.parametrize("flag, value", [("--spin-wait", "0"), ("--spin-wait", "99999"), ("--straight-wait", "0"),
                                         ("--straight-wait", "32768")])
def test_calibration_programs_refuse_waits_nqc_rejects(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                       flag: str, value: str) -> None:
    assert main(["calibrate", "--programs", str(tmp_path / "cal"), flag, value]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and flag in err and "1..32767" in err
    assert not (tmp_path / "cal").exists()


def test_calibration_programs_at_the_limits_compile() -> None:
    require_tool("nqc")
    for name, text in calibration_programs(1, 32767).items():
        compile_nqc(text, "RCX")
    with pytest.raises(ValueError, match="spin_wait"):
        calibration_programs(32768, 200)


def test_the_printed_next_step_carries_the_waits(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["calibrate", "--programs", str(tmp_path / "cal"), "--spin-wait", "120", "--straight-wait", "300"]) == 0
    out = capsys.readouterr().out
    step = out[out.index("cga calibrate"):]
    assert "--spin-wait 120" in step and "--straight-wait 300" in step
