"""Small helpers for tests: programs from assembler text, and `cga` commands run in forked processes (killed where a test needs)."""

from __future__ import annotations

import functools
import os
import signal
import subprocess
import time
from pathlib import Path
from types import ModuleType
from typing import IO

from cga.machine.assembly import parse_text
from cga.machine.program import Program


def asm(text: str) -> Program:
    """Assemble ``text`` (genes not given are once-through Null genes)."""
    return parse_text(text, "<test>")


def load_tool(name: str) -> ModuleType:
    """The script ``tools/<name>.py`` as a module (the tools are scripts, not a package)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, Path(__file__).parents[1] / "tools" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def require_tool(name: str) -> str:
    """The path of an external tool (nqc, nbc); skip the test if it is missing, unless
    ``CGA_REQUIRE_TOOLS=1`` (as CI sets it), which makes a missing tool a failure."""
    import os
    import shutil

    import pytest

    path = shutil.which(name)
    if path is None:
        if os.environ.get("CGA_REQUIRE_TOOLS") == "1":
            pytest.fail(f"{name} is not installed, and CGA_REQUIRE_TOOLS=1")
        pytest.skip(f"{name} is not installed (apt-get install {name})")
    return path


def listed_opcodes(source: str, target: str = "RCX") -> list[str]:
    """The opcode names of ``nqc -L``'s listing of NQC ``source``, in address order."""
    from cga.robot.rcx.compiler import list_nqc

    return [line.split()[1] for line in list_nqc(source, target).splitlines() if line[:3].isdigit()]


def small_experiment():  # type: ignore[no-untyped-def]
    """A tiny experiment (2 runs of 2 layouts, 3 generations of 12, 100 random programs, seed 7)."""
    from cga.experiments.experiment import ExperimentConfig, replace_config

    return replace_config(ExperimentConfig(), runs=2, layouts=("1", "2"), generations=3, population=12,
                          baseline_programs=100, seed=7)


@functools.cache
def warm_for_forks() -> None:
    """Give this process, once, what every ``cga`` command's process loads before it
    works: the CLI's modules, pyplot (0.9 s to import), the machine-code kernels loaded
    from numba's cache, and ``unseen``'s 200 hidden test layouts that judge every run
    (0.6 s to generate).  All of them are caches of pure functions, so a forked command
    computes exactly what a fresh one does; it only starts about 1 s sooner."""
    import numpy as np

    import cga.cli  # noqa: F401
    from cga.methods.ga import random_population
    from cga.scoring.fast import FastEvaluator
    from cga.tasks import load_task
    from cga.view.report import pyplot
    from cga.world.arena import load_layout

    pyplot()
    load_task("unseen").trials(test=True)
    fast = FastEvaluator(load_layout(2))
    pop = random_population(np.random.default_rng(0), 2)
    fast.raw(pop, np.zeros(2, dtype=np.uint64))
    fast.run(Program.from_array(pop[0]), 0, record=True)


