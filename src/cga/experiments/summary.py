"""The tables and plots of an experiment folder (Table 1, Figure 3, §V): ``summary.md``,
``configurations.md`` and their CSVs, ``fitness_*.png``, the layout replays and the
front page, written last (it marks the folder finished, :mod:`cga.experiments.folder`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from cga.experiments.baseline import BaselineResult
from cga.machine.programfile import load_program
from cga.experiments.replays import write_layout_replay
from cga.view.report import count, plot_fitness, write_tables
from cga.experiments.run import ROBUSTNESS_TRIALS, RunResult, layout_slug, robustness_cells
from cga.experiments.settings import ExperimentConfig
from cga.view.frontpage import write_front_page
from cga.world.arena import Arena, load_layout

__all__ = ["LAYOUT_COLUMNS", "by_layout", "layout_row", "write_summary"]

def _fmt(v: float | None, digits: int = 1) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


#: The per-layout aggregates of ``configurations.md`` (and of a sweep's table).
LAYOUT_COLUMNS = ("CGA final best (mean)", "CGA final best (min)", "runs reached",
                  "generation-0 best (mean)", "generation-0 best (max)")


def by_layout(runs: Sequence[RunResult]) -> dict[str, list[RunResult]]:
    """Runs grouped by layout, in first-seen order."""
    groups: dict[str, list[RunResult]] = {}
    for r in runs:
        groups.setdefault(r.layout, []).append(r)
    return groups


def layout_row(runs: Sequence[RunResult], baseline: BaselineResult | None) -> list[str]:
    """:data:`LAYOUT_COLUMNS` for the runs of one layout, then its random baseline's
    best and how many random programs reached the light."""
    return [
        f"{np.mean([r.fitness for r in runs]):.1f}", f"{min(r.fitness for r in runs):.1f}",
        f"{sum(r.reached for r in runs)}/{len(runs)}", f"{np.mean([r.gen0_best for r in runs]):.1f}",
        f"{max(r.gen0_best for r in runs):.1f}",
        f"{baseline.best:.1f}" if baseline else "-", f"{baseline.reached}" if baseline else "-",
    ]



def _robustness(run: RunResult, config: ExperimentConfig, arenas: dict[str, Arena] | None,
                done: dict[str, tuple[str, str]]) -> tuple[str, str]:
    """:func:`robustness_cells` of a run: its worker's, else computed from its folder."""
    if run.folder in done:
        return done[run.folder]
    own = (arenas or {}).get(run.layout) or load_layout(run.layout)
    return robustness_cells(load_program(Path(run.folder) / "best.json"), own, config)


def write_summary(out: Path, config: ExperimentConfig, runs: Sequence[RunResult],
                  baselines: Sequence[BaselineResult], arenas: dict[str, Arena] | None = None,
                  robustness: dict[str, tuple[str, str]] | None = None) -> None:
    """The Figure 3 plots, the per-run table and the per-configuration table
    (``arenas``: the layouts by name, as the folder records them; ``robustness``: the
    robustness cells the runs' workers computed, by run folder)."""
    groups = by_layout(runs)
    for layout, rs in groups.items():
        name = ((arenas or {}).get(layout) or load_layout(layout)).name
        plot_fitness([np.asarray(r.best_curve) for r in rs], out / f"fitness_{layout_slug(layout)}.png",
                     f"{name}: best fitness of {count(len(rs), 'run')}, population {config.ga.population}, "
                     f"seed {config.seed}")
    header = ["configuration", "test", "fitness", "final x", "final y", "min distance",
              "reached light", "time to light (s)", "generation-0 best",
              f"noisy success ({ROBUSTNESS_TRIALS})", f"unseen success ({ROBUSTNESS_TRIALS})"]
    rows = [[layout_slug(r.layout), r.run, f"{r.fitness:.1f}", f"{r.x:.2f}", f"{r.y:.2f}",
             f"{r.min_distance:.2f}", "yes" if r.reached else "no", _fmt(r.time_to_light_s),
             f"{r.gen0_best:.1f}", *_robustness(r, config, arenas, robustness or {})] for r in runs]
    preface = (f"Simulated tests, seed {config.seed}, {count(config.ga.generations, 'generation')}, "
               f"population {config.ga.population}, success radius {config.robot.success_radius:g} units.\n\n")
    base = {b.layout: b for b in baselines}
    best = (f"best of {count(config.baseline_programs, 'random program')}" if config.baseline_programs
            else "best random program (no random baseline)")
    agg_header = ["configuration", *LAYOUT_COLUMNS, best,
                  "random programs that reached"]
    agg = [[layout_slug(layout), *layout_row(rs, base.get(layout))] for layout, rs in groups.items()]
    write_tables(out, "configurations", agg_header, agg, preface)
    write_tables(out, "summary", header, rows, preface)
    for layout, rs in groups.items():
        write_layout_replay(out / layout_slug(layout), [Path(r.folder) for r in rs])
    write_front_page(out)  # last: the front page marks the folder finished (cga.experiments.folder)


