"""The compiled evaluator: the same evaluation as :mod:`cga.machine.executor`, fused for speed.

Numba compiles the world's own pure functions (:mod:`cga.world.motion`,
:mod:`cga.world.light`) from their source, and a loop that mirrors the reference
executor step for step.  Differential tests in ``tests/scoring/fast`` hold it equal to the
reference.
"""

from cga.scoring.fast.evaluator import FastEvaluator, run_program_fast

__all__ = ["FastEvaluator", "run_program_fast"]
