"""The trials of one evaluation: how they combine, what they score, and the reference."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cga.randomness import trial_key
from cga.machine.executor import run_program
from cga.scoring.trials import WALL_SUCCESS, Trials, run_trials
from cga.world.arena import load_layout
from cga.world.noise import Noise
from cga.world.robot import QUANTA_PER_TICK, RobotModel
from cga.world.walls import N_STRETCHES, SAMPLE_QUANTA
from tests.helpers import asm

BASE = Trials((load_layout(1),) * 4)


def test_combining_trials() -> None:
    f = np.array([[1.0, 2.0, 3.0, 10.0], [5.0, 5.0, 5.0, 5.0]])
    assert BASE.combine_fitness(f).tolist() == [4.0, 5.0]
    assert dataclasses.replace(BASE, combine="min").combine_fitness(f).tolist() == [1.0, 5.0]
    q = dataclasses.replace(BASE, combine="quantile", quantile=0.5)
    assert q.combine_fitness(f).tolist() == [2.5, 5.0]
    assert dataclasses.replace(q, quantile=1.0).combine_fitness(f).tolist() == [10.0, 5.0]
    assert dataclasses.replace(q, quantile=0.25).combine_fitness(f).tolist() == [1.75, 5.0]
    with pytest.raises(ValueError, match="trials"):
        BASE.combine_fitness(np.ones(3))


def test_scores_take_every_trial_into_account() -> None:
    x = np.array([[0.0, 100.0], [10.0, 10.0]])
    y = np.zeros((2, 2))
    ttl = np.array([[5.0, -1.0], [4.0, 6.0]])
    trials = Trials((load_layout(1),) * 2, combine="min")
    s = trials.scores(x, y, np.array([[0.0, 50.0], [3.0, 2.0]]), ttl, np.zeros((2, 2)))
    assert s.fitness.tolist() == [180000.0 - 100.0**2, 180000.0 - 100.0]
    assert s.min_distance.tolist() == [0.0, 2.0]
    assert np.isnan(s.time_to_light[0]) and s.time_to_light[1] == 5.0   # every trial must reach it
    assert s.x.tolist() == [0.0, 10.0]


def test_wall_following_scores_ticks_in_the_band_and_succeeds_at_half_the_timer() -> None:
    trials = Trials((load_layout(2),), RobotModel(timer_ticks=1000.0), fitness="wall-following")
    band = np.array([[0], [4], [5]])
    ticks = band * SAMPLE_QUANTA / 100
    assert trials.trial_fitness(np.zeros((3, 1)), np.zeros((3, 1)), band).tolist() == ticks.tolist()
    assert trials.trial_success(np.zeros((3, 1)), band)[:, 0].tolist() == [
        False, 40 >= WALL_SUCCESS * 1000, 50 >= WALL_SUCCESS * 1000]


def test_a_robot_driving_along_the_bottom_wall_follows_it_and_one_standing_still_does_not() -> None:
    arena = dataclasses.replace(load_layout(1), start=(280.0, 15.0, 180.0))   # 15 units from the wall, facing it along
    trials = Trials((arena,), RobotModel(timer_ticks=2000.0), fitness="wall-following")
    along = asm("gene 0: repeat (1) {\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n Wait(500);\n}")
    still = asm("gene 0: repeat (1) {\n Wait(500);\n}")
    moving, standing = (run_trials(p, trials)[0].band_samples for p in (along, still))
    assert standing == 0
    assert 45 <= moving <= 51     # about 5 s of driving along the wall, sampled every 0.1 s


def test_wall_coverage_counts_the_stretches_and_succeeds_on_a_lap() -> None:
    trials = Trials((load_layout(2),), RobotModel(timer_ticks=1000.0), fitness="wall-coverage")
    band = np.array([[0], [0b1011], [2**N_STRETCHES - 2], [2**N_STRETCHES - 1]], dtype=np.float64)
    assert trials.trial_fitness(np.zeros((4, 1)), np.zeros((4, 1)), band)[:, 0].tolist() == [0, 3, 39, 40]
    assert trials.trial_success(np.zeros((4, 1)), band)[:, 0].tolist() == [False, False, False, True]
    assert trials.wall_field == "band_cover" and trials.best_fitness == N_STRETCHES


def test_driving_along_the_bottom_wall_covers_its_stretches_one_after_another() -> None:
    arena = dataclasses.replace(load_layout(1), start=(280.0, 15.0, 180.0))   # 15 units from the wall, facing along it
    trials = Trials((arena,), RobotModel(timer_ticks=2000.0), fitness="wall-coverage")
    runs = [run_trials(asm(f"gene 0: repeat ({n}) {{\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n Wait(500);\n}}"), trials)[0]
            for n in (1, 2)]
    # 13.1 units a second along y = 0 from x = 280: to about 215 after 5 s (stretches 9, 8, 7
    # of 30 units each), to about 150 after 10 s (down to stretch 4 or 5)
    assert [r.x for r in runs] == [pytest.approx(215.0, abs=2.0), pytest.approx(150.0, abs=2.0)]
    assert runs[0].band_cover == 0b111 << 7
    assert runs[1].band_cover in (0b11111 << 5, 0b111111 << 4)
    assert run_trials(asm("gene 0: repeat (1) {\n Wait(500);\n}"), trials)[0].band_cover == 0
    # a figure's caption says what the task counts, not Equation (1)'s distance to the light
    assert trials.trial_words(runs[0]) == "fitness 3 (stretches of the band along the walls), not a success"
    ticks = runs[0].band_samples * SAMPLE_QUANTA // QUANTA_PER_TICK   # a sample each 0.1 s
    assert 450 <= ticks <= 510                                 # about 5 s along the wall
    assert dataclasses.replace(trials, fitness="wall-following").trial_words(runs[0]) == \
        f"fitness {ticks} (ticks along the walls), not a success"    # a success takes half the 2000-tick timer
    light = dataclasses.replace(trials, fitness="paper").trial_words(runs[0])
    assert light == runs[0].outcome() == f"fitness {runs[0].fitness:.0f}, did not reach the light"


def test_trial_t_runs_with_the_trial_key_and_trial_0_with_the_evaluations() -> None:
    program = asm("gene 0: forever {\n OnFwd(OUT_A);\n Wait(Random(50));\n OnFwd(OUT_C);\n Wait(Random(50));\n}")
    robot = RobotModel(timer_ticks=1000.0)
    trials = Trials((load_layout(1),) * 3, robot)
    runs = run_trials(program, trials, 12345)
    assert runs[0] == run_program(program, load_layout(1), robot, 12345)
    assert runs[2] == run_program(program, load_layout(1), robot, trial_key(12345, 2))
    assert len({(r.x, r.y) for r in runs}) == 3
    assert trial_key(12345, 0) == 12345


def test_silent_noise_draws_nothing_and_a_noisy_robot_differs() -> None:
    program = asm("gene 0: repeat (1) {\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n Wait(500);\n}")
    robot = RobotModel(timer_ticks=2000.0)
    quiet = run_trials(program, Trials((load_layout(2),), robot))[0]
    silent = run_trials(program, Trials((load_layout(2),), robot, Noise()))[0]
    noisy = run_trials(program, Trials((load_layout(2),), robot, Noise(motor_mismatch=0.2)))[0]
    assert quiet == silent and (noisy.x, noisy.y) != (quiet.x, quiet.y)


def test_trials_refuse_what_they_cannot_run() -> None:
    with pytest.raises(ValueError, match="at least one arena"):
        Trials(())
    with pytest.raises(ValueError, match="fitness"):
        Trials((load_layout(1),), fitness="speed")
    with pytest.raises(ValueError, match="quantile"):
        Trials((load_layout(1),), combine="quantile")


def test_trials_say_how_they_combine_in_words() -> None:
    # Issue 20, item 15: evolve --task said "mean of N trials" whatever the task's combine.
    from cga.tasks import Task

    for combine, quantile, words in (("mean", None, "mean of 3 trials"), ("min", None, "minimum of 3 trials"),
                                     ("quantile", 0.1, "0.1 quantile of 3 trials")):
        task = Task("t", layout="1", repeats=3, combine=combine, quantile=quantile)
        assert task.trials().combined == words
