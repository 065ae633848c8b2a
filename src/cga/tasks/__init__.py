"""Tasks as data (issue 11): the layout or layout generator, start poses, timer,
noise model, how trials combine, success radius and fitness function of an evaluation.

The built-in tasks ``paper-1``, ``paper-2`` and ``paper-3`` are the paper's three
configurations (§IV.D) with the paper's robot.
"""

from cga.world.noise import Noise
from cga.tasks.task import BUILTIN_TASKS, COMBINE, FITNESS_FUNCTIONS, Task, load_task, task_from_text

__all__ = ["Noise", "Task", "load_task", "task_from_text", "BUILTIN_TASKS", "COMBINE", "FITNESS_FUNCTIONS"]
