"""The arena as a Gymnasium environment, so that other communities can use it (issue 12, "Gymnasium").

:class:`ArenaEnv` is the robot of §III.B in the arena of §III.A, stepped one
*control period* at a time by an agent that reads the sensors and sets the motors:
the sense-act loop of a reactive controller (§I's neural controllers, tabulated in
:mod:`cga.controllers.reactive`), run by the reference
:class:`cga.controllers.reactive_executor.ControlLoop`, with the RCX's opcode
times of §IV.C.  An agent whose choices are a function of the observation gives
exactly, event for event, the track that the compiled
:class:`cga.scoring.fast.evaluator.ReactiveEvaluator` gives for the same policy as a
table (``ReactiveController.policy(table, period)``; ``tests/test_gym.py``).

Install it with the optional extra: ``pip install 'cga[gym]'``.  Importing this
module registers the id ``cga/Arena-v0`` (``gymnasium.make("cga/Arena-v0", task="unseen")``).

=================  ===========================================================
observation        ``MultiDiscrete([101, 101, 2])``: S1 (left light sensor) and
                   S3 (right), whole percent 0..100 (§III.B), and the bumper
                   (1 pressed).  These are all the robot can read, in the units
                   the RCX gives them; a reactive policy over them is a table of
                   101 x 101 x 2 states (:func:`cga.controllers.reactive.state_of`).
action             ``Discrete(9)``: index ``3 * (left + 1) + (right + 1)`` of
                   :data:`cga.controllers.reactive.MOTOR_SIGNS`, each motor -1
                   reverse, 0 off, 1 forward (OUT_A left, OUT_C right): the same
                   numbers a policy table holds, so a table is a policy as it is.
one step           one control period: the action's motor opcodes and a
                   ``Wait(period)`` (default :data:`PERIOD_TICKS` = 20 ticks,
                   0.2 s), then the reading of the bumper and both light sensors
                   (1 opcode each), which is the next observation.  A step is
                   ``period`` ticks and 5 to 7 opcodes of 3.2 ms (a motor that
                   runs costs ``dir`` and ``out``, one that is off ``out``; the
                   ``Wait``; two sensor checks): 0.216 to 0.222 s by default, so
                   about 1,130 steps to the timer.
reward             the change, over the step, of the trial's fitness as the task
                   defines it, divided by its greatest value: Equation (1) at the
                   robot's position over 180,000 (§IV.B), or, for wall following,
                   the ticks spent moving along a wall over the timer
                   (:mod:`cga.world.walls`).  On the step that reaches the light
                   the position counts as the light's (Equation (1) = 180,000).
                   So the return is ``(F_end - F_start) / F_max``: an episode that
                   reaches the light earns more than any that does not, and one
                   that runs to the timer earns what the GA's evaluation scores
                   it, less the start's fitness.
terminated         the robot came within the success radius of the light at some
                   moment of the step (20 units, ``docs/model.md`` item 19); not
                   for a wall-following task, whose success is judged at the timer.
truncated          the timer ran out (25,000 ticks, §IV.C; a task's own timer).
=================  ===========================================================

Randomness: ``reset(seed=...)`` seeds the environment's generator
(``self.np_random``, a :class:`numpy.random.SeedSequence`-seeded PCG64, never
global state); each reset draws from it which trial of the task to run and the
evaluation's 64-bit key, whose :func:`cga.randomness.trial_key` seeds the trial's
noise stream as the GA's evaluation of that trial would (options ``trial`` and
``key`` choose them instead: the same key and trial as the evaluator's give its
noise draws, in the same order).

Version history: v0, the first.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, SupportsFloat

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError:  # pragma: no cover - the message is the point
    raise ImportError("cga.gym needs gymnasium, an optional extra: pip install 'cga[gym]'") from None

from cga.config import build
from cga.controllers.reactive import CONTROL_PERIOD_TICKS, LIGHT_LEVELS, MOTOR_SIGNS, Sensing, check_period
from cga.controllers.reactive_executor import ControlLoop
from cga.world.evaluation import MAX_FITNESS, Evaluation
from cga.randomness import MASK64, trial_key
from cga.view.report import draw_arena, path_points
from cga.tasks import Task, load_task
from cga.scoring.trials import Trials
from cga.world.noise import Noise
from cga.world.robot import QUANTA_PER_TICK, RobotModel
from cga.world.walls import SAMPLE_QUANTA

__all__ = ["ArenaEnv", "ENV_ID", "PERIOD_TICKS", "RESET_OPTIONS"]

#: The id :func:`gymnasium.make` knows this environment by.
ENV_ID = "cga/Arena-v0"
#: The default control period, ticks (10 ms): the neuroevolution methods' (issue 12).
PERIOD_TICKS = CONTROL_PERIOD_TICKS
#: The keys ``reset(options=...)`` takes.
RESET_OPTIONS = ("trial", "key")
#: The default task: the paper's configuration 2 (§IV.D), whose row of obstacles stands
#: between the start and the light.
DEFAULT_TASK = "paper-2"
#: The frame :meth:`ArenaEnv.render` draws: inches and dots per inch (400 x 400 pixels).
FRAME_INCHES, FRAME_DPI = 4.0, 100


class ArenaEnv(gymnasium.Env[np.ndarray, np.int64]):
    """The robot in the arena, one control period per step (the table in :mod:`cga.gym`).

    Args:
        task: a built-in task name (``"paper-2"``, ``"unseen"``, ``"noisy"``,
            :data:`cga.tasks.BUILTIN_TASKS`), a task TOML file, or a
            :class:`cga.tasks.Task`; default ``"paper-2"``.  An episode is one of
            its trials.
        layout: instead of a task, a built-in layout (``"1"``, ``"config2"``,
            ``"trap"``) or a layout TOML file, run as the paper's task (one trial,
            Equation (1), the paper's robot).
        robot: the physical constants (default: the paper's robot); the task's
            timer and success radius apply to it.
        noise: the robot's departures from the model, instead of the task's
            (a :class:`cga.world.noise.Noise` or a mapping of its magnitudes);
            None: the task's own (none but for ``noisy``).
        test: run the task's hidden test trials (``unseen``'s 200 layouts) instead of
            its training trials.
        period: ticks (10 ms) each action is held, 1 to 32767.
        record: keep the trajectory's events (:meth:`evaluation`); on with a render mode.
        render_mode: None or ``"rgb_array"`` (a 400 x 400 frame of the arena and the track so far).

    Raises:
        ValueError: for an unknown task or render mode, both a task and a layout, a
            period out of range, ``test`` for a task without test trials, or a bad
            noise magnitude (:class:`cga.errors.InputError` where a file or key is at fault).
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 5}

    def __init__(self, task: str | Task | None = None, *, layout: str | None = None,
                 robot: RobotModel | None = None, noise: Noise | Mapping[str, float] | None = None,
                 test: bool = False, period: int = PERIOD_TICKS, record: bool = False,
                 render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', not {render_mode!r}")
        check_period(period)
        if task is not None and layout is not None:
            raise ValueError("give a task or a layout, not both")
        if robot is not None and not isinstance(robot, RobotModel):
            raise ValueError(f"robot must be a cga.world.robot.RobotModel, not {type(robot).__name__}")
        if layout is not None:
            picked = Task(name=f"layout {layout}", layout=str(layout))
        elif isinstance(task, Task):
            picked = task
        else:
            picked = load_task(DEFAULT_TASK if task is None else task)
        trials = picked.trials(robot, test=test)
        if noise is not None:
            trials = dataclasses.replace(trials, noise=noise if isinstance(noise, Noise)
                                         else build(Noise, dict(noise), "noise option"))
        #: The task the episodes are trials of.
        self.task = picked
        #: The trials an episode picks from, with the robot, noise and fitness.
        self.trials: Trials = trials
        self.period = int(period)
        self.render_mode = render_mode
        self.record = record or render_mode is not None
        self.observation_space = spaces.MultiDiscrete([LIGHT_LEVELS, LIGHT_LEVELS, 2])
        self.action_space = spaces.Discrete(len(MOTOR_SIGNS))
        self.metadata = {**self.metadata, "render_fps": 100.0 / self.period}
        self._scale = trials.best_fitness
        self._loop: ControlLoop | None = None
        self._over = True
        self._progress = 0.0
        self._reading = (0, 0, False)
        #: The trial (index into :attr:`trials`) and the evaluation key of the episode.
        self.trial = 0
        self.key = 0

    # ------------------------------------------------------------- Gymnasium API
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode: the robot at its trial's start pose, the startup opcodes
        spent, and its first reading.

        Options: ``trial`` (0 .. trials - 1) and ``key`` (0 .. 2**64 - 1), each drawn
        from the seeded generator when not given (both are always drawn, so the
        stream does not depend on the options).
        """
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - set(RESET_OPTIONS))
        if unknown:
            raise ValueError(f"unknown reset option {unknown[0]!r} (options: {', '.join(RESET_OPTIONS)})")
        trial = int(self.np_random.integers(self.trials.count))
        key = int(self.np_random.integers(0, 1 << 64, dtype=np.uint64))
        trial = _whole(options.get("trial", trial), "trial", self.trials.count - 1)
        key = _whole(options.get("key", key), "key", MASK64)
        self.trial, self.key = trial, key
        self._loop = ControlLoop(self.trials.arenas[trial], self.trials.robot, trial_key(key, trial), self.record,
                                 self.trials.noise, self.trials.walls)
        self._loop.observe(Sensing.READING)
        self._reading = self._loop.reading
        self._progress = self._fitness()
        self._over = False
        return self._observation(), self._info()

    def step(self, action: int | np.integer) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Hold ``action``'s motor signs for one period, then read the sensors.  When the
        timer runs out during the ``Wait`` the loop ends there, as the evaluator's does:
        the last observation is then read at the timer without spending opcodes."""
        loop = self._loop
        if loop is None or self._over:
            raise RuntimeError("the episode is over or was never started: call reset() first")
        if isinstance(action, (bool, np.bool_)) or not self.action_space.contains(action):
            raise ValueError(f"action must be a whole number 0..8 (cga.controllers.reactive.MOTOR_SIGNS), "
                             f"not {action!r}")
        left, right = MOTOR_SIGNS[int(action)]
        sim = loop.sim
        loop.act(left, right, self.period)
        if sim.expired:  # the timer ran out in the Wait: the loop ends without reading
            bumped = sim.bumped()
            s1, s3 = sim.light()
            self._reading = (s1, s3, bumped)
        else:  # the reading that begins the next period, as run_reactive takes it
            loop.observe(Sensing.READING)
            self._reading = loop.reading
        terminated = not self.trials.walls and sim.time_to_light >= 0.0
        truncated = sim.expired and not terminated
        progress = MAX_FITNESS if terminated else self._fitness()
        reward = (progress - self._progress) / self._scale
        self._progress = progress
        self._over = terminated or truncated
        return self._observation(), reward, terminated, truncated, self._info()

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """``"rgb_array"``: a ``(400, 400, 3)`` uint8 frame of the arena, the track so far
        and the robot's heading; None without a render mode."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() was called without a render mode; ArenaEnv(render_mode='rgb_array')")
            return None
        if self._loop is None:
            raise RuntimeError("call reset() before render()")
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        sim = self._loop.sim
        fig = Figure(figsize=(FRAME_INCHES, FRAME_INCHES), dpi=FRAME_DPI)
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_axes((0.17, 0.13, 0.78, 0.78))
        draw_arena(ax, sim.arena, sim.robot)
        track = path_points(self.evaluation(), sim.arena, sim.robot)
        ax.plot(track[:, 0], track[:, 1], color="tab:blue", lw=1.0)
        ax.plot(sim.x, sim.y, marker="o", color="tab:blue", ms=6, zorder=6)
        ax.plot([sim.x, sim.x + 12.0 * math.cos(sim.th)], [sim.y, sim.y + 12.0 * math.sin(sim.th)],
                color="tab:red", lw=2, zorder=6)
        s1, s3, bumped = self._reading
        ax.set_title(f"t = {sim.ticks / 100.0:.1f} s   S1 = {s1}  S3 = {s3}" + ("  bumped" if bumped else ""),
                     fontsize=8)
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()

    # ------------------------------------------------------------- the record
    def evaluation(self) -> Evaluation:
        """The episode's record so far (:class:`cga.world.evaluation.Evaluation`, events with
        ``record``): at the timer, what the evaluator gives for the same actions;
        ``instructions`` counts the steps, ``branches`` the changes of observation."""
        if self._loop is None:
            raise RuntimeError("call reset() first")
        return self._loop.result()

    def _fitness(self) -> float:
        """The trial's fitness now (Equation (1), or the wall-following ticks or stretches)."""
        sim = self._loop.sim  # type: ignore[union-attr]
        row = np.zeros((1, self.trials.count))  # this trial's column: its goal (issue 19)
        x, y, band = row.copy(), row.copy(), row.copy()
        x[0, self.trial], y[0, self.trial], band[0, self.trial] = sim.x, sim.y, getattr(sim, self.trials.wall_field)
        return float(self.trials.trial_fitness(x, y, band)[0, self.trial])

    def _observation(self) -> np.ndarray:
        s1, s3, bumped = self._reading
        return np.array([s1, s3, int(bumped)], dtype=np.int64)

    def _info(self) -> dict[str, Any]:
        sim = self._loop.sim  # type: ignore[union-attr]
        return {"ticks": sim.ticks, "x": sim.x, "y": sim.y, "heading_deg": math.degrees(sim.th) % 360.0,
                "min_distance": sim.min_distance, "reached": sim.time_to_light >= 0.0,
                "wall_ticks": sim.band_samples * SAMPLE_QUANTA / QUANTA_PER_TICK,
                "trial": self.trial, "key": self.key}


def _whole(value: object, name: str, most: int) -> int:
    """``value`` as a whole number in 0..``most``, or a ValueError naming the option."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or not 0 <= value <= most:
        raise ValueError(f"reset option {name!r} must be a whole number from 0 to {most}, not {value!r}")
    return int(value)


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="cga.gym:ArenaEnv")
