"""Calibration (§IV.A's method): the calibration programs, run in the virtual RCX on a
robot of known constants, give those constants back."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from cga.robot.calibration import TIMING_OPCODES, UNIT_CM, Measurements, calibrate, calibration_programs
from cga.cli import main
from cga.config import build, load_toml
from cga.randomness import RandomStream
from cga.robot.rcx.compiler import compile_nqc
from cga.robot.rcx.image import parse_rcx
from cga.robot.rcx.vm import VirtualRCX
from cga.world.arena import Arena
from cga.world.robot import RobotModel
from cga.world.noise import Noise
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


# ------------------------------------------------------------------ repeated measurements (issue 23)
def _noisy_runs(name: str, noise: Noise, runs: int) -> list[tuple[float, float]]:
    """``runs`` runs of a calibration program in the virtual RCX on TRUE with ``noise``, each
    with its own key: (degrees turned counter-clockwise, cm driven)."""
    image = parse_rcx(compile_nqc(calibration_programs(90, 200)[name]))
    out = []
    for key in range(runs):
        sim = Simulation(Arena("empty", (), start=(150.0, 150.0, 90.0)), TRUE, noise=noise, key=1000 + key)
        assert VirtualRCX(image, sim, RandomStream(key)).run()
        sim.flush()
        turned = (math.degrees(sim.th) - 90.0 + 180.0) % 360.0 - 180.0
        out.append((turned, math.dist((150.0, 150.0), (sim.x, sim.y)) * UNIT_CM))
    return out


def _measurement_file(path: Path, straight: list[tuple[float, float]], spins: list[float],
                      places: list[list[int]]) -> Path:
    path.write_text("spin_wait = 90\nstraight_wait = 200\nbeam_angle = 25\n\n[straight]\n"
                    f"distance_cm = {[d for _, d in straight]}\nend_heading_deg = {[h for h, _ in straight]}\n\n"
                    f"[spin]\nangle_deg = {spins}\n\n[light]\nplaces = {places}\n")
    return path


def test_repeated_runs_on_a_noisy_robot_give_its_noise_back(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The calibration programs run 40 times each on a robot of known noise, and light read
    20 times at 3 places: the estimates' 95 % intervals hold the true magnitudes, and the
    written robot file carries them (its [noise] section) and TRUE's constants."""
    from cga.robot.calibration import calibrate_measured, load_measurements
    from cga.experiments.recorded import load_robot, load_robot_noise
    from cga.world.noise import Noise

    require_tool("nqc")
    noise = Noise(speed_noise=0.03, light_noise=3.0)
    straight = _noisy_runs("straight.nqc", noise, 40)
    spins = [t for t, _ in _noisy_runs("spin.nqc", noise, 40)]
    places = []
    for k, pose in enumerate([(100.0, 100.0, 225.0), (250.0, 250.0, 180.0), (50.0, 200.0, 270.0)]):
        sim = Simulation(Arena("empty", (), start=pose), TRUE, noise=noise, key=50 + k)
        places.append([sim.light()[0] for _ in range(20)])
    assert all(5 < min(p) and max(p) < 95 for p in places)  # no reading clamped at 0 or 100
    path = _measurement_file(tmp_path / "m.toml", straight, spins, places)
    robot, got, estimates = calibrate_measured(load_measurements(str(path)), Noise())
    for name in ("speed_noise", "light_noise"):
        e = estimates[name]
        assert e.low <= getattr(noise, name) <= e.high, (name, e)
        assert e.value == pytest.approx(getattr(noise, name), rel=0.35) and getattr(got, name) == e.value
    assert estimates["motor_mismatch"].low == 0.0  # no mismatch: the interval reaches 0
    assert robot.spin_deg_per_tick == pytest.approx(TRUE.spin_deg_per_tick, rel=0.02)
    assert robot.wheel_track == pytest.approx(TRUE.wheel_track, rel=0.03)
    out = tmp_path / "robot.toml"
    assert main(["calibrate", "--measurements", str(path), "-o", str(out)]) == 0
    text = out.read_text()
    assert "chi-square interval, 78 df" in text and "Sheppard" in text and "t interval" in text
    assert load_robot_noise(out).speed_noise == pytest.approx(estimates["speed_noise"].value)
    assert load_robot_noise(out).start_position == 5.0  # not measured: the noisy task's guess, said so
    assert "not measured, the noisy task's guesses" in text
    assert load_robot(out).wheel_track == pytest.approx(robot.wheel_track)
    assert main(["simulate", "tests/data/figure1.scm", "--robot", str(out)]) == 0


