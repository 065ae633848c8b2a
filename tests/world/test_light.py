"""The light field at stated points (§III.B).  Expected values are worked by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cga.world.light import (
    LIGHT_OUT_READING,
    NO_READING,
    beam_directions,
    beam_hit,
    beam_reading,
    far_wall,
    in_shadow,
    near_wall,
    readings_at,
    scene_readings,
    sensor_readings,
)
from cga.world.motion import slab
from cga.world.robot import LightField, RobotModel

FIELD = LightField().as_tuple()
BEAM = math.radians(30)


def test_corner_and_wall_values() -> None:
    assert near_wall(0.0, 300.0, FIELD) == 100.0          # the light's corner
    assert near_wall(50.0, 300.0, FIELD) == 95.0          # the knee: slow change near the light
    assert near_wall(300.0, 300.0, FIELD) == 40.0         # (300, 0) and (0, 300)
    assert far_wall(0.0, 300.0, FIELD) == 40.0
    assert far_wall(300.0, 300.0, FIELD) == 10.0          # (300, 300)
    # "when closer to the light, however, the change was less"
    assert (100 - near_wall(25.0, 300.0, FIELD)) / 25 < (near_wall(100.0, 300.0, FIELD) - near_wall(125.0, 300.0, FIELD)) / 25


def test_beam_hits_the_wall_it_faces() -> None:
    hx, hy, length = beam_hit(150.0, 150.0, math.cos(math.radians(210.0)), math.sin(math.radians(210.0)), 300.0, 300.0)
    assert hx == pytest.approx(0.0, abs=1e-12)
    assert hy == pytest.approx(150.0 - 150.0 * math.tan(math.radians(30.0)))
    assert length == pytest.approx(150.0 / math.cos(math.radians(30.0)))


def test_readings_at_the_centre_facing_west() -> None:
    # S1 (left, 210 deg) meets the left wall at y = 63.40 after 173.21 units:
    # 95 - 55 * 13.40 / 250 = 92.05, less 17.32 -> 74.73 -> 75.
    # S3 (right, 150 deg) meets it at y = 236.60: 95 - 55 * 186.60 / 250 = 53.95 - 17.32 -> 37.
    s1, s3 = sensor_readings(150.0, 150.0, *beam_directions(math.pi, BEAM), 300.0, 300.0, FIELD)
    assert (s1, s3) == (75, 37)


def test_readings_next_to_the_light_facing_it() -> None:
    # (10, 10) facing 225 deg: S1 at 255 deg meets the bottom wall at x = 7.32 after 10.35
    # units: 100 - 5 * 7.32 / 50 = 99.27, less 1.04 -> 98.  Symmetric for S3.
    assert sensor_readings(10.0, 10.0, *beam_directions(math.radians(225), BEAM), 300.0, 300.0, FIELD) == (98, 98)


def test_start_readings_are_equal() -> None:
    # §III.B: "the initial luminosities to the left and to the right were equal"
    s1, s3 = sensor_readings(285.0, 285.0, *beam_directions(math.radians(225), math.radians(RobotModel().beam_angle_deg)),
                             300.0, 300.0, FIELD)
    assert s1 == s3 == 31


def test_reading_is_clamped_and_whole() -> None:
    # far corner facing away from the light: 10 % less 0.1 per unit is below zero
    assert beam_reading(290.0, 290.0, math.cos(math.radians(45.0)), math.sin(math.radians(45.0)), 300.0, 300.0, FIELD) == 9
    assert beam_reading(5.0, 5.0, math.cos(math.radians(45.0)), math.sin(math.radians(45.0)), 300.0, 300.0, FIELD) == 0


def test_readings_at_reads_anew_where_the_pose_changed_and_reuses_them_where_not() -> None:
    from cga.world.light import NO_READING, readings_at

    rng = np.random.default_rng(7)
    last = NO_READING
    for _ in range(300):
        x, y, th = (float(v) for v in rng.uniform((0.0, 0.0, -7.0), (300.0, 300.0, 7.0)))
        if rng.random() < 0.3:  # the heading held: the beams' directions are reused
            th = last[2] if not math.isnan(last[2]) else th
        r1, r3, last = readings_at(x, y, th, last, BEAM, 300.0, 300.0, FIELD)
        assert (r1, r3) == sensor_readings(x, y, *beam_directions(th, BEAM), 300.0, 300.0, FIELD)
        assert last[:3] == (x, y, th) and last[7:] == (r1, r3)
    # at the pose of the memo, its readings come back without being computed again
    pinned = (*last[:7], -1, -2)
    assert readings_at(last[0], last[1], last[2], pinned, BEAM, 300.0, 300.0, FIELD) == (-1, -2, pinned)


# ------------------------------------------------------------------ issue 19: the light's corner, the light out
@pytest.mark.parametrize("x, y, deg", [(285.0, 285.0, 225.0), (40.0, 260.0, 10.0), (150.0, 20.0, 300.0),
                                       (210.0, 90.0, 135.0)])
def test_the_light_in_another_corner_is_the_papers_field_mirrored(x: float, y: float, deg: float) -> None:
    th = math.radians(deg)
    paper = readings_at(x, y, th, NO_READING, BEAM, 300.0, 300.0, FIELD)
    assert scene_readings(x, y, th, NO_READING, BEAM, 300.0, 300.0, FIELD, 0, False, False, (), ()) == paper
    # the light at (300, 0) seen from (x, y) is the paper's seen from (300 - x, y), left and right swapped
    r1, r3, _ = scene_readings(300.0 - x, y, math.pi - th, NO_READING, BEAM, 300.0, 300.0, FIELD, 1, False, False, (), ())
    assert (r3, r1) == paper[:2]
    r1, r3, _ = scene_readings(x, 300.0 - y, -th, NO_READING, BEAM, 300.0, 300.0, FIELD, 2, False, False, (), ())
    assert (r3, r1) == paper[:2]
    r1, r3, _ = scene_readings(300.0 - x, 300.0 - y, th + math.pi, NO_READING, BEAM, 300.0, 300.0, FIELD, 3, False, False, (), ())
    assert (r1, r3) == paper[:2]


def test_the_light_out_is_an_even_field_and_keeps_the_memo() -> None:
    memo = readings_at(100.0, 100.0, 1.0, NO_READING, BEAM, 300.0, 300.0, FIELD)[2]
    for corner in range(4):
        assert scene_readings(5.0, 7.0, 2.0, memo, BEAM, 300.0, 300.0, FIELD, corner, True, False, (), ()) == (
            LIGHT_OUT_READING, LIGHT_OUT_READING, memo)


def test_a_box_or_a_wall_between_the_robot_and_the_light_casts_a_shadow() -> None:
    box = ((100.0, 100.0, 150.0, 150.0),)
    assert in_shadow(200.0, 200.0, 0.0, 0.0, box, ())            # the diagonal runs through the box
    assert not in_shadow(200.0, 50.0, 0.0, 0.0, box, ())         # passes below it
    assert not in_shadow(120.0, 90.0, 0.0, 0.0, box, ())         # the box is behind the robot
    assert not in_shadow(150.0, 150.0, 300.0, 300.0, box, ())    # from its corner, away from it
    assert not in_shadow(200.0, 150.0, 0.0, 150.0, box, ())      # along its top edge: touching is no shadow
    assert in_shadow(200.0, 149.0, 0.0, 149.0, box, ())          # just inside it
    assert not in_shadow(150.0, 150.0, 300.0, 0.0, box, ())      # through its corner point only
    assert in_shadow(150.0, 120.0, 0.0, 0.0, box, ())            # on its face, the light behind it
    # a diagonal wall, 10 units thick, across the line from (200, 50) to the light (0, 0)
    wall = (slab(50.0, 100.0, 150.0, 0.0, 10.0),)
    assert in_shadow(200.0, 50.0, 0.0, 0.0, (), wall)
    assert not in_shadow(20.0, 20.0, 0.0, 0.0, (), wall)         # between the wall and the light
    assert not in_shadow(200.0, 50.0, 300.0, 0.0, (), wall)      # the light in another corner
    assert in_shadow(200.0, 50.0, 0.0, 0.0, box, wall) and in_shadow(200.0, 200.0, 0.0, 0.0, box, wall)


def test_shadows_read_the_room_light_in_each_corner_and_keep_the_memo() -> None:
    box = ((100.0, 100.0, 150.0, 150.0),)
    memo = readings_at(100.0, 100.0, 1.0, NO_READING, BEAM, 300.0, 300.0, FIELD)[2]
    # the box hides the corner (0, 0) from (200, 200); mirrored, it hides corner 3 from (50, 50)
    for corner, (x, y) in enumerate([(200.0, 200.0), (20.0, 200.0), (200.0, 20.0), (50.0, 50.0)]):
        lit = scene_readings(x, y, 2.0, memo, BEAM, 300.0, 300.0, FIELD, corner, False, False, box, ())
        dark = scene_readings(x, y, 2.0, memo, BEAM, 300.0, 300.0, FIELD, corner, False, True, box, ())
        assert dark == (LIGHT_OUT_READING, LIGHT_OUT_READING, memo)
        assert lit[:2] != dark[:2]
    # where nothing hides the light, shadows change nothing, bit for bit
    for x, y, th in [(10.0, 10.0, 3.9), (250.0, 40.0, 2.5), (40.0, 250.0, 4.0)]:
        assert scene_readings(x, y, th, NO_READING, BEAM, 300.0, 300.0, FIELD, 0, False, True, box, ()) == \
            readings_at(x, y, th, NO_READING, BEAM, 300.0, 300.0, FIELD)
