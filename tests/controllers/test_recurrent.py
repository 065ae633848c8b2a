"""A recurrent network as data: packing, checks, its step's memory, and its controller."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cga.controllers.reactive import MOTOR_SIGNS, STATES, ReactiveController, Sensing, listing_table, state_of
from cga.controllers.reactive_executor import NetworkStep, run_reactive
from cga.controllers.recurrent import (HEADER, NETWORK_SIZE, activate, check_network, check_networks,
                                       forward, forward_error, pack)
from cga.world.arena import load_layout
from cga.world.robot import RobotModel

#: A latch: hidden h (value 5) holds itself and is set by the bumper; the left motor is
#: forward while h is low and reverse once it is high; the right motor always forward.
LATCH = [(5, "tanh", "sum", -1.0, 1.0, [(5, 3.0), (2, 8.0)]),
         (3, "tanh", "sum", 0.5, 1.0, [(5, -2.0)]),
         (4, "identity", "sum", 1.0, 1.0, [])]


def test_a_network_with_a_loop_remembers_a_bump_that_a_reading_does_not_show() -> None:
    step = NetworkStep(pack(LATCH, 6))
    forward, spin = 3 * (1 + 1) + (1 + 1), 3 * (-1 + 1) + (1 + 1)
    readings = [(50, 50, False)] * 3 + [(50, 50, True)] + [(50, 50, False)] * 20
    picked = [step(*r) for r in readings]
    # the output reads the previous step's h, so the bump shows one decision later, and stays
    assert picked[:4] == [forward] * 4 and picked[5:] == [spin] * 19
    # the same reading, (50, 50, clear), gives two actions: no function of the reading does that
    assert picked[0] != picked[-1]


def test_a_step_reads_the_previous_values_and_leaves_this_steps_in_place() -> None:
    net = pack([(3, "identity", "sum", 0.0, 1.0, [(0, 1.0)]), (4, "identity", "sum", 0.0, 1.0, [(3, 1.0)])], 5)
    previous, current = np.zeros(5), np.zeros(5)
    assert activate(net, previous, current, 40, 0, False) == (0.4, 0.0)   # the right output saw last step's left
    assert activate(net, previous, current, 70, 0, False) == (0.7, 0.4)
    assert previous[3] == 0.7 and previous[:3].tolist() == [0.7, 0.0, 0.0]


def test_max_keeps_the_first_of_equals_and_an_output_nobody_drives_stays_off() -> None:
    net = pack([(3, "identity", "max", 0.0, 1.0, [(0, 1.0), (1, 1.0), (2, -1.0)])], 5)
    previous, current = np.zeros(5), np.zeros(5)
    assert activate(net, previous, current, 20, 90, True) == (0.9, 0.0)
    assert NetworkStep(net)(90, 20, False) == 3 * (1 + 1) + (0 + 1)      # left fwd, right off


def _packed(**change: float) -> np.ndarray:
    net = np.array(pack(LATCH, 6))
    for where, value in change.items():
        net[int(where[1:])] = value
    return net


@pytest.mark.parametrize(("net", "message"), [
    (np.zeros(10), "4096 values"),
    (_packed(i0=4), "header"),                         # fewer values than inputs and outputs
    (_packed(i1=2.5), "header"),
    (_packed(i3=1), "past the inputs"),                # a target that is an input
    (_packed(i9=5), "evaluated once"),                 # h evaluated twice
    (_packed(i4=9), "activations are ids"),
    (_packed(i5=4), "aggregations"),                   # no fifth aggregation (3 is plain-mean)
    (_packed(i6=3), "add up"),
    (_packed(i21=6), "source"),                        # a link from a value the network does not have
    (_packed(i4000=1.0), "past its last link"),
    (_packed(i7=np.inf), "finite"),
])
def test_bad_packed_networks_are_refused(net: np.ndarray, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        check_network(net)


def test_pack_refuses_what_the_step_does_not_compute_and_what_does_not_fit() -> None:
    with pytest.raises(ValueError, match="not sin / sum"):
        pack([(3, "sin", "sum", 0.0, 1.0, [])], 5)
    with pytest.raises(ValueError, match="more than 4096"):
        pack([(3, "tanh", "sum", 0.0, 1.0, [(0, 1.0)] * 2100)], 5)
    net = pack(LATCH, 6)
    assert net.shape == (NETWORK_SIZE,) and not net.flags.writeable
    assert net[:HEADER].tolist() == [6, 3, 3]


def test_a_recurrent_controller_is_the_nine_actions_and_its_network() -> None:
    net = pack(LATCH, 6)
    controller = ReactiveController.recurrent(net, 20)
    assert STATES[Sensing.RECURRENT] == len(MOTOR_SIGNS) == 9
    assert [controller.action(a, 0) for a in range(9)] == [(left, right, 20) for left, right in MOTOR_SIGNS]
    assert controller == ReactiveController.recurrent(np.array(net), 20)
    assert controller != ReactiveController.recurrent(_packed(i7=2.0), 20)
    assert controller != ReactiveController.recurrent(net, 10)
    with pytest.raises(ValueError, match="has a network"):
        ReactiveController(Sensing.RECURRENT, controller.actions, controller.lengths)
    with pytest.raises(ValueError, match="no network"):
        ReactiveController(Sensing.NONE, np.array([[[1, 1, 5]]]), [1], net)
    with pytest.raises(ValueError, match="9 motor settings"):
        ReactiveController(Sensing.RECURRENT, controller.actions[::-1], controller.lengths, net)
    with pytest.raises(ValueError, match="not a function of the reading"):
        state_of(Sensing.RECURRENT, 1, 2, False)


def test_the_listing_says_each_node_and_the_trace_finds_each_action() -> None:
    lines, table = listing_table(ReactiveController.recurrent(pack(LATCH, 6), 20))
    text = "\n".join(lines)
    assert "h1 = tanh(-1 + 1 * sum(3 * h1, 8 * bumper))" in text
    assert "left = tanh(0.5 + 1 * sum(-2 * h1))" in text and "right = identity(1 + 1 * sum())" in text
    assert len(table) == 1 and [lines[row] for row in table[0]][8] == "  A fwd C fwd"


def test_the_runner_decides_once_a_period_and_a_bump_turns_it_for_good() -> None:
    # Configuration 2 from its start: straight ahead until the bumper, then the latch spins it
    # (left reverse, right forward) on the spot for the rest of the run.
    controller = ReactiveController.recurrent(pack(LATCH, 6), 20)
    e, longer = (run_reactive(controller, load_layout(2), RobotModel(timer_ticks=t), record=True)
                 for t in (6000.0, 12000.0))
    assert e.contacts >= 1 and e.branches == longer.branches == 1
    assert (longer.x, longer.y) == (e.x, e.y) != load_layout(2).start[:2]
    assert e.heading_deg != longer.heading_deg
    # one decision a period: 20 ticks of Wait and the opcodes of sensing and acting
    assert 6000 / 30 < e.instructions < 6000 / 20 and abs(longer.instructions - 2 * e.instructions) <= 1


def test_forward_reads_the_values_of_this_step_and_plain_sum_adds_left_to_right() -> None:
    """A feed-forward read (issue 24): a node reads the nodes evaluated before it in the same
    step; ``plain-sum`` adds left to right from 0.0 and is never compensated, as the CMA-ES
    table adds (1e16 + 1 - 1e16 is 0.0 that way, 1.0 compensated)."""
    evals = [(5, "identity", "plain-sum", 2.0, 1.0, [(2, 1e16), (0, 100.0), (2, -1e16)]),   # bumper, S1, bumper
             (3, "identity", "sum", 0.0, 1.0, [(5, 1.0)]),
             (4, "identity", "plain-sum", 0.5, 1.0, [(1, 100.0)])]
    net = pack(evals, 6)
    values = np.zeros(6)
    assert forward(net, values, 1, 50, True) == (2.0, 50.5)   # 2 + ((1e16 + 1.0) - 1e16); 0.5 + 50.0
    assert activate(net, np.zeros(6), np.zeros(6), 1, 50, True) == (0.0, 50.5)   # node 3 read node 5's old 0.0


def test_a_batch_of_one_shape_is_checked_at_once_and_others_network_by_network() -> None:
    net = pack([(3, "tanh", "sum", 0.1, 1.0, [(0, 0.5)]), (4, "relu", "max", 0.0, 1.0, [(1, 1.0), (2, -1.0)])], 5)
    batch = np.tile(net, (3, 1))
    weight = HEADER + 6 * 2 + 1
    batch[1, weight] = -2.0                                      # other weights: the same shape
    assert np.array_equal(check_networks(batch), batch)
    other = batch.copy()
    other[2, weight] = np.inf
    with pytest.raises(ValueError, match="finite"):
        check_networks(other)
    assert check_networks(np.zeros((0, NETWORK_SIZE))).shape == (0, NETWORK_SIZE)
    # a batch of several shapes is checked network by network, and a bad one is still refused
    mixed = np.stack([batch[0], pack([(3, "identity", "sum", 0.0, 1.0, [])], 5)])
    assert np.array_equal(check_networks(mixed), mixed)
    mixed[1, 1] = 7.0                                            # evaluated nodes it does not hold
    with pytest.raises(ValueError):
        check_networks(mixed)
    other = batch.copy()
    other[2, HEADER + 6 * 2] = 9.0                               # another source, not a node: refused
    with pytest.raises(ValueError, match="source"):
        check_networks(other)


def test_the_error_bound_of_a_forward_read_grows_with_the_weights_and_refuses_a_read_out_of_order() -> None:
    """:func:`forward_error` (issue 24): a few ulp for a small network, an output nothing
    drives exact; along a chain it grows with the weights, past the guard; a node read
    before it is evaluated gets no bound at all."""
    small = pack([(5, "tanh", "plain-sum", 0.1, 1.0, [(0, 1.0), (1, -1.0)]),
                  (3, "tanh", "plain-sum", 0.0, 1.0, [(5, 1.0)])], 6)
    left, right = forward_error(small)
    assert 1e-16 < left < 1e-12 and right == 0.0

    def chain(weight: float) -> float:
        nodes = [(5, "identity", "plain-sum", 0.0, 1.0, [(0, 1.0)])]
        nodes += [(6 + k, "identity", "plain-sum", 0.0, 1.0, [(5 + k, weight)]) for k in range(3)]
        return forward_error(pack(nodes + [(3, "tanh", "plain-sum", 0.0, 1.0, [(8, 1.0)])], 9))[0]

    assert chain(1.0) < chain(10.0) < 1e-9 < chain(1e3)   # values of 1e9: beyond the guard
    later = pack([(3, "tanh", "plain-sum", 0.0, 1.0, [(5, 1.0)]), (5, "identity", "plain-sum", 0.0, 1.0, [(0, 1.0)])],
                 6)
    assert forward_error(later) == (math.inf, math.inf)
