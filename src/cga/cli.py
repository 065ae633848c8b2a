"""The ``cga`` command: its arguments, and each command calling the library to do the work.

A command imports what it needs when it runs (the machine code, the experiment
machinery, the exporters, the compiled kernel with numba), and the module itself only
what parsing the arguments and reporting an error need, so that ``cga --help`` and the
quick commands (``decode``, ``show``) start at once and load no numba, scipy or
matplotlib (``tests/test_imports.py``).

Exit status: 0 success, 1 a check failed, 2 bad input (one line on stderr naming
the file and the line or key, no traceback).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from cga.errors import InputError, LimitError
from cga.experiments.folder import holding
from cga.experiments.pools import DependencyNotInstalled, open_executor

if TYPE_CHECKING:  # for the annotations only: ``cga --help`` imports what parsing needs, no more
    from cga.experiments.folder import FolderKind
    from cga.machine.program import Program
    from cga.experiments.recorded import Recorded
    from cga.tasks.robustness import Assessment
    from cga.world.robot import RobotModel

__all__ = ["main"]


def _robot(path: str | None) -> RobotModel:
    """The robot model in TOML file ``path``, or the paper's robot."""
    from cga.world.robotfile import load_robot
    from cga.world.robot import RobotModel

    return load_robot(path) if path else RobotModel()


_PROGRAM_HELP = "program file (.scm, .json or text) or run folder (its best program)"


def _add_recorded_options(p: argparse.ArgumentParser) -> None:
    """PROGRAM and what overrides its record: the options of simulate, verify and view."""
    p.add_argument("program", help=_PROGRAM_HELP)
    p.add_argument("--config", help="layout: 1, 2, 3 or a layout TOML file (default: the recorded one, else 1)")
    p.add_argument("--seed", type=int,
                   help="seed of the evaluation's random stream (default: the recorded key, else seed 0)")
    p.add_argument("--robot", metavar="FILE.toml", help="robot model (TOML) (default: the run's, else the paper's)")
    if p.prog.split()[-1] in ("simulate", "verify"):
        p.add_argument("--task", help="run in this task's trials (a built-in name or a task file) instead of "
                       "the layout: each trial's arena, key and noise")
        p.add_argument("--trial", type=int, metavar="N",
                       help="the trial (1-based) of a task's run or --task that --trajectory and --plot show, and "
                       "that verify checks (default: every trial for verify, trial 1 for the files)")


def _task_trials(args: argparse.Namespace, rec: Recorded):  # type: ignore[no-untyped-def]
    """The trials the program runs in, and the task's name (None: a layout's one
    trial): ``--task``'s (with the recorded robot), else those of the record."""
    if getattr(args, "task", None) is None:
        trials, name = rec.evaluated_in, rec.task.name if rec.task is not None else None
    else:
        if args.config is not None:
            raise InputError("command line", "--task", "a task has its own layouts; drop --config")
        from cga.tasks import load_task

        trials, name = load_task(args.task).trials(rec.robot), args.task
    trial = getattr(args, "trial", None)
    if trial is not None and not 1 <= trial <= trials.count:
        raise InputError("command line", "--trial", f"{trial} is not a trial of {name or rec.arena.name} "
                                                    f"(1 to {trials.count})")
    return trials, name


@contextmanager
def _robot_limits(path: str | None) -> Iterator[None]:
    """A robot-model value that the generated code cannot take, as an error naming
    the robot file (``--robot``) and the key."""
    try:
        yield
    except LimitError as exc:
        raise InputError(path or "the paper's robot model", f"key {exc.key!r}", exc.message) from None


def _exits(one: str) -> str:
    """What each exit status means, for a command's --help; ``one`` says what status 1 is."""
    return (f"exit status: 0 success, 1 {one}, 2 bad input (one line on stderr naming the file and the "
            "line or key, or the flag), 130 interrupted, 141 standard output closed (a pipe's reader quit)")


_RUN_FAILED = "the work failed (a worker died past its retries, or a results file could not be written)"
_STDOUT_FAILED = "standard output could not be written"


def _add_experiment_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--settings", metavar="FILE.toml", help="experiment settings (TOML); flags override it")
    p.add_argument("--seed", type=int, help="the one seed at the top (default 1)")
    p.add_argument("--generations", type=int, help="generations after generation 0 (default 350)")
    p.add_argument("--population", type=int, help="population size (default 64)")
    p.add_argument("--evaluator", choices=["fast", "reference"], help="evaluator (default fast)")
    p.add_argument("--no-memo", action="store_true",
                   help="simulate every evaluation, even one the fast evaluator's exact memo holds (same results, slower)")
    p.add_argument("--robot", metavar="FILE.toml", help="robot model (TOML) instead of the paper's robot")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="local worker processes, at least 1 (default: all cores)")
    p.add_argument("--out", type=Path, help="results folder (default results/<what>-seed<S>-<time>-<process id>)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run on a Dask cluster (pip install 'cga[dask]'); see docs/cluster.md")
    p.add_argument("--resume", metavar="DIR", type=Path,
                   help="continue the interrupted experiment in DIR, with the settings it was started with")


def _command(sub: argparse._SubParsersAction, name: str, summary: str, one: str) -> argparse.ArgumentParser:  # type: ignore[type-arg]
    """A subcommand whose --help gives its one-line summary, options and exit statuses."""
    # (argparse %-formats each help string: a literal % in a summary is written %%)
    return sub.add_parser(name, help=summary.rstrip(".").replace("%", "%%"), description=summary,
                          epilog=_exits(one))


def _add_check_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--check-trials", type=int, default=200, metavar="N",
                   help="trials of the check before download: the program in its own trials on the robot model "
                        "with noise (--robot's [noise] section from cga calibrate, else the noisy task's guesses); "
                        "0 skips it (default 200)")


