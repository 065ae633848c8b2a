"""The band along the walls and its stretches (cga.world.walls; docs/model.md items 38, 89)."""

from __future__ import annotations

import math

import pytest

from cga.world.robot import QUANTA_PER_TICK
from cga.world.walls import N_STRETCHES, SAMPLE_QUANTA, band_samples, band_stretch


@pytest.mark.parametrize(("x", "y", "stretch"), [
    (15.0, 5.0, 0),        # along y = 0 from (0, 0): 15 units
    (150.0, 10.0, 5),      # 150 units, 30 a stretch
    (295.0, 150.0, 15),    # up x = 300: 300 + 150
    (150.0, 290.0, 25),    # back along y = 300: 600 + 150
    (5.0, 150.0, 35),      # down x = 0: 900 + 150
    (5.0, 1.0, 0),         # nearer y = 0 than x = 0: the bottom wall's first stretch
    (1.0, 5.0, 39),        # nearer x = 0: the last stretch, just before (0, 0)
])
def test_a_point_lies_in_the_stretch_of_its_nearest_wall(x: float, y: float, stretch: int) -> None:
    assert band_stretch(x, y, 300.0, 300.0) == stretch


def test_a_lap_inside_the_band_meets_every_stretch_once_and_in_order() -> None:
    side = [15.0 + 270.0 * i / 400 for i in range(400)]
    lap = ([(v, 15.0) for v in side] + [(285.0, v) for v in side] + [(300.0 - v, 285.0) for v in side]
           + [(15.0, 300.0 - v) for v in side])
    seen = [band_stretch(x, y, 300.0, 300.0) for x, y in lap]
    assert sorted(set(seen)) == list(range(N_STRETCHES))
    assert all(b - a in (0, 1) for a, b in zip(seen, seen[1:]))   # never back, never a stretch skipped


def test_a_straight_run_along_the_bottom_wall_samples_its_stretches() -> None:
    # from (15, 15) heading along x at 1 unit a tick for 270 ticks: a sample every 10 ticks
    ticks = 270
    n, stretches = band_samples(15.0, 15.0, 0.0, 1.0, 0.0, 1.0, 0.0, math.inf, 0, ticks * QUANTA_PER_TICK,
                                SAMPLE_QUANTA, 5.0, 30.0, 300.0, 300.0)
    assert n == ticks // (SAMPLE_QUANTA // QUANTA_PER_TICK)       # x = 25, 35, ..., 285
    assert stretches == (1 << 10) - 1                             # 25 to 285 units: stretches 0 to 9
    # across the middle, 40 units or more from every wall, nothing; near the side walls,
    # the side walls' stretches: x = 25 lies in stretch 38 (down x = 0), x = 275 and 285 in 11
    assert band_samples(40.0, 150.0, 0.0, 1.0, 0.0, 1.0, 0.0, math.inf, 0, 220 * QUANTA_PER_TICK,
                        SAMPLE_QUANTA, 5.0, 30.0, 300.0, 300.0) == (0, 0)
    assert band_samples(15.0, 50.0, 0.0, 1.0, 0.0, 1.0, 0.0, math.inf, 0, ticks * QUANTA_PER_TICK,
                        SAMPLE_QUANTA, 5.0, 30.0, 300.0, 300.0) == (3, (1 << 38) | (1 << 11))
    assert band_samples(15.0, 15.0, 0.0, 1.0, 0.0, 0.0, 0.0, math.inf, 0, ticks * QUANTA_PER_TICK,
                        SAMPLE_QUANTA, 5.0, 30.0, 300.0, 300.0) == (0, 0)
