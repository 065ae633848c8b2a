"""The .rcx file format: what nqc writes parses; a damaged file is an error naming the byte."""

from __future__ import annotations

import struct
from pathlib import Path

import pytest

from cga.errors import InputError
from cga.robot.export.nqc import to_nqc
from cga.machine.program import Program
from cga.robot.rcx.compiler import compile_nqc, list_nqc
from cga.robot.rcx.image import load_rcx, parse_rcx
from tests.helpers import require_tool


def test_nqc_output_parses_into_the_listings_bytes(figure1: Program) -> None:
    require_tool("nqc")
    source = to_nqc(figure1)
    image = parse_rcx(compile_nqc(source))
    assert image.target_name == "RCX"
    assert [(s.kind, s.index, s.name) for s in image.symbols] == [(0, 0, "main")]
    listed = bytes(int(b, 16) for line in list_nqc(source).splitlines()[2:]
                   if line[:3].isdigit() for b in line[47:].split())
    assert image.task().code == listed


def _image(code: bytes, target: int = 0) -> bytes:
    pad = code + b"\0" * (-len(code) % 4)
    return (struct.pack("<4sHHHBB", b"RCXI", 0x0102, 1, 1, target, 0) + struct.pack("<BBH", 0, 0, len(code))
            + pad + struct.pack("<BBBB", 0, 0, 5, 0) + b"main\0")


def test_a_hand_made_image_parses() -> None:
    image = parse_rcx(_image(b"\x21\x81\x43\x02\x0a\x00"))
    assert image.task().code == b"\x21\x81\x43\x02\x0a\x00" and image.symbols[0].name == "main"


@pytest.mark.parametrize(("data", "where", "what"), [
    (b"RCX", "byte 0", "ends inside the 12-byte header"),
    (b"XXXX" + _image(b"\x21\x81")[4:], "byte 0", "not an RCX image"),
    (_image(b"\x21\x81")[:4] + b"\x03\x01" + _image(b"\x21\x81")[6:], "byte 4", "version"),
    (_image(b"\x21\x81", target=9), "byte 10", "unknown target"),
    (_image(b"\x21\x81")[:17], "byte 16", "ends inside the code of fragment 0"),
    (_image(b"\x21\x81")[:18], "byte 20", "ends inside the header of symbol 0"),
    (_image(b"\x21\x81")[:-1], "byte 24", "name of symbol 0"),
    (_image(b"\x21\x81")[:-1] + b"x", "byte 28", "not NUL-terminated"),
])
def test_a_damaged_image_names_the_byte(data: bytes, where: str, what: str) -> None:
    with pytest.raises(InputError) as exc:
        parse_rcx(data, "bad.rcx")
    assert exc.value.path == "bad.rcx" and exc.value.where == where and what in exc.value.message


def test_a_huge_or_missing_file_is_an_input_error(tmp_path: Path) -> None:
    big = tmp_path / "big.rcx"
    big.write_bytes(b"\0" * 70000)
    with pytest.raises(InputError, match="too large"):
        load_rcx(big)
    with pytest.raises(InputError, match="No such file"):
        load_rcx(tmp_path / "missing.rcx")
