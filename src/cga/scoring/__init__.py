"""Scoring: the trials of one evaluation and the evaluators that score a population.

* :mod:`cga.scoring.trials`: :class:`~cga.scoring.trials.Trials` (an arena per trial,
  robot, noise, fitness, how trials combine), :class:`~cga.scoring.trials.Scores`, and
  :func:`~cga.scoring.trials.run_trials`, the reference;
* :mod:`cga.scoring.evaluator`: the population scorers (``reference`` or ``fast``);
* :mod:`cga.scoring.fast`: the compiled kernel (numba), tested against the reference
  on thousands of programs, and its exact memo.
"""
