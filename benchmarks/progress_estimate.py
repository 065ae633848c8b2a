"""The progress bar's estimates in a fresh process with a cold numba cache.

    NUMBA_CACHE_DIR=$(mktemp -d) python benchmarks/progress_estimate.py /tmp/run

Runs one paper run (configuration 2, seed 1, 350 generations) with the bar
redrawn every second, each line stamped with the seconds since the start, and
prints the total.  Compare an estimate with the total minus its stamp.  The
numba compile comes before generation 0 is done; the bar starts there, so its
estimates count only the generations after it.
"""

from __future__ import annotations

import sys
import time

from cga.experiments.experiment import ExperimentConfig, RunTask, evolve_run, replace_config
from cga.progress import Progress


class _Stamped:
    """Standard output, each line stamped with the seconds since ``t0``."""

    def __init__(self, t0: float) -> None:
        self.t0 = t0

    def write(self, text: str) -> int:
        return sys.stdout.write(f"[t={time.monotonic() - self.t0:6.1f} s] {text}")

    def flush(self) -> None:
        sys.stdout.flush()


def main() -> None:
    """Run and print the stamped lines, then the total."""
    folder = sys.argv[1] if len(sys.argv) > 1 else "/tmp/cga-progress-estimate"
    cfg = replace_config(ExperimentConfig(), generations=350, runs=1, layouts=("2",))
    t0 = time.monotonic()
    bar = Progress(cfg.ga.generations + 1, "evolve", stream=_Stamped(t0), interval=1.0)  # type: ignore[arg-type]
    evolve_run(RunTask("2", 0, 1, cfg, folder), tick=bar.advance)
    print(f"total {time.monotonic() - t0:.1f} s")


if __name__ == "__main__":
    main()
