"""A recorded program: a program file or a run folder, with its layout, robot and key.

``cga simulate``, ``verify``, ``export`` and ``view`` take either a program file
(``.scm``, ``.json``, text) or a run folder (``config2/run-1``, which holds
``best.json``).  What was recorded with the program is used unless the command
line says otherwise:

* the **layout** or **task**: a run folder's ``task.toml`` (a task's run, a study's
  cell: the task as it ran, its layout's content inside); else the ``layout`` of the
  file's stamp (JSON ``meta``): a built-in layout, a built-in task (a study cell's
  ``paper-2``), or a layout file, read from the copy the results folder above
  recorded (``cga-folder.json``) wherever the command runs from, else from the
  file; else 1 (an unstamped file).  A stamp whose layout cannot be read is
  refused, naming it;
* the **robot model**: the ``settings.toml`` of the experiment the run belongs to
  (the run folder's own, or one or two levels up), else the paper's robot;
* the **random key** of ``Wait(Random(50))`` (§IV.B): the ``key`` of the stamp,
  the one the GA scored the program with, else the key of seed 0.
* the **light test** (issue 19): the ``light_test`` of the stamp (``plain``), else
  the robot model's (the paper's turn-and-drive); it holds with ``--robot`` too,
  since it says what the program's instructions meant when it was scored.

With all three, the reference executor gives the run's recorded figures
(``run.json``, ``trajectory.csv``) exactly: :meth:`Recorded.replay` runs every
trial of the task and combines them as the task does (its timer, success radius and
light test on the robot); the trajectory files and the replay page are of trial 1.
A study's reactive cell (``best.json`` of format ``cga-reactive``) is read as its
reactive controller.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cga.controllers.reactive import ReactiveController
from cga.kinds.reactive_kind import REACTIVE_FORMAT, load_reactive
from cga.errors import InputError
from cga.world.evaluation import Evaluation
from cga.files import read_text_file
from cga.experiments.folder import MARKER, read_marker
from cga.machine.program import Program
from cga.machine.programfile import load_program_meta
from cga.experiments.settings import load_settings
from cga.tasks import BUILTIN_TASKS, Task, load_task, task_from_text
from cga.scoring.trials import Trials, run_trials, trial_table
from cga.world.arena import Arena, builtin_layout, layout_from_text, load_layout
from cga.world.noise import Noise
from cga.world.robot import RobotModel
from cga.world.robotfile import load_robot, load_robot_noise

__all__ = ["Recorded", "Replayed", "load_recorded", "load_robot", "load_robot_noise", "seed_key", "recorded_task",
           "RUN_PROGRAM", "TASK_FILE"]

#: The program file a run folder is read through (its ``meta`` holds the record).
RUN_PROGRAM = "best.json"
_RUN_PROGRAMS = (RUN_PROGRAM, "best.scm")
#: ``settings.toml`` is looked for this many folders above a run folder (a
#: reproduce's run lies at ``OUT/config1/run-1``, a sweep's one level deeper).
_SETTINGS_DEPTH = 3


@dataclass(frozen=True, slots=True)
class Recorded:
    """A program with what it is evaluated in.

    Attributes:
        program: the chromosome, or a study cell's reactive controller.
        meta: what its file says of itself (seed, layout, generation, fitness, key).
        source: the program file that was read.
        folder: the run folder it is the best of (it holds ``run.json``), or None.
        layout: the layout's name as given (``"2"`` or a TOML path).
        arena: that layout.
        robot: the robot model.
        key: the evaluation's 64-bit random key.
        key_recorded: the key is the recorded one (not from a seed).
        noise: a task's run: the noisy robot its trial 1 ran with (None: the model).
        walls: a task's run on the wall-following fitness: count its samples.
        trials: every trial it is evaluated in (a task's, or the layout's one) and
            how they make its fitness.
        task: the task it was evolved on, or None (a layout).
    """

    program: Program | ReactiveController
    meta: dict[str, Any]
    source: Path
    folder: Path | None
    layout: str
    arena: Arena
    robot: RobotModel
    key: int
    key_recorded: bool = field(default=False)
    noise: Noise | None = None
    walls: bool = False
    trials: Trials | None = None
    task: Task | None = None

    @property
    def evaluated_in(self) -> Trials:
        """:attr:`trials`, or the one trial of :attr:`arena` with :attr:`robot`."""
        return self.trials or Trials((self.arena,), self.robot, self.noise or Noise(),
                                     "wall-following" if self.walls else "paper")

    @property
    def reactive(self) -> bool:
        """A reactive controller (a study's cell of a method other than the machine-code ones)."""
        return isinstance(self.program, ReactiveController)

    def where(self) -> str:
        """What it runs in, in words: the task's name and trial count, or the layout."""
        trials = self.evaluated_in
        if self.task is None:
            return self.arena.name
        return f"task {self.task.name} ({trials.count} trial{'s' if trials.count != 1 else ''}, " \
               f"{trials.fitness} fitness, {trials.combine} of the trials)"

    def replay(self, record: bool = False) -> Replayed:
        """Every trial run by the reference (trial ``t`` with the trial key of
        :attr:`key`, as the evaluators do), and the fitness they make."""
        return replayed(self.program, self.evaluated_in, self.key, record)


@dataclass(frozen=True, slots=True)
class Replayed:
    """A recorded program's trials replayed.

    Attributes:
        fitness: the task's fitness, the trials' fitnesses combined (Equation (1)
            for a layout's one trial); what ``run.json`` records.
        runs: each trial's evaluation.
        trial_fitness: each trial's fitness.
        success: whether each trial succeeded.
    """

    fitness: float
    runs: tuple[Evaluation, ...]
    trial_fitness: tuple[float, ...]
    success: tuple[bool, ...]


def replayed(controller: Program | ReactiveController, trials: Trials, key: int, record: bool = False,
             runs: list[Evaluation] | None = None) -> Replayed:
    """:class:`Replayed` of ``controller`` in ``trials`` with ``key`` (``runs``: the
    trials' evaluations if done already)."""
    runs = runs if runs is not None else run_trials(controller, trials, key, record=record)
    table = trial_table([runs])
    fit = trials.trial_fitness(table["x"], table["y"], table[trials.wall_field])
    ok = trials.trial_success(table["time_to_light"], table[trials.wall_field])[0]
    combined = float(trials.combine_fitness(fit)[0])
    return Replayed(combined, tuple(runs), tuple(float(f) for f in fit[0]), tuple(bool(s) for s in ok))


def seed_key(seed: int) -> int:
    """The 64-bit key that ``--seed S`` means: the first word of ``SeedSequence(S)``."""
    if seed < 0:
        raise InputError("command line", "--seed", "must not be negative")
    return int(np.random.SeedSequence(seed).generate_state(1, np.uint64)[0])


def _program_file(path: Path) -> Path:
    if not path.is_dir():
        return path
    for name in _RUN_PROGRAMS:
        if (path / name).is_file():
            return path / name

    marker = read_marker(path) if (path / MARKER).is_file() else None
    what = f"a {marker.kind} folder, not a run folder; give one of its run folders" if marker else \
        "not a cga run folder"
    raise InputError(str(path), "", f"holds no {' or '.join(_RUN_PROGRAMS)}: {what}")


def _load_controller(source: Path) -> tuple[Program | ReactiveController, dict[str, Any]]:
    """A program file's program and stamp, or a reactive ``best.json``'s controller and record."""
    if source.suffix.lower() == ".json" and source.is_file():
        import json

        try:
            head = json.loads(source.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            head = None  # load_program_meta says what is wrong, naming the line
        if isinstance(head, dict) and head.get("format") == REACTIVE_FORMAT:
            controller, record = load_reactive(source)
            return controller, {k: record[k] for k in ("seed", "spawn_key", "layout", "generation", "fitness", "key")
                                if k in record}
    return load_program_meta(source)


def _recorded_layout(source: Path, folder: Path, layout: str) -> Arena | None:
    """The layout file ``layout`` as the results folder holding ``folder`` recorded
    it (its marker, in ``folder`` or up to two levels above), or None."""
    for parent in [folder, *folder.parents][:_SETTINGS_DEPTH]:
        if (parent / MARKER).is_file():
            marker = read_marker(parent)
            if marker is not None and layout in marker.layouts:
                return layout_from_text(marker.layouts[layout], f"{parent / MARKER}: layout {layout!r}")
    return None


def _stamped(source: Path, folder: Path | None, layout: str) -> Arena | Task:
    """What a stamp's ``layout`` names: a built-in layout, a built-in task, the
    recorded copy of a layout file, or the file; anything else is refused."""
    if builtin_layout(layout) is not None:
        return load_layout(layout)
    if layout in BUILTIN_TASKS:
        return load_task(layout)
    if folder is not None:
        arena = _recorded_layout(source, folder, layout)
        if arena is not None:
            return arena
    if Path(layout).is_file():
        return load_layout(layout)
    raise InputError(str(source), "key 'layout'", f"the recorded layout {layout!r} cannot be read (not a built-in "
                                                 "layout or task, not recorded by a results folder around it, no "
                                                 "such file here); give it with --config")


def _settings_robot(folder: Path) -> RobotModel | None:
    """The robot of the experiment whose run ``folder`` is, if its settings are found."""
    for parent in [folder, *folder.parents][:_SETTINGS_DEPTH]:
        settings = parent / "settings.toml"
        if settings.is_file():
            return load_settings(settings).robot
    return None


#: The task a task's run was evolved on, as the run folder records it (``cga evolve --task``).
TASK_FILE = "task.toml"


def recorded_task(folder: Path) -> Task:
    """The task recorded in a task's run folder (:data:`TASK_FILE`: its layout's content inside)."""
    path = folder / TASK_FILE
    return task_from_text(read_text_file(path), str(path))


def load_recorded(path: str | Path, config: str | None = None, robot: str | Path | None = None,
                  seed: int | None = None) -> Recorded:
    """Read a program file or a run folder, with its recorded layout, robot and key.

    Args:
        path: a program file, or a run folder (its ``best.json``).
        config: a layout (``"1"``, ``"2"``, ``"3"`` or a TOML file) instead of the recorded one.
        robot: a robot model file instead of the recorded one.
        seed: take the key of this seed instead of the recorded one.

    Raises:
        InputError: naming the file and the key or line that is wrong.
    """
    source = _program_file(Path(path))
    program, meta = _load_controller(source)
    folder = source.parent if (source.parent / "run.json").is_file() else None
    layout = config if config is not None else str(meta.get("layout", "1"))
    model = load_robot(robot) if robot else (_settings_robot(folder) if folder else None) or RobotModel()
    if "light_test" in meta:  # what the light instruction did when the program was scored
        model = dataclasses.replace(model, light_test=meta["light_test"])
    task: Task | None = None
    if config is not None:
        found: Arena | Task = load_layout(config)
    elif folder is not None and (folder / TASK_FILE).is_file():
        found = recorded_task(folder)  # a task's run or a study's cell: the task as it ran
    elif "layout" in meta:
        found = _stamped(source, source.parent, layout)
    else:
        found = load_layout("1")
    if isinstance(found, Task):
        task, trials = found, found.trials(model)
    else:
        trials = Trials((found,), model)
    noise = trials.noise if task is not None else None
    recorded = meta.get("key")
    if seed is not None or recorded is None:
        key, key_recorded = seed_key(seed or 0), False
    elif isinstance(recorded, bool) or not isinstance(recorded, int) or not 0 <= recorded < 2**64:
        raise InputError(str(source), "key 'key'", "the random key must be a whole number from 0 to 2**64 - 1")
    else:
        key, key_recorded = recorded, True
    return Recorded(program, meta, source, folder, layout, trials.arenas[0], trials.robot, key, key_recorded,
                    noise, trials.walls, trials, task)