def _parser() -> argparse.ArgumentParser:
    from importlib.metadata import version

    ap = argparse.ArgumentParser(prog="cga", description="Cyclic genetic algorithms that evolve multi-loop robot programs.")
    ap.add_argument("--version", action="version", version=f"cga {version('cga')}")
    sub = ap.add_subparsers(dest="command", required=True)

    p = _command(sub, "reproduce", "The paper's experiment: 3 configurations x 5 runs x 350 generations.", _RUN_FAILED)
    _add_experiment_options(p)
    p.add_argument("--runs", type=int, help="runs per configuration (default 5)")
    p.add_argument("--layouts", help="comma-separated layouts: 1,2,3 or TOML files (default 1,2,3)")
    p.add_argument("--baseline", type=int, help="random programs per configuration (default 22400; 0 for none)")
    p.add_argument("--tasks", help=_TASKS_HELP + "; paper-1..3 are the layouts 1..3, in place of --layouts")

    p = _command(sub, "sweep", "Many experiments from one TOML file: a folder per point, one table.", _RUN_FAILED)
    p.add_argument("sweep", metavar="SWEEP.toml", help="the sweep file (see docs/cluster.md)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="local worker processes, at least 1 (default: all cores)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on a Dask cluster")
    p.add_argument("--out", type=Path, help="results folder (default results/sweep-seed<S>-<time>-<process id>)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--resume", action="store_true", help="continue the interrupted sweep in --out")

    p = _command(sub, "compare", "A study: methods x tasks x runs at one budget, and its report (issue 12).",
                 _RUN_FAILED)
    p.add_argument("study", metavar="STUDY.toml", help="the study file (see cga.experiments.study, examples/compare/)")
    p.add_argument("--out", type=Path, help="results folder (default results/compare-seed<S>-<time>-<process id>)")
    p.add_argument("--resume", action="store_true", help="continue the interrupted study in --out")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="local worker processes, at least 1 (default: all cores)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on a Dask cluster")
    p.add_argument("--quick", action="store_true",
                   help="a small variant for tests and a first look: 2 runs of 128 evaluations per cell "
                   "(or the fewest above 128 that every method can spend exactly)")
    p.add_argument("--no-memo", action="store_true", help="simulate every evaluation (same results, slower)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")

    p = _command(sub, "evolve", "One run of the GA in one layout, or on one task.", _RUN_FAILED)
    _add_experiment_options(p)
    where = p.add_mutually_exclusive_group()
    where.add_argument("--config", help="layout: 1, 2, 3 or a layout TOML file (default 1)")
    where.add_argument("--task", help="task: a built-in name or a task TOML file (cga.tasks)")

    p = _command(sub, "robustness", "How often a program succeeds on a noisy robot or on unseen layouts "
                 "(a task's trials it was not evolved on), with a 95 % Wilson interval.", _STDOUT_FAILED)
    p.add_argument("program", help=_PROGRAM_HELP)
    p.add_argument("--task", required=True, help="task: noisy, unseen or any built-in name or task file")
    p.add_argument("--trials", type=int, default=200, help="trials, 1..100000 (default 200)")
    p.add_argument("--seed", type=int,
                   help="seed of the trials' draws (default: the seed the program's run recorded, else 0)")
    p.add_argument("--own-layout", action="store_true",
                   help="run in the program's recorded layout instead of the task's (a noisy task)")
    p.add_argument("--robot", metavar="FILE.toml", help="robot model (default: the recorded one)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="FILE.png", help="overlay the trials' tracks on the arena")

    p = _command(sub, "simulate", "Run one program, or a run's best program, once and print where it ended.",
                 _STDOUT_FAILED)
    _add_recorded_options(p)
    p.add_argument("--evaluator", choices=["fast", "reference"], default="fast",
                   help="evaluator (default fast, as evolve's; both give the same result)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--trajectory", metavar="FILE.csv", help="write the trajectory as CSV")
    p.add_argument("--plot", metavar="FILE.png",
                   help="plot the trajectory, in the format the suffix names (.png, .svg, .pdf, ...)")

    p = _command(sub, "view", "A replay of a program or run in the browser (one HTML file), or the front "
                 "page (index.html) of a results folder.", "the page could not be written")
    _add_recorded_options(p)
    p.add_argument("-o", "--output", metavar="FILE.html",
                   help="write here (default: the run folder's replay.html, else beside PROGRAM, its name "
                   "with .html)")

    p = _command(sub, "export", "Any program or cell as code for a robot: NQC (RCX), NXC (NXT) or Pybricks.",
                 _STDOUT_FAILED)
    p.add_argument("program", help=_PROGRAM_HELP)
    p.add_argument("--target", choices=["nqc", "nxc", "pybricks"], default="nqc", help="language (default nqc)")
    p.add_argument("-o", "--output", metavar="FILE", help="write here (default: standard output)")
    p.add_argument("--robot", metavar="FILE.toml", help="robot model (its turn time goes into the code)")
    p.add_argument("--hub", default="primehub",
                   help="pybricks: ev3, primehub or inventorhub (default primehub)")
    p.add_argument("--ports", metavar="FILE.toml", help="pybricks: ports and sensor kinds (see docs/deploy.md)")
    _add_check_options(p)
    p.add_argument("--min-success", type=float, metavar="P",
                   help="refuse the export (exit 2, nothing written) if the check's success rate is below P (0..1)")

    p = _command(sub, "verify", "Check the NQC export: the virtual RCX's trajectory against the simulator's.",
                 "the trajectories differ, or nqc or the virtual RCX failed")
    _add_recorded_options(p)
    p.add_argument("--rcx", metavar="FILE.rcx", help="run this compiled file instead of compiling the export")
    _add_check_options(p)

    p = _command(sub, "calibrate", "A robot model (TOML) from measurements of your robot (Section IV.A).",
                 _STDOUT_FAILED)
    p.add_argument("--programs", metavar="DIR", type=Path,
                   help="write the calibration programs (spin, straight, timing) as NQC into DIR")
    p.add_argument("--spin-wait", type=int, default=90, help="W of spin.nqc, ticks of 10 ms, 1..32767 (default 90)")
    p.add_argument("--spin-degrees", type=float, help="the angle spin.nqc turned the robot, degrees")
    p.add_argument("--straight-wait", type=int, default=200, help="W of straight.nqc, ticks, 1..32767 (default 200)")
    p.add_argument("--straight-cm", type=float, help="the distance straight.nqc drove the robot, cm")
    p.add_argument("--beam-angle", type=float, default=30.0,
                   help="angle between heading and each light sensor's beam, degrees (default 30)")
    p.add_argument("--timing-seconds", type=float,
                   help="seconds between timing.nqc's two tones (default: keep 3.2 ms per opcode)")
    p.add_argument("--measurements", metavar="FILE.toml",
                   help="repeated measurements (N straight runs, spins, light readings; see docs/deploy.md): the "
                        "model from their means and a [noise] section estimated from their spreads")
    p.add_argument("-o", "--output", metavar="FILE.toml", help="write the robot model here (default: stdout)")

    p = _command(sub, "show", "What a results folder is: its kind, settings, how far it got, what it holds.",
                 _STDOUT_FAILED)
    p.add_argument("folder", metavar="DIR", type=Path, help="a results folder")

    p = _command(sub, "decode", "Print a program as readable NQC-like text, or convert it, keeping its header.",
                 _STDOUT_FAILED)
    p.add_argument("program", help="program file (.scm, .json or text)")
    p.add_argument("--to", choices=["text", "scheme", "json"], default="text", help="output format (default text)")
    return ap


def _check_flags(args: argparse.Namespace) -> None:
    """Flags that are wrong whatever the files say, refused before anything is read or written."""
    from cga.experiments.pools import check_address

    for name, flag in (("output", "-o"), ("trajectory", "--trajectory"), ("plot", "--plot")):
        path = getattr(args, name, None)
        if path:
            _check_writable(path, flag)
    workers = getattr(args, "workers", None)
    if workers is not None and workers < 1:
        raise InputError("command line", "--workers", f"must be at least 1, got {workers}")
    if getattr(args, "scheduler", None) is not None:
        try:
            check_address(args.scheduler)
        except ValueError as exc:
            raise InputError("command line", "--scheduler", str(exc)) from None
    plot = getattr(args, "plot", None)
    if plot is not None:
        from cga.view.report import figure_format

        try:
            figure_format(plot)
        except ValueError as exc:
            raise InputError("command line", "--plot", str(exc)) from None


def _check_writable(path: str, flag: str) -> None:
    """``path``, a file a flag names, can be written: not a folder, in a folder that
    exists (none is made for it), and one that takes a new file (probed with a temporary
    file, removed at once, as the atomic write will make one there).  Every output of a
    command is checked so before any is written."""
    import tempfile

    from cga.experiments.folder import outside_results

    outside_results(path)
    target = Path(path)
    if target.is_dir():
        raise InputError(path, "", f"is a folder; {flag} names the file to write")
    parent = target.parent
    if not parent.is_dir():
        raise InputError(path, "", f"cannot be written: the folder {str(parent)!r} does not exist "
                                   "(create it first; cga makes no folder for a file it is given)")
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".probe", dir=parent)
    except OSError as exc:
        raise InputError(path, "", f"cannot be written: {exc.strerror or exc} (no new file can be made "
                                   f"in {str(parent)!r})") from None
    os.close(fd)
    os.unlink(probe)


