"""One run (cga.experiments.run): its log as it goes."""

from __future__ import annotations

from cga.experiments.experiment import replace_config
from cga.experiments.run import RunTask, evolve_run
from tests.helpers import small_experiment

SMALL = small_experiment()


def test_the_log_grows_by_whole_lines_while_a_run_goes(tmp_path) -> None:
    """log.csv is appended per generation, so tail -f and cga show follow a run."""
    folder = tmp_path / "run"
    seen: list[list[str]] = []

    def tick(n: int) -> None:
        log = folder / "log.csv"
        seen.append(log.read_text().split("\n") if log.exists() else [])

    output = evolve_run(RunTask("2", 0, 1, replace_config(SMALL, generations=5), str(folder)), tick=tick)
    # The tick of generation g comes before its row is appended: the header and rows 0..g-1.
    assert [len(lines) for lines in seen] == [0, 3, 4, 5, 6, 7]
    final = output.files["log.csv"].decode()
    assert (folder / "log.csv").read_text() == final
    for lines in seen[1:]:
        assert lines[-1] == "" and final.startswith("\n".join(lines))

