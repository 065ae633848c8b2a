"""What generated layouts cost (issue 11, item 2): the flood fill and the generator.

    python benchmarks/layouts.py [--repeats 5]

The time of one flood fill (``solvable``) and of one ``farthest_needed`` search in each
built-in layout, and of making the 200 hidden test layouts and the 5 training layouts
of the built-in ``unseen`` task (draws, checks and flood fills included).  Medians of
``--repeats``; the machine is shared and noisy.
"""

from __future__ import annotations

import argparse
import statistics
import timeit
from collections.abc import Callable

from cga.tasks import load_task
from cga.world.arena import BUILTIN_LAYOUTS, load_layout
from cga.world.reachability import farthest_needed, solvable


def _median(fn: Callable[[], object], repeats: int) -> float:
    """The median of ``repeats`` timings of one call, seconds (the standard library's ``timeit``)."""
    return statistics.median(timeit.repeat(fn, number=1, repeat=repeats))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    for name in BUILTIN_LAYOUTS:
        a = load_layout(name)
        fill = _median(lambda: solvable(a.rects, a.start[:2], a.light, 20.0), args.repeats)
        far = _median(lambda: farthest_needed(a.rects, (170.0, 170.0), a.light, 20.0), args.repeats)
        print(f"{name}: solvable {fill * 1e3:.2f} ms, farthest_needed from (170, 170) {far * 1e3:.2f} ms")
    task = load_task("unseen")
    test = _median(task.test_arenas, args.repeats)
    train = _median(task.arenas, args.repeats)
    print(f"unseen: {len(task.test_arenas())} test layouts {test:.3f} s, "
          f"{len(task.arenas())} training layouts {train * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