_CHANGING_FLAGS = ("settings", "seed", "generations", "population", "evaluator", "robot", "runs", "layouts",
                   "baseline", "tasks", "task", "config")
_TASKS_HELP = ("comma-separated tasks: built-in names (paper-1, paper-2, paper-3, trap, unseen, noisy, wall-following, "
               "wall-coverage, "
               "and issue 19's paper-N-starts, unseen-starts, paper-1-45s, paper-2-55s, paper-3-45s, each also -plain) "
               "or task TOML files")


def _tasks(text: str | None) -> tuple[tuple[str, ...], tuple[str, ...]] | None:
    """``--tasks paper-2,unseen,mine.toml``: (layouts, tasks); a paper task is its layout."""
    if text is None:
        return None
    from cga.tasks import load_task

    names = tuple(s.strip() for s in text.split(","))
    if not all(names):
        raise InputError("command line", "--tasks", f"{text!r} has an empty name; {_TASKS_HELP}")
    twice = next((n for i, n in enumerate(names) if n in names[:i]), None)
    if twice is not None:
        raise InputError("command line", "--tasks", f"{twice!r} is given twice; give each task once")
    for name in names:
        load_task(name)  # a bad name or file: its one line now, before anything is written
    layouts = tuple(n.removeprefix("paper-") for n in names if n in ("paper-1", "paper-2", "paper-3"))
    return layouts, tuple(n for n in names if n not in ("paper-1", "paper-2", "paper-3"))


def _settings(args: argparse.Namespace, kind: FolderKind, **extra: object):  # type: ignore[no-untyped-def]
    from cga.experiments.experiment import ExperimentConfig, load_settings, replace_config
    from cga.experiments.folder import expect_kind

    if getattr(args, "resume", None):
        given = [f"--{f}" for f in _CHANGING_FLAGS if getattr(args, f, None) is not None]
        if given:
            raise InputError("command line", "", f"--resume continues with the folder's own settings; drop {', '.join(given)}")
        if args.out is not None:
            raise InputError("command line", "--out", f"--resume {args.resume} continues that folder; drop --out")
        expect_kind(args.resume, kind)
        path = args.resume / "settings.toml"
        if not path.exists():
            raise InputError(str(args.resume), "", "holds no settings.toml: it was stopped before it began; "
                                                   "run the command that started it again")
        return load_settings(path)
    config = load_settings(args.settings) if args.settings else ExperimentConfig()
    changes: dict[str, object] = {k: v for k, v in extra.items() if v is not None}
    for name in ("seed", "generations", "population", "evaluator"):
        value = getattr(args, name, None)
        if value is not None:
            changes[name] = value
    if args.robot:
        changes["robot"] = _robot(args.robot)
    try:
        return replace_config(config, **changes)
    except ValueError as exc:
        raise InputError("command line", "", str(exc)) from None


