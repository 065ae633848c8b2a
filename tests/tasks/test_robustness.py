"""A program judged on trials it was not scored on (issue 11, item 6)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from cga.controllers.segments import SEGMENT_PER_STATE
from cga.machine.programfile import load_program, parse_scheme_many
from cga.tasks.robustness import assess, assessment_trials
from cga.stats import wilson_interval
from cga.tasks import load_task
from cga.world.arena import LIGHT, load_layout
from tests.helpers import run_cli

EVOLVED = parse_scheme_many((Path(__file__).parents[1] / "data" / "evolved.scm").read_text())


def test_an_assessment_is_the_same_for_the_same_seed_and_both_evaluators() -> None:
    program, task = EVOLVED[1], load_task("noisy")
    fast, _ = assess(program, task, trials=30, seed=4)
    again, _ = assess(program, task, trials=30, seed=4)
    ref, _ = assess(program, task, trials=30, seed=4, evaluator="reference")
    other, _ = assess(program, task, trials=30, seed=5)
    assert fast == again and fast.summary() == ref.summary()
    assert other.final_distance != fast.final_distance        # another seed, other noise
    s = fast.success
    assert (s.low, s.high) == wilson_interval(s.successes, 30) and s.trials == 30


def test_a_reactive_controller_is_assessed_alike_by_both_evaluators() -> None:
    controller = SEGMENT_PER_STATE.controller(SEGMENT_PER_STATE.random(np.random.default_rng(3), 1)[0])
    for name in ("unseen", "noisy"):
        fast, _ = assess(controller, load_task(name), trials=20, seed=2)
        ref, recorded = assess(controller, load_task(name), trials=20, seed=2, evaluator="reference", record=True)
        assert fast.summary() == ref.summary() and recorded is not None and len(recorded) == 20
        assert fast.final_distance == tuple(
            float(np.hypot(r.x - LIGHT[0], r.y - LIGHT[1])) for r in recorded)


def test_unseen_trials_are_the_hidden_test_layouts_and_noisy_ones_repeat_the_layout() -> None:
    unseen = assessment_trials(load_task("unseen"), trials=200)
    assert len({a.rects for a in unseen.arenas}) == 200
    assert not {a.rects for a in unseen.arenas} & {a.rects for a in load_task("unseen").arenas()}
    noisy = assessment_trials(load_task("noisy"), trials=7, layout=load_layout(3))
    assert noisy.count == 7 and {a.rects for a in noisy.arenas} == {load_layout(3).rects}
    with pytest.raises(ValueError, match="at most 200"):
        assessment_trials(load_task("unseen"), trials=201)


def test_the_noise_makes_a_difference_the_model_does_not_see() -> None:
    program = load_program(Path(__file__).parents[1] / "data" / "evolved_config2.json")   # reaches the light there
    quiet = assess(program, load_task("paper-2"), trials=5)[0]
    noisy = assess(program, load_task("noisy"), trials=60)[0]
    assert quiet.success.successes == 5
    assert noisy.success.successes < 30


def _cga(*args: str) -> subprocess.CompletedProcess[str]:
    return run_cli(list(args))  # a forked process (tests.helpers), without an interpreter's start-up


def test_cga_robustness_prints_json_and_plots_the_tracks(tmp_path: Path) -> None:
    program = tmp_path / "p.scm"
    program.write_text((Path(__file__).parents[1] / "data" / "figure1.scm").read_text())
    r = _cga("robustness", str(program), "--task", "noisy", "--trials", "12", "--json",
             "--plot", str(tmp_path / "tracks.png"))
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)
    assert got["trials"] == 12 and 0 <= got["successes"] <= 12 and got["task"] == "noisy"
    assert got["wilson_95"] == list(wilson_interval(got["successes"], 12))
    assert (tmp_path / "tracks.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("args, words", [
    (["--task", "nope"], "no such task file"),
    (["--task", "noisy", "--trials", "0"], "--trials"),
    (["--task", "unseen", "--trials", "500"], "at most 200"),
    (["--task", "noisy", "--plot", "x.nope"], "not a figure format"),
])
def test_bad_robustness_input_gets_one_line_and_status_2(tmp_path: Path, args: list[str], words: str) -> None:
    program = Path(__file__).parents[1] / "data" / "figure1.scm"
    r = _cga("robustness", str(program), *args)
    assert r.returncode == 2 and words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


# ------------------------------------------------------------------ issue 20, item 14
_RECORDED = Path(__file__).parents[1] / "data" / "evolved_config2.json"   # its stamp records seed 1


@pytest.mark.parametrize("args, flag, words", [
    (["--task", "noisy", "--seed", "-1"], "--seed", "negative"),
    (["--task", "unseen", "--own-layout", "--trials", "3"], "--own-layout", "hidden test layouts"),
])
def test_robustness_errors_name_the_option_that_is_wrong(capsys, args: list[str], flag: str, words: str) -> None:
    from cga.cli import main

    assert main(["robustness", str(_RECORDED), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"command line: {flag}: " in err and words in err, err


def test_robustness_seeds_with_the_programs_recorded_seed_by_default(capsys) -> None:
    from cga.cli import main

    runs = {}
    for extra in ([], ["--seed", "1"], ["--seed", "0"]):
        assert main(["robustness", str(_RECORDED), "--task", "noisy", "--trials", "4", "--json", *extra]) == 0
        runs[tuple(extra)] = json.loads(capsys.readouterr().out)
    assert runs[()]["seed"] == 1 and runs[()] == runs[("--seed", "1")]
    assert runs[("--seed", "0")]["key"] != runs[()]["key"]


def test_robustness_in_the_programs_own_layout_says_so(capsys) -> None:
    from cga.cli import main

    assert main(["robustness", str(_RECORDED), "--task", "paper-1", "--own-layout", "--trials", "2"]) == 0
    assert capsys.readouterr().out.startswith("paper-1 in configuration 2: ")


def test_the_check_before_download_runs_the_programs_own_trials_with_the_given_noise() -> None:
    """Issue 23: each of the program's trials in turn, fresh draws of the noise each, judged
    as the trials judge success; the fast path equals the reference trial by trial."""
    import dataclasses

    from cga.tasks.robustness import assessment_key, on_robot
    from cga.scoring.trials import run_trials, trial_table
    from cga.world.noise import Noise

    program = EVOLVED[-3]
    trials = load_task("paper-2-starts").trials()
    noise = load_task("noisy").noise
    judged = on_robot(program, trials, noise, 12, seed=6)
    spec = dataclasses.replace(trials, arenas=trials.arenas * 3, noise=noise, combine="mean")
    table = trial_table([run_trials(program, spec, assessment_key(6))])
    ok = spec.trial_success(table["time_to_light"], table["band_samples"])[0]
    assert judged.success.successes == int(ok.sum()) and judged.success.trials == 12
    quiet = on_robot(program, trials, Noise(), 12, seed=6)  # the noise is the one given
    assert quiet.final_distance != judged.final_distance
