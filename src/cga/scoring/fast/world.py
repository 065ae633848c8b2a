"""The world's pure functions compiled by numba, from the same source (:mod:`cga.world`),
and the controllers' few that the reactive loop calls (a recurrent network's step and
the thresholds of its outputs, :mod:`cga.controllers`).

:func:`compile_module` re-creates each named function of a module with a
globals table in which its helpers are the compiled ones, then compiles it with
numba (:func:`cga.scoring.fast.cache.kernel_jit`: cached, keyed by the sources).  No line of geometry or light is written twice.
"""

from __future__ import annotations

import types
from typing import Any

from cga.scoring.fast.cache import kernel_jit

from cga.controllers import network, reactive, recurrent
from cga.world import light, motion, noise, walls

__all__ = ["compile_module", "M", "L", "N", "W", "C"]


def compile_module(module: types.ModuleType, names: tuple[str, ...], inline: tuple[str, ...] = (),
                   uses: tuple[types.SimpleNamespace, ...] = ()) -> types.SimpleNamespace:
    """Compile ``names`` of ``module``; helpers see each other's compiled versions, and
    those of the modules compiled before (``uses``) under the names they are imported by."""
    table: dict[str, Any] = dict(vars(module))
    for compiled in uses:
        table.update({k: v for k, v in vars(compiled).items() if k in table})
    out = {}
    for name in names:
        f = getattr(module, name)
        clone = types.FunctionType(f.__code__, table, f.__name__, f.__defaults__, f.__closure__)
        clone.__module__ = module.__name__
        clone.__qualname__ = f.__qualname__
        out[name] = kernel_jit(inline="always" if name in inline else "never")(clone)
    table.update(out)
    return types.SimpleNamespace(**out)


M = compile_module(
    motion,
    ("heading_trig", "wheel_motion", "pose_at", "_in_slab", "_in_obstacles", "is_blocked", "candidate_capacity",
     "_insert", "_crossings", "_line_crossings", "_slab_crossings", "first_contact", "bumper_pressed", "approach"),
    inline=("heading_trig", "wheel_motion", "pose_at", "_in_slab", "candidate_capacity", "_insert"),
)
L = compile_module(light, ("near_wall", "far_wall", "beam_directions", "beam_hit", "beam_reading",
                           "sensor_readings", "readings_at", "_clip", "_crosses_box", "in_shadow",
                           "scene_readings"), inline=("_clip", "_crosses_box"))
N = compile_module(noise, ("spread", "jittered_quanta", "noisy_reading", "wheel_gains"),
                   inline=("spread", "jittered_quanta", "noisy_reading", "wheel_gains"))
W = compile_module(walls, ("wall_distance", "band_stretch", "band_samples"), uses=(M,))
#: The controllers' functions the reactive loop calls: a recurrent network's step, a
#: feed-forward network's, and the thresholds, their guard and the action index that turn
#: two outputs into an action.
C = types.SimpleNamespace(
    **vars(compile_module(recurrent, ("_clamp", "_activation", "_aggregate", "_evaluate", "activate", "forward"),
                          inline=("_clamp", "_evaluate"))),
    **vars(compile_module(network, ("motor_sign", "undecided"), inline=("motor_sign",))),
    **vars(compile_module(reactive, ("action_index",), inline=("action_index",))))
