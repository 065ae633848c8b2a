"""Reactive controllers as data: segments of motor actions chosen by the sensor state (issue 12).

The paper's program is machine code with jumps (§IV.A).  The methods it is compared
with (§VII) evolve other controllers, which are all one thing here: a table of
*segments*, one per sensor state, each a cycle of *actions*.

* A **sensor state** is what :class:`Sensing` reads at the start of every action:
  nothing (one state), the bumper and which light sensor is brighter (4 states:
  ``2 * bumped + (S1 < S3)``), or the whole reading (``(S1 * 101 + S3) * 2 +
  bumped``, 101 x 101 x 2 = 20,402 states: a reactive policy over whole-percent
  readings, tabulated).
* An **action** is ``(left, right, ticks)``: OUT_A's and OUT_C's sign (-1 reverse,
  0 off, 1 forward) and how long it is held, in ticks of 10 ms (at least 1).
* While the state holds, its segment's actions run in a cycle; when the state
  changes, control goes to the first action of the new state's segment (Parker,
  Parashkevov, Blumenthal and Guldemann's segment-per-sensor-state CGA, §II).
  One state and one segment is Parker's single-loop CGA (§II), open loop; one
  action per state of the whole reading is a reactive network (§I).

:mod:`cga.controllers.reactive_executor` runs one (the specification), the
compiled evaluator (:mod:`cga.scoring.fast.evaluator`) runs many; what each step costs in
RCX time is said there and in ``docs/model.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import TypeVar

import numpy as np

from cga.controllers.recurrent import check_network, network_lines

__all__ = ["Sensing", "ReactiveController", "LIGHT_LEVELS", "STATES", "ACTION_FIELDS", "MOTOR_SIGNS",
           "state_of", "policy_arrays", "recurrent_arrays", "MOTOR_WORDS", "action_index", "check_period", "CONTROL_PERIOD_TICKS", "MAX_TICKS", "state_name", "listing", "listing_table", "trace_position"]

#: Whole-percent light readings, 0..100 (§III.B).
LIGHT_LEVELS = 101
#: An action's fields: left sign, right sign, ticks.
ACTION_FIELDS = 3
#: The 9 actions of a reactive policy, index ``3 * (left + 1) + (right + 1)``: (left, right) signs.
MOTOR_SIGNS = tuple((left, right) for left in (-1, 0, 1) for right in (-1, 0, 1))
#: A reactive policy's control period by default, ticks of 10 ms (0.2 s; ``docs/model.md`` item 55):
#: the neuroevolution methods' and the Gymnasium environment's.
CONTROL_PERIOD_TICKS = 20
#: The longest an action can be held, ticks: what NQC's ``Wait`` and an int16 hold.
MAX_TICKS = 32767


_Sign = TypeVar("_Sign", int, np.ndarray)


def action_index(left: _Sign, right: _Sign) -> _Sign:
    """The index of ``(left, right)`` in :data:`MOTOR_SIGNS` (signs, or arrays of them)."""
    return 3 * (left + 1) + (right + 1)


def check_period(ticks: int) -> None:
    """Refuse a control period that is not a whole number of ticks in 1..:data:`MAX_TICKS`."""
    if isinstance(ticks, bool) or not isinstance(ticks, (int, np.integer)) or not 1 <= ticks <= MAX_TICKS:
        raise ValueError(f"period must be a whole number of ticks from 1 to {MAX_TICKS}, not {ticks!r}")


class Sensing(IntEnum):
    """What a reactive controller reads before each action, and so how many states it has."""

    NONE = 0  # open loop: one state
    BRIGHTER = 1  # bumper x (S1 < S3): 4 states
    READING = 2  # (S1, S3, bumper): 101 x 101 x 2 states
    RECURRENT = 3  # (S1, S3, bumper) into a recurrent network: its state is the action it picks


#: Sensor states of each :class:`Sensing`.
STATES = {Sensing.NONE: 1, Sensing.BRIGHTER: 4, Sensing.READING: LIGHT_LEVELS * LIGHT_LEVELS * 2,
          Sensing.RECURRENT: len(MOTOR_SIGNS)}


def state_of(sensing: Sensing, s1: int, s3: int, bumped: bool) -> int:
    """The sensor state of a reading (``s1``, ``s3`` percent, the bumper); a recurrent
    network's state is its step's (:func:`cga.controllers.recurrent.activate`), not the reading's."""
    if sensing is Sensing.RECURRENT:
        raise ValueError("a recurrent network's state is the action its step picks, not a function of the reading")
    if sensing is Sensing.NONE:
        return 0
    if sensing is Sensing.BRIGHTER:
        return 2 * int(bumped) + int(s1 < s3)
    return (s1 * LIGHT_LEVELS + s3) * 2 + int(bumped)


