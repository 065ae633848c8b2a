"""The decoded text and the assembler that reads it back."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from cga.machine.assembly import parse_text, to_text
from cga.errors import InputError
from cga.machine.program import Program
from tests.machine.test_programfile import programs


def test_figure1_text_round_trips(figure1: Program) -> None:
    text = to_text(figure1)
    assert "gene 2: forever {" in text
    assert "if (S1 < S3) goto gene_2; else goto gene_4;" in text  # Figure 2's branch
    assert parse_text(text) == figure1


@given(programs)
@settings(max_examples=200)
def test_any_program_round_trips_through_text(program: Program) -> None:
    assert parse_text(to_text(program)) == program


def test_hand_written_program_with_padding() -> None:
    p = parse_text(
        """
        // a hand-written program
        gene 0: forever {
            OnFwd(OUT_A); OnFwd(OUT_C);
        }
        """.replace("); On", ");\n On")
    )
    assert p.genes[0].forever and p.genes[0].codes[:2] == (0b000000101, 0b000000110)
    assert p.genes[0].codes[2:] == (0, 0, 0, 0)
    assert all(g.repeat == 1 and g.codes == (0,) * 6 for g in p.genes[1:])


def test_goto_end_is_target_seven() -> None:
    p = parse_text("gene 0: repeat (1) {\n goto end;\n if (BUMPED) goto gene_3; else goto end;\n}")
    assert p.genes[0].codes[:2] == (0b000111111, 0b010011111)


@pytest.mark.parametrize(
    "text, line, words",
    [
        ("gene 0: repeat (4) {\n}", "line 1", "expected 'gene 0"),
        ("gene 1: forever {\n}", "line 1", "expected gene 0"),
        ("gene 0: forever {\n Wait(37);\n}", "line 2", "not in the instruction set"),
        ("gene 0: forever {\n Jump();\n}", "line 2", "not an instruction"),
        ("gene 0: forever {\n Null\n}", "line 2", "ends with ';'"),
        ("gene 0: forever {\n Null;", "line 1", "not closed"),
        ("gene 0: forever {\n" + " Null;\n" * 7 + "}", "line 8", "more than 6"),
        ("", "", "no genes"),
    ],
)
def test_assembler_errors_name_the_line(text: str, line: str, words: str) -> None:
    with pytest.raises(InputError) as err:
        parse_text(text, "prog.txt")
    assert err.value.where == line and words in err.value.message
