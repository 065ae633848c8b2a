"""The arena: walls, obstacles, start pose and light (§III.A, §III.B).

=================  ==========================================================
what               value (paper section)
=================  ==========================================================
size               300 x 300 units = 8 x 8 ft (§III.A, §III.B)
light              the corner (0, 0), luminosity 100 % (§III.A, §IV.B)
start              (285, 285), heading 225 deg: facing the light (§III.B)
obstacles          five 1 x 1 ft squares = 37.5 units (§III.A); layouts are data
robot              a point (§III.B)
=================  ==========================================================

Layouts are TOML files: the three configurations and the trap ship in ``cga/world/layouts``
and a user can pass their own::

    name = "my layout"
    description = "optional words"
    [[obstacles]]
    center = [150.0, 150.0]   # units
    size = 37.5               # side of the square, units (default 1 ft)
    [[walls]]                 # walls as segments (issue 19; the paper has none;
                              # a layout of walls only says obstacles = [] before them)
    ends = [[40.0, 60.0], [120.0, 20.0]]   # units
    thickness = 5.0           # units (default WALL_THICKNESS)
    start = [285.0, 285.0, 225.0]   # optional: the start pose (x, y, heading_deg) a task
                                    # without starts of its own uses (default: the paper's)

Unknown keys are rejected; obstacles must lie inside the arena, walls must end
inside it (their thickness may reach past its edge), and neither may cover the start
or the light.  A wall is a rectangle turned along its segment
(:func:`cga.world.motion.slab`): the robot meets it as it meets a box, and the light
sensors see through it as through a box (``docs/model.md`` item 86).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from cga.config import build, load_toml, parse_toml
from cga.errors import InputError
from cga.world.motion import slab
from cga.world.scene import PAPER_SCENE, Scene

__all__ = [
    "ARENA_SIZE",
    "START",
    "PAPER_LAYOUTS",
    "builtin_layout_text",
    "layout_slug",
    "LIGHT",
    "OBSTACLE_SIZE",
    "Obstacle",
    "Wall",
    "WALL_THICKNESS",
    "Layout",
    "Arena",
    "BUILTIN_LAYOUTS",
    "builtin_layout",
    "load_layout",
    "layout_from_text",
]

#: Side of the square arena, units (§III.B).
ARENA_SIZE = 300.0
#: Start pose (x, y, heading in degrees) of every individual (§III.B).
START = (285.0, 285.0, 225.0)
#: Position of the light source (§IV.B).
LIGHT = (0.0, 0.0)
#: Side of one obstacle: 1 ft of the 8 ft arena, units (§III.A).
OBSTACLE_SIZE = 37.5
#: Names of the layouts that ship with the package: the paper's three configurations
#: and the trap (issue 11, ``docs/model.md`` item 35).
BUILTIN_LAYOUTS = ("config1", "config2", "config3", "trap", "hard-maze", "medium-maze")
#: A wall's thickness when its file gives none, units (5 units = 1.6 in, a LEGO wall).
WALL_THICKNESS = 5.0


@dataclass(frozen=True, slots=True)
class Obstacle:
    """A square obstacle given by its centre and side, units."""

    center: tuple[float, float]
    size: float = OBSTACLE_SIZE

    def __post_init__(self) -> None:
        if not self.size > 0:
            raise ValueError("obstacle size must be positive")

    @property
    def rect(self) -> tuple[float, float, float, float]:
        """``(x0, y0, x1, y1)``, the lower-left and upper-right corners."""
        h = self.size / 2.0
        return (self.center[0] - h, self.center[1] - h, self.center[0] + h, self.center[1] + h)


@dataclass(frozen=True, slots=True)
class Wall:
    """A wall given as a segment between its two ``ends`` and a ``thickness``, units."""

    ends: tuple[tuple[float, float], tuple[float, float]]
    thickness: float = WALL_THICKNESS

    def __post_init__(self) -> None:
        if self.ends[0] == self.ends[1]:
            raise ValueError("ends must be two different points (a wall needs a length)")
        if not self.thickness > 0:
            raise ValueError("thickness must be positive")

    @property
    def segment(self) -> tuple[float, float, float, float, float]:
        """``(x0, y0, x1, y1, thickness)``, as :class:`Arena` keeps it."""
        (x0, y0), (x1, y1) = self.ends
        return (x0, y0, x1, y1, self.thickness)


@dataclass(frozen=True, slots=True)
class Layout:
    """A layout file's content."""

    name: str
    obstacles: tuple[Obstacle, ...]
    description: str = ""
    walls: tuple[Wall, ...] = ()
    #: The start pose ``(x, y, heading_deg)`` of a run in this layout when its task
    #: names none (a maze's published start; the paper's otherwise, §III.B).
    start: tuple[float, float, float] = START


