"""The machine code (§IV.A, Figures 1-2)."""

from __future__ import annotations

from hypothesis import given, strategies as st

from cga.isa import HALT_TARGET, N_CODES, POOL, TABLE, Motor, MotorMode, Op, decode, decode_table, parse_bits


def test_figure2_codes_decode_as_the_paper_says() -> None:
    # Figure 2: the gene ("01" "000000110" "000000011" "001010100" "000011010" "000011001" "000000000")
    assert decode(parse_bits("000000110")) == decode(6)
    on_fwd_c = decode(parse_bits("000000110"))
    assert (on_fwd_c.op, on_fwd_c.arg, on_fwd_c.mode) == (Op.MOTOR, Motor.C, MotorMode.FWD)
    wait = decode(parse_bits("000000011"))
    assert (wait.op, wait.arg) == (Op.WAIT, 50)
    light = decode(parse_bits("001010100"))
    assert (light.op, light.true_target, light.false_target) == (Op.IF_LIGHT, 2, 4)
    rev_c = decode(parse_bits("000011010"))
    assert (rev_c.op, rev_c.arg, rev_c.mode) == (Op.MOTOR, Motor.C, MotorMode.REV)
    rev_a = decode(parse_bits("000011001"))
    assert (rev_a.op, rev_a.arg, rev_a.mode) == (Op.MOTOR, Motor.A, MotorMode.REV)
    assert decode(0).op is Op.NULL and decode(0).assigned


def test_section_iv_a_examples() -> None:
    # "the machine code equivalent of the instruction OnFwd(OUT_A) ... is 00000101"
    fwd_a = decode(0b000000101)
    assert (fwd_a.op, fwd_a.arg, fwd_a.mode) == (Op.MOTOR, Motor.A, MotorMode.FWD)
    # "if 001 010 000 was encountered ... S1<S3 ... loop number 2 ... loop number 0"
    ins = decode(0b001010000)
    assert (ins.op, ins.true_target, ins.false_target) == (Op.IF_LIGHT, 2, 0)


def test_every_code_of_figure1_decodes_to_an_assigned_instruction(figure1) -> None:
    for gene in figure1.genes:
        for code in gene.codes:
            assert decode(code).assigned, format(code, "09b")


def test_pool_has_nineteen_distinct_instructions() -> None:
    assert len(POOL) == 19
    assert len({(s.op, s.arg, s.mode) for s in POOL}) == 19


def test_table_patterns_do_not_overlap() -> None:
    for code in range(N_CODES):
        assert sum(spec.matches(code) for spec in TABLE) <= 1


@given(st.integers(0, N_CODES - 1))
def test_every_9_bit_code_decodes(code: int) -> None:
    ins = decode(code)
    assert ins.code == code
    if ins.branches:
        assert 0 <= ins.true_target <= HALT_TARGET
    if not ins.assigned:
        assert ins.op is Op.NULL


def test_unassigned_codes_exist_and_are_null() -> None:
    unassigned = [c for c in range(N_CODES) if not decode(c).assigned]
    assert 0 < len(unassigned) < N_CODES
    assert decode(0b111111111).assigned is False


def test_decode_table_matches_decode() -> None:
    table = decode_table()
    for code in range(N_CODES):
        ins = decode(code)
        assert tuple(table[code]) == (int(ins.op), ins.arg, ins.mode, ins.true_target, ins.false_target, int(ins.assigned))