def _progress(quiet: bool, label: str):  # type: ignore[no-untyped-def]
    from cga.progress import Forecast, Progress
    from cga.view.report import count

    def make(total: int, runs: int, forecast: Forecast | None = None) -> Progress:
        return Progress(total, f"{label} ({count(runs, 'run')})", enabled=not quiet, forecast=forecast)

    return make


def _layouts(text: str | None) -> tuple[str, ...] | None:
    """``--layouts 1,2,maze.toml``: every name given, none empty."""
    if text is None:
        return None
    names = tuple(s.strip() for s in text.split(","))
    if not all(names):
        raise InputError("command line", "--layouts", f"{text!r} has an empty name; give layouts separated "
                                                      "by commas: 1, 2, 3 or TOML files")
    return names


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from cga.experiments.experiment import MemoTally, reproduce
    from cga.experiments.folder import REPRODUCE

    if args.tasks is not None and args.layouts is not None:
        raise InputError("command line", "--tasks", "give --layouts or --tasks, not both")
    tasks = _tasks(args.tasks)
    config = _settings(args, REPRODUCE, runs=args.runs, layouts=tasks[0] if tasks else _layouts(args.layouts),
                       tasks=tasks[1] if tasks else None, baseline_programs=args.baseline)
    out = _results_folder(args, config.seed, "reproduce")
    t0 = time.perf_counter()
    tally = MemoTally()
    with open_executor(1, args.scheduler) as executor:
        runs, baselines = reproduce(config, out, workers=max(1, args.workers),
                                    progress=_progress(args.quiet, "reproduce"), executor=executor,
                                    resume=args.resume is not None, memo=not args.no_memo,
                                    tally=tally)
    wall = time.perf_counter() - t0
    print((out / "summary.md").read_text())
    print((out / "configurations.md").read_text())
    reached = sum(r.reached for r in runs)
    print(f"{reached}/{len(runs)} runs reached the light; wall time {wall:.1f} s; results in {out}")
    if tally.line():
        print(tally.line())
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from cga.view.report import count
    from cga.experiments.sweep import load_sweep, run_sweep

    if args.resume and not args.out:
        raise InputError("command line", "--resume", "give the sweep's folder with --out")
    sweep = load_sweep(args.sweep)
    out = _results_folder(args, sweep.points[0].seed, "sweep")
    with open_executor(1, args.scheduler) as executor:
        run_sweep(sweep, out, workers=max(1, args.workers),
                  progress=_progress(args.quiet, f"sweep of {count(len(sweep.points), 'point')}"), executor=executor,
                  resume=args.resume)
    print((out / "sweep.md").read_text())
    print(f"results in {out}")
    return 0


@holding
def _cmd_evolve(args: argparse.Namespace) -> int:
    from cga.config import to_toml
    from cga.experiments.experiment import MemoTally, RunTask, claimed_tasks, evolve_run, open_folder, write_run
    from cga.files import atomic_write_text
    from cga.experiments.folder import EVOLVE
    from cga.progress import Progress
    from cga.tasks import load_task
    from cga.view.frontpage import write_front_page

    if args.task is not None and args.task in ("paper-1", "paper-2", "paper-3"):
        args.config, args.task = args.task.removeprefix("paper-"), None  # the paper's task is its layout
    if args.task is not None:
        load_task(args.task)  # a bad name or file: its one line now, before anything is written
    single = args.task is None and not args.resume
    config = _settings(args, EVOLVE, layouts=(args.config or "1",) if single else (),
                       tasks=(args.task,) if args.task else None, runs=1)
    name = (config.layouts or config.tasks)[0]
    out = _results_folder(args, config.seed, "evolve")
    taken, arenas = open_folder(config, out, EVOLVE, resume=args.resume is not None)
    taken.take()
    atomic_write_text(out / "settings.toml", to_toml(config))
    bar = Progress(config.ga.generations + 1, "evolve", enabled=not args.quiet)
    if config.tasks:
        found = claimed_tasks(taken)[name]  # the task as recorded when the folder was started
        task = RunTask(name, 0, 1, config, str(out), found.arenas()[0], not args.no_memo, found)
    else:
        task = RunTask(name, 0, 1, config, str(out), arenas[name], memo=not args.no_memo)
    if args.scheduler or args.workers <= 1:
        with open_executor(1, args.scheduler) as executor:
            if executor is None:
                output = evolve_run(task, tick=bar.advance)
            else:
                output = executor.submit(evolve_run, task).result()
    else:
        # One run: spread the individuals of each generation over threads (fast) or processes (reference).
        output = evolve_run(task, tick=bar.advance, workers=args.workers)
    result = write_run(out, output)
    write_front_page(out)
    ttl = "-" if result.time_to_light_s is None else f"{result.time_to_light_s:.1f} s"
    if task.task is not None:
        record = json.loads(output.files["task.json"])
        test = record["test"]
        print(f"task {task.task.name}: training fitness {result.fitness:.1f} ({task.task.trials().combined}); "
              f"test: {test['successes']}/{test['trials']} "
              f"trials succeeded ({test['success_rate']:.0%}, 95 % CI {test['wilson_95'][0]:.0%}-"
              f"{test['wilson_95'][1]:.0%}); results in {out}")
    else:
        print(f"final best fitness {result.fitness:.1f} at ({result.x:.2f}, {result.y:.2f}); "
              f"reached the light: {'yes' if result.reached else 'no'} ({ttl}); results in {out}")
    tally = MemoTally()
    tally.add(output)
    if tally.line():
        print(tally.line())
    return 0


