"""cga.gym: the arena as a Gymnasium environment (issue 12, "Gymnasium")."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

from cga.controllers.reactive import STATES, ReactiveController, Sensing  # noqa: E402
from cga.errors import InputError  # noqa: E402
from cga.world.evaluation import MAX_FITNESS, Evaluation, fitness  # noqa: E402
from cga.scoring.fast.evaluator import ReactiveEvaluator  # noqa: E402
from cga.gym import ENV_ID, PERIOD_TICKS, ArenaEnv  # noqa: E402
from cga.tasks import Task, load_task  # noqa: E402
from cga.world.walls import SAMPLE_QUANTA  # noqa: E402

ROOT = Path(__file__).parents[1]


def steer(s1: int, s3: int, bumped: int) -> int:
    """A hand-written policy: spin left when bumped, turn toward the brighter
    sensor (S1 left, S3 right) by more than 2 points, else drive forward.
    Actions are MOTOR_SIGNS indices 3 * (left + 1) + (right + 1)."""
    if bumped:
        return 2  # (-1, 1)
    if s1 > s3 + 2:
        return 5  # (0, 1): toward S1
    if s3 > s1 + 2:
        return 7  # (1, 0): toward S3
    return 8  # (1, 1)


def steer_table() -> np.ndarray:
    """:func:`steer` as a policy table over every state ``(S1 * 101 + S3) * 2 + bumped``."""
    state = np.arange(STATES[Sensing.READING])
    return np.array([steer(int(s) // 2 // 101, int(s) // 2 % 101, int(s) % 2) for s in state])


def episode(env: ArenaEnv, **reset: object) -> tuple[list[float], bool, bool, dict]:
    """Step ``env`` with :func:`steer` from ``reset(**reset)`` to its end; the rewards,
    how it ended and the last info, with the start's position as ``start``."""
    obs, info = env.reset(**reset)  # type: ignore[arg-type]
    start = (info["x"], info["y"])
    rewards = []
    while True:
        obs, reward, terminated, truncated, info = env.step(steer(*obs))
        assert env.observation_space.contains(obs)
        rewards.append(float(reward))
        if terminated or truncated:
            return rewards, terminated, truncated, {**info, "start": start}


def track_bits(ev: Evaluation) -> bytes:
    """The events as float64 bytes: equal only if every time, pose and sign is, bit for bit."""
    assert ev.events is not None
    return np.array(ev.events, dtype=np.float64).tobytes()


# ------------------------------------------------------------------- the Gymnasium contract
def test_check_env_passes() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning from the checker is a failure too
        check_env(gymnasium.make(ENV_ID, task="paper-1").unwrapped)
        check_env(gymnasium.make(ENV_ID, task="unseen", render_mode="rgb_array").unwrapped)


def test_spaces() -> None:
    env = ArenaEnv()
    assert env.observation_space == gymnasium.spaces.MultiDiscrete([101, 101, 2])
    assert env.action_space == gymnasium.spaces.Discrete(9)
    assert env.task.name == "paper-2" and env.period == PERIOD_TICKS == 20


