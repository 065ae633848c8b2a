"""Controller kinds: what a study needs of a chromosome (issue 12).

* :mod:`cga.kinds.kind`: the :class:`~cga.kinds.kind.ControllerKind` protocol (a batch
  evaluator, the reference fitness, the ``best.*`` files of a run folder, success on
  hidden test trials);
* :mod:`cga.kinds.machine_code`: the paper's multi-loop machine code (§IV.B);
* :mod:`cga.kinds.reactive_kind`: every method whose batches decode to reactive
  controllers (:mod:`cga.controllers`).
"""
