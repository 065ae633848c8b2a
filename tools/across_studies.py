"""Methods of several studies on the same seeds, tested against each other.

    python tools/across_studies.py docs/results/hard-maze docs/results/hard-maze-recurrent --task hard-maze \\
        --against neat-recurrent --out docs/results/hard-maze-recurrent/across.md

A study's report tests every method against the CGA of the same study.  A method added
later in a study of its own (a new method is often run alone to save the others' time) has
the same cells' seeds when the seed, the task and the budget are the same (a cell's seed
depends only on the seed, the task and the run, ``cga.experiments.study.cell_seed``), and the
same judgement keys when ``judge_keys`` is the same.  This script reads every cell's
``run.json`` of ``TASK`` in the given study folders, checks that each run index has one seed,
one budget and one set of judgement keys in all of them (and stops, exit 2, naming the cell
where not), and tests every pair of methods as the report does: search success by Fisher's
exact test with the odds ratio, judged success by Mann-Whitney U with Vargha and Delaney's
A12, Holm's correction over all of them (``cga.stats``): every pair, or with ``--against M``
method M against each other one.  It writes a Markdown table.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from pathlib import Path
from typing import Any

from cga.files import atomic_write_text
from cga.stats import a12_magnitude, fisher_exact, holm, mann_whitney, vargha_delaney_a12


def _refuse(message: str) -> None:
    """One line on standard error, exit status 2 (bad input)."""
    sys.stderr.write(f"across_studies: {message}\n")
    raise SystemExit(2)


def cells(studies: list[Path], task: str) -> dict[str, list[dict[str, Any]]]:
    """Each method's ``run.json`` records of ``task``, by run index, from every study.

    Raises:
        SystemExit: (2) for a method found in two studies, a run index whose seed, budget or
            judgement keys differ between cells, or a method with fewer runs than another.
    """
    found: dict[str, list[dict[str, Any]]] = {}
    where: dict[str, Path] = {}
    reference: dict[int, tuple[Any, ...]] = {}
    for study in studies:
        for folder in sorted((study / task).glob("*")):
            files = sorted(folder.glob("run-*/run.json"))
            if not files:
                continue
            if folder.name in found:
                _refuse(f"{folder}: method {folder.name} is also in {where[folder.name]}")
            where[folder.name] = folder
            found[folder.name] = []
            for path in files:
                record = json.loads(path.read_text(encoding="utf-8"))
                same = (record["seed"], tuple(record["spawn_key"]), record["budget"],
                        tuple(record["judgement"]["keys"]))
                if reference.setdefault(record["run"], same) != same:
                    _refuse(f"{path}: run {record['run']} has another seed, budget or judgement keys than "
                             "the same run of the other studies")
                found[folder.name].append(record)
    if not found:
        _refuse(f"no cell of task {task!r} in {', '.join(map(str, studies))}")
    runs = {len(v) for v in found.values()}
    if len(runs) != 1:
        _refuse(f"the methods have different numbers of runs: {', '.join(f'{k} {len(v)}' for k, v in found.items())}")
    return found


def report(found: dict[str, list[dict[str, Any]]], task: str, studies: list[Path], against: str | None = None) -> str:
    """The Markdown table: per method its counts, then the tests after Holm: every pair's, or
    (``against``) that method's against each other one."""
    lines = [f"# {task}: methods of {len(studies)} studies on the same seeds", "",
             "Studies: " + ", ".join(f"`{s}`" for s in studies) + ". Made by `tools/across_studies.py`; "
             "each run index has one seed, budget and set of judgement keys in every study (checked).", "",
             "| method | runs | search success | final controller succeeds on some key | judged success, mean |",
             "|---|---|---|---|---|"]
    for method, records in found.items():
        lines.append(f"| {method} | {len(records)} | {sum(r['search_success'] for r in records)} | "
                     f"{sum(r['success_probability'] > 0 for r in records)} | "
                     f"{100 * sum(r['success_probability'] for r in records) / len(records):.1f} % |")
    tests = []
    pairs = (list(itertools.combinations(found, 2)) if against is None
             else [(against, other) for other in found if other != against])
    for a, b in pairs:
        ra, rb = found[a], found[b]
        ratio, p = fisher_exact(sum(r["search_success"] for r in ra), len(ra), sum(r["search_success"] for r in rb),
                                len(rb))
        tests.append((a, b, "search success", "Fisher", p, f"odds ratio {ratio:.3g}"))
        ja, jb = [r["success_probability"] for r in ra], [r["success_probability"] for r in rb]
        a12 = vargha_delaney_a12(ja, jb)
        tests.append((a, b, "judged success", "Mann-Whitney", mann_whitney(ja, jb),
                      f"A12 = {a12:.2f}, {a12_magnitude(a12)}"))
    adjusted = holm([t[4] for t in tests])
    lines += ["", "| method | against | endpoint | test | p | p (Holm) | effect |", "|---|---|---|---|---|---|---|"]
    lines += [f"| {a} | {b} | {endpoint} | {test} | {p:.2g} | {q:.2g} | {effect} |"
              for (a, b, endpoint, test, p, effect), q in zip(tests, adjusted)]
    lines += ["", "Two-sided tests, unpaired; Holm's correction over every test of the table. A12 is the chance "
              "that a run of the first method beats one of the second (ties half)."]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("studies", type=Path, nargs="+")
    parser.add_argument("--task", required=True)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--against", help="test this method against each other one (default: every pair)")
    args = parser.parse_args()
    for study in args.studies:
        if not (study / "study.toml").is_file():
            parser.exit(2, f"{study}: not a study folder (no study.toml)\n")
    found = cells(args.studies, args.task)
    if args.against is not None and args.against not in found:
        _refuse(f"--against {args.against}: no such method in the studies ({', '.join(found)})")
    text = report(found, args.task, args.studies, args.against)
    atomic_write_text(args.out, text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
