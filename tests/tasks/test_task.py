"""Tasks as data (issue 11, item 1): the paper's tasks, the file format, bad files."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from cga.config import build, to_toml
from cga.controllers.network import tabulate, weight_count
from cga.controllers.reactive import CONTROL_PERIOD_TICKS, MOTOR_SIGNS, ReactiveController, Sensing, action_index, policy_arrays
from cga.scoring.fast.evaluator import FastEvaluator, ReactiveEvaluator
from cga.scoring.trials import run_trials
from cga.errors import InputError
from cga.world.evaluation import fitness
from cga.tasks import BUILTIN_TASKS, Noise, Task, load_task, task_from_text
from cga.world.arena import START, Arena, load_layout
from cga.world.reachability import farthest_needed
from cga.world.robot import RobotModel
from tests.helpers import asm

EXAMPLES = Path(__file__).parents[2] / "examples" / "tasks"


@pytest.mark.parametrize("n", [1, 2, 3])
def test_paper_tasks_are_the_papers_layouts_with_the_papers_robot(n: int) -> None:
    task = load_task(f"paper-{n}")
    assert task.arenas() == (load_layout(n),)
    assert task.robot() == RobotModel()
    assert task.trials_per_evaluation == 1 and task.test_arenas() == ()
    assert task.noise == Noise() and task.noise.silent
    assert (task.combine, task.fitness) == ("mean", "paper")


def test_every_built_in_task_loads_and_the_trap_task_runs_the_trap() -> None:
    tasks = {name: load_task(name) for name in BUILTIN_TASKS}
    assert tasks["trap"].arenas() == (load_layout("trap"),)
    unseen = tasks["unseen"]
    train, test = unseen.arenas(), unseen.test_arenas()
    assert len(train) == unseen.trials_per_evaluation == 5 and len(test) == 200
    assert not {a.rects for a in train} & {a.rects for a in test}
    assert unseen.robot() == RobotModel()


def test_the_noise_model_has_item_3s_magnitudes_all_zero_by_default() -> None:
    names = [f.name for f in dataclasses.fields(Noise)]
    assert names == ["motor_mismatch", "speed_noise", "light_noise", "opcode_jitter",
                     "start_position", "start_heading_deg"]
    assert all(getattr(Noise(), name) == 0.0 for name in names)
    assert not Noise(light_noise=2.0).silent


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_the_example_task_files_load(path: Path) -> None:
    task = load_task(path)
    assert task.name == path.stem
    assert len(task.arenas()) == task.trials_per_evaluation // task.repeats


def test_trials_are_every_layout_with_every_start_layout_by_layout() -> None:
    task = load_task(EXAMPLES / "unseen-worst-tenth.toml")
    arenas = task.arenas()
    assert task.trials_per_evaluation == 16 and len(arenas) == 16
    assert [a.start for a in arenas[:2]] == [START, (285.0, 200.0, 200.0)]
    assert arenas[0].rects == arenas[1].rects != arenas[2].rects
    assert dataclasses.replace(task, repeats=3).trials_per_evaluation == 48
    assert dataclasses.replace(task, repeats=3).trials().count == 48


def test_a_layout_file_is_found_beside_the_task_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "tasks").mkdir()
    (tmp_path / "tasks" / "mine.toml").write_text('name = "mine"\n[[obstacles]]\ncenter = [100.0, 100.0]\n')
    (tmp_path / "tasks" / "t.toml").write_text('name = "t"\nlayout = "mine.toml"\n')
    monkeypatch.chdir(tmp_path)
    task = load_task("tasks/t.toml")
    assert task.arenas()[0].rects == ((81.25, 81.25, 118.75, 118.75),)


@pytest.mark.parametrize("name", ["unseen", "paper-2", "noisy", "wall-following", "paper-2-starts-plain", "paper-1-45s"])
def test_a_task_written_as_toml_reads_back_equal(name: str) -> None:
    task = load_task(name)
    assert build(Task, tomllib.loads(to_toml(task))) == task


def test_a_task_that_names_no_file_or_built_in() -> None:
    with pytest.raises(InputError, match="no such task file.*paper-1, paper-2, paper-3"):
        load_task("paper-4")


@pytest.mark.parametrize("text, key, words", [
    ('name = "x"\nlayuot = "1"\n', "layuot", "unknown key"),
    ('name = "x"\n', "layout", "exactly one"),
    ('name = "x"\nlayout = "1"\n[generator]\nseed = 1\n', "layout", "exactly one"),
    ('layout = "1"\n', "name", "required"),
    ('name = "x"\nlayout = "nowhere.toml"\n', "layout", "no such layout file 'nowhere.toml'"),
    ('name = "x"\nlayout = 2\n', "layout", "expected str"),
    ('name = "x"\nlayout = "1"\ncombine = "median"\n', "combine", "mean, min, quantile"),
    ('name = "x"\nlayout = "1"\ncombine = "quantile"\n', "quantile", "needs a quantile"),
    ('name = "x"\nlayout = "1"\ncombine = "quantile"\nquantile = 1.5\n', "quantile", "[0, 1]"),
    ('name = "x"\nlayout = "1"\nquantile = 0.5\n', "quantile", "only for combine"),
    ('name = "x"\nlayout = "1"\nfitness = "distance"\n', "fitness", "must be one of paper, wall-following, wall-coverage"),
    ('name = "x"\nlayout = "1"\nlight_test = "turn"\n', "light_test", "must be one of paper, plain"),
    ('name = "x"\nlayout = "2"\nstarts = [[150.0, 150.0, 0.0]]\n', "starts", "covers the start"),
    ('name = "x"\nlayout = "1"\nstarts = [[350.0, 150.0, 0.0]]\n', "starts", "inside"),
    ('name = "x"\nlayout = "1"\nstarts = []\n', "starts", "1 to 1000"),
    ('name = "x"\nlayout = "1"\nstarts = [[1.0, 2.0]]\n', "starts[0]", "3 values"),
    ('name = "x"\nlayout = "1"\nrepeats = 0\n', "repeats", "between 1"),
    ('name = "x"\nlayout = "1"\ntimer_ticks = 0\n', "timer_ticks", "(0, 10**9]"),
    ('name = "x"\nlayout = "1"\nsuccess_radius = -1.0\n', "success_radius", "positive"),
    ('name = "x"\nlayout = "1"\n[noise]\nlight_noize = 1.0\n', "noise.light_noize", "unknown key"),
    ('name = "x"\nlayout = "1"\n[noise]\nlight_noise = -1.0\n', "noise.light_noise", "between 0 and 100"),
    ('name = "x"\n[generator]\ncount = 0\n', "generator.count", "count must be"),
    ('name = "x"\n[generator]\nseed = 1\ncolour = 1\n', "generator.colour", "unknown key"),
    # issue 20, item 5: a generator task is judged on its hidden test layouts; none is refused at load
    ('name = "x"\n[generator]\ntest_count = 0\n', "generator.test_count", "between 1 and 100,000"),
    # item 16: bounded trials (1,000 starts x 10,000 repeats grew to 1.9 GB with no output)
    ('name = "x"\nlayout = "1"\nrepeats = 10000\nstarts = [' + ", ".join(["[285.0, 285.0, 225.0]"] * 1000) + "]\n",
     "repeats", "10,000,000 trials per evaluation; a task has at most 10,000"),
    ('name = "x"\nstarts = [[285.0, 285.0, 225.0], [15.0, 15.0, 0.0]]\n[generator]\ntest_count = 100000\n',
     "generator", "200,000 hidden test trials; a task has at most 100,000"),

    # issue 19: a goal apart from the light, a light that changes, a hold
    ('name = "x"\nlayout = "1"\ngoals = [[150.0, 150.0]]\n', "goals", "lies inside the obstacle"),
    ('name = "x"\nlayout = "1"\ngoals = [[20.0, 350.0]]\n', "goals", "does not lie inside"),
    ('name = "x"\nlayout = "1"\ngoals = [[20.0, 50.0], [1.0, 1.0]]\nlights = [[0.0, 0.0], [300.0, 0.0], '
     '[0.0, 300.0]]\n', "goals", "2 goals and 3 lights"),
    ('name = "x"\nlayout = "1"\nlights = [[150.0, 0.0]]\n', "lights", "not a corner"),
    ('name = "x"\nlayout = "1"\nlight_out_ticks = -1\n', "light_out_ticks", "must not be negative"),
    ('name = "x"\nlayout = "1"\nhold_ticks = 2500\ntimer_ticks = 2500\n', "hold_ticks", "not shorter than the timer"),
    ('name = "x"\nlayout = "1"\nhold_ticks = -5\n', "hold_ticks", "must not be negative"),
    ('name = "x"\nlayout = "1"\nhold_tick = 5\n', "hold_tick", "unknown key"),
    ('name = "x"\nlayout = "1"\nshadows = 1\n', "shadows", "expected bool, got int"),
    ('name = "x"\nlayout = "hard-maze"\nstarts = [[47.5, 275.0, 0.0]]\ngoals = [[157.7, 198.5]]\n', "goals",
     "lies inside wall 2"),
    ('name = "x"\nlayout = "medium-maze"\n', "starts", "wall 0 covers the start at (285, 285)"),
])
def test_a_bad_task_file_names_the_file_and_the_key(tmp_path: Path, text: str, key: str, words: str) -> None:
    path = tmp_path / "bad-task.toml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        load_task(path)
    message = str(err.value)
    assert message.startswith(f"{path}: key {key!r}: "), message
    assert words in message, message
    assert "\n" not in message


def test_a_bad_layout_file_named_by_a_task_is_named_itself(tmp_path: Path) -> None:
    (tmp_path / "lay.toml").write_text('name = "l"\n[[obstacles]]\ncentre = [1.0, 2.0]\n')
    (tmp_path / "t.toml").write_text('name = "t"\nlayout = "lay.toml"\n')
    with pytest.raises(InputError, match=r"lay\.toml: key 'obstacles\[0\]\.centre': unknown key"):
        load_task(tmp_path / "t.toml")


def test_an_arena_from_a_task_is_an_arena() -> None:
    assert all(isinstance(a, Arena) for a in load_task("unseen").arenas())


def test_the_task_file_in_docs_model_md_is_the_example_file(tmp_path: Path) -> None:
    text = (Path(__file__).parents[2] / "docs" / "model.md").read_text()
    block = text.split("**36. The task file.**", 1)[1].split("```toml\n", 1)[1].split("```", 1)[0]
    (tmp_path / "config2-three-starts.toml").write_text(block)
    assert load_task(tmp_path / "config2-three-starts.toml") == load_task(EXAMPLES / "config2-three-starts.toml")


# ------------------------------------------------------------------ issue 19: tasks that need sensing
STARTS = ((285.0, 285.0, 225.0), (285.0, 285.0, 45.0), (285.0, 150.0, 90.0), (150.0, 285.0, 0.0))


@pytest.mark.parametrize("base", ["paper-1", "paper-2", "paper-3", "unseen"])
def test_the_several_start_tasks_take_the_worst_of_four_reachable_starts(base: str) -> None:
    task, plain = load_task(f"{base}-starts"), load_task(f"{base}-starts-plain")
    assert task.starts == STARTS and task.combine == "min" and task.timer_ticks is None
    assert task.robot().light_test == "paper" and plain.robot().light_test == "plain"
    assert dataclasses.replace(plain, name=task.name, description=task.description, light_test="paper") == task
    radius = task.robot().success_radius
    for arena in task.arenas():
        assert farthest_needed(arena.rects, arena.start[:2], (0.0, 0.0), radius) is not None, arena.name
    # the minimum counts: one trial at the light and three far from it score the far ones' worst
    values = np.array([[fitness(0.0, 0.0), fitness(200.0, 200.0), fitness(100.0, 280.0), fitness(280.0, 280.0)]])
    assert task.trials().combine_fitness(values)[0] == fitness(280.0, 280.0)


@pytest.mark.parametrize(("name", "seconds"), [("paper-1-45s", 45), ("paper-2-55s", 55), ("paper-3-45s", 45)])
def test_the_short_timer_tasks_are_the_paper_layouts_with_a_shorter_timer(name: str, seconds: int) -> None:
    task, plain = load_task(name), load_task(f"{name}-plain")
    paper = load_task(name.rsplit("-", 1)[0])
    assert task.robot().timer_ticks == plain.robot().timer_ticks == seconds * 100
    assert task.arenas() == paper.arenas() and plain.robot().light_test == "plain"
    # more than the straight run (403 units at full speed: 31 s), less than twice it
    straight = math.hypot(285.0, 285.0) / task.robot().wheel_speed
    assert straight < task.robot().timer_ticks < 2.0 * straight


def test_the_four_starts_with_the_short_timer_are_both_tasks_in_one() -> None:
    # item 90: paper-2-starts-plain's starts and minimum, paper-2-55s-plain's timer (the paper
    # start's route is the longest of the four, so item 78's rule gives configuration 2's 55 s)
    task = load_task("paper-2-starts-55s-plain")
    starts, short = load_task("paper-2-starts-plain"), load_task("paper-2-55s-plain")
    assert task.arenas() == starts.arenas() and task.trials().combine == "min" == starts.combine
    assert task.robot() == short.robot() and task.robot().light_test == "plain"
    assert task.trials_per_evaluation == 4


def test_the_light_test_goes_into_the_trials_robot_and_back_out_of_task_toml() -> None:
    task = load_task("paper-2-starts-plain")
    assert task.trials().robot.light_test == "plain"
    assert "light_test" not in to_toml(load_task("paper-2-starts"))  # the default keeps older task.toml bytes


# ------------------------------------------------------------------ issue 19: the cue T-maze
def test_the_cue_tmaze_runs_both_variants_the_goal_and_light_on_the_same_side() -> None:
    task = load_task("cue-tmaze")
    trials = task.trials()
    assert trials.count == 2 and trials.combine == "min" and trials.robot.timer_ticks == 4000.0
    left, right = (a.scene for a in trials.arenas)
    assert (left.goal, left.light, right.goal, right.light) == ((20.0, 50.0), (0.0, 0.0), (280.0, 50.0), (300.0, 0.0))
    assert left.hold_ticks == right.hold_ticks == 800 and left.light_out_ticks == right.light_out_ticks == 600
    assert {a.start for a in trials.arenas} == {(150.0, 260.0, 270.0)}
    # the T is mirror-symmetric about the stem's middle, x = 150
    rects = set(trials.arenas[0].rects)
    assert rects == {(300.0 - x1, y0, 300.0 - x0, y1) for x0, y0, x1, y1 in rects}
    # its scenes go into task.toml and back; a paper task's file has none of the new keys
    assert task_from_text(to_toml(task), "t") == task
    assert not {"goals", "lights", "light_out_ticks", "hold_ticks", "shadows"} & set(
        tomllib.loads(to_toml(load_task("paper-2"))))


def test_the_trap_with_shadows_is_the_trap_with_its_scenes_shadowed() -> None:
    task = load_task("trap-shadows")
    assert task_from_text(to_toml(task), "t") == task and tomllib.loads(to_toml(task))["shadows"] is True
    shadowed, plain = task.arenas()[0], load_task("trap").arenas()[0]
    assert shadowed.scene.shadows and not plain.scene.shadows
    assert dataclasses.replace(shadowed, scene=plain.scene, name=plain.name) == plain


def test_a_goal_counts_in_fitness_and_success_where_the_light_does_not() -> None:
    """Equation (1) to the goal: a robot at the goal scores the maximum; at the light, less."""
    task = dataclasses.replace(load_task("paper-1"), goals=((100.0, 280.0),))
    trials = task.trials()
    fit = trials.trial_fitness(np.array([[100.0, 0.0]]).T, np.array([[280.0, 0.0]]).T, np.zeros((2, 1)))
    assert fit[0, 0] == fitness(0.0, 0.0) and fit[1, 0] == fitness(100.0, 280.0)


def test_a_tabulated_network_keeps_one_track_after_the_cue_so_it_succeeds_in_at_most_one_variant() -> None:
    """A CMA-ES or NEAT controller is a table of the current reading (:mod:`cga.controllers.network`).
    The light goes out at 6 s and the robot is let go at 8 s: from the dark on, both variants
    read the same at the same pose, so the table picks the same actions.  Where its steps take
    the same time during the cue (every action drives both wheels), the tracks after the
    release are the same, event for event, in the reference; no track reaches both goals in
    the timer, so such a controller succeeds in at most one variant (``docs/model.md`` item 85)."""
    rng = np.random.default_rng(1985)
    tables = tabulate(rng.normal(0.0, 2.0, size=(150, weight_count(4))), 4)
    both_on = np.array([action_index(left or 1, right or 1) for left, right in MOTOR_SIGNS], dtype=np.int8)
    tables = both_on[tables]
    trials = load_task("cue-tmaze").trials()
    hold = trials.arenas[0].scene.hold_ticks
    actions, lengths = policy_arrays(tables, CONTROL_PERIOD_TICKS)
    out = ReactiveEvaluator(trials, Sensing.READING).raw(actions, lengths, np.zeros(len(tables), dtype=np.uint64))
    assert np.array_equal(out[:, 0, :3], out[:, 1, :3])      # the same final pose in both variants
    assert not ((out[:, 0, 5] >= 0.0) & (out[:, 1, 5] >= 0.0)).any()
    cued = 0
    for table in tables[:: 5]:
        left, right = run_trials(ReactiveController.policy(table, CONTROL_PERIOD_TICKS), trials, 0, record=True)
        assert left.events is not None and right.events is not None
        assert [e for e in left.events if e[0] > hold] == [e for e in right.events if e[0] > hold]
        cued += [e for e in left.events if e[0] <= hold] != [e for e in right.events if e[0] <= hold]
    assert cued >= 10   # the cue reached the tables: they acted on it while the robot was held


TMAZE_SOLVER = """
gene 0: repeat (1) {
    if (S1 < S3) goto gene_1; else goto gene_4;
}
gene 1: repeat (1) {
    Wait(500);
    Wait(200);
    Wait(100);
    OnFwd(OUT_A);
    OnFwd(OUT_C);
    Wait(500);
}
gene 2: repeat (2) {
    Wait(500);
}
gene 3: repeat (1) {
    Wait(100);
    OnRev(OUT_C);
    Wait(50);
    Wait(20);
    Wait(20);
    OnFwd(OUT_C);
}
gene 4: repeat (1) {
    Wait(500);
    Wait(200);
    Wait(100);
    OnFwd(OUT_A);
    OnFwd(OUT_C);
    Wait(500);
}
gene 5: repeat (1) {
    Wait(500);
    Wait(500);
    Wait(100);
    OnRev(OUT_A);
    Wait(50);
    Wait(20);
}
gene 6: forever {
    Wait(20);
    OnFwd(OUT_A);
    Wait(500);
}
"""


def test_a_program_of_several_loops_reads_the_cue_while_held_and_reaches_the_cued_goal_in_both() -> None:
    """The task can be solved, by memory: gene 0 branches on the cue while the robot is held
    (the light on its right: genes 1-3, up the stem and a right turn to the left arm; else
    genes 4-6, a left turn to the right arm), and where it runs keeps what it read."""
    program = asm(TMAZE_SOLVER)
    trials = load_task("cue-tmaze").trials()
    left, right = run_trials(program, trials, 0)
    assert left.reached and right.reached
    assert left.x < 20.0 and right.x > 280.0          # each at its own arm's end
    fast = FastEvaluator(trials)(program.to_array()[None], np.zeros(1, dtype=np.uint64))
    assert fast.time_to_light[0] == (left.time_to_light + right.time_to_light) / 2   # success in both
    # with no cue (the light out from the start) it takes the right arm in both: the cue decides
    dark = dataclasses.replace(load_task("cue-tmaze"), light_out_ticks=0).trials()
    assert [r.reached for r in run_trials(program, dark, 0)] == [False, True]


LAP = """
gene 0: forever {
    OnFwd(OUT_A);
    OnFwd(OUT_C);
    Wait(100);
    Off(OUT_C);
    Wait(20);
    if (BUMPED) goto gene_1; else goto gene_0;
}
gene 1: repeat (1) {
    OnRev(OUT_A);
    OnRev(OUT_C);
    Wait(50);
    OnFwd(OUT_C);
    Wait(50);
    goto gene_0;
}
"""


def test_wall_coverage_can_be_solved_by_going_round_the_arena() -> None:
    """The task can be solved: curving right and backing off to the left at each bump
    (genes 0 and 1) takes the robot round the arena in the band, through all 40 stretches,
    where the wall-following task's fitness is saturated by time along any one wall."""
    program = asm(LAP)
    trials = load_task("wall-coverage").trials()
    (lap,) = run_trials(program, trials, 0)
    assert lap.band_cover == (1 << 40) - 1                      # every stretch, so a success
    assert trials.trial_success(np.array([-1.0]), np.array([float(lap.band_cover)])).all()
    fast = FastEvaluator(trials)(program.to_array()[None], np.zeros(1, dtype=np.uint64))
    assert fast.fitness[0] == 40.0
    # without the back-off the robot stays on the first wall it meets: a few stretches only
    stuck = asm(LAP.replace("goto gene_1; else goto gene_0;", "goto gene_0; else goto gene_0;"))
    (one,) = run_trials(stuck, trials, 0)
    assert 0 < bin(one.band_cover).count("1") <= 4
