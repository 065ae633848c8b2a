"""The robot model refuses what it cannot run, with a ValueError that names the field."""

from __future__ import annotations

import pytest

from cga.world.robot import RobotModel


@pytest.mark.parametrize(("change", "words"), [
    ({"opcode_ticks": 1.797693134862316e306}, "opcode_ticks is absurdly large"),  # found by hypothesis: overflowed
    ({"opcode_ticks": 2.0e6}, "opcode_ticks is absurdly large"),
    ({"opcode_ticks": 0.1234}, "whole number of 0.01 ticks"),
    ({"opcode_ticks": 0.0}, "opcode_ticks must be positive"),
    ({"timer_ticks": 10.5}, "timer_ticks must be a whole number"),
])
def test_a_model_it_cannot_run_is_refused_naming_the_field(change: dict[str, float], words: str) -> None:
    with pytest.raises(ValueError, match=words):
        RobotModel(**change)  # type: ignore[arg-type]


def test_the_papers_robot_and_whole_quanta_are_accepted() -> None:
    assert RobotModel().opcode_ticks > 0
    assert RobotModel(opcode_ticks=0.17).opcode_ticks == 0.17