@dataclass(frozen=True, eq=False)
class ReactiveController:
    """Segments of actions, one per sensor state.

    Attributes:
        sensing: what is read before each action.
        actions: ``(states, longest, 3)`` int16: segment ``s``'s actions
            ``actions[s, :lengths[s]]``, each ``(left, right, ticks)``; rows past a
            segment's length are ignored (keep them 0).
        lengths: ``(states,)`` int16, each segment's length (at least 1).
        network: a recurrent network's packed vector (:mod:`cga.controllers.recurrent`),
            with ``Sensing.RECURRENT`` only; its ``actions`` are then the 9 of
            :data:`MOTOR_SIGNS` in order, each held the control period.

    Raises:
        ValueError: for shapes that do not fit ``sensing``, signs outside -1..1,
            ticks below 1 or above 32767, lengths outside 1..longest, or a network
            missing, not packed, or given to other sensing.
    """

    sensing: Sensing
    actions: np.ndarray
    lengths: np.ndarray
    network: np.ndarray | None = None

    def __post_init__(self) -> None:
        actions = np.ascontiguousarray(self.actions, dtype=np.int16)
        lengths = np.ascontiguousarray(self.lengths, dtype=np.int16)
        states = STATES[Sensing(self.sensing)]
        if actions.ndim != 3 or actions.shape[0] != states or actions.shape[2] != ACTION_FIELDS \
                or actions.shape[1] < 1:
            raise ValueError(f"{Sensing(self.sensing).name} controllers have actions of shape "
                             f"({states}, n, {ACTION_FIELDS}), got {actions.shape}")
        if lengths.shape != (states,) or lengths.min() < 1 or lengths.max() > actions.shape[1]:
            raise ValueError(f"lengths must be {states} values in 1..{actions.shape[1]}")
        used = np.arange(actions.shape[1])[None, :] < lengths[:, None]
        live = actions[used]
        if live.size and (np.abs(live[:, :2]).max() > 1 or live[:, 2].min() < 1):
            raise ValueError("an action's signs must be -1, 0 or 1 and its ticks at least 1")
        network = None
        if Sensing(self.sensing) is Sensing.RECURRENT:
            if self.network is None:
                raise ValueError("a recurrent controller has a network")
            network = check_network(self.network)
            period = int(actions[0, 0, 2])
            if not np.array_equal(actions, recurrent_arrays(1, period)[0][0]):
                raise ValueError("a recurrent controller's actions are the 9 motor settings in order, "
                                 "each held one control period")
        elif self.network is not None:
            raise ValueError(f"{Sensing(self.sensing).name} controllers have no network")
        actions.setflags(write=False)
        lengths.setflags(write=False)
        object.__setattr__(self, "sensing", Sensing(self.sensing))
        object.__setattr__(self, "actions", actions)
        object.__setattr__(self, "lengths", lengths)
        object.__setattr__(self, "network", network)

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, ReactiveController) and self.sensing == other.sensing
                and np.array_equal(self.actions, other.actions) and np.array_equal(self.lengths, other.lengths)
                and (self.network is None if other.network is None
                     else self.network is not None and np.array_equal(self.network, other.network)))

    def __hash__(self) -> int:
        network = b"" if self.network is None else self.network.tobytes()
        return hash((int(self.sensing), self.actions.tobytes(), self.lengths.tobytes(), network))

    def action(self, state: int, index: int) -> tuple[int, int, int]:
        """Action ``index`` of segment ``state``: ``(left, right, ticks)``."""
        left, right, ticks = self.actions[state, index]
        return int(left), int(right), int(ticks)

    @classmethod
    def policy(cls, table: np.ndarray, ticks: int) -> ReactiveController:
        """A reactive policy: ``table`` ``(20402,)`` action indices (0..8, :data:`MOTOR_SIGNS`) by
        :func:`state_of` ``(Sensing.READING, ...)``, each held ``ticks`` (the control period)."""
        actions, lengths = policy_arrays(np.asarray(table)[None], ticks)
        return cls(Sensing.READING, actions[0], lengths[0])

    @classmethod
    def recurrent(cls, network: np.ndarray, ticks: int) -> ReactiveController:
        """A recurrent network (its packed vector, :mod:`cga.controllers.recurrent`) deciding
        every ``ticks`` (the control period)."""
        actions, lengths = recurrent_arrays(1, ticks)
        return cls(Sensing.RECURRENT, actions[0], lengths[0], np.asarray(network))


def policy_arrays(tables: np.ndarray, ticks: int) -> tuple[np.ndarray, np.ndarray]:
    """Policy tables ``(n, 20402)`` of action indices (0..8) as the reactive evaluators
    take them: ``actions`` ``(n, 20402, 1, 3)`` and ``lengths`` ``(n, 20402)``, every
    action held ``ticks`` (10 ms each)."""
    tables = np.asarray(tables)
    states = STATES[Sensing.READING]
    if tables.ndim != 2 or tables.shape[1] != states or (tables.size and (tables.min() < 0 or tables.max() > 8)):
        raise ValueError(f"policy tables are (n, {states}) action indices 0..8, got shape {tables.shape}")
    return _held(tables, ticks), np.ones((len(tables), states), dtype=np.int16)