@dataclass(frozen=True, slots=True)
class Arena:
    """The world the robot moves in.

    Attributes:
        name: shown in reports.
        rects: the obstacles as ``(x0, y0, x1, y1)`` tuples, units.
        width: units along x.
        height: units along y.
        start: start pose ``(x, y, heading_deg)``.
        segments: the walls as ``(x0, y0, x1, y1, thickness)`` tuples, units (none in
            the paper's layouts).
        scene: the trial's goal, light corner, light-out time and hold (issue 19,
            :mod:`cga.world.scene`; default: the paper's).
    """

    name: str
    rects: tuple[tuple[float, float, float, float], ...]
    width: float = ARENA_SIZE
    height: float = ARENA_SIZE
    start: tuple[float, float, float] = START
    segments: tuple[tuple[float, float, float, float, float], ...] = ()
    scene: Scene = PAPER_SCENE

    def __post_init__(self) -> None:
        points = ((self.start[0], self.start[1], "start"), (*self.light, "light"))
        for i, (x0, y0, x1, y1) in enumerate(self.rects):
            if not (0 <= x0 < x1 <= self.width and 0 <= y0 < y1 <= self.height):
                raise ValueError(f"obstacle {i} {self.rects[i]} does not lie inside the {self.width:g} x {self.height:g} arena")
            for px, py, what in points:
                if x0 < px < x1 and y0 < py < y1:
                    raise ValueError(f"obstacle {i} covers the {what} at ({px:g}, {py:g})")
        for i, row in enumerate(self.slabs):
            x0, y0, x1, y1, _ = self.segments[i]
            if not (0 <= min(x0, x1) and max(x0, x1) <= self.width and 0 <= min(y0, y1) and max(y0, y1) <= self.height):
                raise ValueError(f"wall {i} {self.segments[i]} does not end inside the {self.width:g} x {self.height:g} arena")
            for px, py, what in points:
                along = (px - row[0]) * row[2] + (py - row[1]) * row[3]
                across = (py - row[1]) * row[2] - (px - row[0]) * row[3]
                if 0 < along < row[4] and abs(across) < row[5]:
                    raise ValueError(f"wall {i} covers the {what} at ({px:g}, {py:g})")
        if not all(math.isfinite(v) for v in self.start):
            raise ValueError("the start pose must be finite")

    @property
    def slabs(self) -> tuple[tuple[float, ...], ...]:
        """The walls as the motion functions take them (:func:`cga.world.motion.slab`)."""
        return tuple(slab(*segment) for segment in self.segments)

    @property
    def wall_corners(self) -> tuple[tuple[tuple[float, float], ...], ...]:
        """Each wall's four corners in order around it, units: what a picture draws."""
        out = []
        for ax, ay, ux, uy, length, half, *_ in self.slabs:
            nx, ny = -uy * half, ux * half
            bx, by = ax + ux * length, ay + uy * length
            out.append(((ax + nx, ay + ny), (bx + nx, by + ny), (bx - nx, by - ny), (ax - nx, ay - ny)))
        return tuple(out)

    @classmethod
    def from_layout(cls, layout: Layout) -> Arena:
        """Build the arena of a layout."""
        return cls(layout.name, tuple(o.rect for o in layout.obstacles), start=layout.start,
                   segments=tuple(w.segment for w in layout.walls))

    @property
    def light(self) -> tuple[float, float]:
        """The light's position, units: the scene's corner (the paper's (0, 0) by default)."""
        lx, ly = self.scene.light
        return (self.width if lx > 0.0 else 0.0, self.height if ly > 0.0 else 0.0)

    @property
    def goal(self) -> tuple[float, float]:
        """The point that fitness and success measure to, units (the light's place by default)."""
        return self.scene.goal


def builtin_layout(name: str | int | Path) -> str | None:
    """The built-in layout a name means (``"2"`` or ``"config2"`` -> ``"config2"``,
    ``"trap"``), or None."""
    text = str(name)
    text = {"1": "config1", "2": "config2", "3": "config3"}.get(text, text)
    return text if text in BUILTIN_LAYOUTS else None


def layout_slug(layout: str) -> str:
    """Folder name of a layout: ``config1`` for ``"1"``, the file stem otherwise."""
    return builtin_layout(layout) or Path(layout).stem


#: The paper's three layouts (§IV.D, Figure 2): fixed, so results folders do not copy them.
PAPER_LAYOUTS = ("config1", "config2", "config3")


def builtin_layout_text(name: str) -> str:
    """The TOML text of built-in layout ``name`` (a name :func:`builtin_layout` gives)."""
    return (resources.files("cga.world") / "layouts" / f"{name}.toml").read_text(encoding="utf-8")


def load_layout(name_or_path: str | int | Path) -> Arena:
    """An arena from a built-in layout (``1``, ``"config2"``) or a TOML file.

    Raises:
        InputError: for a missing or bad file, naming the key that is wrong.
    """
    text = str(name_or_path)
    builtin = builtin_layout(text)
    if builtin is not None:
        ref = resources.files("cga.world") / "layouts" / f"{builtin}.toml"
        with resources.as_file(ref) as p:
            data = load_toml(p)
        source = f"{builtin}.toml"
    else:
        path = Path(text)
        if not path.is_file():
            raise InputError(text or "''", "", "no such layout file (built-in layouts: 1, 2, 3, trap)")
        data = load_toml(path)
        source = text
    return _arena(data, source)


def layout_from_text(text: str, source: str) -> Arena:
    """An arena from a layout file's TOML ``text`` (as a results folder records it);
    ``source`` names it in errors."""
    return _arena(parse_toml(text, source), source)


def _arena(data: dict[str, Any], source: str) -> Arena:
    layout = build(Layout, data, source)
    try:
        return Arena.from_layout(layout)
    except ValueError as exc:
        message = str(exc)
        key = "walls" if message.startswith("wall") else "obstacles" if message.startswith("obstacle") else "start"
        raise InputError(source, f"key {key!r}", message) from None
