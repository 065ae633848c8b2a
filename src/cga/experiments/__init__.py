"""Experiments: settings, runs, baselines, sweeps, studies and their folders (§IV.D, §V).

* :mod:`cga.experiments.settings`: :class:`~cga.experiments.settings.ExperimentConfig`;
* :mod:`cga.experiments.experiment`: the protocol of ``cga reproduce`` (the plan, the
  jobs, :func:`~cga.experiments.experiment.reproduce`), with :mod:`~cga.experiments.run`
  (one run), :mod:`~cga.experiments.baseline` and :mod:`~cga.experiments.summary`;
* :mod:`cga.experiments.sweep`, :mod:`cga.experiments.study` and
  :mod:`cga.experiments.comparison`: ``cga sweep`` and ``cga compare``;
* :mod:`cga.experiments.folder` (markers and claims), :mod:`cga.experiments.show`
  (``cga show``), :mod:`cga.experiments.recorded` (a recorded program and its replay),
  :mod:`cga.experiments.replays` (replay pages from a folder's records);
* :mod:`cga.experiments.jobs` and :mod:`cga.experiments.pools`: where the work runs.

The experiment layer knows settings, folders and executors, not genes.
"""
