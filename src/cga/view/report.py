"""Tables and plots of what evolved (§V Figure 3, §VI Figures 4-5, Table 1).

* :func:`trajectory_csv` and :func:`plot_trajectory`: the path of one
  evaluation over the arena, obstacles and light, arcs drawn as arcs.
* :func:`plot_fitness`: best fitness per generation of several runs, their
  average in bold (Figure 3).
* :func:`summary_markdown`: the results table, like Table 1 but from the
  simulation.

Matplotlib is used headless (the Agg backend); figures are written atomically.
"""

from __future__ import annotations

import io
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np

from cga.controllers.reactive import LIGHT_LEVELS, MOTOR_SIGNS, MOTOR_WORDS
from cga.world.evaluation import MAX_FITNESS, Evaluation, EventKind
from cga.files import atomic_write_bytes, atomic_write_text
from cga.world.arena import Arena
from cga.world.motion import heading_trig, pose_at, wheel_motion
from cga.world.robot import RobotModel

if TYPE_CHECKING:
    import matplotlib.pyplot as plt


def pyplot() -> ModuleType:
    """``matplotlib.pyplot`` on the Agg backend, imported on first use: matplotlib takes
    0.5-1 s to import, and most commands draw nothing."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot

    return matplotlib.pyplot

__all__ = ["trajectory_csv", "path_points", "draw_arena", "plot_trajectory", "render_trajectory", "plot_fitness",
           "figure_format", "figure_bytes", "count", "save_figure", "markdown_table", "csv_line", "csv_table",
           "write_tables"]

_KIND_NAMES = {EventKind.MOVE: "move", EventKind.CONTACT: "contact", EventKind.BRANCH: "branch"}


def trajectory_csv(evaluation: Evaluation) -> str:
    """The events of an evaluation as CSV (times in seconds, angles in degrees)."""
    if evaluation.events is None:
        raise ValueError("the evaluation was run without record=True")
    lines = ["t_s,event,x,y,heading_deg,left,right,from_gene,to_gene"]
    for e in evaluation.events:
        motors = (e.a, e.b, "", "") if e.kind != EventKind.BRANCH else ("", "", e.a, e.b)
        lines.append(
            f"{e.t / 100.0!r},{_KIND_NAMES[e.kind]},{e.x!r},{e.y!r},{math.degrees(e.th) % 360.0!r},"
            + ",".join(str(m) for m in motors)
        )
    return "\n".join(lines) + "\n"


def path_points(evaluation: Evaluation, arena: Arena, robot: RobotModel) -> np.ndarray:
    """Points along the path, ``(n, 2)``, arcs sampled every few degrees."""
    if evaluation.events is None:
        raise ValueError("the evaluation was run without record=True")
    speed, track, _, _ = robot.as_tuple()
    x, y, th = arena.start[0], arena.start[1], math.radians(arena.start[2])
    c, s = heading_trig(th)
    pts = [(x, y)]
    for e in evaluation.events:
        if e.kind == EventKind.BRANCH:
            continue
        v, w = wheel_motion(e.a, e.b, speed, track)
        if w != 0.0 and v != 0.0:
            span = (e.th - th) / w
            steps = max(2, int(abs(e.th - th) / math.radians(5.0)) + 1)
            for t in np.linspace(0.0, span, steps)[1:]:
                px, py, _, _, _ = pose_at(x, y, th, c, s, v, w, float(t))
                pts.append((px, py))
        pts.append((e.x, e.y))
        x, y, th = e.x, e.y, e.th
        c, s = heading_trig(th)
    return np.asarray(pts)


def draw_arena(ax: plt.Axes, arena: Arena, robot: RobotModel) -> None:
    """The arena on ``ax``: walls, obstacles, the light, the goal with the robot's success
    radius (dashed; the goal is the light unless a task sets one) and the start, in units
    (300 = 8 ft), with equal axes."""
    from matplotlib.patches import Circle, Polygon, Rectangle

    ax.add_patch(Rectangle((0, 0), arena.width, arena.height, fill=False, lw=2, color="k"))
    for x0, y0, x1, y1 in arena.rects:
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color="0.45"))
    for corners in arena.wall_corners:
        ax.add_patch(Polygon(corners, closed=True, color="0.45"))
    ax.plot(*arena.light, marker="*", ms=18, color="gold", mec="darkorange", zorder=5, label="light")
    ax.plot(arena.start[0], arena.start[1], marker="o", color="tab:green", zorder=5, label="start")
    ax.set_xlim(-8, arena.width + 8)
    ax.set_ylim(-8, arena.height + 8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (units; 300 = 8 ft)")
    ax.set_ylabel("y (units)")
    ax.add_patch(Circle(arena.goal, robot.success_radius, fill=False, ls="--", color="darkorange"))
    if arena.goal != arena.light:  # a goal apart from the light (issue 19): its own mark
        ax.plot(*arena.goal, marker="X", ms=9, color="darkorange", zorder=5, label="goal")


def figure_format(path: str | Path) -> str:
    """The figure format a file name's suffix asks for (``out.svg`` -> ``svg``).

    Raises:
        ValueError: for a suffix matplotlib does not write, naming the ones it does.
    """
    from matplotlib.backend_bases import FigureCanvasBase

    known = FigureCanvasBase.get_supported_filetypes()
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in known:
        raise ValueError(f"{Path(path).suffix or 'no suffix'!r} is not a figure format; use one of "
                         + ", ".join(f".{k}" for k in sorted(known)))
    return fmt


def figure_bytes(fig: plt.Figure, fmt: str = "png") -> bytes:
    """A figure as bytes in format ``fmt`` (PNG by default); the figure is closed."""
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=110, bbox_inches="tight")
    pyplot().close(fig)
    return buf.getvalue()


def save_figure(fig: plt.Figure, path: str | Path) -> None:
    """Write a figure as PNG, atomically, and close it."""
    atomic_write_bytes(path, figure_bytes(fig))


def plot_trajectory(evaluation: Evaluation, arena: Arena, robot: RobotModel, path: str | Path,
                    title: str = "", caption: str | None = None) -> None:
    """Write :func:`render_trajectory` to ``path`` (atomically), in the format its suffix names."""
    atomic_write_bytes(path, render_trajectory(evaluation, arena, robot, title, figure_format(path), caption))


def render_trajectory(evaluation: Evaluation, arena: Arena, robot: RobotModel, title: str = "",
                      fmt: str = "png", caption: str | None = None) -> bytes:
    """Figures 4-5 as bytes (PNG by default): the path over the arena; contacts marked, the radius drawn.
    ``caption``: the outcome under the title (:meth:`cga.scoring.trials.Trials.trial_words`;
    default :meth:`cga.world.evaluation.Evaluation.outcome`, a light task's)."""
    fig, ax = pyplot().subplots(figsize=(5.5, 5.5))
    draw_arena(ax, arena, robot)
    pts = path_points(evaluation, arena, robot)
    ax.plot(pts[:, 0], pts[:, 1], color="tab:blue", lw=1.2, label="path")
    assert evaluation.events is not None
    hits = [(e.x, e.y) for e in evaluation.events if e.kind == EventKind.CONTACT]
    if hits:
        h = np.asarray(hits)
        ax.plot(h[:, 0], h[:, 1], "x", color="tab:red", ms=5, label="bump")
    ax.plot(evaluation.x, evaluation.y, marker="s", color="tab:blue", zorder=6, label="end")
    words = evaluation.outcome() if caption is None else caption
    ax.set_title((title + "\n" if title else "") + words, fontsize=9)
    ax.legend(loc="upper left", fontsize=7, framealpha=0.9)
    return figure_bytes(fig, fmt)


def plot_fitness(curves: Sequence[np.ndarray], path: str | Path, title: str) -> None:
    """Figure 3: best fitness per generation of each run, the average in bold."""
    fig, ax = pyplot().subplots(figsize=(6.5, 4))
    for i, c in enumerate(curves):
        ax.plot(np.arange(len(c)), c, lw=0.8, alpha=0.8, label=f"run {i + 1}")
    if curves:
        n = min(len(c) for c in curves)
        ax.plot(np.arange(n), np.mean([c[:n] for c in curves], axis=0), lw=2.6, color="k", label="average")
    ax.set_xlabel("generation")
    ax.set_ylabel("best fitness (Equation 1)")
    ax.set_ylim(0, MAX_FITNESS * 1.02)
    ax.axhline(MAX_FITNESS, color="0.6", lw=0.6, ls=":")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    save_figure(fig, path)


def count(n: int, noun: str) -> str:
    """``1 generation``, ``350 generations``: a number and its noun, for headers."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """A GitHub Markdown table."""
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def csv_line(values: Iterable[object]) -> str:
    """One CSV line, newline included (values contain no commas)."""
    return ",".join(str(c) for c in values) + "\n"


def csv_table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """Plain CSV (values contain no commas)."""
    return "".join(csv_line(r) for r in [header, *rows])


def write_tables(folder: Path, stem: str, header: Sequence[str], rows: Sequence[Sequence[object]],
                 preface: str = "") -> None:
    """``stem.md`` and ``stem.csv`` side by side."""
    atomic_write_text(folder / f"{stem}.md", preface + markdown_table(header, rows))
    atomic_write_text(folder / f"{stem}.csv", csv_table(header, rows))


def plot_tracks(runs: Sequence[Evaluation], arenas: Sequence[Arena], robot: RobotModel, path: str | Path,
                title: str = "", success: Sequence[bool] | None = None) -> None:
    """The tracks of many trials over one arena (``cga robustness --plot``): green where
    the trial succeeded, red where not.  The obstacles are drawn when every trial had the
    same ones (a noisy robot); unseen layouts differ, so then only the walls are."""
    fig, ax = pyplot().subplots(figsize=(5.5, 5.5))
    same = len({(a.rects, a.segments) for a in arenas}) == 1
    first = arenas[0]
    draw_arena(ax, first if same else Arena(first.name, (), start=first.start), robot)
    for i, (run, arena) in enumerate(zip(runs, arenas)):
        pts = path_points(run, arena, robot)
        ok = run.reached if success is None else success[i]
        ax.plot(pts[:, 0], pts[:, 1], color="tab:green" if ok else "tab:red", lw=0.6, alpha=0.35)
    note = "" if same else "\n(each trial in its own layout; obstacles not drawn)"
    ax.set_title((title + "\n" if title else "") + f"{len(runs)} trials: green succeeded, red did not" + note,
                 fontsize=8)
    atomic_write_bytes(path, figure_bytes(fig, figure_format(path)))


def render_policy(table: np.ndarray, title: str = "") -> bytes:
    """A reactive policy as two maps over (S1, S3), clear and bumped, coloured by
    action (:data:`cga.controllers.reactive.MOTOR_SIGNS`): PNG bytes.

    Args:
        table: ``(20402,)`` action indices 0..8 by state ``(S1 * 101 + S3) * 2 + bumped``.
        title: the figure's title.
    """
    from matplotlib.colors import ListedColormap

    grid = np.asarray(table).reshape(LIGHT_LEVELS, LIGHT_LEVELS, 2)
    colours = ["#7f0000", "#d7301f", "#fc8d59", "#2166ac", "#f0f0f0", "#67a9cf", "#fdd49e", "#1a9850", "#006837"]
    fig, axes = pyplot().subplots(1, 2, figsize=(9.5, 4.4), constrained_layout=True)
    for bumped, ax in enumerate(axes):
        im = ax.imshow(grid[:, :, bumped], origin="lower", cmap=ListedColormap(colours), vmin=-0.5, vmax=8.5,
                       interpolation="nearest")
        ax.set_xlabel("S3 (right), %")
        ax.set_ylabel("S1 (left), %")
        ax.set_title("bumped" if bumped else "clear")
    bar = fig.colorbar(im, ax=axes, ticks=range(9), shrink=0.9)
    bar.ax.set_yticklabels([f"A {MOTOR_WORDS[a]} C {MOTOR_WORDS[c]}" for a, c in MOTOR_SIGNS])
    if title:
        fig.suptitle(title)
    return figure_bytes(fig)