def _recorded(args: argparse.Namespace) -> Recorded:
    """What ``PROGRAM --config --robot --seed`` name: the program with its recorded
    layout, robot and key, each unless the command line gives it."""
    from cga.experiments.recorded import load_recorded

    return load_recorded(args.program, args.config, args.robot, args.seed)


def _key_words(rec: Recorded, seed: int | None) -> str:
    return f"seed {seed or 0}" if not rec.key_recorded else f"recorded key {rec.key}"


def _emit(text: str, output: str | None) -> None:
    """Write ``text`` atomically to ``output``, or to standard output."""
    from cga.files import atomic_write_text

    if not output:
        sys.stdout.write(text)
        return
    with _writing(output):
        atomic_write_text(output, text)


@contextmanager
def _writing(path: str) -> Iterator[None]:
    """A file the user named that cannot be written is bad input naming it (exit 2)."""
    try:
        yield
    except OSError as exc:
        raise InputError(path, "", f"cannot be written: {exc.strerror or exc}") from None


def _cmd_simulate(args: argparse.Namespace) -> int:
    from cga.machine.executor import run_program
    from cga.view.report import plot_trajectory, trajectory_csv

    rec = _recorded(args)
    arena, robot, key = rec.arena, rec.robot, rec.key
    trials, name = _task_trials(args, rec)
    if name is not None or trials.count > 1 or trials.walls or rec.reactive:
        return _simulate_task(args, rec, trials, name)
    program = _machine_code_only(rec, "simulate")
    if args.evaluator == "fast":
        from cga.scoring.fast import FastEvaluator
        from cga.scoring.trials import Trials
        from cga.world.noise import Noise

        result = FastEvaluator(Trials((arena,), robot, rec.noise or Noise(),
                                      "wall-following" if rec.walls else "paper")).run(program, key, record=True)
    else:
        result = run_program(program, arena, robot, key, record=True, noise=rec.noise, walls=rec.walls)
    if args.trajectory:
        _emit(trajectory_csv(result), args.trajectory)
    if args.plot:
        with _writing(args.plot):
            plot_trajectory(result, arena, robot, args.plot, f"{Path(args.program).name} in {arena.name}")
    if args.json:
        print(json.dumps({**result.summary(), "seed": args.seed, "key": key, "config": rec.layout}))
    else:
        ttl = "never" if result.time_to_light_s is None else f"{result.time_to_light_s:.2f} s"
        end = "halted" if result.halted else "timer expired"
        print(f"final position ({_units(result.x)}, {_units(result.y)}), heading {result.heading_deg:.1f} deg, "
              f"fitness {result.fitness:.1f}\nmin distance to the light {result.min_distance:.2f}, "
              f"reached the light: {ttl}; {end} at {result.elapsed_s:.2f} s")
    return 0


def _units(v: float, digits: int = 2) -> str:
    """A coordinate to ``digits`` decimals (units).  A robot pressed against the wall at 0 may
    stand a rounding error beyond it (-8.8e-14, inside the motion's tolerance ``EPS``), which
    would print as "-0.00": a value that rounds to zero prints as 0.00."""
    return f"{round(v, digits) + 0.0:.{digits}f}"


def _simulate_task(args: argparse.Namespace, rec: Recorded, trials, name: str | None) -> int:  # type: ignore[no-untyped-def]
    """``cga simulate`` of a task's run, a study's cell or ``--task``: the task's fitness
    (the trials' fitnesses combined, what the run recorded) first, then each trial."""
    import numpy as np

    from cga.experiments.recorded import replayed
    from cga.scoring.trials import run_trials

    shown = (args.trial or 1) - 1
    record = bool(args.trajectory or args.plot)
    if args.evaluator == "reference" or rec.reactive:
        runs = run_trials(rec.program, trials, rec.key, record=record)
    else:
        from cga.scoring.fast import FastEvaluator

        fast = FastEvaluator(trials, memo=False)
        program = _machine_code_only(rec, "simulate")
        runs = [fast.run(program, rec.key, trial=t, record=record and t == shown) for t in range(trials.count)]
    done = replayed(rec.program, trials, rec.key, runs=runs)
    label = name or rec.arena.name
    if args.trajectory:
        from cga.view.report import trajectory_csv

        _emit(trajectory_csv(runs[shown]), args.trajectory)
    if args.plot:
        from cga.view.report import plot_trajectory

        with _writing(args.plot):
            plot_trajectory(runs[shown], trials.arenas[shown], trials.robot, args.plot,
                            f"{Path(args.program).name}, trial {shown + 1} of {trials.count} of {label}",
                            trials.trial_words(runs[shown]))
    ok = np.array(done.success)
    if args.json:
        print(json.dumps({"task": label, "fitness": done.fitness, "key": rec.key, "combine": trials.combine,
                          "fitness_function": trials.fitness, "successes": int(ok.sum()), "trials": [
                              {**r.summary(), "fitness": f, "success": s}
                              for r, f, s in zip(runs, done.trial_fitness, done.success)]}))
        return 0
    many = f"{trials.combined}, " if trials.count > 1 else ""
    what = trials.fitness_words
    print(f"{label}: fitness {done.fitness:.1f} ({many}{what}); {int(ok.sum())}/{trials.count} trials succeeded")
    for t, (r, f, s) in enumerate(zip(runs, done.trial_fitness, done.success)):
        print(f"trial {t + 1} ({trials.arenas[t].name}): final position ({_units(r.x)}, {_units(r.y)}), "
              f"trial fitness {f:.1f}, {'succeeded' if s else 'failed'}")
    if args.trajectory or args.plot:
        print(f"trajectory of trial {shown + 1} of {trials.count} written")
    return 0


