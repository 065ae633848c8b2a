"""Exact motion and contact (§IV.A calibration, §III.B contact)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings, strategies as st

from cga.world.arena import Arena, load_layout
from cga.world.motion import (approach, bumper_pressed, candidate_capacity, first_contact, heading_trig,
                              is_blocked, pose_at, slab, wheel_motion)
from cga.world.robot import RobotModel
from cga.world.simulation import Simulation

ROBOT = RobotModel()
SPEED, TRACK = ROBOT.wheel_speed, ROBOT.wheel_track


def _h(th: float) -> tuple[float, float, float]:
    """A heading as the motion functions take it: the angle, its cosine and sine."""
    return (th, *heading_trig(th))


def _buf(arena: Arena) -> list[float]:
    return [0.0] * candidate_capacity(len(arena.rects))


@pytest.mark.parametrize("ticks", [45, 90])
def test_spin_turns_one_degree_per_tick_in_place(ticks: int) -> None:
    # OnRev(OUT_A), OnFwd(OUT_C), Wait(45) -> 45 degrees counter-clockwise, 0 cm in x and y.
    sim = Simulation(Arena("empty", ()), ROBOT)
    sim.set_motor(0, -1)
    sim.set_motor(1, 1)
    sim.spend_ticks(ticks)
    sim.flush()
    assert (sim.x, sim.y) == (285.0, 285.0)
    assert math.degrees(sim.th) - 225.0 == pytest.approx(ticks, abs=1e-9)


def test_forward_speed_follows_from_the_spin_and_track() -> None:
    assert ROBOT.wheel_speed == pytest.approx(math.pi / 180 * 15 / 2)
    x, y, th = pose_at(0.0, 0.0, *_h(0.0), SPEED, 0.0, 100.0)[:3]
    assert (x, y, th) == (pytest.approx(13.0899693899575), 0.0, 0.0)


def test_one_wheel_pivots_about_the_other() -> None:
    v, w = wheel_motion(1, 0, SPEED, TRACK)          # left forward, right off: clockwise pivot
    assert w < 0 and v == pytest.approx(SPEED / 2)
    x, y, th = pose_at(100.0, 100.0, *_h(0.0), v, w, 180.0 / math.degrees(-w) * 1.0)[:3]  # half a turn
    # pivoting about the right wheel at (100, 92.5): half a turn lands at (100, 85)
    assert (x, y) == (pytest.approx(100.0), pytest.approx(85.0))
    assert math.degrees(th) == pytest.approx(-180.0)


def test_straight_run_into_an_obstacle_stops_at_the_contact_point() -> None:
    arena = Arena("one box", ((100.0, 130.0, 137.5, 167.5),))
    # heading west along y = 150 from x = 250: the box's right edge is at x = 137.5
    t = first_contact(250.0, 150.0, *_h(math.pi), SPEED, 0.0, 5000.0, 300.0, 300.0, arena.rects, (), _buf(arena))
    x, y, _ = pose_at(250.0, 150.0, *_h(math.pi), SPEED, 0.0, t)[:3]
    assert x == pytest.approx(137.5, abs=1e-9) and y == pytest.approx(150.0, abs=1e-9)
    assert t == pytest.approx((250.0 - 137.5) / SPEED)
    assert bumper_pressed(x, y, *heading_trig(math.pi), ROBOT.bumper_reach, 300.0, 300.0, arena.rects, ())
    # backing away is free
    assert first_contact(x, y, *_h(math.pi), -SPEED, 0.0, 100.0, 300.0, 300.0, arena.rects, (), _buf(arena)) == 100.0


def test_the_diagonal_hits_the_central_obstacle_at_its_corner() -> None:
    arena = load_layout(1)
    th = math.radians(225.0)
    t = first_contact(285.0, 285.0, *_h(th), SPEED, 0.0, 1e6, 300.0, 300.0, arena.rects, (), _buf(arena))
    x, y, _ = pose_at(285.0, 285.0, *_h(th), SPEED, 0.0, t)[:3]
    assert (x, y) == (pytest.approx(168.75, abs=1e-9), pytest.approx(168.75, abs=1e-9))


def test_walls_stop_the_robot_in_the_corner_of_the_light() -> None:
    empty = Arena("empty", ())
    th = math.radians(225.0)
    t = first_contact(285.0, 285.0, *_h(th), SPEED, 0.0, 1e6, 300.0, 300.0, (), (), _buf(empty))
    x, y, _ = pose_at(285.0, 285.0, *_h(th), SPEED, 0.0, t)[:3]
    assert abs(x) < 1e-9 and abs(y) < 1e-9


def test_an_arc_into_a_wall_stops_on_the_wall() -> None:
    v, w = wheel_motion(1, 0, SPEED, TRACK)
    t = first_contact(295.0, 150.0, *_h(0.0), v, w, 1e5, 300.0, 300.0, (), (), [0.0] * 8)
    x, y, _ = pose_at(295.0, 150.0, *_h(0.0), v, w, t)[:3]
    # the pivot circle (centre (295, 142.5), radius 7.5) crosses x = 300 first
    assert x == pytest.approx(300.0, abs=1e-9) and 142.5 < y < 150.0


def test_touching_obstacles_are_one_solid() -> None:
    rects = ((100.0, 100.0, 137.5, 137.5), (137.5, 100.0, 175.0, 137.5))
    assert is_blocked(137.5, 120.0, 300.0, 300.0, rects, ())         # on the shared edge
    assert not is_blocked(137.5, 137.5, 300.0, 300.0, rects, ())     # on the outer boundary
    # sliding exactly along the seam is impossible: the robot stops where it enters
    t = first_contact(137.5, 200.0, *_h(-math.pi / 2), SPEED, 0.0, 1e5, 300.0, 300.0, rects, (), [0.0] * 24)
    _, y, _ = pose_at(137.5, 200.0, *_h(-math.pi / 2), SPEED, 0.0, t)[:3]
    assert y == pytest.approx(137.5, abs=1e-9)


def test_approach_finds_the_closest_point_and_the_entry_time() -> None:
    # a straight pass at distance 10 from the light, radius 20
    dmin, t_in = approach(-100.0, 10.0, *_h(0.0), 1.0, 0.0, 300.0, 20.0, math.inf)
    assert dmin == pytest.approx(10.0)
    assert t_in == pytest.approx(100.0 - math.sqrt(300.0))
    # an arc: circle of radius 5 centred at (30, 0) passes within 25 of the light
    dmin, t_in = approach(35.0, 0.0, *_h(math.pi / 2), 5.0 * 0.01, 0.01, 2 * math.pi / 0.01, 20.0, math.inf)
    assert dmin == pytest.approx(25.0) and t_in == -1.0


@given(
    x=st.floats(1, 299), y=st.floats(1, 299), th=st.floats(-10, 10),
    left=st.sampled_from([-1, 0, 1]), right=st.sampled_from([-1, 0, 1]),
    duration=st.floats(0, 20000), layout=st.sampled_from(["1", "2", "3"]),
)
@settings(max_examples=400, deadline=None)
def test_motion_never_leaves_the_arena_or_enters_an_obstacle(x, y, th, left, right, duration, layout) -> None:
    arena = load_layout(layout)
    if is_blocked(x, y, 300.0, 300.0, arena.rects, ()):
        return
    v, w = wheel_motion(left, right, SPEED, TRACK)
    t = first_contact(x, y, *_h(th), v, w, duration, 300.0, 300.0, arena.rects, (), _buf(arena))
    assert 0.0 <= t <= duration
    for frac in (0.25, 0.5, 0.75, 1.0):
        px, py, _ = pose_at(x, y, *_h(th), v, w, t * frac)[:3]
        assert not is_blocked(px, py, 300.0, 300.0, arena.rects, ())
        assert all(math.isfinite(c) for c in (px, py))


@given(x=st.floats(-300, 300), y=st.floats(-300, 300), th=st.floats(-10, 10),
       left=st.sampled_from([-1, 0, 1]), right=st.sampled_from([-1, 0, 1]),
       duration=st.floats(0, 5000), beat=st.floats(0, 500))
@settings(max_examples=2000, deadline=None)
def test_approachs_early_out_changes_nothing_a_caller_keeps(x, y, th, left, right, duration, beat) -> None:
    v, w = wheel_motion(left, right, SPEED, TRACK)
    full = approach(x, y, *_h(th), v, w, duration, ROBOT.success_radius, math.inf)
    quick = approach(x, y, *_h(th), v, w, duration, ROBOT.success_radius, beat)
    # what the simulation keeps: the new least distance, and the entry time
    assert min(beat, quick[0]) == min(beat, full[0]) and quick[1] == full[1]
    if quick != full:
        assert quick == (math.inf, -1.0) and full[0] >= beat


# ------------------------------------------------------------------ issue 19: walls as segments
#: A wall from (200, 50) to (250, 150), 10 units thick: its face toward -x crosses
#: y = 100 at x = 225 - 5 / cos(atan(1/2)) (the centre line there, less half the
#: thickness over the face normal's x part).
SLANTED = slab(200.0, 50.0, 250.0, 150.0, 10.0)
SLANTED_FACE = 225.0 - 5.0 * math.sqrt(5.0) / 2.0


def test_a_straight_run_into_a_slanted_wall_stops_on_its_face() -> None:
    slabs = (SLANTED,)
    t = first_contact(100.0, 100.0, *_h(0.0), SPEED, 0.0, 5000.0, 300.0, 300.0, (), slabs, [0.0] * 16)
    x, y, _ = pose_at(100.0, 100.0, *_h(0.0), SPEED, 0.0, t)[:3]
    assert x == pytest.approx(SLANTED_FACE, abs=1e-9) and y == 100.0
    assert bumper_pressed(x, y, *heading_trig(0.0), ROBOT.bumper_reach, 300.0, 300.0, (), slabs)
    assert not bumper_pressed(x, y, *heading_trig(math.pi), ROBOT.bumper_reach, 300.0, 300.0, (), slabs)
    # past the wall's end (y = 160 > 150 + 5 cos) the same run is free to the arena's wall
    t = first_contact(100.0, 160.0, *_h(0.0), SPEED, 0.0, 5000.0, 300.0, 300.0, (), slabs, [0.0] * 16)
    assert pose_at(100.0, 160.0, *_h(0.0), SPEED, 0.0, t)[0] == pytest.approx(300.0, abs=1e-9)


def test_an_arc_into_a_slanted_wall_stops_on_it() -> None:
    v, w = wheel_motion(1, 0, SPEED, TRACK)   # clockwise pivot about the right wheel
    x0, y0, th0 = 215.0, 100.0, 0.0
    t = first_contact(x0, y0, *_h(th0), v, w, 1e5, 300.0, 300.0, (), (SLANTED,), [0.0] * 16)
    x, y, _ = pose_at(x0, y0, *_h(th0), v, w, t)[:3]
    assert t < 2 * math.pi / abs(w)
    # on the face: the point's distance from the centre line is half the thickness
    ax, ay, ux, uy, *_ = SLANTED
    assert abs((y - ay) * ux - (x - ax) * uy) == pytest.approx(5.0, abs=1e-9)


def test_a_wall_and_a_box_that_touch_are_one_solid() -> None:
    rects = ((150.0, 90.0, 180.0, 110.0),)
    slabs = (slab(180.0, 100.0, 250.0, 100.0, 20.0),)   # from the box's right edge on
    assert is_blocked(180.0, 100.0, 300.0, 300.0, rects, slabs)       # on the seam
    assert is_blocked(200.0, 109.0, 300.0, 300.0, rects, slabs)
    assert not is_blocked(200.0, 111.0, 300.0, 300.0, rects, slabs)
    assert not is_blocked(200.0, 110.0, 300.0, 300.0, rects, slabs)   # on the outer boundary


@pytest.mark.parametrize("length, thickness", [(0.0, 5.0), (10.0, 0.0), (10.0, -1.0)])
def test_a_wall_needs_a_length_and_a_thickness(length: float, thickness: float) -> None:
    with pytest.raises(ValueError):
        slab(100.0, 100.0, 100.0 + length, 100.0, thickness)


@given(
    x=st.floats(1, 299), y=st.floats(1, 299), th=st.floats(-10, 10),
    left=st.sampled_from([-1, 0, 1]), right=st.sampled_from([-1, 0, 1]),
    duration=st.floats(0, 20000), layout=st.sampled_from(["hard-maze", "medium-maze"]),
)
@settings(max_examples=400, deadline=None)
def test_motion_never_enters_a_wall(x, y, th, left, right, duration, layout) -> None:
    arena = load_layout(layout)
    slabs = arena.slabs
    if is_blocked(x, y, 300.0, 300.0, (), slabs):
        return
    v, w = wheel_motion(left, right, SPEED, TRACK)
    t = first_contact(x, y, *_h(th), v, w, duration, 300.0, 300.0, (), slabs, [0.0] * candidate_capacity(len(slabs)))
    assert 0.0 <= t <= duration
    for frac in (0.25, 0.5, 0.75, 1.0):
        px, py, _ = pose_at(x, y, *_h(th), v, w, t * frac)[:3]
        assert not is_blocked(px, py, 300.0, 300.0, (), slabs)
    if t < duration:  # stopped by contact: a little further is blocked
        px, py, _ = pose_at(x, y, *_h(th), v, w, t + 1e-3)[:3]
        assert is_blocked(px, py, 300.0, 300.0, (), slabs)
