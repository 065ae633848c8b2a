"""A study's timing.csv (:mod:`cga.experiments.timing`): read back as written, torn lines passed over."""

from __future__ import annotations

from pathlib import Path

from cga.experiments.timing import TIMING_HEADER, cell_line, invocation_line, timed_cells


def test_cells_read_back_as_written_and_other_lines_are_passed_over(tmp_path: Path) -> None:
    timing = tmp_path / "timing.csv"
    timing.write_text(TIMING_HEADER + cell_line("paper-3", "cyclic-ga", 1, 2.5) + "cell,paper-3,neat,1,8.0\n"
                      + invocation_line(11.0) + "cell,paper-3,neat,2,nan\ncell,paper-3,neat,3,x\ncell,paper-3,neat\n"
                      "cell,paper-3,neat,4,-1\ncell,paper-3,ne")
    assert timed_cells(timing) == [("paper-3/cyclic-ga", 2.5), ("paper-3/neat", 8.0)]
    assert timed_cells(tmp_path / "none.csv") == []


def test_a_cells_line_has_the_headers_columns_and_the_millisecond() -> None:
    line = cell_line("unseen", "neat", 12, 3.14159)
    assert line == "cell,unseen,neat,12,3.142\n" and len(line.split(",")) == len(TIMING_HEADER.split(","))


def test_an_invocations_line_has_the_headers_columns() -> None:
    line = invocation_line(74.0444)
    assert line == "invocation,,,,74.044\n" and len(line.split(",")) == len(TIMING_HEADER.split(","))
