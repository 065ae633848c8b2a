"""The move of ``src/cga`` into layer folders (issue 21), as a script, in one piece.

    python tools/relayer.py            # on a clean checkout: move, rewrite, stage
    python tools/relayer.py --dry-run  # print what it would move, change nothing

Half of the package sat flat in ``src/cga/``, five layers at one level.  This script
puts every module in the folder of its layer (:data:`MODULE_MOVES`), each with
``git mv`` so that history follows the files, moves the tests so that ``tests/``
keeps mirroring the package, and rewrites every reference to a moved module in
``src/``, ``tests/``, ``benchmarks/``, ``examples/``, ``docs/``, ``tools/``, the
README, CONTRIBUTING and ``pyproject.toml``:

* dotted names: ``cga.fast.evaluator`` -> ``cga.scoring.fast.evaluator`` (imports,
  ``:mod:`` references, strings such as ``cga/__init__``'s lazy table, numba's
  ``KERNEL_MODULES``, ``mock.patch`` targets), and ``from cga import ga``;
* paths: ``src/cga/fast/evaluator.py``, ``tests/fast/test_evaluator.py``;
* test modules imported by others: ``tests.test_checkpoint``;
* in each moved test, ``Path(__file__)``'s parents, one more per level deeper.

It stages everything it did (``git add``) and commits nothing: run the tests, then
commit the move as one commit.  Results folders hold no module names, so folders
written before the move load, view and resume after it (tests/data covers them).
Recorded results (``docs/results``, ``tests/data``) are never rewritten.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Old module or package (dotted, under ``cga``) -> where the move puts it.  Modules
#: not listed stay where they are: the helpers (errors, config, files, randomness,
#: progress, stats), the entry points (__init__, cli, gym) and the folders that
#: already are a layer (world, controllers, tasks, view, methods).
MODULE_MOVES: dict[str, str] = {
    # the machine code: the paper's chromosome and the executor that is its spec
    "isa": "machine.isa", "program": "machine.program", "assembly": "machine.assembly",
    "programfile": "machine.programfile", "executor": "machine.executor", "trace": "machine.trace",
    # the world's record of one evaluation
    "evaluation": "world.evaluation",
    # scoring: trials, the population scorers, the compiled kernel
    "trials": "scoring.trials", "evaluator": "scoring.evaluator", "fast": "scoring.fast",
    # tasks
    "robustness": "tasks.robustness",
    # view
    "report": "view.report",
    # the robot: calibration and the code for real robots
    "calibration": "robot.calibration", "export": "robot.export", "rcx": "robot.rcx",
    # what a study needs of a chromosome
    "controllers.kind": "kinds.kind", "controllers.machine_code": "kinds.machine_code",
    "controllers.reactive_kind": "kinds.reactive_kind",
    # the optimizers
    "ga": "methods.ga", "checkpoint": "methods.checkpoint",
    # experiments
    "settings": "experiments.settings", "experiment": "experiments.experiment", "run": "experiments.run",
    "baseline": "experiments.baseline", "summary": "experiments.summary", "sweep": "experiments.sweep",
    "study": "experiments.study", "comparison": "experiments.comparison", "folder": "experiments.folder",
    "recorded": "experiments.recorded", "show": "experiments.show", "jobs": "experiments.jobs",
    "pools": "experiments.pools", "replays": "experiments.replays",
}

#: The new layer packages and their docstrings (the folders that already exist keep theirs).
NEW_PACKAGES: dict[str, str] = {
    "machine": '''"""The machine code: the paper's chromosome and the executor that is its specification.

* :mod:`cga.machine.isa`: the 9-bit instruction set as one table (§IV.A, Figure 1);
* :mod:`cga.machine.program`: :class:`~cga.machine.program.Program` and its genes as
  immutable data, and the ``(7, 7)`` array the GA works on (§IV.B);
* :mod:`cga.machine.assembly` and :mod:`cga.machine.programfile`: NQC-like text,
  Scheme (Figure 1) and JSON program files;
* :mod:`cga.machine.executor`: the reference executor, **the specification** (§IV.C),
  and :mod:`cga.machine.trace`, what it reports on request.

It drives the world (:mod:`cga.world`) and knows nothing of scoring or evolution.
"""
''',
    "scoring": '''"""Scoring: the trials of one evaluation and the evaluators that score a population.

* :mod:`cga.scoring.trials`: :class:`~cga.scoring.trials.Trials` (an arena per trial,
  robot, noise, fitness, how trials combine), :class:`~cga.scoring.trials.Scores`, and
  :func:`~cga.scoring.trials.run_trials`, the reference;
* :mod:`cga.scoring.evaluator`: the population scorers (``reference`` or ``fast``);
* :mod:`cga.scoring.fast`: the compiled kernel (numba), tested against the reference
  on thousands of programs, and its exact memo.
"""
''',
    "kinds": '''"""Controller kinds: what a study needs of a chromosome (issue 12).

