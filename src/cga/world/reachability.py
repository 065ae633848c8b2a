"""Is the light reachable? A flood fill on a fine grid (§III.B: a point robot).

``docs/model.md`` item 33 gives the reasoning below in full.

A layout is *solvable* when a path for the point robot leads from the start to
the light's success disc (the robot has reached the light within
``success_radius`` units of it, ``docs/model.md`` item 19) without touching an
obstacle.  The robot is a differential drive that can spin in place (§IV.A), so
any polyline it can follow without contact it can drive.

The fill works on the nodes ``(i h, j h)`` of a grid of step ``h`` units
(default :data:`GRID_STEP`, 2.5 units = 2 cm), ``0 <= i, j <= 300 / h``.  A node
is free when it lies in no obstacle, the obstacles taken as *closed* squares (a
point on an edge is blocked, as in the motion model, item 13); the arena's walls
are not obstacles (the robot may move along a wall).  Two free nodes that are
neighbours along x or y are joined.

Why this is sound (a "solvable" verdict is never wrong): the segment between two
free neighbours is ``h`` long and axis-parallel; it can only meet a square if the
square lies strictly between the two nodes along it, and a square is 37.5 units
wide, far more than ``h``.  So joined nodes give a contact-free polyline.  What it
can miss: a passage narrower than ``h`` may hold no grid line, so a layout whose
only way through is a gap of 2.5 units or less is called unsolvable.  The paper's
narrowest gap is 9.25 units (configuration 3, between the end obstacles and the
walls), and such a layout would be rejected, never wrongly accepted.

Walls given as segments (issue 19) are turned rectangles, which a grid segment can
clip at a corner with both its nodes outside; so a node is blocked when it lies within
``h`` of a wall (the wall's rectangle widened by ``h`` on every side, which holds the
points within ``h`` of it).  Two free nodes are then more than ``h`` from the wall
and the segment between them, ``h`` long, cannot meet it.  The verdict stays sound; a
gap narrower than the wall's widening is called closed.

The start must be a grid node (285 = 114 x 2.5) and the light's disc holds the
node (0, 0); :func:`solvable` checks both.
"""

from __future__ import annotations

import math
import heapq
from collections.abc import Sequence

import numpy as np

__all__ = ["GRID_STEP", "free_grid", "solvable", "farthest_needed", "disc_clear"]

#: Grid step of the flood fill, units (2.5 units = 2 cm; see the module docstring).
GRID_STEP = 2.5

Rect = tuple[float, float, float, float]
#: A wall as :func:`cga.world.motion.slab` gives it.
Slab = tuple[float, ...]


def free_grid(rects: Sequence[Rect], width: float, height: float, step: float = GRID_STEP,
              slabs: Sequence[Slab] = ()) -> np.ndarray:
    """``(nx, ny)`` booleans: node ``(i, j)`` at ``(i step, j step)`` lies in no closed rectangle
    and more than ``step`` from every wall (``slabs``; see the module docstring).

    Raises:
        ValueError: if ``step`` does not divide the arena's sides, or is not smaller
            than every obstacle side (the fill would no longer be sound).
    """
    nx, ny = width / step, height / step
    if not (step > 0 and nx == round(nx) and ny == round(ny)):
        raise ValueError(f"step {step:g} must divide the {width:g} x {height:g} arena")
    for x0, y0, x1, y1 in rects:
        if min(x1 - x0, y1 - y0) <= step:
            raise ValueError(f"step {step:g} must be smaller than every obstacle side")
    xs = np.arange(int(round(nx)) + 1) * step
    ys = np.arange(int(round(ny)) + 1) * step
    free = np.ones((len(xs), len(ys)), dtype=bool)
    for x0, y0, x1, y1 in rects:
        inx = (xs >= x0) & (xs <= x1)
        iny = (ys >= y0) & (ys <= y1)
        free[np.ix_(inx, iny)] = False
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    for ax, ay, ux, uy, length, half, *_ in slabs:
        along = (gx - ax) * ux + (gy - ay) * uy
        across = (gy - ay) * ux - (gx - ax) * uy
        free[(along >= -step) & (along <= length + step) & (np.abs(across) <= half + step)] = False
    return free


def disc_clear(rects: Sequence[Rect], centre: tuple[float, float], radius: float) -> bool:
    """True when no closed rectangle meets the closed disc of ``radius`` around ``centre``."""
    cx, cy = centre
    for x0, y0, x1, y1 in rects:
        dx = max(x0 - cx, 0.0, cx - x1)
        dy = max(y0 - cy, 0.0, cy - y1)
        if math.hypot(dx, dy) <= radius:
            return False
    return True


def solvable(rects: Sequence[Rect], start: tuple[float, float], light: tuple[float, float],
             radius: float, width: float = 300.0, height: float = 300.0,
             step: float = GRID_STEP, slabs: Sequence[Slab] = ()) -> bool:
    """Whether a contact-free path leads from ``start`` to within ``radius`` of ``light``.

    Args:
        rects: obstacles ``(x0, y0, x1, y1)``, units.
        start: the robot's start position, units; must be a grid node.
        light: the light's position, units.
        radius: the success radius, units.
        width, height: the arena, units.
        step: the grid step, units.
        slabs: walls as segments (:attr:`cga.world.arena.Arena.slabs`).

    Raises:
        ValueError: if the start is not a grid node, or for a bad ``step``.
    """
    return farthest_needed(rects, start, light, radius, width, height, step, slabs) is not None


def farthest_needed(rects: Sequence[Rect], start: tuple[float, float], light: tuple[float, float],
                    radius: float, width: float = 300.0, height: float = 300.0,
                    step: float = GRID_STEP, slabs: Sequence[Slab] = ()) -> float | None:
    """How far from the light a path from ``start`` to the light's disc must go, units.

    The least, over the grid's contact-free paths (arguments as :func:`solvable`),
    of the largest distance from the light along the path; ``None`` when no path
    exists.  A path that never moves away from the light needs the start's own
    distance; more than that is the detour that Equation (1) punishes on the way
    (a trap's depth, ``docs/model.md`` item 35).  The search is a bottleneck
    (minimax) Dijkstra over the grid nodes.
    """
    free = free_grid(rects, width, height, step, slabs)
    si, sj = start[0] / step, start[1] / step
    nx, ny = free.shape
    if not (si == round(si) and sj == round(sj) and 0 <= si < nx and 0 <= sj < ny):
        raise ValueError(f"the start ({start[0]:g}, {start[1]:g}) is not a node of the {step:g}-unit grid")
    xs = np.arange(nx) * step - light[0]
    ys = np.arange(ny) * step - light[1]
    far = np.hypot(xs[:, None], ys[None, :])
    i, j = int(round(si)), int(round(sj))
    if not free[i, j]:
        return None
    ok = free.tolist()  # plain lists: the search touches each node a few times
    dist = far.tolist()
    ok[i][j] = False  # a node leaves ``ok`` when it is first queued
    todo = [(dist[i][j], i, j)]
    while todo:
        worst, i, j = heapq.heappop(todo)
        if dist[i][j] <= radius:
            return worst
        for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= a < nx and 0 <= b < ny and ok[a][b]:
                ok[a][b] = False
                heapq.heappush(todo, (max(worst, dist[a][b]), a, b))
    return None