class CliProcess:
    """``cga ARGS`` in a forked copy of the test process: a real process, which SIGKILL
    stops wherever it is (inside a write, between generations), but without a fresh
    interpreter's start-up (imports and the compiled kernels' load, about 1.5 s, which was
    most of each kill of the kill -9 tests), and from a parent warmed once
    (:func:`warm_for_forks`), so without a first command's loads either.  It quacks like :class:`subprocess.Popen`
    as far as the tests use it (``pid``, ``poll``, ``wait``, ``send_signal``,
    ``returncode``, ``stderr.read()``); its stdout and stderr go to files, read with
    :meth:`output`.

    The child touches no file descriptor of the parent's (pytest-xdist talks to its
    workers over stdin and stdout): it points 0, 1 and 2 elsewhere first and leaves
    with ``os._exit``, so no exit handler of the parent runs in it."""

    def __init__(self, args: list[str], env: dict[str, str] | None = None, cwd: str | None = None) -> None:
        import os
        import sys
        import tempfile

        warm_for_forks()
        self._out, self._err = tempfile.TemporaryFile(), tempfile.TemporaryFile()
        self.returncode: int | None = None
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the child: run the command, never return into pytest
            code = 1
            try:
                os.setpgid(0, 0)  # its own process group, with the pool workers it starts
                null = os.open(os.devnull, os.O_RDONLY)
                os.dup2(null, 0)
                os.dup2(self._out.fileno(), 1)
                os.dup2(self._err.fileno(), 2)
                sys.stdin = open(0, closefd=False)
                sys.stdout = open(1, "w", closefd=False)
                sys.stderr = open(2, "w", closefd=False)
                if env is not None:
                    os.environ.clear()
                    os.environ.update(env)
                if cwd is not None:
                    os.chdir(cwd)
                from cga.cli import main

                code = main(list(args))
            except SystemExit as exc:
                code = 0 if exc.code is None else exc.code if isinstance(exc.code, int) else 1
            except BaseException:
                import traceback

                traceback.print_exc()
            finally:
                try:
                    sys.stdout.flush()
                    sys.stderr.flush()
                finally:
                    os._exit(code)
        self.pid = pid
        self.stderr = _Reader(self._err)

    def poll(self) -> int | None:
        """The exit status once the process has ended (-N after signal N), else None."""
        import os

        if self.returncode is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        """Wait until the process ends; :class:`subprocess.TimeoutExpired` after ``timeout`` s."""
        import os
        import subprocess
        import time

        if timeout is None:
            if self.returncode is None:
                self.returncode = os.waitstatus_to_exitcode(os.waitpid(self.pid, 0)[1])
            return self.returncode
        end = time.monotonic() + timeout
        while self.poll() is None:
            if time.monotonic() > end:
                raise subprocess.TimeoutExpired(["cga"], timeout)
            time.sleep(0.005)
        assert self.returncode is not None
        return self.returncode

    def send_signal(self, sig: int) -> None:
        """Send ``sig`` to the command's own process (its pool workers, if any, live on)."""
        import os

        if self.poll() is None:
            os.kill(self.pid, sig)

    def kill_group(self) -> None:
        """SIGKILL the command and every process it started (its process group), as a
        job scheduler or a lost machine stops a job, and wait for the command."""
        import os

        try:
            os.killpg(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.wait()

    def output(self) -> tuple[str, str]:
        """What the process wrote to stdout and stderr, once it has ended."""
        self.wait()
        return _Reader(self._out).read().decode(), self.stderr.read().decode()


class _Reader:
    """A temporary file read from its start (``proc.stderr.read()``, as of a pipe)."""

    def __init__(self, fh: IO[bytes]) -> None:
        self._fh = fh

    def read(self) -> bytes:
        self._fh.seek(0)
        return self._fh.read()


def run_cli(args: list[str], cwd: str | Path | None = None, check: bool = False) -> subprocess.CompletedProcess[str]:
    """``cga ARGS`` run to its end in a forked process (:class:`CliProcess`), as
    ``subprocess.run(..., capture_output=True, text=True)`` returns it; ``check`` fails
    the test on a non-zero status."""
    proc = CliProcess(args, cwd=None if cwd is None else str(cwd))
    out, err = proc.output()
    code = proc.wait()
    assert code == 0 or not check, err
    return subprocess.CompletedProcess(["cga", *args], code, out, err)


def progress_files(out: Path) -> set[tuple[str, int]]:
    """The checkpoints and finished runs under ``out``, with their modification times:
    what shows that a run made progress (files may vanish meanwhile)."""
    seen = set()
    for p in _files(out):
        if p.name.startswith("checkpoint") or p.name == "run.json":
            try:
                seen.add((str(p), p.stat().st_mtime_ns))
            except FileNotFoundError:
                pass
    return seen


def _files(out: Path) -> list[Path]:
    """The files under ``out`` now, ``[]`` if it does not exist. ``os.walk`` passes over a
    folder that a running command removes meanwhile, where ``Path.rglob`` raises."""
    return [Path(top, name) for top, _, names in os.walk(out) for name in names]


def temporaries(out: Path) -> set[str]:
    """The temporary files of atomic writes under ``out`` (names are unique per write)."""
    return {str(p) for p in _files(out) if p.name.startswith(".") and p.name.endswith(".tmp")}


def stop_in_write(write: int) -> dict[str, str]:
    """The environment of a command that stops itself (SIGSTOP) inside its ``write``-th
    atomic write, after the temporary file is written and before the rename
    (:data:`cga.files.FAULT_STOP_IN_WRITE`; 0: it never stops)."""
    from cga.files import FAULT_STOP_IN_WRITE

    env = dict(os.environ)
    env.pop(FAULT_STOP_IN_WRITE, None)
    if write:
        env[FAULT_STOP_IN_WRITE] = str(write)
    return env


def kill_after_progress(proc: CliProcess, out: Path, inside_write: bool, delay: float) -> bool:
    """SIGKILL the command where the kill must land: ``inside_write``, once a temporary
    file of an atomic write shows under ``out`` (started with :func:`stop_in_write`, the
    command stops inside that write, so the kill lands there for certain); otherwise
    ``delay`` seconds after it next wrote a checkpoint or a run, once no write is under way.
    False if it finished first.  The kill stops the command's pool workers too.  Killing relative to progress, not to the wall clock,
    keeps the test meaningful however fast the machine is."""
    before, writes = progress_files(out), temporaries(out)
    deadline = time.monotonic() + 120.0
    while proc.poll() is None and time.monotonic() < deadline:
        if inside_write and temporaries(out) - writes:
            break
        if not inside_write and progress_files(out) - before:
            time.sleep(delay)
            while proc.poll() is None and temporaries(out) - writes:
                time.sleep(0.001)  # let the write under way end: this kill lands between writes
            break
        time.sleep(0.002)
    if proc.poll() is not None:
        return False
    # The whole group: a pool worker the command left behind would go on writing its
    # run folder while the test reads it.
    proc.kill_group()
    return True
