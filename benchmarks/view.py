"""What the replay pages cost: time and size (issue 13).

    python benchmarks/view.py RUN_FOLDER_OR_PROGRAM ...   # e.g. results/paper/config2/run-1
    python benchmarks/view.py --folder RESULTS_FOLDER     # also the folder's pages (index, per layout)

For each program (with its recorded layout, robot and key): the time of the
evaluation a run already does for its trajectory (``record=True``), the time of
the same evaluation traced plus its page, the difference (what a run's
``replay.html`` adds), and the page's size.  The same for 20 random programs
(generation 0 of layout 2).  With ``--folder``: the time to write the per-layout
pages and ``index.html`` from the runs' pages, as ``cga reproduce`` does at the
end.  Medians of 5 repeats; the machine is shared and noisy.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cga.machine.executor import run_program
from cga.methods.ga import random_population
from cga.machine.program import Program
from cga.experiments.recorded import load_recorded, seed_key
from cga.machine.trace import Trace
from cga.experiments.replays import write_layout_replay
from cga.view.frontpage import run_folders, write_front_page
from cga.view.replay import Replay, replay_page
from cga.world.arena import load_layout
from cga.world.robot import RobotModel


def _median(fn: Callable[[], object], repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def measure(name: str, program: Program, layout: str, robot: RobotModel, key: int) -> tuple[float, float, int]:
    arena = load_layout(layout)
    plain = _median(lambda: run_program(program, arena, robot, key, record=True))

    def traced() -> str:
        trace = Trace()
        ev = run_program(program, arena, robot, key, trace=trace)
        return replay_page(name, arena, robot, [Replay(name, program, ev, trace)])

    with_page = _median(traced)
    size = len(traced().encode())
    print(f"{name}: evaluation {plain * 1e3:.1f} ms, traced + page {with_page * 1e3:.1f} ms, "
          f"extra {(with_page - plain) * 1e3:.1f} ms, page {size / 1024:.0f} KiB")
    return plain, with_page, size


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("programs", nargs="*", help="program files or run folders")
    ap.add_argument("--folder", type=Path, help="a finished results folder: time its pages")
    args = ap.parse_args()
    for path in args.programs:
        rec = load_recorded(path)
        measure(str(path), rec.program, rec.layout, rec.robot, rec.key)
    pop = random_population(np.random.default_rng(np.random.SeedSequence(2026)), 20)
    sizes, extras = [], []
    for i, p in enumerate(pop):
        plain, with_page, size = measure(f"random {i}", Program.from_array(p), "2", RobotModel(), seed_key(i))
        sizes.append(size)
        extras.append(with_page - plain)
    print(f"random programs: page median {statistics.median(sizes) / 1024:.0f} KiB, "
          f"max {max(sizes) / 1024:.0f} KiB; extra time median {statistics.median(extras) * 1e3:.1f} ms")
    if args.folder:
        groups = run_folders(args.folder)

        def pages() -> None:
            for layout, runs in groups.items():
                write_layout_replay(args.folder / layout, runs)
            write_front_page(args.folder)

        n = sum(len(r) for r in groups.values())
        print(f"{args.folder}: per-layout pages and index.html for {n} runs: {_median(pages) * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