def _cmd_robustness(args: argparse.Namespace) -> int:
    import dataclasses

    from cga.tasks.robustness import assess
    from cga.tasks import load_task

    if not 1 <= args.trials <= 100_000:
        raise InputError("command line", "--trials", f"{args.trials} is not between 1 and 100,000")
    if args.seed is not None and args.seed < 0:
        raise InputError("command line", "--seed", f"{args.seed} is negative; a seed is a whole number from 0")
    rec = _recorded(argparse.Namespace(program=args.program, config=None, robot=args.robot, seed=None))
    task = load_task(args.task)
    if args.own_layout and task.generator is not None:
        raise InputError("command line", "--own-layout", f"task {args.task!r} is judged on its hidden test layouts, "
                                                         "which --own-layout would replace; drop --own-layout")
    if args.seed is None:  # the run's own seed, the one its summary's robustness columns used
        recorded = rec.meta.get("seed")
        args.seed = recorded if isinstance(recorded, int) and not isinstance(recorded, bool) and recorded >= 0 else 0
    try:
        judged, runs = assess(rec.program, task, rec.robot, args.trials, args.seed,
                              rec.arena if args.own_layout else None, record=bool(args.plot))
    except ValueError as exc:  # more trials than the task has test layouts
        raise InputError("command line", "--trials", str(exc)) from None
    if args.own_layout:
        judged = dataclasses.replace(judged, task=f"{judged.task} in {rec.arena.name}")
    if args.plot:
        from cga.view.report import figure_format, plot_tracks
        from cga.tasks.robustness import assessment_trials
        from cga.scoring.trials import trial_table

        try:
            figure_format(args.plot)
        except ValueError as exc:
            raise InputError("command line", "--plot", str(exc)) from None
        spec = assessment_trials(task, rec.robot, args.trials, rec.arena if args.own_layout else None)
        table = trial_table([runs or []])
        ok = spec.trial_success(table["time_to_light"], table[spec.wall_field])[0]
        with _writing(args.plot):
            plot_tracks(runs or [], spec.arenas, spec.robot, args.plot,
                        f"{Path(args.program).name} on {args.task}: {judged.success.text()}", list(ok))
    if args.json:
        print(json.dumps({**judged.summary(), "program": str(args.program)}))
    else:
        print(judged.text())
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from cga.config import load_toml
    from cga.robot.export import export
    from cga.robot.export.pybricks import setup_for
    from cga.experiments.recorded import load_recorded

    rec = load_recorded(args.program, robot=args.robot)
    setup = None
    if args.target == "pybricks":
        setup = setup_for(args.hub, load_toml(args.ports) if args.ports else None, args.ports or "--hub")
    elif args.ports or args.hub != "primehub":
        raise InputError("command line", "--hub/--ports", "only apply to --target pybricks")
    if args.min_success is not None and not 0.0 <= args.min_success <= 1.0:
        raise InputError("command line", "--min-success", f"{args.min_success:g} is not a share between 0 and 1")
    with _robot_limits(args.robot):
        text = export(rec.program, args.target, rec.meta, rec.robot, setup, str(rec.source))
    judged, words = _download_check(rec, args.robot, args.check_trials)
    if args.min_success is not None:
        if judged is None:
            raise InputError("command line", "--min-success", "needs the check: drop --check-trials 0")
        if judged.success.rate < args.min_success:
            raise InputError(str(rec.source), "", f"{words}: below --min-success {args.min_success:g}; "
                                                  "nothing written")
    if judged is not None:
        print(words, file=sys.stderr)  # standard output may be the program itself
    _emit(text, args.output)
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from cga.randomness import trial_key
    from cga.robot.rcx.compiler import CompileError, CompilerMissing
    from cga.robot.rcx.image import load_rcx
    from cga.robot.rcx.verification import TOLERANCE, verify
    from cga.robot.rcx.vm import VMError

    rec = _recorded(args)
    _rcx_only(rec)
    image = load_rcx(args.rcx) if args.rcx else None
    trials, name = _task_trials(args, rec)
    picked = range(trials.count) if args.trial is None else (args.trial - 1,)
    agree = True
    for t in picked:  # every trial of a task (or the one --trial names): its arena, key and noise
        arena, key = trials.arenas[t], trial_key(rec.key, t)
        try:
            with _robot_limits(args.robot):
                v = verify(rec.program, arena, trials.robot, key, image, trials.noise)
        except CompilerMissing as exc:
            print(f"cga: {exc}", file=sys.stderr)
            return 2
        except (CompileError, VMError) as exc:
            print(f"cga: {exc}", file=sys.stderr)
            return 1
        which = f"trial {t + 1} of {trials.count} of {name}, " if name is not None else ""
        print(f"{args.program} in {arena.name}, {which}{_key_words(rec, args.seed)}: {v.motions} motions compared, "
              f"{v.opcodes} RCX opcodes run")
        print(f"max deviation: position {v.max_position:.3g} units, heading {v.max_heading_deg:.3g} deg "
              f"(tolerance {TOLERANCE:g})")
        print(f"simulator: ({_units(v.reference.x, 4)}, {_units(v.reference.y, 4)}) at {v.reference.elapsed_s:.2f} s; "
              f"virtual RCX: ({_units(v.rcx.x, 4)}, {_units(v.rcx.y, 4)}) at {v.rcx.elapsed_s:.2f} s")
        if v.divergence:
            print(f"diverged: {v.divergence}")
        agree = agree and v.ok
    judged, words = _download_check(rec, args.robot, args.check_trials)
    if judged is not None:
        print(words)
    print("agree" if agree else "DIFFER")
    return 0 if agree else 1


def _machine_code_only(rec: Recorded, command: str) -> Program:
    """The recorded machine-code program, for the runners that take machine code only
    (``simulate``'s single trial and its fast evaluator); a reactive controller (a
    study's cell) goes to the trials' reference runner instead, and is refused here in
    one line."""
    from cga.controllers.reactive import ReactiveController

    if isinstance(rec.program, ReactiveController):
        raise InputError(str(rec.source), "", f"holds a reactive controller (a study cell of a method that "
                                              f"evolves sensor-state segments or a network); this path of "
                                              f"cga {command} runs the machine-code chromosome only")
    return rec.program


