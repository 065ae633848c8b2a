"""The flood fill that says whether a layout can be solved (§III.B: a point robot)."""

from __future__ import annotations

import math

import pytest

from cga.world.evaluation import fitness
from cga.world.arena import START, load_layout
from cga.world.reachability import GRID_STEP, disc_clear, farthest_needed, free_grid, solvable

RADIUS = 20.0


def _box(cx: float, cy: float, side: float = 37.5) -> tuple[float, float, float, float]:
    return (cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2)


#: Three boxes that wall off the light's corner: the square [0, 25]^2, which holds
#: the whole success disc, is closed in by them and the two walls.
CORNER_WALL = (_box(18.75, 43.75), _box(43.75, 43.75), _box(43.75, 18.75))


@pytest.mark.parametrize("layout", ["1", "2", "3", "trap"])
def test_the_built_in_layouts_are_solvable(layout: str) -> None:
    arena = load_layout(layout)
    assert solvable(arena.rects, arena.start[:2], arena.light, RADIUS)
    assert disc_clear(arena.rects, arena.light, RADIUS)


def test_a_walled_off_light_is_not_solvable() -> None:
    assert disc_clear(CORNER_WALL, (0.0, 0.0), RADIUS)
    assert not solvable(CORNER_WALL, START[:2], (0.0, 0.0), RADIUS)
    assert farthest_needed(CORNER_WALL, START[:2], (0.0, 0.0), RADIUS) is None


def test_a_gap_wider_than_the_step_is_found_and_a_narrower_one_may_not_be() -> None:
    # A box on the left wall above the light, and one on the bottom wall g units to
    # its right: the only way into the corner is the slot 37.5 < x < 37.5 + g.
    def slot(g: float) -> tuple[tuple[float, float, float, float], ...]:
        return ((0.0, 25.0, 37.5, 62.5), (37.5 + g, 0.0, 75.0 + g, 37.5))

    assert not solvable(slot(0.0), START[:2], (0.0, 0.0), RADIUS)
    assert solvable(slot(1.5 * GRID_STEP), START[:2], (0.0, 0.0), RADIUS)
    # A slot no wider than the step may hold no grid line: then the fill calls it
    # closed (it is sound, not complete).
    assert not solvable(slot(0.5 * GRID_STEP), START[:2], (0.0, 0.0), RADIUS)


def test_a_start_inside_a_ring_of_obstacles_is_not_solvable() -> None:
    ring = (_box(240.0, 285.0), _box(285.0, 240.0), _box(250.0, 250.0))
    assert not solvable(ring, START[:2], (0.0, 0.0), RADIUS)


def test_an_obstacle_edge_blocks_a_node_on_it() -> None:
    free = free_grid((_box(150.0, 150.0),), 300.0, 300.0)
    # The box is [131.25, 168.75]^2: the nodes 132.5 .. 167.5 lie in it; 130 and 170 do not.
    assert not free[53, 53] and not free[67, 67] and free[52, 60] and free[68, 60]
    edge = free_grid(((130.0, 130.0, 170.0, 170.0),), 300.0, 300.0)
    assert not edge[52, 60] and not edge[68, 60]  # closed: the edge itself is blocked


def test_disc_clear_measures_to_the_nearest_point_of_each_box() -> None:
    assert disc_clear(((20.1, 0.0, 60.0, 40.0),), (0.0, 0.0), 20.0)
    assert not disc_clear(((20.0, 0.0, 60.0, 40.0),), (0.0, 0.0), 20.0)
    assert disc_clear(((15.0, 15.0, 50.0, 50.0),), (0.0, 0.0), 21.0)  # corner at 21.2
    assert not disc_clear(((14.0, 14.0, 50.0, 50.0),), (0.0, 0.0), 20.0)


def test_the_trap_makes_a_robot_in_its_corner_go_further_from_the_light() -> None:
    """The trap's cup is open away from the light, so that Equation (1) rewards its
    inside corner: the straight line from the start ends there, and getting out means
    going more than 50 units further from the light first (configuration 2: about 20)."""
    trap, row = load_layout("trap"), load_layout("2")
    corner = (170.0, 170.0)  # the grid node just outside the L's inside corner (168.75, 168.75)
    here = math.hypot(*corner)
    detour = farthest_needed(trap.rects, corner, trap.light, RADIUS)
    assert detour is not None and detour - here > 50.0
    around_the_row = farthest_needed(row.rects, corner, row.light, RADIUS)
    assert around_the_row is not None and around_the_row - here < 25.0
    # Stuck in the corner scores more than any point the way out passes.
    assert fitness(168.75, 168.75) > fitness(detour, 0.0) + 30_000
    # The diagonal from the start meets the cup: the L's corner box stands on it.
    assert any(x0 <= 150.0 <= x1 and y0 <= 150.0 <= y1 for x0, y0, x1, y1 in trap.rects)


def test_the_step_must_divide_the_arena_and_be_smaller_than_the_obstacles() -> None:
    with pytest.raises(ValueError, match="divide"):
        free_grid((), 300.0, 300.0, step=7.0)
    with pytest.raises(ValueError, match="smaller"):
        free_grid(((0.0, 0.0, 2.0, 2.0),), 300.0, 300.0, step=2.5)
    with pytest.raises(ValueError, match="not a node"):
        solvable((), (284.0, 285.0), (0.0, 0.0), RADIUS)


# ------------------------------------------------------------------ issue 19: walls as segments
def test_the_hard_maze_is_solvable_only_by_going_away_from_the_light_first() -> None:
    """Lehman and Stanley's hard maze is deceptive: every route from its start to the
    light's corner first goes further from the light than the start is (here 68 units
    further); the medium maze needs no such detour."""
    hard = load_layout("hard-maze")
    need = farthest_needed(hard.rects, hard.start[:2], hard.light, RADIUS, slabs=hard.slabs)
    assert need is not None and need > math.hypot(*hard.start[:2]) + 50.0
    medium = load_layout("medium-maze")
    need = farthest_needed(medium.rects, medium.start[:2], medium.light, RADIUS, slabs=medium.slabs)
    assert need == pytest.approx(math.hypot(*medium.start[:2]))


def test_a_wall_across_the_corner_closes_it_and_blocks_the_nodes_near_it() -> None:
    from cga.world.motion import slab

    across = (slab(0.0, 60.0, 60.0, 0.0, 4.0),)    # a thin diagonal wall cutting off the corner
    assert not solvable((), START[:2], (0.0, 0.0), RADIUS, slabs=across)
    assert solvable((), START[:2], (0.0, 0.0), RADIUS)
    free = free_grid((), 300.0, 300.0, slabs=across)
    # a node 2.5 units (one step) from the wall's side is blocked, one 5 units off is free
    assert not free[round(32.5 / GRID_STEP), round(32.5 / GRID_STEP)]   # 3.5 units from the centre line
    assert free[round(35.0 / GRID_STEP), round(35.0 / GRID_STEP)]       # 7.1 units from it
