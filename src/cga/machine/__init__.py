"""The machine code: the paper's chromosome and the executor that is its specification.

* :mod:`cga.machine.isa`: the 9-bit instruction set as one table (§IV.A, Figure 1);
* :mod:`cga.machine.program`: :class:`~cga.machine.program.Program` and its genes as
  immutable data, and the ``(7, 7)`` array the GA works on (§IV.B);
* :mod:`cga.machine.assembly` and :mod:`cga.machine.programfile`: NQC-like text,
  Scheme (Figure 1) and JSON program files;
* :mod:`cga.machine.executor`: the reference executor, **the specification** (§IV.C),
  and :mod:`cga.machine.trace`, what it reports on request.

It drives the world (:mod:`cga.world`) and knows nothing of scoring or evolution.
"""