def _download_check(rec: Recorded, robot: str | None, count: int) -> tuple[Assessment | None, str]:
    """The check before download (issue 23): the success rate of ``rec`` in its own
    trials on the robot model in use, with ``robot``'s measured noise, else the
    ``noisy`` task's guesses; and the words that say which.  None for ``count`` 0."""
    from cga.world.robotfile import load_robot_noise
    from cga.tasks.robustness import on_robot
    from cga.tasks import load_task

    if not 0 <= count <= 100_000:
        raise InputError("command line", "--check-trials", f"{count} is not between 0 and 100,000")
    if count == 0:
        return None, ""
    noise = load_robot_noise(robot) if robot else None
    words = f"the noise measured in {robot}" if noise is not None else \
        "noise GUESSED (the noisy task's magnitudes, docs/model.md item 37; measure yours: cga calibrate)"
    judged = on_robot(rec.program, rec.evaluated_in, noise or load_task("noisy").noise, count)
    return judged, (f"check before download: {judged.success.text()} trials succeeded, in {rec.where()} on the "
                    f"robot model with {words}")


def _rcx_only(rec: Recorded) -> None:
    """``verify`` runs NQC on the virtual RCX: a policy table (a network's cell) is refused in one line."""
    from cga.controllers.reactive import ReactiveController
    from cga.robot.export.reactive import refusal

    why = refusal(rec.program, "nqc") if isinstance(rec.program, ReactiveController) else None
    if why is not None:
        raise InputError(str(rec.source), "", f"holds a reactive controller that cga verify cannot check on the "
                                              f"virtual RCX: {why}")


def _cmd_view(args: argparse.Namespace) -> int:
    from cga.files import atomic_write_text
    from cga.experiments.replays import view_folder
    from cga.view.replay import record_replay, replay_page

    folder = Path(args.program)
    overrides = [f"--{f}" for f in ("config", "seed", "robot") if getattr(args, f) is not None]

    def shown(page: Path, written: list[Path], t0: float) -> int:
        # A results folder's pages: those missing are written (never in an unfinished folder), none rewritten.
        if written:
            print(f"wrote {len(written)} missing page{'s' if len(written) != 1 else ''} in "
                  f"{time.perf_counter() - t0:.2f} s: {', '.join(map(str, written))}")
        print(f"{page}{'' if written else ' (written before; nothing changed)'}")
        return 0

    t0 = time.perf_counter()
    if any((folder / name).is_file() for name in ("summary.csv", "sweep.csv", "comparison.csv")):
        if overrides or args.output:
            raise InputError("command line", "", f"a results folder is shown as recorded; drop "
                                                 f"{', '.join(overrides + (['-o'] if args.output else []))}")
        return shown(*view_folder(folder), t0)
    rec = _recorded(args)
    if rec.folder is not None and not overrides and not args.output:
        # A run folder (or its best program) as recorded: the page the run wrote, and a cga evolve
        # folder's front page; a missing one is written, except in an unfinished folder.
        return shown(*view_folder(rec.folder, front=(rec.folder / "settings.toml").is_file()), t0)
    from dataclasses import replace

    from cga.view.replay import task_words

    # Beside the program; but a results folder never gets a new file: a run's program seen with other
    # settings goes to the current directory.
    out = Path(args.output) if args.output else \
        Path(rec.source.stem + ".html") if rec.folder is not None else rec.source.with_suffix(".html")
    name = rec.folder.name if rec.folder is not None else rec.source.name
    title = f"{name} in {rec.arena.name}, {_key_words(rec, args.seed)}"
    replay = record_replay(name, rec.program, rec.arena, rec.robot, rec.key, noise=rec.noise, walls=rec.walls)
    if rec.task is not None:
        replay = replace(replay, task=task_words(rec.task.name, rec.evaluated_in, rec.replay().fitness))
    if not args.output:
        _check_writable(str(out), "-o")   # the page's default place, checked as -o is (outside results folders)
    atomic_write_text(out, replay_page(title, rec.arena, rec.robot, [replay]))
    print(f"wrote {out}")
    return 0


def _calibrate_measured(args: argparse.Namespace) -> int:
    """``cga calibrate --measurements FILE``: the model and its estimated noise, each with its interval."""
    from cga.robot.calibration import calibrate_measured, load_measurements
    from cga.config import to_toml
    from cga.tasks import load_task

    given = [f"--{f.replace('_', '-')}" for f in ("spin_degrees", "straight_cm", "timing_seconds", "programs")
             if getattr(args, f) is not None]
    if given:
        raise InputError("command line", "--measurements", f"the file holds the measurements; drop {', '.join(given)}")
    m = load_measurements(args.measurements)
    robot, noise, estimates = calibrate_measured(m, load_task("noisy").noise, path=args.measurements)
    lines = [f"# cga robot model from cga calibrate --measurements {args.measurements}: the means of "
             f"{len(m.spin_degrees)} spins and {len(m.straight_cm)} straight runs;",
             f"# forward speed {robot.forward_speed_cm_s:.2f} cm/s. Use it with --robot FILE (its [noise] is the "
             "check before download's, and a task's with noise = \"FILE\").",
             "# [noise]: standard deviations (docs/model.md item 81), each with its 95 % interval:"]
    lines += [f"#   {k} = {e.value:.4g} ({e.low:.4g} to {e.high:.4g}): {e.how}" for k, e in estimates.items()]
    lines.append(f"#   not measured, the noisy task's guesses (docs/model.md item 37): "
                 f"{', '.join(k for k in ('opcode_jitter', 'start_position', 'start_heading_deg'))}")
    _emit("\n".join(lines) + "\n" + to_toml(robot) + "\n" + to_toml(noise, "noise"), args.output)
    return 0


