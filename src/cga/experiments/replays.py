"""The replay pages of a run folder written from what it recorded (issue 13, issue 20).

A run writes its own ``replay.html`` as it finishes; a folder made before runs did,
or by a command that wrote none, gets them here from its best program, recorded
layout, robot and key (:func:`cga.experiments.recorded.load_recorded`): one page per run, one
per layout of an experiment with every run's track, and then the front page
(:mod:`cga.view.frontpage`).  ``cga view FOLDER`` calls :func:`view_folder`.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import replace
from functools import partial
from pathlib import Path

from cga.files import atomic_write_text
from cga.experiments.folder import refuse_unfinished
from cga.experiments.recorded import load_recorded
from cga.view.report import trajectory_csv
from cga.view.frontpage import FRONT_PAGE, RUN_REPLAY, run_folders, study_cells, write_front_page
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


def _missing(folder: Path, front: bool = True) -> list[tuple[Path, Callable[[], object]]]:
    """The pages of ``folder`` that are missing, each with what writes it, in the order they
    must be written (a layout's page is made from its runs' pages, a front page last)."""
    todo: list[tuple[Path, Callable[[], object]]] = []
    if (folder / "sweep.csv").is_file():
        for point in sorted(folder.glob("point-*/summary.csv")):
            todo += _missing(point.parent)
    elif (folder / "summary.csv").is_file():
        for layout, runs in run_folders(folder).items():
            todo += [(run / RUN_REPLAY, partial(write_run_replay, run)) for run in runs
                     if not (run / RUN_REPLAY).is_file()]
            if not (folder / layout / RUN_REPLAY).is_file():
                todo.append((folder / layout / RUN_REPLAY, partial(write_layout_replay, folder / layout, runs)))
    elif (folder / "comparison.csv").is_file():
        todo += [(cell / RUN_REPLAY, partial(write_run_replay, cell)) for cell in study_cells(folder)
                 if not (cell / RUN_REPLAY).is_file()]
    elif (folder / "run.json").is_file() and not (folder / RUN_REPLAY).is_file():
        todo.append((folder / RUN_REPLAY, partial(write_run_replay, folder)))
    if front and not (folder / FRONT_PAGE).is_file():
        todo.append((folder / FRONT_PAGE, partial(write_front_page, folder)))
    return todo


def view_folder(folder: Path, front: bool = True) -> tuple[Path, list[Path]]:
    """The pages of a results folder (and of a sweep's points) that are missing, written: every
    replay its front page links to, then the front page (``front``: and the front page; a run
    folder of an experiment has none).  A page that exists is never rewritten, and none is
    written in an unfinished results folder (:func:`cga.experiments.folder.refuse_unfinished`:
    its own command writes them when it finishes).  Returns the folder's page (its front page,
    or a run's replay) and the pages written.

    Raises:
        InputError: a page is missing and the folder is unfinished.
    """
    folder = Path(folder)
    todo = _missing(folder, front)
    if todo:
        refuse_unfinished(folder, "pages")
    for _, write in todo:
        write()
    return folder / (FRONT_PAGE if front else RUN_REPLAY), [path for path, _ in todo]
