"""A recorded program: a program file or a run folder, with its layout, robot and key.

``cga simulate``, ``verify``, ``export`` and ``view`` take either a program file
(``.scm``, ``.json``, text) or a run folder (``config2/run-1``, which holds
``best.json``).  What was recorded with the program is used unless the command
line says otherwise:

* the **layout**: the ``layout`` of the file's stamp (JSON ``meta``), else 1;
* the **robot model**: the ``settings.toml`` of the experiment the run belongs to
  (the run folder's own, or one or two levels up), else the paper's robot;
* the **random key** of ``Wait(Random(50))`` (§IV.B): the ``key`` of the stamp,
  the one the GA scored the program with, else the key of seed 0.
* the **light test** (issue 19): the ``light_test`` of the stamp (``plain``), else
  the robot model's (the paper's turn-and-drive); it holds with ``--robot`` too,
  since it says what the program's instructions meant when it was scored.

With all three, the reference executor gives the run's recorded figures
(``run.json``, ``trajectory.csv``) exactly.  A task's run (it holds ``task.toml``)
records its first trial: that trial's arena, and the noisy robot it ran with, with
the task's timer, success radius and light test.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cga.errors import InputError
from cga.program import Program
from cga.world.arena import Arena, load_layout
from cga.world.noise import Noise
from cga.world.robot import RobotModel

__all__ = ["Recorded", "load_recorded", "load_robot", "seed_key", "recorded_task", "RUN_PROGRAM", "TASK_FILE"]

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
        program: the chromosome.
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
    """

    program: Program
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


def seed_key(seed: int) -> int:
    """The 64-bit key that ``--seed S`` means: the first word of ``SeedSequence(S)``."""
    if seed < 0:
        raise InputError("command line", "--seed", "must not be negative")
    return int(np.random.SeedSequence(seed).generate_state(1, np.uint64)[0])


def load_robot(path: str | Path) -> RobotModel:
    """The robot model in a TOML file (unknown keys rejected)."""
    from cga.config import build, load_toml

    return build(RobotModel, load_toml(path), str(path))


def _program_file(path: Path) -> Path:
    if not path.is_dir():
        return path
    for name in _RUN_PROGRAMS:
        if (path / name).is_file():
            return path / name
    raise InputError(str(path), "", f"holds no {' or '.join(_RUN_PROGRAMS)}: not a cga run folder")


def _settings_robot(folder: Path) -> RobotModel | None:
    """The robot of the experiment whose run ``folder`` is, if its settings are found."""
    from cga.experiment import load_settings

    for parent in [folder, *folder.parents][:_SETTINGS_DEPTH]:
        settings = parent / "settings.toml"
        if settings.is_file():
            return load_settings(settings).robot
    return None


#: The task a task's run was evolved on, as the run folder records it (``cga evolve --task``).
TASK_FILE = "task.toml"


def recorded_task(folder: Path):  # type: ignore[no-untyped-def]
    """The task recorded in a task's run folder (:data:`TASK_FILE`)."""
    from cga.config import build, load_toml
    from cga.tasks import Task

    return build(Task, load_toml(folder / TASK_FILE), str(folder / TASK_FILE))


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
    from cga.programfile import load_program_meta

    source = _program_file(Path(path))
    program, meta = load_program_meta(source)
    folder = source.parent if (source.parent / "run.json").is_file() else None
    layout = config if config is not None else str(meta.get("layout", "1"))
    noise, walls, task = None, False, None
    if config is None and folder is not None and (folder / TASK_FILE).is_file():
        task = recorded_task(folder)  # a task's run: its first trial's arena and robot
        arena, noise, walls = task.arenas()[0], task.noise, task.fitness == "wall-following"
    else:
        arena = load_layout(layout)
    model = load_robot(robot) if robot else (_settings_robot(folder) if folder else None) or RobotModel()
    if task is not None:
        model = task.robot(model)  # the task's timer, success radius and light test
    if "light_test" in meta:  # what the light instruction did when the program was scored
        model = dataclasses.replace(model, light_test=meta["light_test"])
    recorded = meta.get("key")
    if seed is not None or recorded is None:
        return Recorded(program, meta, source, folder, layout, arena, model, seed_key(seed or 0), False, noise, walls)
    if isinstance(recorded, bool) or not isinstance(recorded, int) or not 0 <= recorded < 2**64:
        raise InputError(str(source), "key 'key'", "the random key must be a whole number from 0 to 2**64 - 1")
    return Recorded(program, meta, source, folder, layout, arena, model, recorded, True, noise, walls)
