"""Sweeps: many experiments from one TOML file, one folder per point, one table.

A sweep file::

    [base]                      # settings every point starts from (as --settings)
    runs = 3
    baseline_programs = 0
    [base.ga]
    generations = 100

    [grid]                      # every combination of these values is a point
    seed = [1, 2]
    "ga.bit_flip_rate" = [0.001, 0.00333, 0.01]
    layouts = [["1"], ["2"], ["my_layout.toml"]]
    # or tasks (cga.tasks), with layouts = [] in [base] if only tasks should run:
    # tasks = [["unseen"], ["noisy"], ["my_task.toml"]]

    [[points]]                  # and/or explicit points (overrides of base)
    "ga.population" = 32

Keys are the settings' own, dotted for nested tables (``ga.population``,
``robot.beam_angle_deg``); unknown keys are rejected.  ``cga sweep FILE`` writes
``OUT/point-001/ ...`` (each an experiment folder as ``cga reproduce`` writes it)
and ``OUT/sweep.csv`` / ``sweep.md``, one row per point and layout.  All points'
runs go to the same executor together.
"""

from __future__ import annotations

import copy
import itertools
import math
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cga.config import build, parse_toml
from cga.errors import InputError
from cga.experiments.experiment import (LAYOUT_COLUMNS, ExperimentConfig, by_layout, execute, layout_row, layout_slug,
                            open_folder, plan_claimed)
from cga.files import atomic_write_text, read_text_file
from cga.experiments.folder import SWEEP, SWEEP_POINT, claim, holding
from cga.view.report import count, write_tables
from cga.view.frontpage import write_front_page

if TYPE_CHECKING:
    from cga.progress import MakeProgress

__all__ = ["Sweep", "MAX_POINTS", "load_sweep", "run_sweep"]

#: The most points a sweep may have (counted before any is built): each is a folder
#: of experiments, so more is a mistake, not a plan.
MAX_POINTS = 10_000


@dataclass(frozen=True, slots=True)
class Sweep:
    """The points of a sweep: each a full configuration and the overrides that made it."""

    points: tuple[ExperimentConfig, ...]
    overrides: tuple[dict[str, Any], ...]
    keys: tuple[str, ...]
    text: str = ""  # the sweep file, copied into the sweep's folder as ``sweep.toml``


def _flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in table.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[prefix + k] = v
    return out


def _apply(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    merged = copy.deepcopy(base)
    for dotted, value in overrides.items():
        node = merged
        *path, last = dotted.split(".")
        for part in path:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ValueError(dotted)
        node[last] = value
    return merged


def load_sweep(path: str | Path) -> Sweep:
    """Read a sweep file.

    Raises:
        InputError: naming the file and the key that is wrong.
    """
    name = str(path)
    text = read_text_file(path)
    data = parse_toml(text, path)
    unknown = set(data) - {"base", "grid", "points"}
    if unknown:
        raise InputError(name, f"key {sorted(unknown)[0]!r}", "unknown key (known: base, grid, points)")
    base = data.get("base", {})
    grid = _flatten(data.get("grid", {}))
    points = data.get("points", [])
    if not isinstance(base, dict):
        raise InputError(name, "key 'base'", "expected a table")
    if not isinstance(points, list) or not all(isinstance(p, dict) for p in points):
        raise InputError(name, "key 'points'", "expected an array of tables ([[points]])")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise InputError(name, f"key 'grid.{key}'", "expected a non-empty list of values")
    count = math.prod(len(v) for v in grid.values()) if grid else 0
    if count + len(points) > MAX_POINTS:
        raise InputError(name, "key 'grid'" if count > MAX_POINTS else "key 'points'",
                         f"{count + len(points)} points; a sweep has at most {MAX_POINTS}")
    overrides = [dict(zip(grid, combo)) for combo in itertools.product(*grid.values())] if grid else []
    overrides += [_flatten(p) for p in points]
    if not overrides:
        raise InputError(name, "", "no points: give a [grid] table or [[points]]")
    configs = []
    for i, ov in enumerate(overrides):
        try:
            merged = _apply(base, ov)
        except ValueError as exc:
            raise InputError(name, f"key {str(exc)!r}", "cannot set a value inside a non-table") from None
        configs.append(build(ExperimentConfig, merged, f"{name} (point {i + 1})"))
    keys = tuple(dict.fromkeys(k for ov in overrides for k in ov))
    return Sweep(tuple(configs), tuple(overrides), keys, text)


@holding
def run_sweep(sweep: Sweep, out: Path, workers: int = 1,
              progress: MakeProgress | None = None,
              executor: Executor | None = None, resume: bool = False) -> Path:
    """Run every point (reusing finished runs) and write the combined table.

    The sweep's folder and every point's folder and layouts are checked before
    anything is written (:func:`cga.experiments.folder.claim`): an unfinished sweep continues
    only with ``resume`` and the same sweep file; a finished one is refused.
    """
    out = Path(out)
    top = claim(out, SWEEP, sweep.text, resume=resume)
    fresh = top.fresh
    checked = [open_folder(cfg, out / f"point-{i + 1:03d}", SWEEP_POINT, look=not fresh, finished_ok=True)
               for i, cfg in enumerate(sweep.points)]
    top.take()
    atomic_write_text(out / "sweep.toml", sweep.text)
    plans = [plan_claimed(cfg, *c) for cfg, c in zip(sweep.points, checked)]
    results = execute(plans, workers, progress, executor)
    header = ["point", *sweep.keys, "configuration", *LAYOUT_COLUMNS, "best random", "random programs that reached"]
    rows = []
    for i, (ov, (runs, baselines)) in enumerate(zip(sweep.overrides, results)):
        base = {b.layout: b for b in baselines}
        values = ["|".join(map(str, ov[k])) if isinstance(ov.get(k), list) else ov.get(k, "") for k in sweep.keys]
        for layout, rs in by_layout(runs).items():
            rows.append([i + 1, *values, layout_slug(layout), *layout_row(rs, base.get(layout))])
    write_tables(out, "sweep", header, rows, f"Sweep of {count(len(sweep.points), 'point')}.\n\n")
    write_front_page(out)
    return out
