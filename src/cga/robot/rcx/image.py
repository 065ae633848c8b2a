"""The ``.rcx`` file that ``nqc -O`` writes: a header, code fragments, symbols.

Layout (all little-endian; ``../shared/reference/rcx-bytecode.md``):

* 12-byte header: ``RCXI``, u16 version 0x0102, u16 fragment count, u16 symbol
  count, u8 target (0 RCX, 1 CyberMaster, 2 Scout, 3 RCX2, 4 Spybotics, 5 Swan),
  u8 0;
* each fragment: u8 type (0 task, 1 subroutine), u8 number, u16 length, then the
  bytecode padded to a multiple of 4;
* each symbol: u8 type (0 task, 1 sub, 2 var), u8 index, u8 length including
  the NUL, u8 0, the name.

A file is parsed, never trusted: every error names the file and the byte offset.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

from cga.errors import InputError

__all__ = ["Fragment", "Symbol", "RcxImage", "parse_rcx", "load_rcx", "TARGETS"]

MAGIC = b"RCXI"
VERSION = 0x0102
TARGETS = {0: "RCX", 1: "CyberMaster", 2: "Scout", 3: "RCX2", 4: "Spybotics", 5: "Swan"}
FRAGMENT_KINDS = {0: "task", 1: "subroutine"}
SYMBOL_KINDS = {0: "task", 1: "sub", 2: "var"}


@dataclass(frozen=True, slots=True)
class Fragment:
    """A task or subroutine: its ``kind`` (0 task, 1 subroutine), number and bytecode."""

    kind: int
    number: int
    code: bytes


@dataclass(frozen=True, slots=True)
class Symbol:
    """A name the compiler recorded: ``kind`` (0 task, 1 sub, 2 var), index, name."""

    kind: int
    index: int
    name: str


@dataclass(frozen=True, slots=True)
class RcxImage:
    """A parsed ``.rcx`` file."""

    target: int
    fragments: tuple[Fragment, ...]
    symbols: tuple[Symbol, ...]

    @property
    def target_name(self) -> str:
        """``RCX``, ``RCX2``, ..."""
        return TARGETS[self.target]

    def task(self, number: int = 0) -> Fragment:
        """Task ``number`` (0 is ``main``)."""
        for f in self.fragments:
            if f.kind == 0 and f.number == number:
                return f
        raise KeyError(f"the image has no task {number}")


def parse_rcx(data: bytes, path: str = "<rcx>") -> RcxImage:
    """Read an ``.rcx`` image; :class:`InputError` names the byte that is wrong."""

    def need(offset: int, n: int, what: str) -> bytes:
        if offset + n > len(data):
            raise InputError(path, f"byte {offset}", f"file ends inside the {what}")
        return data[offset:offset + n]

    head = need(0, 12, "12-byte header")
    magic, version, n_frag, n_sym, target, zero = struct.unpack("<4sHHHBB", head)
    if magic != MAGIC:
        raise InputError(path, "byte 0", f"not an RCX image (starts with {magic!r}, expected b'RCXI')")
    if version != VERSION:
        raise InputError(path, "byte 4", f"image version 0x{version:04x} is not supported (expected 0x0102)")
    if target not in TARGETS:
        raise InputError(path, "byte 10", f"unknown target {target}")
    pos = 12
    fragments = []
    for i in range(n_frag):
        kind, number, length = struct.unpack("<BBH", need(pos, 4, f"header of fragment {i}"))
        if kind not in FRAGMENT_KINDS:
            raise InputError(path, f"byte {pos}", f"fragment {i} has unknown type {kind}")
        code = need(pos + 4, length, f"code of fragment {i}")
        fragments.append(Fragment(kind, number, code))
        pos += 4 + (length + 3) // 4 * 4
    symbols = []
    for i in range(n_sym):
        kind, index, length, _ = struct.unpack("<BBBB", need(pos, 4, f"header of symbol {i}"))
        if kind not in SYMBOL_KINDS or length == 0:
            raise InputError(path, f"byte {pos}", f"symbol {i} is malformed (type {kind}, length {length})")
        raw = need(pos + 4, length, f"name of symbol {i}")
        if raw[-1] != 0:
            raise InputError(path, f"byte {pos + 4 + length - 1}", f"name of symbol {i} is not NUL-terminated")
        try:
            name = raw[:-1].decode("ascii")
        except UnicodeDecodeError:
            raise InputError(path, f"byte {pos + 4}", f"name of symbol {i} is not ASCII") from None
        symbols.append(Symbol(kind, index, name))
        pos += 4 + length
    if pos > len(data):
        raise InputError(path, f"byte {len(data)}", "file ends inside the padding")
    return RcxImage(target, tuple(fragments), tuple(symbols))


def load_rcx(path: str | Path, limit: int = 1 << 16) -> RcxImage:
    """Read and parse an ``.rcx`` file (the RCX holds at most a few KB)."""
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > limit:
            raise InputError(str(p), "", f"{size} bytes is too large for an RCX program (limit {limit})")
        data = p.read_bytes()
    except OSError as exc:
        raise InputError(str(p), "", exc.strerror or str(exc)) from None
    return parse_rcx(data, str(p))
