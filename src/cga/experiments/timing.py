"""A study's ``timing.csv``: the wall time of each cell and of each invocation.

The one file of a study that differs between machines and between a run and its
resume, so no result is read from it; the progress bar's forecast
(:class:`cga.progress.Forecast`) and ``cga show`` read it as a guide.  Columns:
``what,task,method,run,wall_s``; ``what`` is ``cell`` (a finished cell's search and
judgement, seconds) or ``invocation`` (one ``cga compare`` from start to end).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

__all__ = ["TIMING_HEADER", "cell_line", "invocation_line", "timed_cells"]

#: The first line of ``timing.csv``.
TIMING_HEADER = "what,task,method,run,wall_s\n"


def cell_line(task: str, method: str, run: int, wall_s: float) -> str:
    """The line of a finished cell (seconds to the millisecond)."""
    return f"cell,{task},{method},{run},{wall_s:.3f}\n"


def invocation_line(wall_s: float) -> str:
    """The line of one ``cga compare`` from start to end (seconds to the millisecond)."""
    return f"invocation,,,,{wall_s:.3f}\n"


def timed_cells(timing: Path) -> list[tuple[str, float]]:
    """``("task/method", wall seconds)`` of each cell the file holds, in its order; a line
    that is not a cell's whole row is passed over, and a missing file holds none."""
    rows = []
    try:
        text = timing.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return []
    for row in csv.reader(text.splitlines()):
        if len(row) == 5 and row[0] == "cell":
            try:
                wall_s = float(row[4])
            except ValueError:
                continue
            if math.isfinite(wall_s) and wall_s >= 0:
                rows.append((f"{row[1]}/{row[2]}", wall_s))
    return rows
