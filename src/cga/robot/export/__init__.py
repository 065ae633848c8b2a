"""Evolved programs as code for real robots (§VI): NQC (RCX), NXC (NXT), Pybricks.

:func:`export` picks the target; each target is a module of its own, and
:mod:`cga.robot.export.reactive` writes the reactive controllers (issue 23).
"""

from __future__ import annotations

from cga.controllers.reactive import ReactiveController, Sensing
from cga.errors import InputError
from cga.robot.export.nqc import NQC, to_nqc
from cga.robot.export.nxc import NXC, to_nxc
from cga.robot.export.pybricks import PybricksSetup, to_pybricks
from cga.robot.export.reactive import policy_nxc, policy_pybricks, refusal, segments_pybricks, write_segments
from cga.machine.program import Program
from cga.world.robot import RobotModel

__all__ = ["TARGETS", "SUFFIXES", "export"]

TARGETS = ("nqc", "nxc", "pybricks")
#: The usual file suffix of each target.
SUFFIXES = {"nqc": ".nqc", "nxc": ".nxc", "pybricks": ".py"}


def export(program: Program | ReactiveController, target: str, meta: dict[str, object] | None = None,
           robot: RobotModel | None = None, setup: PybricksSetup | None = None, source: str = "<program>") -> str:
    """The source text of ``program`` (machine code or a reactive controller) for ``target``
    (one of :data:`TARGETS`).

    Raises:
        InputError: naming ``source``, for a controller the target cannot hold (a policy
            table on the RCX).
    """
    if target not in TARGETS:
        raise ValueError(f"unknown target {target!r} (known: {', '.join(TARGETS)})")
    if isinstance(program, ReactiveController):
        why = refusal(program, target)
        if why is not None:
            raise InputError(source, "", f"holds a reactive controller that cannot go to {target}: {why}")
        policy = program.sensing is Sensing.READING
        if target == "pybricks":
            return (policy_pybricks if policy else segments_pybricks)(program, meta, setup)
        return (policy_nxc if policy else write_segments)(program, NQC if target == "nqc" else NXC, meta)
    if target == "nqc":
        return to_nqc(program, meta, robot)
    if target == "nxc":
        return to_nxc(program, meta, robot)
    return to_pybricks(program, meta, robot, setup)