* :mod:`cga.kinds.kind`: the :class:`~cga.kinds.kind.ControllerKind` protocol (a batch
  evaluator, the reference fitness, the ``best.*`` files of a run folder, success on
  hidden test trials);
* :mod:`cga.kinds.machine_code`: the paper's multi-loop machine code (§IV.B);
* :mod:`cga.kinds.reactive_kind`: every method whose batches decode to reactive
  controllers (:mod:`cga.controllers`).
"""
''',
    "robot": '''"""The real robot: a model from measurements, and code that runs on the brick (§VI).

* :mod:`cga.robot.calibration`: a robot model from measured spins and drives (§IV.A);
* :mod:`cga.robot.export`: the program as NQC (RCX), NXC (NXT) or Pybricks;
* :mod:`cga.robot.rcx`: the RCX in software (its ``.rcx`` files, a virtual RCX, the
  ``nqc`` compiler) and ``cga verify``.
"""
''',
    "experiments": '''"""Experiments: settings, runs, baselines, sweeps, studies and their folders (§IV.D, §V).

* :mod:`cga.experiments.settings`: :class:`~cga.experiments.settings.ExperimentConfig`;
* :mod:`cga.experiments.experiment`: the protocol of ``cga reproduce`` (the plan, the
  jobs, :func:`~cga.experiments.experiment.reproduce`), with :mod:`~cga.experiments.run`
  (one run), :mod:`~cga.experiments.baseline` and :mod:`~cga.experiments.summary`;
* :mod:`cga.experiments.sweep`, :mod:`cga.experiments.study` and
  :mod:`cga.experiments.comparison`: ``cga sweep`` and ``cga compare``;
