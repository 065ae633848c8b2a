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
    near_wall,
    readings_at,
    scene_readings,
    sensor_readings,
)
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
    assert scene_readings(x, y, th, NO_READING, BEAM, 300.0, 300.0, FIELD, 0, False) == paper
    # the light at (300, 0) seen from (x, y) is the paper's seen from (300 - x, y), left and right swapped
    r1, r3, _ = scene_readings(300.0 - x, y, math.pi - th, NO_READING, BEAM, 300.0, 300.0, FIELD, 1, False)
    assert (r3, r1) == paper[:2]
    r1, r3, _ = scene_readings(x, 300.0 - y, -th, NO_READING, BEAM, 300.0, 300.0, FIELD, 2, False)
    assert (r3, r1) == paper[:2]
    r1, r3, _ = scene_readings(300.0 - x, 300.0 - y, th + math.pi, NO_READING, BEAM, 300.0, 300.0, FIELD, 3, False)
    assert (r1, r3) == paper[:2]


def test_the_light_out_is_an_even_field_and_keeps_the_memo() -> None:
    memo = readings_at(100.0, 100.0, 1.0, NO_READING, BEAM, 300.0, 300.0, FIELD)[2]
    for corner in range(4):
        assert scene_readings(5.0, 7.0, 2.0, memo, BEAM, 300.0, 300.0, FIELD, corner, True) == (
            LIGHT_OUT_READING, LIGHT_OUT_READING, memo)
