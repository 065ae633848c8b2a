"""Program files: Scheme (Figure 1), JSON, and errors that name the place."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings, strategies as st

from cga.errors import InputError
from cga.machine.program import Gene, Program
from cga.machine.programfile import load_program, parse_json, parse_scheme, to_json, to_scheme

programs = st.builds(
    lambda genes: Program(tuple(genes)),
    st.lists(st.builds(Gene, st.integers(0, 3), st.tuples(*[st.integers(0, 511)] * 6)), min_size=7, max_size=7),
)


def test_figure1_round_trips_byte_for_byte(figure1_text: str) -> None:
    assert to_scheme(parse_scheme(figure1_text)) == figure1_text


def test_figure1_first_gene(figure1: Program) -> None:
    assert figure1.genes[0].repeat == 3
    assert figure1.genes[0].codes[0] == 0b000000101
    assert figure1.genes[6].repeat == 1
    assert figure1.genes[2].forever


@given(programs)
@settings(max_examples=200)
def test_scheme_and_json_round_trip(program: Program) -> None:
    meta = {"seed": 3, "generation": 350, "fitness": 179912.5}
    assert parse_scheme(to_scheme(program, meta)) == program
    assert parse_json(to_json(program, meta)) == program


def test_json_is_stamped_with_its_format_version(figure1: Program) -> None:
    data = json.loads(to_json(figure1, {"seed": 1}))
    assert data["format"] == "cga-program" and data["version"] == 1 and data["meta"] == {"seed": 1}


@pytest.mark.parametrize(
    "text, where, words",
    [
        ('(("11" "000000101"))', "line 1", "1 loop count and 6 instructions"),
        ('(("1" "000000101" "0" "0" "0" "0" "0"))', "line 1", "loop count must be 2 binary digits"),
        ('(("11" "000000101" "000000101" "000000101"\n "000000101" "000000101" "00000010x"))', "line 2", "9 binary digits"),
        ("(\n(", "line 2", "file ends"),
        ("hello", "line 1", "unexpected"),
    ],
)
def test_bad_scheme_names_the_line(text: str, where: str, words: str) -> None:
    with pytest.raises(InputError) as err:
        parse_scheme(text, "bad.scm")
    assert err.value.path == "bad.scm" and err.value.where == where and words in err.value.message


def test_scheme_with_six_genes_is_refused(figure1_text: str) -> None:
    six = "\n".join(figure1_text.splitlines()[:6]) + ")"
    with pytest.raises(InputError, match="7 genes"):
        parse_scheme(six, "six.scm")


@pytest.mark.parametrize(
    "mutate, key",
    [
        (lambda d: d.update(version=2), "key 'version'"),
        (lambda d: d.update(extra=1), "key 'extra'"),
        (lambda d: d["genes"][3].update(repeat="1"), "key 'genes[3].repeat'"),
        (lambda d: d["genes"][1]["codes"].__setitem__(4, 5), "key 'genes[1].codes[4]'"),
        (lambda d: d["genes"].pop(), "key 'genes'"),
    ],
)
def test_bad_json_names_the_key(figure1: Program, mutate, key: str) -> None:
    data = json.loads(to_json(figure1))
    mutate(data)
    with pytest.raises(InputError) as err:
        parse_json(json.dumps(data), "bad.json")
    assert err.value.where == key


def test_json_syntax_error_names_the_line() -> None:
    with pytest.raises(InputError) as err:
        parse_json('{"format": "cga-program",\n "version": 1,\n oops}', "bad.json")
    assert err.value.where == "line 3"


def test_binary_and_missing_files_are_refused(tmp_path) -> None:
    p = tmp_path / "x.scm"
    p.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(InputError, match="not UTF-8"):
        load_program(p)
    with pytest.raises(InputError) as err:
        load_program(tmp_path / "missing.scm")
    assert "missing.scm" in str(err.value)


def test_utf8_bom_is_accepted(tmp_path, figure1_text: str, figure1: Program) -> None:
    p = tmp_path / "bom.scm"
    p.write_bytes(b"\xef\xbb\xbf" + figure1_text.encode())
    assert load_program(p) == figure1


# ------------------------------------------------------------------ issue 9
@pytest.mark.parametrize("meta, key", [
    ({"layout": "2\n#define x"}, "meta.layout"),
    ({"fitness": "x"}, "meta.fitness"),
    ({"fitness": True}, "meta.fitness"),
    ({"seed": 1.5}, "meta.seed"),
    ({"spawn_key": [0, "a"]}, "meta.spawn_key"),
    ({"generation": -1}, "meta.generation"),
    ({"colour": "red"}, "meta.colour"),
])
def test_json_meta_is_checked_key_by_key(figure1: Program, tmp_path, meta: dict, key: str) -> None:
    from cga.machine.programfile import load_program_meta

    p = tmp_path / "p.json"
    text = to_json(figure1).replace('"meta": {}', '"meta": ' + json.dumps(meta))
    p.write_text(text)
    with pytest.raises(InputError) as err:
        load_program_meta(p)
    assert err.value.where == f"key {key!r}"


def test_meta_a_run_writes_is_accepted(figure1: Program, tmp_path) -> None:
    from cga.machine.programfile import load_program_meta

    meta = {"seed": 1, "spawn_key": [1, 0], "layout": "runs/my layout.toml", "generation": 350, "fitness": 179999.4}
    p = tmp_path / "p.json"
    p.write_text(to_json(figure1, meta))
    assert load_program_meta(p) == (figure1, meta)


def test_a_truncated_file_is_reported_at_its_last_line(figure1_text: str) -> None:
    text = figure1_text.rstrip()[:-1] + "\n"  # the closing parenthesis is gone
    last = text.count("\n")
    with pytest.raises(InputError) as err:
        parse_scheme(text)
    assert err.value.where == f"line {last}"
    j = '{"format": "cga-program",\n"version": 1,\n\n\n\n\n\n"genes": [\n'
    with pytest.raises(InputError) as err:
        parse_json(j)
    assert err.value.where == "line 8"
