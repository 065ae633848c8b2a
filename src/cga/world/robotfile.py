"""Robot model files: a :class:`~cga.world.robot.RobotModel` in TOML, and its ``[noise]``.

A robot model file holds the model's fields (unknown keys rejected), as
``cga calibrate`` writes them; ``cga calibrate --measurements`` adds a ``[noise]``
section, the :class:`~cga.world.noise.Noise` magnitudes estimated from repeated
measurements (issue 23).  :func:`load_robot` reads the model and checks the section;
:func:`load_robot_noise` reads the section, for the check before download and for a
task that names the file (``noise = "my-robot.toml"``, :mod:`cga.tasks.task`).

It sits with the world, below the tasks and the experiments that read such files,
so that a task can name one without importing upwards (issue 21's layers).
"""

from __future__ import annotations

from pathlib import Path

from cga.config import build, load_toml
from cga.errors import InputError
from cga.world.noise import Noise
from cga.world.robot import RobotModel

__all__ = ["load_robot", "load_robot_noise"]


def load_robot(path: str | Path) -> RobotModel:
    """The robot model in a TOML file (unknown keys rejected; a ``[noise]`` section, as
    ``cga calibrate --measurements`` writes, is checked and left to :func:`load_robot_noise`)."""
    return _robot_file(path)[0]


def load_robot_noise(path: str | Path) -> Noise | None:
    """The ``[noise]`` section of a robot model file (:class:`cga.world.noise.Noise`'s
    fields, standard deviations), or None if it has none."""
    return _robot_file(path)[1]


def _robot_file(path: str | Path) -> tuple[RobotModel, Noise | None]:
    data = dict(load_toml(path))
    section = data.pop("noise", None)
    noise = None
    if section is not None:
        if not isinstance(section, dict):
            raise InputError(str(path), "key 'noise'", "must be a table ([noise]) of noise magnitudes")
        noise = build(Noise, section, str(path), "noise.")
    return build(RobotModel, data, str(path)), noise
