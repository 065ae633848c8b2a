"""The RCX brick in software: its ``.rcx`` program files, a virtual RCX that runs
their bytecode in the simulator, the ``nqc`` compiler, and the check that an
exported program does on the brick what the simulator says (§VI)."""
