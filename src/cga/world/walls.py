"""How much of a motion follows a wall: the measure of the wall-following task (§III.A).

§III.A: "The robot was assigned two tasks: navigation through an obstacle maze
until reaching a light source and wall following."  The paper gives no fitness for
the second; ours (``docs/model.md`` item 38) is the simulated time the robot spends
**moving** with its centre inside a band along the arena's walls, between
:data:`BAND` ``[0]`` and ``[1]`` units from the nearest wall.  Time standing still,
spinning in place or pressed against a wall or an obstacle earns nothing: the
penalty for standing still is that it scores no time (a negative fitness would
break the roulette selection of §IV.B).

The time is measured on a fixed grid of the clock: at every :data:`SAMPLE_QUANTA`
(0.1 s of simulated time), the robot counts if at that moment it is translating
(forward or backward speed not zero, and not stopped by a contact) and inside the
band.  The grid belongs to the clock, not to the motion, so cutting a motion in two
(a sensor read integrates the motion so far) does not change the count, and the
count is a whole number, so the compiled evaluator's skipped cycles add it exactly.

The same samples say **where** along the walls the robot moved: the band is cut into
:data:`N_STRETCHES` equal stretches of the arena's perimeter (30 units each in the
paper's 300-unit arena), a sample's stretch is that of the point of the nearest wall
(:func:`band_stretch`), and a motion's stretches are a bit set (bit ``k``: stretch
``k``).  The ``wall-coverage`` fitness counts the distinct stretches a trial moved
in (``docs/model.md`` item 89): time can be earned on one stretch, coverage only by
going round.  A skipped cycle repeats its path, so it adds no stretch.
"""

from __future__ import annotations

from cga.world.motion import pose_at
from cga.world.robot import QUANTA_PER_TICK

__all__ = ["BAND", "SAMPLE_QUANTA", "N_STRETCHES", "band_samples", "band_stretch", "wall_distance"]

#: The band along the walls, units from the nearest wall (the robot is a point; 5
#: units keep it off the wall, 30 is 0.8 ft, under one obstacle's side).
BAND = (5.0, 30.0)
#: One sample every 0.1 s of simulated time (1000 quanta of 0.1 ms).
SAMPLE_QUANTA = 1000
#: The band's stretches: the arena's perimeter in this many equal parts (30 units in
#: the paper's 300 x 300 arena, one obstacle's side and the band's outer edge).
N_STRETCHES = 40


def wall_distance(x: float, y: float, width: float, height: float) -> float:
    """Distance from ``(x, y)`` to the nearest of the arena's four walls, units."""
    return min(x, y, width - x, height - y)


def band_stretch(x: float, y: float, width: float, height: float) -> int:
    """The stretch (0 to :data:`N_STRETCHES` - 1) of the point of the nearest wall to
    ``(x, y)``: the perimeter is walked from ``(0, 0)`` along ``y = 0``, up ``x = width``,
    back along ``y = height`` and down ``x = 0`` (units; a tie goes to the earlier wall)."""
    d = wall_distance(x, y, width, height)
    if d == y:
        along = x
    elif d == width - x:
        along = width + y
    elif d == height - y:
        along = width + height + (width - x)
    else:
        along = 2.0 * width + height + (height - y)
    k = int(along * N_STRETCHES / (2.0 * (width + height)))
    return min(max(k, 0), N_STRETCHES - 1)


def band_samples(x: float, y: float, th: float, c: float, s: float, v: float, w: float,
                 tc: float, start_q: int, end_q: int, sample_q: int, lo: float, hi: float,
                 width: float, height: float) -> tuple[int, int]:
    """Samples of the clock grid in ``(start_q, end_q]`` (quanta) at which a motion
    from ``(x, y, th)`` (``c``, ``s`` its heading's cosine and sine) at ``(v, w)``,
    stopped by contact after ``tc`` ticks, is translating inside the band ``[lo, hi]``,
    and the bit set of their stretches (:func:`band_stretch`): ``(count, stretches)``."""
    if v == 0.0 or end_q <= start_q:
        return 0, 0
    dt = (end_q - start_q) / QUANTA_PER_TICK
    n = 0
    stretches = 0
    for k in range(start_q // sample_q + 1, end_q // sample_q + 1):
        t = (k * sample_q - start_q) / QUANTA_PER_TICK
        if t < tc or tc >= dt:
            px, py, _, _, _ = pose_at(x, y, th, c, s, v, w, t)
            d = wall_distance(px, py, width, height)
            if lo <= d <= hi:
                n += 1
                stretches |= 1 << band_stretch(px, py, width, height)
    return n, stretches
