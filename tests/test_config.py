"""TOML into dataclasses: errors name the user's key, never a class of ours."""

from __future__ import annotations

import pytest

from cga.config import build
from cga.errors import InputError
from cga.experiments.experiment import ExperimentConfig
from cga.robot.export.pybricks import PybricksSetup
from cga.tasks import Task
from cga.world.arena import Layout
from cga.world.robot import RobotModel


@pytest.mark.parametrize("cls, data, key", [
    (RobotModel, {"success_radius": -1.0}, "success_radius"),
    (RobotModel, {"light": {"knee": 400.0}}, "light.knee"),
    (ExperimentConfig, {"robot": {"success_radius": 0.0}}, "robot.success_radius"),
    (ExperimentConfig, {"runs": 0}, "runs"),
    (ExperimentConfig, {"ga": {"population": 1}}, "ga.population"),
    (ExperimentConfig, {"layouts": []}, "layouts"),
    (PybricksSetup, {"light_mode": "dim"}, "light_mode"),
    (Layout, {"name": "x"}, "obstacles"),
    (Layout, {"name": "x", "obstacles": [{"size": 3.0}]}, "obstacles[0].center"),
    (Layout, {"name": "x", "obstacles": [{"center": [1.0, 1.0], "size": -3.0}]}, "obstacles[0].size"),
    # an optional nested table (``LayoutGenerator | None``) names its own key too
    (Task, {"name": "x", "generator": {"count": 0}}, "generator.count"),
    (Task, {"name": "x", "generator": {"seed": 1.5}}, "generator.seed"),
])
def test_errors_name_the_users_key(cls: type, data: dict, key: str) -> None:
    with pytest.raises(InputError) as err:
        build(cls, data, "f.toml")
    assert err.value.path == "f.toml" and err.value.where == f"key {key!r}"
    for name in ("RobotModel", "ExperimentConfig", "PybricksSetup", "Layout", "__init__", "positional"):
        assert name not in str(err.value)
