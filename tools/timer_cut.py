"""How long do a study's final programs take?  Their judged success if the timer were cut.

    python tools/timer_cut.py docs/results/sensing-starts --out docs/results/sensing-starts/timer-cut

Issue 19 asks for tasks on which chance does not succeed; a shorter timer is one lever
(``docs/model.md`` item 78).  This takes each machine-code cell of a finished study (the
CGA's and random search's runs: their ``best.json``), judges its final program again with
the run's own judgement keys (:func:`cga.experiments.study.judge_keys`, the study's seed and
``judge_keys``), on the cell's recorded task with the timer cut to each of ``--seconds``,
and writes ``timer-cut.md`` (per method: runs whose program succeeds on some key, and the
mean judged success, at each timer) and ``timer-cut.json`` (every run's figures, with the
seed).  A run up to a time T is the same whatever the timer beyond T, so the figures at the
task's own timer are the study's: the script checks that they equal each ``run.json``'s
``success_probability`` and stops if one does not.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import tomllib
from pathlib import Path

import numpy as np

from cga.experiments.recorded import recorded_task
from cga.experiments.study import judge, judge_keys
from cga.files import atomic_write_text
from cga.kinds.machine_code import MACHINE_CODE_KIND
from cga.machine.programfile import load_program

SECONDS = (55, 75, 100, 150, 200, 250)


def measure(study: Path, seconds: tuple[int, ...]) -> dict[str, object]:
    """Every machine-code cell's judged success at each timer of ``seconds``."""
    config = tomllib.loads((study / "study.toml").read_text(encoding="utf-8"))
    seed, count = int(config["seed"]), int(config["judge_keys"])
    rows: dict[str, object] = {"study": str(study), "seed": seed, "judge_keys": count, "seconds": list(seconds),
                               "tasks": {}}
    for task_name in config["tasks"]:
        per_method: dict[str, list[dict[str, object]]] = {}
        for cell in sorted((study / task_name).glob("*/run-*")):
            record = json.loads((cell / "run.json").read_text(encoding="utf-8"))
            if record["kind"] != MACHINE_CODE_KIND.name:
                continue
            task = recorded_task(cell)
            program = load_program(cell / "best.json").to_array()
            keys = judge_keys(seed, task_name, int(record["run"]), count)
            shares = []
            for s in (*seconds, task.robot().timer_ticks / 100):
                cut = dataclasses.replace(task, timer_ticks=int(round(s * 100)))
                verdict = judge(MACHINE_CODE_KIND, program, cut, cut.trials(), keys)
                shares.append(verdict.success_probability)
            if shares[-1] != record["success_probability"]:
                raise SystemExit(f"{cell}: judged {shares[-1]} at the task's timer, run.json says "
                                 f"{record['success_probability']}")
            per_method.setdefault(record["method"], []).append({"run": record["run"], "success": shares[:-1]})
        rows["tasks"][task_name] = per_method  # type: ignore[index]
    return rows


def table(rows: dict[str, object]) -> str:
    """The Markdown table of :func:`measure`'s figures."""
    seconds: list[int] = rows["seconds"]  # type: ignore[assignment]
    head = " | ".join(f"{s} s" for s in seconds)
    lines = [f"Final programs of `{rows['study']}` judged again with each run's {rows['judge_keys']} judgement keys "
             f"(seed {rows['seed']}), the timer cut: runs whose program succeeds on some key / mean judged success.", "",
             f"| task | method | {head} |", "|---|---|" + "---|" * len(seconds)]
    for task, methods in rows["tasks"].items():  # type: ignore[attr-defined]
        for method, runs in methods.items():
            shares = np.array([r["success"] for r in runs])
            cells = " | ".join(f"{int((shares[:, i] > 0).sum())}/{len(runs)}, {100 * shares[:, i].mean():.1f} %"
                               for i in range(len(seconds)))
            lines.append(f"| {task} | {method} | {cells} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("study", type=Path, help="a finished study folder (cga compare --out)")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--seconds", default=",".join(map(str, SECONDS)), help="timers to cut to, seconds")
    args = ap.parse_args()
    rows = measure(args.study, tuple(int(s) for s in args.seconds.split(",")))
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "timer-cut.json", json.dumps(rows, indent=1) + "\n")
    atomic_write_text(args.out / "timer-cut.md", table(rows))
    print(table(rows), end="")


if __name__ == "__main__":
    main()
