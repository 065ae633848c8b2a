"""The real robot: a model from measurements, and code that runs on the brick (§VI).

* :mod:`cga.robot.calibration`: a robot model from measured spins and drives (§IV.A);
* :mod:`cga.robot.export`: the program as NQC (RCX), NXC (NXT) or Pybricks;
* :mod:`cga.robot.rcx`: the RCX in software (its ``.rcx`` files, a virtual RCX, the
  ``nqc`` compiler) and ``cga verify``.
"""
