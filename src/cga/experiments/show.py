"""``cga show``: what a results folder (or a run folder inside one) is, how far it
got, and what it holds.

It reads the marker (:mod:`cga.experiments.folder`), the settings (:mod:`cga.experiments.settings`) and each
run's ``run.json``, ``log.csv`` and ``checkpoint.json``; it writes nothing, and loads
no numba, scipy or matplotlib, so it answers at once.
"""

from __future__ import annotations

import json
import tomllib
from statistics import median
from pathlib import Path

from cga.errors import InputError
from cga.experiments.folder import EVOLVE, KINDS, MARKER, STUDY, SWEEP, SWEEP_POINT, read_marker
from cga.experiments.settings import load_settings
from cga.experiments.timing import timed_cells
from cga.world.arena import layout_slug

__all__ = ["describe"]


def _run_progress(run: Path, generations: int | None) -> str:
    """Where one run folder stands: finished, or how far its log and checkpoint got
    (``generations``: of the run; None for a study's cell, whose steps vary by method)."""
    record = run / "run.json"
    if record.is_file():
        try:
            data = json.loads(record.read_text(encoding="utf-8"))
            if data.get("format") == "cga-study-run":  # a study's cell (cga.experiments.study)
                return (f"finished, fitness {float(data['fitness']):.1f}, judged success "
                        f"{float(data['success_probability']):.0%}")
            return f"finished, fitness {float(data['fitness']):.1f}, reached the light: " \
                   f"{'yes' if data['reached'] else 'no'}"
        except (OSError, ValueError, KeyError, TypeError):
            return "finished (run.json unreadable)"
    parts = []
    log = run / "log.csv"
    if log.is_file():
        rows = log.read_bytes().count(b"\n") - 1
        if rows > 0:
            parts.append(f"generation {rows - 1} of {generations} logged" if generations is not None
                         else f"step {rows - 1} logged")
    manifest = run / "checkpoint.json"
    if manifest.is_file():
        try:
            parts.append(f"checkpoint at generation {int(json.loads(manifest.read_text())['generation'])}")
        except (OSError, ValueError, KeyError, TypeError):
            parts.append("checkpoint unreadable")
    return ", ".join(parts) if parts else "not started"


