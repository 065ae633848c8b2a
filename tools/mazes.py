"""Write Lehman and Stanley's hard and medium mazes as cga layouts (issue 19).

The published walls (``shared/reference/benchmarks.md`` §1; Lehman and Stanley,
"Abandoning Objectives", 2011, as shipped by goNEAT_NS and the neat-python book code)
are placed in the 300 x 300 arena so that the maze's goal lies in the light's corner
(0, 0) (``docs/model.md`` item 87):

* **hard maze** (box 5..200 x 5..200, goal (31, 20) near its corner (5, 5)): scaled by
  300 / 195 about that corner, not turned.
* **medium maze** (box 5..295 x 5..135, goal (270, 100) near its corner (295, 135)):
  turned half a revolution and scaled by 300 / 290, so that corner becomes (0, 0); the
  arena beyond the maze's far side is one box.

Lehman's robot is a disc of radius 8; ours is a point (§III.B), so each wall is as thick
as that disc (16 maze units, scaled): a point among the thick walls moves where the
disc could among the thin ones (a flat-ended wall lies inside the disc's sweep, so no
route of Lehman's robot is closed).  The start is rounded to the flood fill's 2.5-unit
grid (:mod:`cga.world.reachability`).

Run ``python tools/mazes.py`` to rewrite ``src/cga/world/layouts/{hard,medium}-maze.toml``;
a test checks that the files are what this script writes.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

#: Lehman's robot's radius, maze units; a wall is as thick as the robot (twice the radius).
BODY_RADIUS = 8.0
#: The flood fill's grid, units (:data:`cga.world.reachability.GRID_STEP`).
GRID = 2.5

HARD = {
    "box": (5.0, 5.0, 200.0, 200.0), "start": (36.0, 184.0), "heading": 0.0, "goal": (31.0, 20.0),
    "walls": [(5, 49, 57, 53), (56, 54, 56, 157), (57, 106, 158, 162), (77, 200, 108, 164),
              (5, 80, 33, 121), (200, 146, 87, 91), (56, 55, 133, 30)],
    "turned": False,
}
MEDIUM = {
    "box": (5.0, 5.0, 295.0, 135.0), "start": (30.0, 22.0), "heading": 0.0, "goal": (270.0, 100.0),
    "walls": [(241, 135, 58, 65), (114, 5, 73, 42), (130, 91, 107, 46), (196, 5, 139, 51),
              (219, 125, 182, 63), (267, 5, 214, 63), (271, 135, 237, 88)],
    "turned": True,
}


def placement(maze: dict) -> tuple[float, Callable[[float, float], tuple[float, float]]]:
    """The scale and the map from maze units to arena units of a maze."""
    x0, y0, x1, y1 = maze["box"]
    scale = 300.0 / max(x1 - x0, y1 - y0)
    if maze["turned"]:
        return scale, lambda x, y: ((x1 - x) * scale, (y1 - y) * scale)
    return scale, lambda x, y: ((x - x0) * scale, (y - y0) * scale)


def _grid(v: float) -> float:
    return round(v / GRID) * GRID


def layout(name: str, maze: dict, description: str) -> str:
    """The layout TOML of ``maze``."""
    scale, place = placement(maze)
    sx, sy, heading = start(maze)
    gx, gy = goal(maze)
    thickness = 2.0 * BODY_RADIUS * scale
    x0, y0, x1, y1 = maze["box"]
    top = (y1 - y0) * scale
    lines = [
        f"# Written by tools/mazes.py from Lehman and Stanley's {name} (benchmarks.md §1): scale {scale:.6f},",
        f"# {'turned half a revolution, ' if maze['turned'] else ''}walls {thickness:.4f} units thick "
        f"(the robot's disc of radius 8). Start ({sx:g}, {sy:g}), heading {heading:g} deg;",
        f"# the published goal lies at ({gx:.4f}, {gy:.4f}). Do not edit by hand.",
        f'name = "{name}"',
        f'description = "{description}"',
        "obstacles = []",
        f"start = [{sx:.1f}, {sy:.1f}, {heading:.1f}]",
    ]
    if top < 300.0 - 1e-9:
        mid = (300.0 + top) / 2
        lines += ["[[walls]]  # the arena beyond the maze's far side, closed",
                  f"ends = [[0.0, {mid:.6f}], [300.0, {mid:.6f}]]", f"thickness = {300.0 - top:.6f}"]
    for wx0, wy0, wx1, wy1 in maze["walls"]:
        a = place(float(wx0), float(wy0))
        b = place(float(wx1), float(wy1))
        lines += ["[[walls]]", f"ends = [[{a[0]:.6f}, {a[1]:.6f}], [{b[0]:.6f}, {b[1]:.6f}]]",
                  f"thickness = {thickness:.6f}"]
    return "\n".join(lines) + "\n"


def start(maze: dict) -> tuple[float, float, float]:
    """The published start pose in arena units (on the flood fill's grid) and degrees."""
    _, place = placement(maze)
    sx, sy = place(*maze["start"])
    return _grid(sx), _grid(sy), (maze["heading"] + (180.0 if maze["turned"] else 0.0)) % 360.0


def goal(maze: dict) -> tuple[float, float]:
    """The published goal in arena units."""
    _, place = placement(maze)
    return place(*maze["goal"])


def main(out: Path) -> None:
    (out / "hard-maze.toml").write_text(layout("hard-maze", HARD, "Lehman and Stanley's hard maze (2011), its goal in the light's corner"), encoding="utf-8")
    (out / "medium-maze.toml").write_text(layout("medium-maze", MEDIUM, "Lehman and Stanley's medium maze (2011), its goal in the light's corner"), encoding="utf-8")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parents[1] / "src" / "cga" / "world" / "layouts")
