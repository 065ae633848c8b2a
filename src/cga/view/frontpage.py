"""The front page of a results folder: ``index.html`` (issue 13).

``cga reproduce``, ``cga evolve`` and ``cga sweep`` write it at the folder's root;
``cga view FOLDER`` writes it (and any replay that is missing, :mod:`cga.experiments.replays`)
for a folder made before.  It shows what the folder holds, read from its own files:

* an experiment (``summary.csv``): the per-run table (Table 1's form, §V), the
  per-configuration table, the Figure 3 fitness plots, and links to each run's
  replay (``config2/run-1/replay.html``) and to one page per configuration that
  replays all its runs together (``config2/replay.html``);
* a sweep (``sweep.csv``): its table, with a link to each point's front page;
* a study (``comparison.csv``, as ``cga compare`` writes): the report's table and
  plots, the report itself, and a link to every cell's replay
  (``paper-2/cyclic-ga/run-01/replay.html``);
* a single run (``run.json``, as ``cga evolve`` writes): its record (a task's run:
  each trial's figures too), its trajectory plot and its replay.

Every link is relative and names a file that exists in the folder.
"""

from __future__ import annotations

import csv
import html
import io
import json
from collections.abc import Sequence
from pathlib import Path

from cga.errors import InputError
from cga.files import atomic_write_text

__all__ = ["front_page", "write_front_page", "run_folders", "study_cells", "RUN_REPLAY", "FRONT_PAGE"]

RUN_REPLAY = "replay.html"
FRONT_PAGE = "index.html"

_STYLE = """body { font: 14px/1.4 system-ui, sans-serif; margin: 16px; color: #222; max-width: 1200px; }
table { border-collapse: collapse; margin: 8px 0 16px; }
th, td { border: 1px solid #ccc; padding: 2px 8px; text-align: right; }
th { background: #f0f0f0; }
img { max-width: 560px; margin: 4px; border: 1px solid #ddd; }
pre { background: #f6f6f6; padding: 8px; }"""


def _e(text: object) -> str:
    return html.escape(str(text))


def _link(folder: Path, target: str, text: str) -> str:
    """A link to ``target`` (relative to ``folder``) if that file exists, else the text."""
    return f'<a href="{_e(target)}">{_e(text)}</a>' if (folder / target).is_file() else _e(text)


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _csv(path: Path) -> tuple[list[str], list[list[str]]]:
    rows = list(csv.reader(io.StringIO(path.read_text())))
    return rows[0], rows[1:]


def run_folders(folder: Path) -> dict[str, list[Path]]:
    """The run folders of an experiment folder, by layout folder, in run order."""
    groups: dict[str, list[Path]] = {}
    for run in sorted(folder.glob("*/run-*/run.json"), key=lambda p: (p.parent.parent.name, int(p.parent.name[4:]))):
        groups.setdefault(run.parent.parent.name, []).append(run.parent)
    return groups


def _experiment(folder: Path) -> list[str]:
    parts = []
    header, rows = _csv(folder / "summary.csv")
    preface = (folder / "summary.md").read_text().split("\n\n", 1)[0] if (folder / "summary.md").is_file() else ""
    parts.append(f"<p>{_e(preface)}</p><h2>Runs</h2>")
    linked = [[_e(c) for c in row] + [_link(folder, f"{row[0]}/run-{row[1]}/{RUN_REPLAY}", "replay")] for row in rows]
    parts.append(_table([*header, "watch"], linked))
    if (folder / "configurations.csv").is_file():
        header, rows = _csv(folder / "configurations.csv")
        parts.append("<h2>Configurations</h2>" + _table(header, [[_e(c) for c in row] for row in rows]))
    plots = sorted(p.name for p in folder.glob("fitness_*.png"))
    if plots:
        parts.append("<h2>Best fitness per generation</h2>" + "".join(f'<img src="{_e(p)}" alt="{_e(p)}">' for p in plots))
    parts.append("<h2>Replays</h2><ul>")
    for layout, runs in run_folders(folder).items():
        links = ", ".join(_link(folder, f"{layout}/{r.name}/{RUN_REPLAY}", r.name) for r in runs)
        parts.append(f"<li>{_link(folder, f'{layout}/{RUN_REPLAY}', f'{layout}: all {len(runs)} runs')}: {links}</li>")
    parts.append("</ul>")
    return parts


def _sweep(folder: Path) -> list[str]:
    header, rows = _csv(folder / "sweep.csv")
    linked = [[_link(folder, f"point-{int(row[0]):03d}/{FRONT_PAGE}", row[0])] + [_e(c) for c in row[1:]] for row in rows]
    return ["<h2>Points</h2>", _table(header, linked)]


