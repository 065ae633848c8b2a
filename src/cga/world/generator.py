"""Unseen layouts: five 1-foot obstacles "placed between the robot and the light" (§III.A).

The paper fixed its obstacles "for consistency" (§III.B); a program evolved on three
layouts may have learnt the layouts, not the task.  A :class:`LayoutGenerator` makes
as many seeded layouts as wanted, a training set and a hidden test set from disjoint
seeds (issue 11, item 2; ``docs/model.md`` item 34).

"Between", in code: take the line of sight from the start position ``s`` to the light
``l``, its length ``D`` (403 units from the paper's start), its direction ``u`` and the
normal ``n`` (``u`` turned 90 degrees counter-clockwise).  An obstacle's centre is

    ``s + t D u + d n``,  with  ``t`` uniform in [:data:`NEAR`, :data:`FAR`] and
    ``d`` uniform in [-:data:`SPREAD`, :data:`SPREAD`] units.

The paper's own layouts fit this: their centres lie at ``t`` = 0.45 to 0.47 and
``|d|`` at most 164.05 units (configuration 3's end obstacles).  A draw of five is
kept only if all of these hold, else the generator draws again from the same stream:

* every obstacle lies inside the arena;
* no obstacle covers a start position (the closed square) or meets the light's
  success disc (:func:`cga.world.reachability.disc_clear`);
* the line of sight meets an obstacle, so no layout lets the robot drive straight to
  the light (each of the paper's does not: §VI, Figure 4);
* a path leads from every start to the success disc
  (:func:`cga.world.reachability.solvable`).

Obstacles may touch or overlap; they then act as one solid (item 13), as in
configuration 2.  Centres are rounded to 1/8 unit (1 mm) before the checks: a binary
fraction, so an obstacle's corners are exact (its side is 37.5 units to the bit) and a
layout written out as TOML reads back the same.

Seeds: layout ``i`` of the training set comes from
``SeedSequence(seed, spawn_key=(0, i))`` and of the test set from
``SeedSequence(seed, spawn_key=(1, i))``: every layout has its own stream, so a
layout does not depend on how many are made, and no test layout shares a stream with
a training one.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cga.world.arena import ARENA_SIZE, LIGHT, START, Layout, Obstacle
from cga.world.reachability import disc_clear, solvable

__all__ = [
    "NEAR",
    "FAR",
    "SPREAD",
    "OBSTACLES",
    "MAX_DRAWS",
    "SPLITS",
    "LayoutGenerator",
    "placement",
    "blocks_line",
    "rejection",
    "draw_centres",
    "generate_layout",
]

#: Nearest and farthest fraction of the way from the start to the light at which an
#: obstacle's centre may stand: 0.2 of 403 units is 81 units (about 2 ft), which
#: leaves room at the start and keeps the obstacles out of the light's corner.
NEAR, FAR = 0.2, 0.8
#: Largest distance of a centre from the line of sight, units: just more than the
#: paper's widest (164.05, configuration 3).
SPREAD = 165.0
#: Obstacles per layout (§III.A).
OBSTACLES = 5
#: Draws of five obstacles tried for one layout before the generator gives up.
MAX_DRAWS = 10_000
#: The two sets a generator makes, and the first element of their spawn keys.
SPLITS = {"train": 0, "test": 1}

#: Centres are whole multiples of 1 / _GRAIN units.
_GRAIN = 8.0

Rect = tuple[float, float, float, float]


def placement(centre: tuple[float, float], start: tuple[float, float] = START[:2],
              light: tuple[float, float] = LIGHT) -> tuple[float, float]:
    """``(t, d)`` of a centre: the fraction of the way along the line of sight from
    ``start`` to ``light``, and the signed distance from that line, units (positive
    to the left of the direction of sight)."""
    dx, dy = light[0] - start[0], light[1] - start[1]
    length = math.hypot(dx, dy)
    ux, uy = dx / length, dy / length
    px, py = centre[0] - start[0], centre[1] - start[1]
    return (px * ux + py * uy) / length, px * -uy + py * ux


def blocks_line(rect: Rect, p: tuple[float, float], q: tuple[float, float]) -> bool:
    """Whether the closed square ``rect`` meets the segment from ``p`` to ``q`` (clipping)."""
    lo, hi = 0.0, 1.0
    for a, b, r0, r1 in ((p[0], q[0] - p[0], rect[0], rect[2]), (p[1], q[1] - p[1], rect[1], rect[3])):
        if b == 0.0:
            if not r0 <= a <= r1:
                return False
            continue
        t0, t1 = sorted(((r0 - a) / b, (r1 - a) / b))
        lo, hi = max(lo, t0), min(hi, t1)
    return lo <= hi


def rejection(rects: Sequence[Rect], starts: Sequence[tuple[float, float, float]] = (START,),
              light: tuple[float, float] = LIGHT, radius: float = 20.0) -> str | None:
    """Why a draw of obstacles is not a layout, or None when it is one.

    The checks of the module docstring, cheapest first: ``"outside"`` (an obstacle
    leaves the arena), ``"start"`` (one covers a start position), ``"disc"`` (one
    meets the success disc), ``"sight"`` (the line of sight from the first start is
    open), ``"unsolvable"`` (no path from some start to the disc).
    """
    if not all(0.0 <= x0 and 0.0 <= y0 and x1 <= ARENA_SIZE and y1 <= ARENA_SIZE for x0, y0, x1, y1 in rects):
        return "outside"
    for sx, sy, _ in starts:
        if any(x0 <= sx <= x1 and y0 <= sy <= y1 for x0, y0, x1, y1 in rects):
            return "start"
    if not disc_clear(rects, light, radius):
        return "disc"
    if not any(blocks_line(r, (starts[0][0], starts[0][1]), light) for r in rects):
        return "sight"
    if not all(solvable(rects, (sx, sy), light, radius) for sx, sy, _ in starts):
        return "unsolvable"
    return None


def draw_centres(rng: np.random.Generator,
                 starts: Sequence[tuple[float, float, float]] = (START,)) -> list[tuple[float, float]]:
    """One draw of :data:`OBSTACLES` centres "between" the first start and the light,
    rounded to 1/8 unit (not yet checked: see :func:`rejection`)."""
    sx, sy = starts[0][0], starts[0][1]
    dx, dy = LIGHT[0] - sx, LIGHT[1] - sy
    length = math.hypot(dx, dy)
    t = rng.uniform(NEAR, FAR, OBSTACLES)
    d = rng.uniform(-SPREAD, SPREAD, OBSTACLES)
    cx = np.round((sx + t * dx - d * dy / length) * _GRAIN) / _GRAIN
    cy = np.round((sy + t * dy + d * dx / length) * _GRAIN) / _GRAIN
    return [(float(x), float(y)) for x, y in zip(cx, cy)]


def generate_layout(seed: np.random.SeedSequence, name: str,
                    starts: Sequence[tuple[float, float, float]] = (START,),
                    radius: float = 20.0) -> Layout:
    """One layout of :data:`OBSTACLES` 1-foot obstacles drawn from ``seed``'s stream:
    the first draw of :func:`draw_centres` that :func:`rejection` accepts.

    Args:
        seed: the layout's own seed sequence.
        name: the layout's name.
        starts: start poses ``(x, y, heading_deg)``; the first sets the line of sight.
        radius: the success radius around the light, units.

    Raises:
        ValueError: if :data:`MAX_DRAWS` draws give no acceptable layout.
    """
    rng = np.random.default_rng(seed)
    for _ in range(MAX_DRAWS):
        obstacles = tuple(Obstacle(c) for c in draw_centres(rng, starts))
        if rejection([o.rect for o in obstacles], starts, LIGHT, radius) is None:
            return Layout(name, obstacles, "five 1-foot obstacles between the start and the light, generated")
    raise ValueError(f"no acceptable layout in {MAX_DRAWS} draws for these start poses and success radius")


@functools.lru_cache(maxsize=4096)
def _cached_layout(seed: int, spawn_key: tuple[int, int], name: str,
                   starts: tuple[tuple[float, float, float], ...], radius: float) -> Layout:
    """:func:`generate_layout` of layout ``spawn_key`` of generator ``seed``, kept per process
    (a layout is immutable; 4096 of them are a few MB)."""
    return generate_layout(np.random.SeedSequence(seed, spawn_key=spawn_key), name, starts, radius)


@dataclass(frozen=True, slots=True)
class LayoutGenerator:
    """Seeded layouts for training and a hidden test set (§III.A; issue 11, item 2).

    Attributes:
        seed: the generator's own seed: a task's layouts are part of the task, the
            same for every run and every method that the task compares.
        count: training layouts, all of which every evaluation runs (K).
        test_count: hidden test layouts a result is judged on, at least 1 (a
            generator task is judged on them: ``evolve --task``, a study's test
            success, ``cga robustness``).
    """

    seed: int = 0
    count: int = 1
    test_count: int = 200

    def __post_init__(self) -> None:
        if not 0 <= self.seed < 2**128:
            raise ValueError("seed must be a whole number from 0 to 2**128 - 1")
        if not 1 <= self.count <= 10_000:
            raise ValueError("count must be between 1 and 10,000 training layouts")
        if not 1 <= self.test_count <= 100_000:
            raise ValueError("test_count must be between 1 and 100,000 test layouts (a result is judged on them)")

    def spawn_key(self, split: str, index: int) -> tuple[int, int]:
        """The spawn key of layout ``index`` of ``split`` (``"train"`` or ``"test"``)."""
        return (SPLITS[split], index)

    def layout(self, split: str, index: int, starts: Sequence[tuple[float, float, float]] = (START,),
               radius: float = 20.0) -> Layout:
        """Layout ``index`` (0-based) of ``split``, named ``generated-train-3`` and so on.

        Each process keeps the layouts it made (:func:`_cached_layout`): a layout is a
        pure function of these arguments, and judging a result on the 200 test layouts
        made them again in every run.
        """
        return _cached_layout(self.seed, self.spawn_key(split, index), f"generated-{split}-{index}",
                              tuple((p[0], p[1], p[2]) for p in starts), radius)

    def training(self, starts: Sequence[tuple[float, float, float]] = (START,),
                 radius: float = 20.0) -> tuple[Layout, ...]:
        """The :attr:`count` training layouts."""
        return tuple(self.layout("train", i, starts, radius) for i in range(self.count))

    def test(self, starts: Sequence[tuple[float, float, float]] = (START,),
             radius: float = 20.0) -> tuple[Layout, ...]:
        """The :attr:`test_count` hidden test layouts."""
        return tuple(self.layout("test", i, starts, radius) for i in range(self.test_count))