* :mod:`cga.experiments.folder` (markers and claims), :mod:`cga.experiments.show`
  (``cga show``), :mod:`cga.experiments.recorded` (a recorded program and its replay),
  :mod:`cga.experiments.replays` (replay pages from a folder's records);
* :mod:`cga.experiments.jobs` and :mod:`cga.experiments.pools`: where the work runs.

The experiment layer knows settings, folders and executors, not genes.
"""
''',
}

#: Where nothing is rewritten: recorded results, whose bytes are a contract.
FROZEN = ("tests/data/", "docs/results/")
#: Text files whose references are rewritten.
TEXT_SUFFIXES = (".py", ".md", ".toml", ".txt", ".cfg", ".yaml", ".yml", ".html", ".js", ".json", ".sh")


def new_name(old: str) -> str:
    """The dotted name (``cga.`` first) that module ``old`` has after the move."""
    parts = old.split(".")
    assert parts[0] == "cga"
    for n in range(len(parts), 1, -1):
        stem = ".".join(parts[1:n])
        if stem in MODULE_MOVES:
            return ".".join(["cga", MODULE_MOVES[stem], *parts[n:]])
    return old


def _git(*args: str) -> str:
    return subprocess.run(["git", "-C", str(ROOT), *args], check=True, capture_output=True, text=True).stdout


def source_moves(root: Path) -> list[tuple[str, str]]:
    """``(old path, new path)`` under ``src/cga`` of every module or package that exists."""
    moves = []
    for old, new in MODULE_MOVES.items():
        o, n = old.replace(".", "/"), new.replace(".", "/")
        if (root / "src/cga" / f"{o}.py").is_file():
            moves.append((f"src/cga/{o}.py", f"src/cga/{n}.py"))
        elif (root / "src/cga" / o).is_dir():
            moves.append((f"src/cga/{o}", f"src/cga/{n}"))
    return moves


def test_moves(root: Path) -> list[tuple[str, str]]:
    """``(old path, new path)`` of the tests that mirror a moved module or package."""
    moves = []
    for old, new in MODULE_MOVES.items():
        o, n = old.replace(".", "/"), new.replace(".", "/")
        if (root / "src/cga" / o).is_dir() or (root / "src/cga" / n).is_dir():
            if (root / "tests" / o).is_dir():
                moves.append((f"tests/{o}", f"tests/{n}"))
            continue
        od, _, ob = o.rpartition("/")
        nd, _, nb = n.rpartition("/")
        test = f"tests/{od + '/' if od else ''}test_{ob}.py"
        if (root / test).is_file():
            moves.append((test, f"tests/{nd}/test_{nb}.py"))
    return moves


def _test_module(path: str) -> str:
    return path.removesuffix(".py").replace("/", ".")


#: A line holding this is left as it is (a benchmark that names a module in both houses).
KEEP = "relayer: keep"


def rewrite(text: str, paths: dict[str, str], tests: dict[str, str]) -> str:
    """``text`` with every reference to a moved module, file or test rewritten (but on
    the lines that say :data:`KEEP`)."""
    if KEEP in text:
        return "".join(line if KEEP in line else rewrite(line, paths, tests)
                       for line in text.splitlines(keepends=True))

    def dotted(m: re.Match[str]) -> str:
        return new_name(m.group(0))

    text = re.sub(r"(?<![\w.])cga(?:\.[A-Za-z_]\w*)+", dotted, text)

    def from_cga(m: re.Match[str]) -> str:
        names = [n.strip() for n in m.group(1).split(",")]
        parents = {new_name(f"cga.{n}").rpartition(".")[0] for n in names}
        if len(parents) != 1:
            raise SystemExit(f"cannot rewrite {m.group(0)!r}: its modules land in different layers")
        return f"from {parents.pop()} import {m.group(1)}"

    text = re.sub(r"(?m)\bfrom cga import (\w+(?:, *\w+)*)$", from_cga, text)
    if paths:
        alternatives = "|".join(re.escape(p) for p in sorted(paths, key=len, reverse=True))

        def path(m: re.Match[str]) -> str:
            return m.group(1) + paths[m.group(2)]

        # ``src/cga/fast/evaluator.py``, ``cga/fast/``, ``tests/fast/test_evaluator.py``
        text = re.sub(rf"(?<![\w/.-])((?:src/)?)({alternatives})(?![\w])", path, text)
    if tests:
        names = "|".join(re.escape(t) for t in sorted(tests, key=len, reverse=True))
        text = re.sub(rf"(?<![\w.])({names})(?![\w])", lambda m: tests[m.group(1)], text)
    return text


def deepen(text: str, levels: int) -> str:
    """``Path(__file__)``'s parents in a test moved ``levels`` folders deeper."""
    if levels == 0:
        return text

    def parents(m: re.Match[str]) -> str:
        chain = m.group(2)
        if chain.startswith(".parents["):
            n = int(chain[len(".parents["):-1])
        else:
            n = chain.count(".parent") - 1
        return f"{m.group(1)}.parents[{n + levels}]"

    return re.sub(r"(Path\(__file__\)(?:\.resolve\(\))?)((?:\.parent)+(?!s)|\.parents\[\d+\])", parents, text)


def _tracked_text_files(root: Path) -> list[str]:
    files = _git("ls-files").splitlines()
    return [f for f in files if f.endswith(TEXT_SUFFIXES) and not f.startswith(FROZEN)
            and f != "tools/relayer.py" and (root / f).is_file()]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dry-run", action="store_true", help="print the moves; change nothing")
    ap.add_argument("--allow-dirty", action="store_true", help="run on a working tree with changes")
    args = ap.parse_args(argv)
    if not args.dry_run and not args.allow_dirty and _git("status", "--porcelain", "--untracked-files=no").strip():
        print("relayer: the working tree has changes; run it on a clean checkout", file=sys.stderr)
        return 2
    src, tst = source_moves(ROOT), test_moves(ROOT)
    if not src:
        print("relayer: nothing to move (the house is in layers already)", file=sys.stderr)
        return 2
    for old, new in src + tst:
        print(f"git mv {old} {new}")
    if args.dry_run:
        return 0
    for package, doc in NEW_PACKAGES.items():
        folder = ROOT / "src/cga" / package
        folder.mkdir(exist_ok=True)
        init = folder / "__init__.py"
        if not init.exists():
            init.write_text(doc)
            _git("add", str(init.relative_to(ROOT)))
    for old, new in src + tst:
        target = ROOT / new
        target.parent.mkdir(parents=True, exist_ok=True)
        if new.startswith("tests/"):  # every test folder is a package, as tests/ is
            for folder in target.parents:
                if folder == ROOT / "tests":
                    break
                init = folder / "__init__.py"
                if not init.exists():
                    init.write_text("")
                    _git("add", str(init.relative_to(ROOT)))
        _git("mv", old, new)
        left = ROOT / old
        if left.is_dir() and all(p.name == "__pycache__" for p in left.iterdir()):
            shutil.rmtree(left)  # compiled files only: a folder left would be a namespace package
    # Paths relative to the package root (``cga/fast/``) and to the repository (``tests/fast/``).
    paths: dict[str, str] = {}
    for old, new in src:
        paths[old.removeprefix("src/")] = new.removeprefix("src/")
    for old, new in tst:
        paths[old] = new
    tests = {_test_module(o): _test_module(n) for o, n in tst if o.endswith(".py")}
    tests.update({o.replace("/", "."): n.replace("/", ".") for o, n in tst if not o.endswith(".py")})
    depth = {n: n.count("/") - o.count("/") for o, n in tst if n.endswith(".py")}
    changed = []
    for f in _tracked_text_files(ROOT):
        p = ROOT / f
        text = p.read_text(encoding="utf-8")
        out = rewrite(text, paths, tests)
        levels = depth.get(f) or next((n.count("/") - o.count("/") for o, n in tst
                                       if not n.endswith(".py") and f.startswith(n + "/")), 0)
        out = deepen(out, levels)
        if out != text:
            p.write_text(out, encoding="utf-8")
            changed.append(f)
    if changed:
        _git("add", *changed)
    print(f"moved {len(src)} modules or packages and {len(tst)} tests; rewrote references in {len(changed)} files")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
