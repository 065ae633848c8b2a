"""Writing results safely (cga.files): atomic, and with the mode the umask gives."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from cga.files import append_line, atomic_write_text


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o002, 0o664), (0o077, 0o600)])
def test_files_get_the_mode_the_umask_gives_as_other_tools_files_do(tmp_path: Path, umask: int, mode: int) -> None:
    # Issue 20, item 17: every file was 0600 (mkstemp's mode) whatever the umask.
    old = os.umask(umask)
    try:
        atomic_write_text(tmp_path / "a.txt", "x\n")
        atomic_write_text(tmp_path / "a.txt", "y\n")  # replaced: the new file's mode too
        append_line(tmp_path / "log.csv", "a,b\n")
        with open(tmp_path / "plain.txt", "w") as fh:  # what any other tool gets
            fh.write("z\n")
    finally:
        os.umask(old)
    for name in ("a.txt", "log.csv", "plain.txt"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == mode, name
    assert (tmp_path / "a.txt").read_text() == "y\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "log.csv", "plain.txt"]  # no temporary left


def test_the_fault_hook_stops_the_process_inside_the_write_it_names(tmp_path: Path) -> None:
    """CGA_FAULT_STOP_IN_WRITE=2 (what the kill tests use): the second atomic write has its
    temporary file written and is not renamed; the first is complete, the third never starts."""
    import signal
    import subprocess
    import sys

    code = ("import sys\nfrom cga.files import atomic_write_text\n"
            "for name in ('a', 'b', 'c'):\n    atomic_write_text(sys.argv[1] + '/' + name, name * 3)\n")
    env = {**os.environ, "CGA_FAULT_STOP_IN_WRITE": "2"}
    proc = subprocess.Popen([sys.executable, "-c", code, str(tmp_path)], env=env)
    try:
        _, status = os.waitpid(proc.pid, os.WUNTRACED)
        assert os.WIFSTOPPED(status) and os.WSTOPSIG(status) == signal.SIGSTOP
        temporary, *rest = sorted(p.name for p in tmp_path.iterdir())  # (".b.XXXX.tmp" sorts first)
        assert rest == ["a"] and (tmp_path / "a").read_text() == "aaa"
        assert temporary.startswith(".b.") and temporary.endswith(".tmp")
        assert (tmp_path / temporary).read_text() == "bbb"
    finally:
        proc.kill()
        proc.wait()
    assert not (tmp_path / "b").exists() and not (tmp_path / "c").exists()