def _cmd_calibrate(args: argparse.Namespace) -> int:
    from cga.robot.calibration import Measurements, calibrate, calibration_programs
    from cga.config import to_toml
    from cga.files import atomic_write_text

    if args.measurements:
        return _calibrate_measured(args)
    try:
        if args.programs:
            from cga.experiments.folder import outside_results

            outside_results(args.programs)
            programs = calibration_programs(args.spin_wait, args.straight_wait)
            args.programs.mkdir(parents=True, exist_ok=True)
            for name, text in programs.items():
                atomic_write_text(args.programs / name, text)
            print(f"wrote spin.nqc, straight.nqc and timing.nqc to {args.programs}; run them on the robot "
                  f"(nqc -TRCX -d FILE), measure, then: cga calibrate --spin-wait {args.spin_wait} "
                  f"--straight-wait {args.straight_wait} --spin-degrees D --straight-cm C "
                  f"[--timing-seconds S] -o robot.toml")
            if args.spin_degrees is None and args.straight_cm is None:
                return 0
        if args.spin_degrees is None or args.straight_cm is None:
            raise InputError("command line", "--spin-degrees/--straight-cm", "both measurements are needed")
        m = Measurements(args.spin_wait, args.spin_degrees, args.straight_wait, args.straight_cm,
                         args.beam_angle, args.timing_seconds)
        robot = calibrate(m)
    except LimitError as exc:
        raise InputError("command line", "--" + exc.key.replace("_", "-"), exc.message) from None
    except InputError:
        raise
    except ValueError as exc:
        raise InputError("command line", "", str(exc)) from None
    head = (f"# cga robot model from cga calibrate: spin.nqc Wait({m.spin_wait_ticks}) turned "
            f"{m.spin_degrees:g} deg; straight.nqc Wait({m.straight_wait_ticks}) drove {m.straight_cm:g} cm;\n"
            f"# beam angle {m.beam_angle_deg:g} deg; timing "
            f"{'not measured (3.2 ms per opcode)' if m.timing_seconds is None else f'{m.timing_seconds:g} s'}.\n"
            f"# Forward speed {robot.forward_speed_cm_s:.2f} cm/s; use it with --robot FILE.\n")
    _emit(head + to_toml(robot), args.output)
    return 0


def _cmd_decode(args: argparse.Namespace) -> int:
    from cga.machine.programfile import load_program_meta, save_formats

    program, meta = load_program_meta(args.program)
    sys.stdout.write(save_formats(program, meta)[{"text": ".txt", "scheme": ".scm", "json": ".json"}[args.to]])
    return 0


def _cmd_show(args: argparse.Namespace) -> int:
    from cga.experiments.show import describe

    print("\n".join(describe(args.folder)))
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from cga.experiments.comparison import compare
    from cga.experiments.study import load_study, quick

    if args.resume and not args.out:
        raise InputError("command line", "--resume", "give the study's folder with --out")
    config = load_study(args.study)
    if args.quick:
        config = quick(config, args.study)
    out = _results_folder(args, config.seed, "compare")
    with open_executor(1, args.scheduler) as executor:
        report = compare(config, out, workers=args.workers, progress=_progress(args.quiet, "compare"),
                         executor=executor, resume=args.resume, memo=not args.no_memo)
    print(report.read_text().split("\n## Seeds")[0])
    print(f"results in {out}")
    return 0


def _results_folder(args: argparse.Namespace, seed: int, what: str) -> Path:
    """A command's results folder: ``--resume DIR``, ``--out``, or a fresh default name;
    kept in ``args.results`` for the messages of :func:`_what_is_kept`."""
    from cga.experiments.experiment import run_folder_default
    from cga.experiments.folder import outside_results

    resume = args.resume if isinstance(args.resume, Path) else None
    args.results = resume or args.out or run_folder_default(Path("results"), seed, what)
    if not args.resume:
        outside_results(args.results, itself=False)   # the folder itself is claimed (cga.experiments.folder.claim)
    return args.results


def _what_is_kept(args: argparse.Namespace) -> str:
    """After a failure: what the results folder keeps and how to go on, for an
    unfinished folder of this command; nothing where no folder was begun, or where
    it is finished (never a ``--resume`` of a finished folder)."""
    from cga.experiments.folder import KINDS, next_step, read_marker

    folder: Path | None = getattr(args, "results", None)
    if folder is None or not folder.is_dir():
        return ""
    try:
        marker = read_marker(folder)
    except InputError:
        return ""
    if marker is None or (folder / KINDS[marker.kind].finished).exists():
        return ""
    return f"; what is done is kept in {folder} ({next_step(folder, KINDS[marker.kind])})"


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``cga`` console script."""
    args = _parser().parse_args(argv)
    experiment = args.command in ("reproduce", "sweep", "evolve", "compare")
    commands = {"reproduce": _cmd_reproduce, "sweep": _cmd_sweep, "evolve": _cmd_evolve, "compare": _cmd_compare,
                "simulate": _cmd_simulate, "decode": _cmd_decode, "export": _cmd_export,
                "verify": _cmd_verify, "calibrate": _cmd_calibrate, "view": _cmd_view, "show": _cmd_show,
                "robustness": _cmd_robustness}
    try:
        _check_flags(args)
        status = commands[args.command](args)
        sys.stdout.flush()
        return status
    except BrokenPipeError:
        from cga.files import stdout_closed

        return stdout_closed()
    except InputError as exc:
        print(f"cga: {exc}", file=sys.stderr)
        return 2
    except DependencyNotInstalled as exc:
        print(f"cga: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:
        from cga.experiments.experiment import WorkerFailure

        if not isinstance(exc, WorkerFailure):
            raise
        print(f"cga: {exc}{_what_is_kept(args)}", file=sys.stderr)
        return 1
    except OSError as exc:
        where = exc.filename or ("the results folder" if experiment else "a file")
        print(f"cga: cannot write {where}: {exc.strerror or exc}{_what_is_kept(args)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"cga: interrupted{_what_is_kept(args)}", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
