"""MAP-Elites on the machine-code chromosome with pyribs (issue 24; Mouret and Clune 2015).

The `ribs` package's archive and scheduler, with an emitter of cga's own:

* archive: :class:`ribs.archives.GridArchive` over the final position of an
  evaluation (:func:`cga.methods.novelty_search.behaviour`, arena units), ``cells``
  x ``cells`` cells over ``[0, extent]`` on both axes (default 30 x 30 over the
  300-unit arena: 10-unit cells, about the robot's size); a cell keeps the program
  of highest fitness (Equation (1), §IV.B) that ended in it.
  The solution is the ``(7, 7)`` int16 chromosome itself.
* emitter (:class:`cga.methods.mutation_emitter.PaperMutation`, ribs's ask/tell emitter interface): its first
  ask draws random programs exactly as the GA's generation 0 (with the same run
  seed, the very same programs and keys); after that, each program of a batch is
  an elite drawn uniformly from the archive (in ribs's storage order), mutated with
  the paper's operator and rates (:func:`cga.methods.ga.mutate`: bit flips 1/300,
  instruction replacement 1/5000).
  No crossover: MAP-Elites' variation is one parent's.
* coverage (the share of cells filled) and QD score (the sum of the elites'
  fitness, offset 0: Equation (1) is never negative) are ribs's
  (``archive.stats``); :meth:`MapElites.summary` reports them and
  :meth:`MapElites.files` writes the archive (``archive.csv``) and its heatmap over
  the arena (``archive.png``, :func:`draw_archive`).
* final controller: the best-fitness program ever evaluated (the archive's best
  elite), with the key of that evaluation; the step's record reports it, so
  ``best`` never decreases.
* randomness: every draw of a step (the elites picked, the mutations, the keys)
  comes from the step's generator (:func:`cga.methods.ga.generation_rng`); the archive gets
  a seed of its own from the run's seed sequence, so ribs never reads NumPy's
  global state.

Resume: :class:`cga.methods.replayed.ReplayedSearch` (the archive is built again
and the recorded steps replayed, nothing evaluated).  Budget: ``batch``
programs a step, the last step cut to what is left (and still told to the archive).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from cga.errors import InputError
from cga.files import atomic_write_bytes
from cga.methods.ga import GAConfig, GenerationRecord, Scores
from cga.methods.method import PAPER_BUDGET, check_budget
from cga.methods.novelty_search import behaviour
from cga.methods.replayed import ReplayedSearch
from cga.view.report import draw_arena, figure_bytes
from cga.scoring.trials import Trials
from cga.world.arena import ARENA_SIZE, layout_slug

if TYPE_CHECKING:
    import matplotlib.pyplot as plt


__all__ = ["MapElitesConfig", "MapElites", "archive_grid", "read_archive", "draw_archive", "archive_figure",
           "report_archives"]

_PAPER = GAConfig()


@dataclass(frozen=True, slots=True)
class MapElitesConfig:
    """Settings of MAP-Elites.

    Attributes:
        batch: programs a step (default 64, the GA's population, so a step costs a generation).
        cells: cells along each axis of the archive (default 30).
        extent: the archive covers ``[0, extent]`` on x and y, arena units (default 300, the arena).
        bit_flip_rate: probability that each of the 392 bits flips (default 1/300, §IV.B).
        replace_rate: probability that each instruction is replaced from the pool (default 1/5000, §IV.B).
        budget: evaluations of the run (default 22,464 = 64 x 351, the paper's).
    """

    batch: int = _PAPER.population
    cells: int = 30
    extent: float = ARENA_SIZE
    bit_flip_rate: float = _PAPER.bit_flip_rate
    replace_rate: float = _PAPER.replace_rate
    budget: int = PAPER_BUDGET

    def __post_init__(self) -> None:
        if not 1 <= self.batch <= 1_000_000:
            raise ValueError("batch must be between 1 and 1,000,000")
        if not 1 <= self.cells <= 1000:
            raise ValueError("cells must be between 1 and 1,000")
        if not 0.0 < self.extent < 1e6:
            raise ValueError("extent must be a positive length")
        GAConfig(bit_flip_rate=self.bit_flip_rate, replace_rate=self.replace_rate)   # the GA's checks of the rates
        check_budget(self.budget)


class MapElites(ReplayedSearch[MapElitesConfig]):
    """MAP-Elites over the final position, behind the method interface.

    Attributes:
        archive: the ribs :class:`~ribs.archives.GridArchive`.

    Args:
        config: the settings.
        seed: the run's seed sequence.
    """

    def _start(self) -> None:
        from ribs.archives import GridArchive
        from ribs.schedulers import Scheduler

        from cga.methods.mutation_emitter import PaperMutation

        cfg = self.config
        archive_seed = int(np.random.SeedSequence(self.seed.entropy, spawn_key=(*self.seed.spawn_key, 2**32 - 1))
                           .generate_state(1)[0])
        self.archive = GridArchive(solution_dim=self.shape, dims=(cfg.cells, cfg.cells),
                                   ranges=[(0.0, cfg.extent), (0.0, cfg.extent)], qd_score_offset=0.0,
                                   seed=archive_seed, solution_dtype=np.int16, objective_dtype=np.float64,
                                   measures_dtype=np.float64)
        self.emitter = PaperMutation(self.archive, cfg.batch, cfg.bit_flip_rate, cfg.replace_rate)
        self.scheduler = Scheduler(self.archive, [self.emitter])
        self._measures = np.empty((0, 2))

    def _size(self) -> int:
        # The last step is cut to what the budget has left and told to the archive all the same.
        return min(self.config.batch, self.budget - self.evaluations)

    def _propose(self, rng: np.random.Generator, n: int) -> np.ndarray:
        self.emitter.batch_size = n
        self.emitter.rng = rng
        try:
            solutions = self.scheduler.ask()
        finally:
            self.emitter.rng = None
        return np.asarray(solutions, dtype=np.int16)

    def tell(self, scores: Scores) -> GenerationRecord:
        """Take the scores; keep the best so far; add the batch to the archive."""
        self._measures = behaviour(scores)
        return super().tell(scores)

    def _learn(self, batch: np.ndarray, fitness: np.ndarray) -> None:
        self.scheduler.tell(fitness, self._measures)

    def summary(self) -> dict[str, float | int]:
        """Ribs's archive statistics: ``coverage`` (share of cells filled), ``qd_score``
        (sum of the elites' fitness), ``elites`` (cells filled), ``cells``; and ``extent``."""
        stats = self.archive.stats
        return {"coverage": float(stats.coverage), "qd_score": float(stats.qd_score),
                "elites": int(stats.num_elites), "cells": int(self.archive.cells), "extent": self.config.extent}

    def elites(self) -> dict[str, np.ndarray]:
        """The archive's elites in cell order: ``cell`` ``(m, 2)`` (x, y indices),
        ``fitness`` ``(m,)``, ``position`` ``(m, 2)``, ``program`` ``(m, 7, 7)`` int16."""
        data = self.archive.data()
        order = np.argsort(data["index"], kind="stable")
        cell = np.asarray(self.archive.int_to_grid_index(data["index"][order])).reshape(-1, 2)
        return {"cell": cell.astype(np.int64), "fitness": np.asarray(data["objective"][order], dtype=np.float64),
                "position": np.asarray(data["measures"][order], dtype=np.float64),
                "program": np.asarray(data["solution"][order], dtype=np.int16)}

    def files(self, trials: Trials, title: str = "") -> dict[str, bytes]:
        """``archive.csv`` (one elite a line) and ``archive.png`` (its heatmap over trial 0's arena)."""
        elites = self.elites()
        lines = ["cell_x,cell_y,fitness,x,y,program"]
        for (cx, cy), f, (x, y), p in zip(elites["cell"], elites["fitness"], elites["position"], elites["program"]):
            lines.append(f"{cx},{cy},{float(f)!r},{float(x)!r},{float(y)!r},{' '.join(str(int(v)) for v in p.ravel())}")
        grid = archive_grid(elites["cell"], elites["fitness"], self.config.cells)
        fig = archive_figure(grid, self.config.extent, trials, title, self.summary())
        return {"archive.csv": ("\n".join(lines) + "\n").encode(), "archive.png": figure_bytes(fig)}


def archive_grid(cell: np.ndarray, fitness: np.ndarray, cells: int) -> np.ndarray:
    """Elites' fitness as a ``(cells, cells)`` grid, ``[y, x]``, NaN where a cell is empty."""
    grid = np.full((cells, cells), np.nan)
    cell = np.asarray(cell, dtype=np.int64).reshape(-1, 2)
    grid[cell[:, 1], cell[:, 0]] = fitness
    return grid


def read_archive(folder: Path) -> np.ndarray:
    """The archive grid (:func:`archive_grid`) of a finished MAP-Elites run folder, from its
    ``archive.csv`` and the cell count in its ``run.json`` (for the study's report).

    Raises:
        InputError: naming the file and the line or key, for a file that is not one.
    """
    run_json, table = folder / "run.json", folder / "archive.csv"
    try:
        cells = int(round(float(json.loads(run_json.read_text())["archive"]["cells"]) ** 0.5))
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(str(run_json), "key 'archive.cells'", f"not a MAP-Elites run's record ({exc})") from None
    cell, fitness = [], []
    try:
        lines = table.read_text().splitlines()
    except OSError as exc:
        raise InputError(str(table), "the file", str(exc)) from None
    for number, line in enumerate(lines[1:], start=2):
        fields = line.split(",")
        try:
            cx, cy, f = int(fields[0]), int(fields[1]), float(fields[2])
        except (ValueError, IndexError):
            raise InputError(str(table), f"line {number}", "expected cell_x,cell_y,fitness,...") from None
        if not (0 <= cx < cells and 0 <= cy < cells):
            raise InputError(str(table), f"line {number}", f"cell ({cx}, {cy}) outside the {cells} x {cells} grid")
        cell.append((cx, cy))
        fitness.append(f)
    return archive_grid(np.array(cell, dtype=np.int64).reshape(-1, 2), np.array(fitness), cells)


def draw_archive(ax: plt.Axes, grid: np.ndarray, extent: float, vmax: float | None = None) -> Any:
    """Draw an archive's grid (:func:`archive_grid`) on ``ax`` over ``[0, extent]^2``
    (arena units, y up); empty cells are left blank.  Returns the image (for a colour bar)."""
    return ax.imshow(np.ma.masked_invalid(grid), origin="lower", extent=(0.0, extent, 0.0, extent),
                     cmap="viridis", vmin=0.0, vmax=vmax, interpolation="nearest", zorder=1, alpha=0.9)


def archive_figure(grid: np.ndarray, extent: float, trials: Trials, title: str = "",
                   summary: Mapping[str, float | int] | None = None,
                   more: Sequence[tuple[str, np.ndarray]] = ()) -> plt.Figure:
    """A figure of archives over trial 0's arena: ``grid`` and any ``more`` ``(title, grid)``
    side by side, one colour scale (the report draws several runs with ``more``)."""
    import matplotlib.pyplot as plt

    panels = [(title, grid), *more]
    vmax = max([float(np.nanmax(g)) for _, g in panels if np.isfinite(g).any()] or [1.0])
    fig, axes = plt.subplots(1, len(panels), figsize=(5.0 * len(panels), 5.0), squeeze=False)
    image: Any = None
    for ax, (name, g) in zip(axes[0], panels):
        draw_arena(ax, trials.arenas[0], trials.robot)
        image = draw_archive(ax, g, extent, vmax)
        filled = int(np.isfinite(g).sum())
        ax.set_title((name + "\n" if name else "") + f"{filled} of {g.size} cells filled", fontsize=9)
    if summary is not None:
        fig.suptitle(f"coverage {summary['coverage']:.3f}, QD score {summary['qd_score']:.0f}", fontsize=9)
    fig.colorbar(image, ax=axes[0].tolist(), shrink=0.8, label="fitness of the cell's elite (Equation (1))")
    return fig


def report_archives(out: Path, runs: Sequence[tuple[str, Trials, Path]]) -> list[str]:
    """The archives of a study's MAP-Elites runs, for its report: per task, one figure
    (``archives_<task>.png`` in ``out``) of the best fitness each cell reached in any run
    and the share of runs that filled it.  ``runs``: ``(task, its trials, run folder)``
    of every MAP-Elites run.  Returns the report's Markdown lines (none without runs).
    """
    import matplotlib.pyplot as plt

    lines: list[str] = []
    for task in dict.fromkeys(name for name, _, _ in runs):
        mine = [(trials, folder) for name, trials, folder in runs if name == task]
        grids = np.array([read_archive(folder) for _, folder in mine])
        trials = mine[0][0]
        record = json.loads((mine[0][1] / "run.json").read_text())
        extent = float(MapElitesConfig().extent if "extent" not in record.get("archive", {})
                       else record["archive"]["extent"])
        filled = np.isfinite(grids)
        best = np.where(filled.any(axis=0), np.nanmax(np.where(filled, grids, -np.inf), axis=0), np.nan)
        fig, axes = plt.subplots(1, 2, figsize=(10.5, 5.0))
        for ax, grid, label, vmax in ((axes[0], best, "best fitness of the cell in any run", None),
                                      (axes[1], filled.mean(axis=0), "share of runs that filled the cell", 1.0)):
            draw_arena(ax, trials.arenas[0], trials.robot)
            image = draw_archive(ax, np.where(filled.any(axis=0), grid, np.nan), extent, vmax)
            fig.colorbar(image, ax=ax, shrink=0.8, label=label)
        coverage = filled.mean(axis=(1, 2))
        fig.suptitle(f"{task}: MAP-Elites archives of {len(mine)} runs; coverage median {np.median(coverage):.3f}",
                     fontsize=9)
        name = f"archives_{layout_slug(task)}.png"
        atomic_write_bytes(out / name, figure_bytes(fig))
        lines += [f"![MAP-Elites archives on {task}]({name})", ""]
    return (["## MAP-Elites archives", "", "Coverage and QD score of each run (ribs's): key `archive` "
             "of its `run.json`.", "", *lines] if lines else [])
