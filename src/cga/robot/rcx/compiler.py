"""Calling the real ``nqc`` (Debian package ``nqc``, 3.1) to compile and list NQC.

The compiler is an external program: every function here says what to install
when it is missing, and a compile error comes back with nqc's own message.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

__all__ = ["CompilerMissing", "CompileError", "find_tool", "compile_nqc", "list_nqc", "NQC_TARGETS"]

#: ``-T`` targets the exporter's programs are compiled for.
NQC_TARGETS = ("RCX", "RCX2")


class CompilerMissing(RuntimeError):
    """The external compiler is not installed."""


class CompileError(RuntimeError):
    """The compiler rejected the source; the message is the compiler's."""


def find_tool(name: str, package: str | None = None) -> str:
    """The path of ``name``, or :class:`CompilerMissing` saying how to install it."""
    path = shutil.which(name)
    if path is None:
        raise CompilerMissing(f"{name} is not installed (Debian/Ubuntu: apt-get install {package or name})")
    return path


def _run_nqc(source: str, args: list[str], target: str) -> tuple[subprocess.CompletedProcess[bytes], Path]:
    if target not in NQC_TARGETS:
        raise ValueError(f"target {target!r} is not one of {NQC_TARGETS}")
    nqc = find_tool("nqc")
    tmp = Path(tempfile.mkdtemp(prefix="cga-nqc-"))
    src = tmp / "program.nqc"
    src.write_text(source)
    proc = subprocess.run([nqc, f"-T{target}", *args, str(src)], capture_output=True, cwd=tmp, timeout=60)
    if proc.returncode != 0:
        shutil.rmtree(tmp, ignore_errors=True)
        message = (proc.stderr or proc.stdout).decode(errors="replace").strip()
        raise CompileError(f"nqc -T{target} failed: {message}")
    return proc, tmp


def compile_nqc(source: str, target: str = "RCX") -> bytes:
    """Compile NQC ``source`` with ``nqc -T<target> -O``; the ``.rcx`` file's bytes."""
    _, tmp = _run_nqc(source, ["-Oprogram.rcx"], target)
    try:
        return (tmp / "program.rcx").read_bytes()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def list_nqc(source: str, target: str = "RCX") -> str:
    """``nqc -T<target> -L``: the listing, an opcode a line with its bytes."""
    proc, tmp = _run_nqc(source, ["-L"], target)
    shutil.rmtree(tmp, ignore_errors=True)
    return proc.stdout.decode()