# ------------------------------------------------------------------- the same track as the evaluator
@pytest.mark.parametrize(("task", "trial", "ends"), [
    ("paper-1", None, "terminated"),   # the policy reaches the light
    ("paper-2", None, "truncated"),    # it does not, behind the row
    ("noisy", 3, "truncated"),         # noise drawn in the evaluator's order
    ("unseen", 2, "terminated"),       # a generated layout, trial 2's arena and key
    ("wall-following", None, "truncated"),
    # wall following where the policy passes the light: the light does not end the episode
    (Task("walls in config1", layout="config1", fitness="wall-following"), None, "truncated"),
])
def test_a_policy_stepped_through_the_env_gives_the_evaluators_track(task: str | Task, trial: int | None,
                                                                     ends: str) -> None:
    env = ArenaEnv(task, record=True)
    options = {"key": 0xC0FFEE12345} | ({} if trial is None else {"trial": trial})
    rewards, terminated, truncated, info = episode(env, seed=7, options=options)
    assert (terminated, truncated) == (ends == "terminated", ends == "truncated")
    assert env.key == 0xC0FFEE12345 and env.trial == (trial or 0)
    ours = env.evaluation()
    fast = ReactiveEvaluator(env.trials, Sensing.READING).run(
        ReactiveController.policy(steer_table(), PERIOD_TICKS), key=env.key, record=True, trial=env.trial)
    assert ours.events and fast.events is not None and len(ours.events) <= len(fast.events)
    assert track_bits(ours) == track_bits(fast)[:len(track_bits(ours))]
    last = [e for e in ours.events if e.kind != 2][-1]
    assert (info["x"], info["y"]) == (ours.x, ours.y) == (last.x, last.y)
    if truncated:  # the whole evaluation: pose, fitness, distance, contacts, branches, actions
        assert ours == fast
        assert info["ticks"] == env.trials.robot.timer_ticks
    else:  # it reached the light when the evaluator's robot did, in the same step
        assert fast.reached and ours.time_to_light is not None and ours.time_to_light == fast.time_to_light
        assert ours.time_to_light <= info["ticks"] < ours.time_to_light + PERIOD_TICKS + 2
    start = info["start"]  # the arena's start pose, jittered on the noisy robot
    assert (start == env.trials.arenas[env.trial].start[:2]) == env.trials.noise.silent
    if env.trials.walls:
        assert sum(rewards) == pytest.approx(fast.band_samples * SAMPLE_QUANTA / 100 / env.trials.robot.timer_ticks)
        assert sum(rewards) > 0 and info["reached"] == (env.task.layout == "config1")
    elif terminated:  # the light counts as reached: the greatest return there is
        assert sum(rewards) == pytest.approx((MAX_FITNESS - fitness(*start)) / MAX_FITNESS)
    else:
        assert sum(rewards) == pytest.approx((fast.fitness - fitness(*start)) / MAX_FITNESS)


def test_a_layout_is_the_paper_task_in_it() -> None:
    by_layout, by_task = ArenaEnv(layout="2", record=True), ArenaEnv("paper-2", record=True)
    episode(by_layout, seed=1)
    episode(by_task, seed=1)
    assert by_layout.evaluation() == by_task.evaluation()


def test_the_test_trials_are_the_hidden_layouts() -> None:
    env = ArenaEnv("unseen", test=True)
    assert env.trials.count == 200
    assert env.trials.arenas == load_task("unseen").trials(test=True).arenas
    env.reset(seed=0, options={"trial": 199})
    assert env.trial == 199


# ------------------------------------------------------------------- seeds
def rollout(env: ArenaEnv, seed: int, steps: int = 150) -> list[tuple]:
    actions = np.random.default_rng(np.random.SeedSequence(99)).integers(9, size=steps)
    obs, info = env.reset(seed=seed)
    out: list[tuple] = [(tuple(obs), info["trial"], info["key"])]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(int(a))
        out.append((tuple(obs), reward, terminated, truncated, info["x"], info["y"], info["heading_deg"]))
        if terminated or truncated:
            break
    return out


def test_reset_with_a_seed_gives_the_same_episode() -> None:
    first, again = rollout(ArenaEnv("noisy"), 5), rollout(ArenaEnv("noisy"), 5)
    assert first == again
    assert rollout(ArenaEnv("noisy"), 6) != first  # another seed: another key, other noise


def test_later_resets_follow_the_first_seed() -> None:
    def keys(env: ArenaEnv) -> list[tuple[int, int]]:
        env.reset(seed=3)
        picked = []
        for _ in range(4):
            env.reset()
            picked.append((env.trial, env.key))
        return picked

    a, b = keys(ArenaEnv("unseen")), keys(ArenaEnv("unseen"))
    assert a == b and len(set(a)) == 4 and {t for t, _ in a} <= set(range(5))


def test_options_do_not_shift_the_stream() -> None:
    # both draws happen whether or not an option replaces one, so the next reset is the same
    plain, chosen = ArenaEnv("unseen"), ArenaEnv("unseen")
    plain.reset(seed=4)
    chosen.reset(seed=4, options={"trial": 1})
    assert chosen.trial == 1
    plain.reset()
    chosen.reset()
    assert (plain.trial, plain.key) == (chosen.trial, chosen.key)


