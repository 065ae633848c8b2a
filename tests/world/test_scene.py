"""A trial's scene (issue 19): its defaults are the paper's, its settings checked, and the
reference simulation holds the robot and measures to the goal."""

from __future__ import annotations

import dataclasses
import math

import pytest

from cga.tasks import load_task
from cga.world.arena import load_layout
from cga.world.evaluation import fitness
from cga.world.light import LIGHT_OUT_READING
from cga.world.robot import RobotModel
from cga.world.scene import PAPER_SCENE, Scene
from cga.world.simulation import Simulation


def test_the_default_scene_is_the_papers() -> None:
    assert PAPER_SCENE == Scene() and load_layout(2).scene == PAPER_SCENE
    assert PAPER_SCENE.as_tuple() == (0.0, 0.0, 0.0, math.inf, 0.0, 0.0, 0.0)
    assert Scene(shadows=True).as_tuple()[-1] == 1.0


def test_corners_times_and_the_still_scene() -> None:
    assert [Scene(light=c).corner for c in ((0.0, 0.0), (300.0, 0.0), (0.0, 300.0), (300.0, 300.0))] == [0, 1, 2, 3]
    scene = Scene(light_out_ticks=600, hold_ticks=800)
    assert (scene.light_out_quanta, scene.hold_quanta, scene.settle_quanta) == (60_000.0, 80_000, 80_000)
    assert Scene(light_out_ticks=900, hold_ticks=100).settle_quanta == 90_000
    assert Scene(hold_ticks=100).settle_quanta == 10_000


@pytest.mark.parametrize("kwargs, words", [({"light_out_ticks": -1}, "light_out_ticks"), ({"hold_ticks": -1}, "hold_ticks"),
                                           ({"goal": (math.nan, 0.0)}, "goal"), ({"light": (-1.0, 0.0)}, "light")])
def test_a_bad_scene_is_refused(kwargs: dict[str, object], words: str) -> None:
    with pytest.raises(ValueError, match=words):
        Scene(**kwargs)  # type: ignore[arg-type]


def test_a_held_robot_stays_put_and_the_goal_is_what_distance_and_fitness_measure_to() -> None:
    arena = dataclasses.replace(load_layout(1), scene=Scene(goal=(285.0, 150.0), hold_ticks=500))
    sim = Simulation(arena, RobotModel(), record=True)
    assert sim.min_distance == 135.0
    sim.set_output(0, True)
    sim.set_output(1, True)
    sim.spend_ticks(400)
    assert (sim.x, sim.y, sim.events) == (285.0, 285.0, [])      # held: no motion, no event
    sim.spend_ticks(200)
    result = sim.result(False, 0, 0)
    moved = math.hypot(result.x - 285.0, result.y - 285.0)
    assert moved == pytest.approx(100 * RobotModel().wheel_speed)  # only the 100 ticks after the hold
    assert result.fitness == fitness(result.x - 285.0, result.y - 150.0)


def test_in_the_trap_with_shadows_the_cup_hides_the_light_from_the_start() -> None:
    """Shadows reach the reference simulation: at the trap's start the cup hides the light
    (both sensors read the room's light), where without shadows they read the field."""
    dark = Simulation(load_task("trap-shadows").arenas()[0], RobotModel()).light()
    lit = Simulation(load_layout("trap"), RobotModel()).light()
    assert dark == (LIGHT_OUT_READING, LIGHT_OUT_READING) and lit[0] > LIGHT_OUT_READING + 10
