"""The reactive translation is faithful (issue 23): single-loop and segment controllers,
exported to NQC, compiled by nqc, run in the virtual RCX, each match the reference
runner motion by motion, with a deviation of exactly 0.

Per layout: 40 random controllers of each chromosome (the methods' generation 0),
5 of each with the paper's 25,000-tick timer and the rest with 5,000 ticks, and
hand-made ones at the edges (one-tick actions, segments of one action, both motors
off, the longest wait); a third of them again on a noisy robot.
"""

from __future__ import annotations

import numpy as np
import pytest

from cga.controllers.reactive import MAX_TICKS, ReactiveController, Sensing
from cga.controllers.reactive_executor import run_reactive
from cga.controllers.segments import SEGMENT_PER_STATE, SINGLE_LOOP
from cga.robot.rcx.verification import verify
from cga.world.arena import load_layout
from cga.world.noise import Noise
from cga.world.robot import RobotModel
from tests.helpers import require_tool

PAPER = RobotModel()
SHORT = RobotModel(timer_ticks=5000.0)
NOISE = Noise(motor_mismatch=0.05, speed_noise=0.02, light_noise=2.0, opcode_jitter=0.1, start_position=5.0,
              start_heading_deg=5.0)


def _edges() -> list[ReactiveController]:
    one_tick = np.array([[(1, -1, 1), (-1, 1, 1), (0, 0, 1)]], dtype=np.int16)
    mixed = np.zeros((4, 3, 3), dtype=np.int16)
    mixed[0, 0] = (1, 1, 1)
    mixed[1, :3] = [(1, 0, 3), (0, 1, 2), (-1, -1, 1)]
    mixed[2, :2] = [(-1, -1, 40), (1, -1, 5)]
    mixed[3, 0] = (0, 0, 2)
    return [ReactiveController(Sensing.NONE, one_tick, [3]),
            ReactiveController(Sensing.NONE, np.array([[(1, 1, MAX_TICKS)]], dtype=np.int16), [1]),
            ReactiveController(Sensing.BRIGHTER, mixed, [1, 3, 2, 1]),
            ReactiveController(Sensing.BRIGHTER, np.ones((4, 1, 3), dtype=np.int16), [1, 1, 1, 1])]


def _controllers(config: int) -> list[tuple[ReactiveController, RobotModel]]:
    rng = np.random.default_rng(2300 + config)
    out: list[tuple[ReactiveController, RobotModel]] = []
    for kind in (SINGLE_LOOP, SEGMENT_PER_STATE):
        made = [kind.controller(g) for g in kind.random(rng, 40)]
        out += [(c, PAPER) for c in made[:5]] + [(c, SHORT) for c in made[5:]]
    return out + [(c, SHORT) for c in _edges()]


@pytest.mark.parametrize("config", [1, 2, 3])
def test_every_controller_matches_the_reference_runner(config: int) -> None:
    require_tool("nqc")
    arena = load_layout(str(config))
    controllers = _controllers(config)
    assert len(controllers) == 84
    motions = 0
    for i, (c, robot) in enumerate(controllers):
        key = (config << 32) + i
        for noise in (None, NOISE) if i % 3 == 0 else (None,):
            v = verify(c, arena, robot, key=key, noise=noise)
            assert v.ok and v.max_position == 0.0 and v.max_heading_deg == 0.0, \
                f"configuration {config}, controller {i}, noise {noise is not None}: {v.divergence}"
            assert v.reference == run_reactive(c, arena, robot, key, record=True, noise=noise)
            motions += v.motions
    assert motions > 84 * 20  # the comparison had something to compare