def test_a_known_wheel_mismatch_comes_back_from_the_end_headings(tmp_path: Path) -> None:
    """A straight run turns by -m x distance / track: headings made so give m back."""
    from cga.robot.calibration import estimate_noise, load_measurements

    track_cm = TRUE.wheel_track * UNIT_CM
    runs = [(d, math.degrees(0.04 * d / track_cm) + wobble) for d, wobble in
            zip((19.0, 19.4, 18.8, 19.2, 19.1, 19.3), (0.3, -0.2, 0.1, -0.3, 0.2, -0.1))]
    path = _measurement_file(tmp_path / "m.toml", [(h, d) for d, h in runs], [95.0, 96.0, 94.5],
                             [[40, 41, 40]])
    e = estimate_noise(load_measurements(str(path)), TRUE)["motor_mismatch"]
    assert e.value == pytest.approx(0.04, rel=0.05) and 0.0 < e.low < 0.04 < e.high
    assert "-0.04" in e.how  # the right wheel is the faster: the robot veered left


@pytest.mark.parametrize("change, where, says", [
    ("distance_cm = [19.5, 19.8]", "straight.distance_cm", "too few repeats"),
    ("distance_cm = [19.5, -19.8, 19.1]", "straight.distance_cm[1]", "-19.8 is out of range"),
    ("distance_cm = [19.5, \"far\", 19.1]", "straight.distance_cm[1]", "'far' is not a number"),
    ("distance_cm = [19.5, true, 19.1]", "straight.distance_cm[1]", "'True' is not a number"),
    ("end_heading_deg = [1.0, 200.0, 0.0]", "straight.end_heading_deg[1]", "200.0 is out of range"),
    ("angle_deg = [95.0, 0.0, 96.0]", "spin.angle_deg[1]", "0.0 is out of range"),
    ("angle_deg = [95.0, nan, 96.0]", "spin.angle_deg[1]", "'nan' is not a number"),
    ("places = [[40, 101, 40]]", "light.places[0][1]", "101 is out of range"),
    ("places = [[40, 41]]", "light.places[0]", "too few repeats"),
    ("spin_wait = 0", "spin_wait", "1..32767"),
    ("spin_wait = 9.5", "spin_wait", "not a whole number"),
    ("wheels = 2", "wheels", "unknown key"),
])
def test_a_bad_measurement_file_is_one_line_naming_the_file_and_the_value(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], change: str, where: str, says: str) -> None:
    good = {"spin_wait": "spin_wait = 90", "distance_cm": "distance_cm = [19.5, 19.8, 19.1]",
            "end_heading_deg": "end_heading_deg = [1.0, 0.5, 0.0]", "angle_deg": "angle_deg = [95.0, 96.0, 94.0]",
            "places": "places = [[40, 41, 40]]"}
    key = change.split(" = ")[0]
    lines = {**good, key: change} if key in good else {**good, "spin_wait": good["spin_wait"] + "\n" + change}
    path = tmp_path / "m.toml"
    path.write_text(f"{lines['spin_wait']}\n[straight]\n{lines['distance_cm']}\n{lines['end_heading_deg']}\n"
                    f"[spin]\n{lines['angle_deg']}\n[light]\n{lines['places']}\n")
    assert main(["calibrate", "--measurements", str(path), "-o", str(tmp_path / "r.toml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and f"'{where}'" in err and says in err, err
    assert "Traceback" not in err and not (tmp_path / "r.toml").exists()


def test_a_task_names_a_calibrated_robot_file_for_its_noise(tmp_path: Path) -> None:
    from cga.config import to_toml
    from cga.errors import InputError
    from cga.tasks import load_task, task_from_text

    (tmp_path / "robot.toml").write_text("spin_deg_per_tick = 1.1\n\n[noise]\nspeed_noise = 0.04\nlight_noise = 1.5\n")
    (tmp_path / "t.toml").write_text('name = "mine"\nlayout = "2"\nnoise = "robot.toml"\n')
    task = load_task(tmp_path / "t.toml")
    assert (task.noise.speed_noise, task.noise.light_noise, task.noise.motor_mismatch) == (0.04, 1.5, 0.0)
    (tmp_path / "robot.toml").unlink()  # the task records the magnitudes themselves
    assert task_from_text(to_toml(task), "task.toml").noise == task.noise
    (tmp_path / "plain.toml").write_text("spin_deg_per_tick = 1.1\n")
    (tmp_path / "u.toml").write_text('name = "u"\nlayout = "2"\nnoise = "plain.toml"\n')
    with pytest.raises(InputError, match="has no \\[noise\\] section"):
        load_task(tmp_path / "u.toml")
    with pytest.raises(InputError, match="no such robot model file"):
        load_task(tmp_path / "t.toml")