def _study_so_far(folder: Path, cells: list[Path]) -> list[str]:
    """A line per task and method of a study: its finished runs of the study's ``runs``,
    and what they show so far (search success, judged and test success medians, the
    median wall time of a cell from ``timing.csv``).  Descriptive only: the report
    (``comparison.md``), written when every cell is done, holds the tests."""
    try:
        runs: object = tomllib.loads((folder / "study.toml").read_text(encoding="utf-8")).get("runs")
    except (OSError, ValueError):
        runs = None
    walls: dict[str, list[float]] = {}
    for key, wall_s in timed_cells(folder / "timing.csv"):
        walls.setdefault(key, []).append(wall_s)
    records: dict[str, list[dict[str, object]]] = {}
    for cell in cells:
        key = f"{cell.parent.parent.name}/{cell.parent.name}"
        records.setdefault(key, [])
        try:
            data = json.loads((cell / "run.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(data, dict) and data.get("format") == "cga-study-run":
            records[key].append(data)
    lines = []
    for key, found in records.items():
        of = f" of {runs}" if isinstance(runs, int) else ""
        words = [f"{len(found)}{of} runs finished"]
        try:
            if found:
                words.append(f"search success {sum(bool(d['search_success']) for d in found)} of {len(found)}")
                judged = [float(d["success_probability"]) for d in found]  # type: ignore[arg-type]
                words.append(f"judged success median {median(judged):.0%}")
                tests = [float(d["test_success"]) for d in found if d.get("test_success") is not None]  # type: ignore[arg-type]
                if tests:
                    words.append(f"test success median {median(tests):.0%}")
        except (KeyError, TypeError, ValueError):
            words.append("(a run.json unreadable)")
        if walls.get(key):
            words.append(f"a cell takes {median(walls[key]):.0f} s (median)")
        lines.append(f"{key}: " + ", ".join(words))
    return lines


def _holdings(folder: Path) -> str:
    files = [p for p in folder.rglob("*") if p.is_file()]
    size = sum(p.stat().st_size for p in files)
    top = sorted(p.name + ("/" if p.is_dir() else "") for p in folder.iterdir())
    return f"{len(files)} files, {size / 1024:.0f} KiB: {', '.join(top)}"


def _run_of(folder: Path) -> Path | None:
    """The results folder (one with a marker) a run folder lies in, up to three levels
    up (a reproduce's ``OUT/config1/run-1``, a sweep's point, a study's
    ``OUT/task/method/run-01``); None if ``folder`` is no such run folder."""
    if not any((folder / name).is_file() for name in ("run.json", "log.csv", "checkpoint.json")):
        return None
    for parent in list(folder.parents)[:3]:
        if (parent / MARKER).is_file():
            return parent
    return None


def _describe_run(folder: Path, results: Path) -> list[str]:
    """``cga show`` of a run folder inside a results folder."""
    marker = read_marker(results)
    assert marker is not None
    record = folder / "run.json"
    lines = [f"{folder}: a run folder of the {marker.kind} folder {results}, "
             f"{_run_progress(folder, None)}"]
    if record.is_file():
        try:
            data = json.loads(record.read_text(encoding="utf-8"))
            what = {k: data[k] for k in ("layout", "task", "method", "kind", "run", "seed", "generations", "steps",
                                        "evaluations") if k in data}
            lines.append("run: " + ", ".join(f"{k} {v}" for k, v in what.items()))
        except (OSError, ValueError):
            lines.append("run: run.json unreadable")
    if (folder / "task.toml").is_file():
        lines.append("task: task.toml (the task as it ran, its layout inside)")
    lines.append(f"holds: {_holdings(folder)}")
    return lines


def describe(folder: Path) -> list[str]:
    """``cga show DIR``: what a results folder is, how far it got, and what it holds.

    Raises:
        InputError: the folder does not exist or has no (or a bad) marker.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(str(folder), "", "is not a folder")
    marker = read_marker(folder)
    if marker is None:
        inside = _run_of(folder)
        if inside is not None:
            return _describe_run(folder, inside)
        cells = sorted(p for p in folder.glob("*/*/run-*") if (p / "run.json").is_file())
        if (folder / "study.toml").is_file() and cells:
            # a study's results as committed (docs/results/...): the files without the folder's marker
            return [f"{folder}: a study's results without its {MARKER} (a copy, as committed; nothing to resume)",
                    f"settings: study.toml; {len(cells)} finished cells", *_study_so_far(folder, cells),
                    f"holds: {_holdings(folder)}"]
        raise InputError(str(folder), "", f"holds no {MARKER}: not a results folder of this cga, nor a run "
                                          "folder inside one")
    kind = KINDS[marker.kind]
    finished = (folder / kind.finished).exists()
    lines = [f"{folder}: {kind.name}, {'finished' if finished else 'unfinished'}"
             + ("" if finished else f" (continue: {kind.resume_command(folder)})")]
    if kind is SWEEP:
        points = sorted(p for p in folder.glob("point-*") if p.is_dir())
        done = sum((p / SWEEP_POINT.finished).exists() for p in points)
        lines.append(f"settings: sweep.toml; {len(points)} point folders, {done} finished")
        for p in points:
            state = "finished" if (p / SWEEP_POINT.finished).exists() else "unfinished"
            lines += [f"{p.name}: {state}", *("  " + line for line in describe(p)[1:-1])]
    elif kind is STUDY and (folder / "study.toml").is_file():
        cells = sorted(p for p in folder.glob("*/*/run-*") if p.is_dir())
        done = sum((p / "run.json").is_file() for p in cells)
        lines.append(f"settings: study.toml; {len(cells)} cell folders begun, {done} finished")
        lines += _study_so_far(folder, cells)
        lines += [f"{p.relative_to(folder)}: {_run_progress(p, None)}" for p in cells]
    elif (folder / "settings.toml").is_file():
        config = load_settings(folder / "settings.toml")
        where = ", ".join(([f"layouts {', '.join(config.layouts)}"] if config.layouts else [])
                          + ([f"tasks {', '.join(config.tasks)}"] if config.tasks else []))
        lines.append(f"settings: settings.toml: seed {config.seed}, {where}, "
                     f"{config.runs} runs, {config.ga.generations} generations, population {config.ga.population}")
        if kind is EVOLVE:
            lines.append(f"run: {_run_progress(folder, config.ga.generations)}")
        else:
            for layout in config.layouts:
                for r in range(1, config.runs + 1):
                    run = folder / layout_slug(layout) / f"run-{r}"
                    lines.append(f"{layout_slug(layout)}/run-{r}: {_run_progress(run, config.ga.generations)}")
    else:
        lines.append("settings: none yet (stopped before it began)")
    for name in marker.layouts:
        lines.append(f"layout {name}: recorded in {MARKER}")
    for name in marker.tasks:
        lines.append(f"task {name}: recorded in {MARKER}")
    lines.append(f"holds: {_holdings(folder)}")
    return lines