def study_cells(folder: Path) -> list[Path]:
    """The finished cells of a study folder (``<task>/<method>/run-NN``), in order."""
    return sorted(p.parent for p in folder.glob("*/*/run-*/run.json"))


def _study(folder: Path) -> list[str]:
    header, rows = _csv(folder / "comparison.csv")
    parts = ["<h2>Comparison</h2>", _table(header, [[_e(c) for c in row] for row in rows])]
    plots = sorted(p.name for p in folder.glob("*.png"))
    if plots:
        parts.append("<h2>Plots</h2>" + "".join(f'<img src="{_e(p)}" alt="{_e(p)}">' for p in plots))
    parts.append("<h2>Replays</h2><ul>")
    groups: dict[str, list[Path]] = {}
    for cell in study_cells(folder):
        groups.setdefault(f"{cell.parent.parent.name}/{cell.parent.name}", []).append(cell)
    for group, cells in groups.items():
        links = ", ".join(_link(folder, f"{group}/{c.name}/{RUN_REPLAY}", c.name) for c in cells)
        parts.append(f"<li>{_e(group)}: {links}</li>")
    parts.append("</ul>")
    if (folder / "comparison.md").is_file():
        parts.append(f"<details><summary>comparison.md</summary><pre>{_e((folder / 'comparison.md').read_text())}"
                     "</pre></details>")
    return parts


#: The keys of ``run.json`` a run's front page shows, those it has, in this order (a
#: reproduce or evolve run's; a study cell's; a task's run has its trials besides).
_RUN_KEYS = ("layout", "task", "method", "kind", "run", "seed", "generations", "steps", "evaluations", "fitness",
             "x", "y", "min_distance", "reached", "success", "time_to_light_s", "gen0_best", "test_success")


def _shown(key: str, value: object) -> str:
    """A value of ``run.json`` as the tables show it: yes/no, "never" for no time to the
    light, fitnesses to 0.1, positions and distances to 0.01 units (as summary.csv)."""
    if value is None:
        return "never" if key == "time_to_light_s" else ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.1f}" if key in ("fitness", "gen0_best", "time_to_light_s") else f"{value:.2f}"
    return str(value)


def _single_run(folder: Path) -> list[str]:
    record = json.loads((folder / "run.json").read_text())
    keys = [k for k in _RUN_KEYS if k in record]
    parts = [_table(keys, [[_e(_shown(k, record[k])) for k in keys]])]
    trials = record.get("trials")
    if trials:
        names = list(trials[0])
        parts.append("<h2>Trials</h2>" + _table(names, [[_e(_shown(k, t.get(k))) for k in names] for t in trials]))
    parts.append(f"<p>{_link(folder, RUN_REPLAY, 'watch the replay')} &middot; "
                 f"{_link(folder, 'best.txt', 'the program')} &middot; {_link(folder, 'log.csv', 'the log')}</p>")
    if (folder / "trajectory.png").is_file():
        parts.append('<img src="trajectory.png" alt="trajectory">')
    return parts


def front_page(folder: Path) -> str:
    """The HTML of ``folder``'s front page (the folder's name is not in it: the
    same results in two folders give the same bytes)."""
    folder = Path(folder)
    if (folder / "summary.csv").is_file():
        title, parts = "cga experiment", _experiment(folder)
    elif (folder / "sweep.csv").is_file():
        title, parts = "cga sweep", _sweep(folder)
    elif (folder / "comparison.csv").is_file():
        title, parts = "cga study", _study(folder)
    elif (folder / "run.json").is_file():
        title, parts = "cga run", _single_run(folder)
    else:
        raise InputError(str(folder), "", "holds no summary.csv, sweep.csv, comparison.csv or run.json: not a "
                                          "finished cga results folder")
    for name in ("settings.toml", "sweep.toml", "study.toml", "task.toml"):
        if (folder / name).is_file():
            parts.append(f"<details><summary>{name}</summary><pre>{_e((folder / name).read_text())}</pre></details>")
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{_e(title)}</title>'
            f"<style>{_STYLE}</style></head><body><h1>{_e(title)}</h1>\n" + "\n".join(parts) + "\n</body></html>\n")


def write_front_page(folder: Path) -> Path:
    """Write ``folder/index.html``; return its path."""
    path = Path(folder) / FRONT_PAGE
    atomic_write_text(path, front_page(Path(folder)))
    return path