# ------------------------------------------------------------------- rendering
def test_render_draws_the_track_so_far() -> None:
    env = ArenaEnv("paper-1", render_mode="rgb_array")
    env.reset(seed=0)
    before = env.render()
    assert before is not None and before.shape == (400, 400, 3) and before.dtype == np.uint8
    for _ in range(40):
        env.step(8)
    after = env.render()
    assert after is not None and after.shape == before.shape and not np.array_equal(after, before)


def test_render_without_a_mode_returns_nothing() -> None:
    env = ArenaEnv()
    env.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert env.render() is None


# ------------------------------------------------------------------- bad options
@pytest.mark.parametrize(("kwargs", "words"), [
    ({"task": "papr-2"}, "no such task file"),
    ({"task": "paper-2", "layout": "2"}, "not both"),
    ({"layout": "no/such/layout.toml"}, "no such"),
    ({"period": 0}, "period"),
    ({"period": 2.5}, "period"),
    ({"period": True}, "period"),
    ({"period": 40000}, "period"),
    ({"render_mode": "human"}, "render_mode"),
    ({"test": True}, "no hidden test layouts"),
    ({"noise": {"motor_mismatchx": 0.1}}, "motor_mismatchx"),
    ({"noise": {"light_noise": -1.0}}, "light_noise"),
    ({"robot": "fast"}, "RobotModel"),
])
def test_bad_options_are_refused(kwargs: dict, words: str) -> None:
    with pytest.raises(ValueError, match=re.escape(words)):
        ArenaEnv(**kwargs)


def test_a_bad_noise_key_names_the_key() -> None:
    with pytest.raises(InputError) as err:
        ArenaEnv(noise={"motor_mismatchx": 0.1})
    assert "noise option" in str(err.value) and "'motor_mismatchx'" in str(err.value)


@pytest.mark.parametrize(("options", "words"), [
    ({"trail": 1}, "unknown reset option 'trail'"),
    ({"trial": 1}, "'trial' must be a whole number from 0 to 0"),
    ({"trial": -1}, "'trial'"),
    ({"key": -1}, "'key'"),
    ({"key": 1 << 64}, "'key'"),
    ({"key": 1.0}, "'key'"),
])
def test_bad_reset_options_are_refused(options: dict, words: str) -> None:
    with pytest.raises(ValueError, match=re.escape(words)):
        ArenaEnv("paper-2").reset(seed=0, options=options)


@pytest.mark.parametrize("action", [9, -1, 2.5, True, "8"])
def test_bad_actions_are_refused(action: object) -> None:
    env = ArenaEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be"):
        env.step(action)  # type: ignore[arg-type]


def test_no_step_before_reset_or_after_the_end() -> None:
    env = ArenaEnv("paper-1")
    with pytest.raises(RuntimeError, match="reset"):
        env.step(8)
    _, terminated, _, _ = episode(env, seed=0, options={"key": 1})
    assert terminated
    with pytest.raises(RuntimeError, match="reset"):
        env.step(8)
    env.reset()
    env.step(8)  # a new episode steps again


# ------------------------------------------------------------------- the optional extra and the example
def test_gymnasium_is_imported_by_cga_gym_only() -> None:
    for path in (ROOT / "src" / "cga").rglob("*.py"):
        if path.name == "gym.py" and path.parent.name == "cga":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            assert not any(n.split(".")[0] == "gymnasium" for n in names), path


def run_example(*args: str) -> list[str]:
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "gym_random_agent.py"), *args],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()


def test_the_random_agent_example_runs() -> None:
    lines = run_example("--task", "paper-1", "--seed", "4", "--episodes", "2")
    assert len(lines) == 2 and run_example("--task", "paper-1", "--seed", "4", "--episodes", "2") == lines
    assert run_example("--task", "paper-1", "--seed", "5", "--episodes", "2") != lines
    best = (MAX_FITNESS - fitness(285.0, 285.0)) / MAX_FITNESS
    for i, line in enumerate(lines):
        found = re.fullmatch(rf"episode {i + 1}: return (-?[0-9.]+), ([0-9]+) steps, (reached|did not reach) .*",
                             line)
        assert found, line
        ret, steps = float(found[1]), int(found[2])
        if found[3] == "reached":  # the greatest return there is, before the timer
            assert ret == pytest.approx(best, abs=1e-6) and steps < 1130
        else:  # to the timer: 25,000 ticks of 20-tick periods and their opcodes
            assert ret < best and 1100 < steps < 1150
