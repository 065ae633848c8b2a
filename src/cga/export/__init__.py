"""Evolved programs as code for real robots (§VI): NQC (RCX), NXC (NXT), Pybricks.

:func:`export` picks the target; each target is a module of its own.
"""

from __future__ import annotations

from cga.export.nqc import to_nqc
from cga.export.nxc import to_nxc
from cga.export.pybricks import PybricksSetup, to_pybricks
from cga.program import Program
from cga.world.robot import RobotModel

__all__ = ["TARGETS", "SUFFIXES", "export"]

TARGETS = ("nqc", "nxc", "pybricks")
#: The usual file suffix of each target.
SUFFIXES = {"nqc": ".nqc", "nxc": ".nxc", "pybricks": ".py"}


def export(program: Program, target: str, meta: dict[str, object] | None = None,
           robot: RobotModel | None = None, setup: PybricksSetup | None = None) -> str:
    """The source text of ``program`` for ``target`` (one of :data:`TARGETS`)."""
    if target == "nqc":
        return to_nqc(program, meta, robot)
    if target == "nxc":
        return to_nxc(program, meta, robot)
    if target == "pybricks":
        return to_pybricks(program, meta, robot, setup)
    raise ValueError(f"unknown target {target!r} (known: {', '.join(TARGETS)})")
