"""``cga export`` and ``cga verify`` of a study's cells (issue 23): the single-loop and
segment CGAs' controllers go to NQC and verify in the virtual RCX over every trial of
their task; a network's table goes to NXC and Pybricks, and NQC and verify say in one
line why not."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cga.cli import main
from cga.methods.registry import method_entry
from tests.helpers import require_tool

METHODS = ["single-loop-cga", "segment-cga", "cma-es"]


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    if method_entry("cma-es").missing():
        pytest.skip("needs cma (the [neuro] extra)")
    work = tmp_path_factory.mktemp("cells")
    (work / "study.toml").write_text(f"seed = 3\nruns = 1\nbudget = 128\nmethods = {json.dumps(METHODS)}\n"
                                     'tasks = ["paper-2", "paper-2-starts"]\n')
    assert main(["compare", str(work / "study.toml"), "--quick", "--quiet", "--workers", "1",
                 "--out", str(work / "X")]) == 0
    return work / "X"


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    capsys.readouterr()
    status = main(argv)
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize("method", ["single-loop-cga", "segment-cga"])
def test_a_segment_cell_exports_to_every_target_and_verifies_over_every_trial(study, capsys, method, tmp_path) -> None:
    require_tool("nqc")
    for task, trials in (("paper-2", 1), ("paper-2-starts", 4)):
        cell = study / task / method / "run-01"
        status, out, err = _run(["export", str(cell)], capsys)
        assert status == 0 and "task main()" in out and "state0_action0:" in out, err
        for target in ("nxc", "pybricks"):
            status, out, err = _run(["export", str(cell), "--target", target, "-o", str(tmp_path / target)], capsys)
            assert status == 0 and (tmp_path / target).read_text().count("SEGMENTS" if target == "pybricks"
                                                                        else "state0_action0:") >= 1, err
        status, out, err = _run(["verify", str(cell)], capsys)
        assert status == 0, out + err
        assert out.count("motions compared") == trials and out.count("position 0 units, heading 0 deg") == trials
        assert out.rstrip().endswith("agree")


def test_a_network_cell_exports_its_table_to_nxc_and_pybricks_and_nqc_says_why_not(study, capsys, tmp_path) -> None:
    cell = study / "paper-2" / "cma-es" / "run-01"
    for command in (["export", str(cell)], ["export", str(cell), "--target", "nqc", "-o", str(tmp_path / "n.nqc")],
                    ["verify", str(cell)]):
        status, out, err = _run(command, capsys)
        assert status == 2 and err.count("\n") == 1 and "20,402 states" in err and "32 variables" in err, err
        assert "Traceback" not in err
    assert not (tmp_path / "n.nqc").exists()
    status, out, err = _run(["export", str(cell), "--target", "nxc"], capsys)
    assert status == 0 and "byte POLICY[] = {" in out and "Wait(200);" in out, err
    status, out, err = _run(["export", str(cell), "--target", "pybricks", "--hub", "ev3"], capsys)
    assert status == 0 and "POLICY = bytes.fromhex(" in out and "PERIOD_MS = 200" in out, err


def test_export_prints_the_check_before_download_and_min_success_refuses(study, capsys, tmp_path) -> None:
    """Issue 23: the success rate in the cell's own trials with the noisy guesses (or a
    robot file's measured noise), its Wilson interval; below --min-success nothing is written."""
    from cga.experiments.recorded import load_recorded
    from cga.tasks.robustness import on_robot
    from cga.tasks import load_task

    cell = study / "paper-2-starts" / "segment-cga" / "run-01"
    rec = load_recorded(cell)
    guessed = on_robot(rec.program, rec.evaluated_in, load_task("noisy").noise, 40)
    out_file = tmp_path / "s.nqc"
    status, out, err = _run(["export", str(cell), "--check-trials", "40", "-o", str(out_file)], capsys)
    assert status == 0 and out_file.is_file()
    assert err == (f"check before download: {guessed.success.text()} trials succeeded, in {rec.where()} on the "
                   "robot model with noise GUESSED (the noisy task's magnitudes, docs/model.md item 37; measure "
                   "yours: cga calibrate)\n")
    refused = tmp_path / "r.nqc"
    above = min(1.0, guessed.success.rate + 0.01)
    status, out, err = _run(["export", str(cell), "--check-trials", "40", "--min-success", str(above),
                             "-o", str(refused)], capsys)
    assert status == 2 and err.count("\n") == 1 and f"below --min-success {above:g}; nothing written" in err
    assert not refused.exists() and out == ""
    status, out, err = _run(["export", str(cell), "--check-trials", "40", "--min-success",
                             str(guessed.success.rate)], capsys)
    assert status == 0 and "task main()" in out
    robot = tmp_path / "measured.toml"
    robot.write_text("[noise]\nlight_noise = 30.0\nmotor_mismatch = 0.3\n")
    from cga.world.noise import Noise

    measured = on_robot(rec.program, rec.evaluated_in, Noise(light_noise=30.0, motor_mismatch=0.3), 40)
    status, out, err = _run(["verify", str(cell), "--robot", str(robot), "--check-trials", "40"], capsys)
    assert status == 0 and f"check before download: {measured.success.text()} trials succeeded" in out
    assert f"with the noise measured in {robot}" in out and out.rstrip().endswith("agree")
    status, out, err = _run(["export", str(cell), "--min-success", "1.5"], capsys)
    assert status == 2 and "--min-success" in err