def _held(indices: np.ndarray, ticks: int) -> np.ndarray:
    """Action indices ``(n, k)`` (0..8) as actions ``(n, k, 1, 3)``, each held ``ticks``."""
    check_period(ticks)
    by_index = np.empty((len(MOTOR_SIGNS), ACTION_FIELDS), dtype=np.int16)
    by_index[:, :2] = MOTOR_SIGNS
    by_index[:, 2] = ticks
    # one gather: 8 times faster than filling the signs and the ticks apart (0.05 ms a table)
    return np.take(by_index, indices.astype(np.intp), axis=0).reshape(*indices.shape, 1, ACTION_FIELDS)


def recurrent_arrays(n: int, ticks: int) -> tuple[np.ndarray, np.ndarray]:
    """The reactive evaluators' ``actions`` ``(n, 9, 1, 3)`` and ``lengths`` ``(n, 9)`` of ``n``
    recurrent networks deciding every ``ticks``: state ``a`` is action ``a`` of
    :data:`MOTOR_SIGNS`, held ``ticks``."""
    states = len(MOTOR_SIGNS)
    return _held(np.tile(np.arange(states), (n, 1)), ticks), np.ones((n, states), dtype=np.int16)


#: A motor sign in a listing.
MOTOR_WORDS = {-1: "rev", 0: "off", 1: "fwd"}



def state_name(sensing: Sensing, state: int) -> str:
    """A sensor state in words (S1 is the left light sensor, S3 the right)."""
    if sensing is Sensing.NONE:
        return "always"
    if sensing is Sensing.RECURRENT:
        left, right = MOTOR_SIGNS[state]
        return f"the network picks A {MOTOR_WORDS[left]} C {MOTOR_WORDS[right]}"
    bumped = state % 2 if sensing is Sensing.READING else state // 2
    touch = "bumped" if bumped else "clear"
    if sensing is Sensing.BRIGHTER:
        return f"{touch}, {'S1 < S3 (right brighter)' if state % 2 else 'S1 >= S3'}"
    reading = state // 2
    return f"{touch}, S1 = {reading // LIGHT_LEVELS}, S3 = {reading % LIGHT_LEVELS}"


def listing_table(controller: ReactiveController) -> tuple[list[str], list[list[int]]]:
    """The controller as lines of text, and the line of each action (``table[row][col]``,
    see :func:`trace_position`): each state's segment, one action a line (``OUT_A OUT_C
    ticks``); a policy table as the share of readings of each of the 9 actions, clear
    and bumped."""
    lines = [f"# reactive controller: {controller.sensing.name.lower()} sensing, "
             f"{len(controller.lengths)} state{'s' if len(controller.lengths) > 1 else ''}"]
    table: list[list[int]] = []
    if controller.sensing is Sensing.RECURRENT:
        assert controller.network is not None
        lines[0] = "# reactive controller: a recurrent network (its state is the action it picks)"
        lines.append(f"# it decides every {int(controller.actions[0, 0, 2])} ticks, from S1/100, S3/100 and the "
                     "bumper; an output below -1/3 is rev, above 1/3 fwd, else off")
        lines += network_lines(controller.network)
        lines.append("actions:")
        table.append([])
        for left, right in MOTOR_SIGNS:
            table[-1].append(len(lines))
            lines.append(f"  A {MOTOR_WORDS[left]} C {MOTOR_WORDS[right]}")
        return lines, table
    if controller.sensing is Sensing.READING:
        signs = [tuple(int(v) for v in a[0, :2]) for a in controller.actions]
        lines.append(f"# every action is held {int(controller.actions[0, 0, 2])} ticks")
        for bumped in (0, 1):
            picked = signs[bumped::2]
            lines.append(f"{'bumped' if bumped else 'clear'}:")
            table.append([])
            for left, right in MOTOR_SIGNS:
                table[-1].append(len(lines))
                share = picked.count((left, right)) / len(picked)
                lines.append(f"  A {MOTOR_WORDS[left]} C {MOTOR_WORDS[right]}: {share:6.1%} of readings")
        return lines, table
    for state, length in enumerate(controller.lengths):
        lines.append(f"{state_name(controller.sensing, state)}:")
        table.append([])
        for index in range(int(length)):
            left, right, ticks = controller.action(state, index)
            table[-1].append(len(lines))
            lines.append(f"  A {MOTOR_WORDS[left]}  C {MOTOR_WORDS[right]}  {ticks:4d} ticks")
    return lines, table


def trace_position(controller: ReactiveController, state: int, index: int) -> tuple[int, int]:
    """Where action ``index`` of ``state`` is in :func:`listing_table`'s table: the
    state and index, or for a policy table, the bumper and the action's index."""
    if controller.sensing is Sensing.READING:
        left, right = (int(v) for v in controller.actions[state, 0, :2])
        return state % 2, action_index(left, right)
    if controller.sensing is Sensing.RECURRENT:
        return 0, state
    return state, index


def listing(controller: ReactiveController) -> str:
    """:func:`listing_table`'s lines as one text."""
    return "\n".join(listing_table(controller)[0]) + "\n"
