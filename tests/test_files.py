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
