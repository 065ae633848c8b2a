"""Hostile input: over 10,000 inputs to the Scheme, JSON, assembler and TOML readers.

Every input must end in the project's own InputError (naming the file), or parse;
nothing may end in another exception or a hang.  The inputs: random bytes, valid
files damaged at random (truncated, cut, spliced, digits made huge), random JSON
and TOML structures with wrong types, huge numbers, NaN and deep nesting, and
explicit cases (a 10 MB file, a BOM, UTF-16).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from cga.machine.assembly import to_text
from cga.config import to_toml
from cga.errors import InputError
from cga.experiments.experiment import ExperimentConfig, load_settings
from cga.machine.programfile import load_program, to_json
from cga.experiments.sweep import load_sweep
from cga.world.arena import load_layout

DATA = Path(__file__).parent / "data"
FIG1_SCM = (DATA / "figure1.scm").read_text()
FIG1 = load_program(DATA / "figure1.scm")
VALID = {
    ".scm": FIG1_SCM,
    ".json": to_json(FIG1, {"seed": 1}),
    ".txt": to_text(FIG1),
    "settings": to_toml(ExperimentConfig()),
    "layout": (Path(__file__).parent.parent / "src/cga/world/layouts/config1.toml").read_text(),
    "sweep": '[base]\nruns = 1\n[grid]\nseed = [1, 2]\n"ga.population" = [8]\n',
}
FUZZ = settings(max_examples=700, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def _load(kind: str, path: Path) -> object:
    if kind in (".scm", ".json", ".txt"):
        return load_program(path)
    if kind == "settings":
        return load_settings(path)
    if kind == "layout":
        return load_layout(path)
    return load_sweep(path)


def _check(tmp_path: Path, kind: str, data: bytes) -> None:
    suffix = kind if kind.startswith(".") else ".toml"
    path = tmp_path / f"input{suffix}"
    path.write_bytes(data)
    try:
        _load(kind, path)
    except InputError as exc:
        assert str(path) in str(exc)
        assert exc.where == "" or exc.where.startswith(("line ", "key "))


KINDS = list(VALID)


@pytest.mark.parametrize("kind", KINDS)
@FUZZ
@given(data=st.binary(max_size=3000))
def test_random_bytes(tmp_path, kind: str, data: bytes) -> None:
    _check(tmp_path, kind, data)


@st.composite
def damaged(draw, text: str) -> bytes:  # type: ignore[no-untyped-def]
    raw = text
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["truncate", "cut", "insert", "splice", "huge", "nan", "nest", "dup"]))
        n = len(raw)
        i = draw(st.integers(0, max(n - 1, 0)))
        j = draw(st.integers(i, n))
        if op == "truncate":
            raw = raw[:i]
        elif op == "cut":
            raw = raw[:i] + raw[j:]
        elif op == "insert":
            raw = raw[:i] + draw(st.text(max_size=40)) + raw[i:]
        elif op == "splice":
            raw = raw[:i] + raw[j:] + raw[i:j]
        elif op == "huge":
            raw = raw[:i] + "9" * draw(st.integers(20, 400)) + raw[i:]
        elif op == "nan":
            raw = raw[:i] + draw(st.sampled_from(["nan", "NaN", "inf", "-inf", "1e999", "-0"])) + raw[i:]
        elif op == "nest":
            k = draw(st.integers(50, 5000))
            raw = raw[:i] + draw(st.sampled_from(["[", "(", "{"])) * k + raw[i:]
        else:
            raw = raw[:j] + raw[i:j] + raw[j:]
    return raw.encode("utf-8", "surrogatepass")


@pytest.mark.parametrize("kind", KINDS)
@FUZZ
@given(data=st.data())
def test_damaged_valid_files(tmp_path, kind: str, data) -> None:  # type: ignore[no-untyped-def]
    _check(tmp_path, kind, data.draw(damaged(VALID[kind])))


json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**30), 10**30) | st.floats(allow_nan=False) | st.text(max_size=12),
    lambda inner: st.lists(inner, max_size=8) | st.dictionaries(st.text(max_size=8), inner, max_size=8),
    max_leaves=40,
)


@settings(max_examples=1200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(value=json_values, keep=st.booleans())
def test_json_structures(tmp_path, value, keep: bool) -> None:  # type: ignore[no-untyped-def]
    if keep:  # a valid header with a random body, to reach the deeper checks
        value = {"format": "cga-program", "version": 1, "genes": value}
    _check(tmp_path, ".json", json.dumps(value).encode())


def _toml_value(v) -> str:  # type: ignore[no-untyped-def]
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return {float("inf"): "inf", float("-inf"): "-inf"}.get(v, "nan" if v != v else repr(v))
    if isinstance(v, str):
        return json.dumps(v)
    return "[" + ", ".join(_toml_value(x) for x in v) + "]"


SETTINGS_KEYS = ["seed", "runs", "layouts", "evaluator", "baseline_programs", "checkpoint_every", "bogus",
                 "ga.population", "ga.generations", "ga.bit_flip_rate", "ga.replace_rate", "ga.elites",
                 "robot.wheel_track", "robot.beam_angle_deg", "robot.opcode_ticks", "robot.timer_ticks",
                 "robot.light.attenuation", "robot.light.knee"]
toml_scalars = (st.booleans() | st.integers(-(2**63), 2**63 - 1) | st.floats() | st.text(max_size=10)
                | st.lists(st.integers(-5, 5) | st.text(max_size=3), max_size=4))


@settings(max_examples=1200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(entries=st.dictionaries(st.sampled_from(SETTINGS_KEYS), toml_scalars, max_size=6))
def test_settings_with_wrong_types_huge_numbers_and_nan(tmp_path, entries) -> None:  # type: ignore[no-untyped-def]
    tables: dict[str, list[str]] = {}
    for key, value in entries.items():
        *table, name = key.split(".")
        tables.setdefault(".".join(table), []).append(f"{name} = {_toml_value(value)}")
    text = "\n".join(tables.pop("", [])) + "\n"
    for table, lines in tables.items():
        text += f"[{table}]\n" + "\n".join(lines) + "\n"
    _check(tmp_path, "settings", text.encode())


@pytest.mark.parametrize("kind", KINDS)
def test_explicit_hostile_files(tmp_path, kind: str) -> None:
    for data in (
        b"(" * (10 * 1024 * 1024),                      # 10 MB
        VALID[kind].encode("utf-16"),                   # UTF-16 with its BOM
        b"\x00" * 100,
        ("[" * 100000).encode(),                        # deep nesting
        b"",
    ):
        _check(tmp_path, kind, data)
    path = tmp_path / ("bom" + (kind if kind.startswith(".") else ".toml"))
    path.write_bytes(b"\xef\xbb\xbf" + VALID[kind].encode())
    _load(kind, path)                                   # a UTF-8 BOM is fine
