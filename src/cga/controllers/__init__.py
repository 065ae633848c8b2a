"""Controller kinds: what a chromosome is and how it is run, scored and written out
(issue 12, "Where it goes").  :mod:`cga.kinds.kind` is the protocol,
:mod:`cga.kinds.machine_code` the paper's multi-loop machine code (§IV.B).
"""
