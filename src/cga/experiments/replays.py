"""The replay pages of a run folder written from what it recorded (issue 13, issue 20).

A run writes its own ``replay.html`` as it finishes; a folder made before runs did,
or by a command that wrote none, gets them here from its best program, recorded
layout, robot and key (:func:`cga.experiments.recorded.load_recorded`): one page per run, one
per layout of an experiment with every run's track, and then the front page
(:mod:`cga.view.frontpage`).  ``cga view FOLDER`` calls :func:`view_folder`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from cga.files import atomic_write_text
from cga.experiments.recorded import load_recorded
from cga.view.report import trajectory_csv
from cga.view.frontpage import RUN_REPLAY, run_folders, study_cells, write_front_page
from cga.view.replay import record_replay, replay_page, run_title, task_words, tracks_text

__all__ = ["write_run_replay", "write_layout_replay", "view_folder"]


def write_run_replay(run: Path) -> Path:
    """Write a run folder's ``replay.html`` from its best program, recorded layout,
    robot and key (for folders made before runs wrote it themselves)."""
    rec = load_recorded(run)
    record = json.loads((run / "run.json").read_text())
    title = run_title(rec.arena, record["run"], int(rec.meta.get("generation", record.get("generations", 0))))
    if "method" in record:  # a study's cell, titled as the cell wrote it
        title = f"{record['method']}: {title}"
    words = task_words(rec.task.name, rec.evaluated_in, float(record["fitness"])) if rec.task is not None else ""
    replay = replace(record_replay(f"run {record['run']}", rec.program, rec.arena, rec.robot, rec.key,
                                   noise=rec.noise, walls=rec.walls), task=words)
    recorded = run / "trajectory.csv"
    if not rec.key_recorded and not (recorded.is_file() and recorded.read_text() == trajectory_csv(replay.evaluation)):
        replay = replace(replay, note="this run's random key was not recorded (a folder from before it was), and "
                                      "with the key of seed 0 the replay differs from its trajectory.csv")
    path = run / RUN_REPLAY
    atomic_write_text(path, replay_page(title, rec.arena, rec.robot, [replay]))
    return path


def write_layout_replay(layout_folder: Path, runs: Sequence[Path]) -> Path:
    """Write ``config2/replay.html``: every run's track of one layout on one page,
    taken from the runs' own replay pages (written first where a run from before
    has none)."""
    for run in runs:
        if not (run / RUN_REPLAY).is_file():
            write_run_replay(run)
    rec = load_recorded(runs[0])
    tracks = [tracks_text((run / RUN_REPLAY).read_text()) for run in runs]
    title = f"{rec.arena.name}: {len(runs)} runs"
    path = layout_folder / RUN_REPLAY
    atomic_write_text(path, replay_page(title, rec.arena, rec.robot, tracks))
    return path


def view_folder(folder: Path) -> Path:
    """Front pages for a results folder (and a sweep's points), with every replay
    they link to that is missing; return the front page's path."""
    folder = Path(folder)
    if (folder / "sweep.csv").is_file():
        for point in sorted(folder.glob("point-*/summary.csv")):
            view_folder(point.parent)
    elif (folder / "summary.csv").is_file():
        for layout, runs in run_folders(folder).items():
            write_layout_replay(folder / layout, runs)
    elif (folder / "comparison.csv").is_file():
        for cell in study_cells(folder):
            if not (cell / RUN_REPLAY).is_file():
                write_run_replay(cell)
    elif (folder / "run.json").is_file() and not (folder / RUN_REPLAY).is_file():
        write_run_replay(folder)
    return write_front_page(folder)
