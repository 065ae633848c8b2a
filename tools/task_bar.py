"""Issue 19's bar, task by task, from the studies' cells: does chance stay below half, and does some method get through?

    python tools/task_bar.py docs/results/paper-1-starts docs/results/sensing-starts ... --out docs/results/task-bar.md

Issue 19 asks of each new task, over 30 runs at the paper's budget, that random search
succeed in at most half its runs and some method in most ("a task nobody solves tells
nobody apart").  This script reads every cell's ``run.json`` of the given study folders
(``TASK/METHOD/run-NN/run.json``) and writes one row per task: the runs, random search's
search successes, the CGA's, the methods with the most (and their count), the runs whose final
controller succeeds on all its judgement keys for the CGA and random search, and whether the
bar is met.  A method of a task found in two studies (a method run later on the same seeds)
must have the same records there, run for run, or the script stops (exit 2, naming the cell).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from cga.files import atomic_write_text
from cga.methods.registry import PAPER_METHOD

#: The method that stands for chance (issue 19's bar).
CHANCE = "random-search"


def _refuse(message: str) -> None:
    """One line on standard error, exit status 2 (bad input)."""
    sys.stderr.write(f"task_bar: {message}\n")
    raise SystemExit(2)


def records(studies: list[Path]) -> dict[str, dict[str, list[dict[str, Any]]]]:
    """Each task's methods' ``run.json`` records, in run order, from every study folder.

    Raises:
        SystemExit: (2) for a folder that is no study's, a ``run.json`` that is not a study
            cell's, or a method of a task whose records differ between two studies.
    """
    found: dict[str, dict[str, list[dict[str, Any]]]] = {}
    seen_in: dict[tuple[str, str], Path] = {}
    for study in studies:
        if not (study / "study.toml").is_file():
            _refuse(f"{study}: holds no study.toml, so it is no study's folder")
        for folder in sorted(p for p in study.glob("*/*") if p.is_dir()):
            files = sorted(folder.glob("run-*/run.json"))
            if not files:
                continue
            task, method = folder.parent.name, folder.name
            runs = []
            for path in files:
                try:
                    record = json.loads(path.read_text(encoding="utf-8"))
                except (OSError, ValueError) as exc:
                    _refuse(f"{path}: not readable as JSON ({exc})")
                if not isinstance(record, dict) or record.get("format") != "cga-study-run":
                    _refuse(f"{path}: not a study cell's run.json")
                runs.append(record)
            if (task, method) in seen_in:
                if runs != found[task][method]:
                    _refuse(f"{folder}: {method} on {task} differs from its cells in {seen_in[task, method]}")
                continue
            seen_in[task, method] = folder
            found.setdefault(task, {})[method] = runs
    if not found:
        _refuse(f"no study cells in {', '.join(map(str, studies))}")
    return found


def _count(runs: list[dict[str, Any]], key: str) -> int:
    return sum(bool(r[key]) for r in runs)


def _all_keys(runs: list[dict[str, Any]]) -> int:
    return sum(float(r["success_probability"]) == 1.0 for r in runs)


def verdict(methods: dict[str, list[dict[str, Any]]]) -> tuple[bool, bool]:
    """``(chance held, someone through)``: random search succeeds in at most half its runs
    (True where it was not run), and some method in more than half of its runs."""
    chance = methods.get(CHANCE)
    held = chance is None or 2 * _count(chance, "search_success") <= len(chance)
    through = any(2 * _count(runs, "search_success") > len(runs) for runs in methods.values())
    return held, through


def report(found: dict[str, dict[str, list[dict[str, Any]]]], studies: list[Path]) -> str:
    """The Markdown table, a row per task in the order first found."""
    lines = ["# Issue 19's bar, task by task", "",
             "Made by `tools/task_bar.py` from every cell's `run.json` of " + ", ".join(f"`{s}`" for s in studies)
             + ". Search success: some evaluation of the search succeeded; all keys: the final controller "
             "succeeds on every one of its judgement keys. The bar (issue 19): random search in at most "
             "half its runs, some method in most.", "",
             "| task | runs | random search: search success | the CGA: search success | most search successes | "
             "final controller on all keys: the CGA / random search | chance held / someone through | bar |",
             "|---|---|---|---|---|---|---|---|"]
    for task, methods in found.items():
        runs = len(next(iter(methods.values())))
        most = max(_count(r, "search_success") for r in methods.values())
        best = ", ".join(m for m in methods if _count(methods[m], "search_success") == most)
        cga, chance = methods.get(PAPER_METHOD), methods.get(CHANCE)
        held, through = verdict(methods)
        lines.append(
            f"| {task} | {runs} | {'-' if chance is None else _count(chance, 'search_success')} | "
            f"{'-' if cga is None else _count(cga, 'search_success')} | "
            f"{best} {most} | "
            f"{'-' if cga is None else _all_keys(cga)} / {'-' if chance is None else _all_keys(chance)} | "
            f"{'yes' if held else 'no'} / {'yes' if through else 'no'} | {'**met**' if held and through else 'not met'} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("studies", type=Path, nargs="+", help="study folders (cga compare's)")
    ap.add_argument("--out", type=Path, help="write the table here (atomically) as well as to standard output")
    args = ap.parse_args()
    text = report(records(args.studies), args.studies)
    sys.stdout.write(text)
    if args.out is not None:
        atomic_write_text(args.out, text)


if __name__ == "__main__":
    main()
