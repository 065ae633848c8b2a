"""The reactive network as data: its tabulation equals the readable reference on every state; its
recurrent form is its equations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cga.controllers.network import (GUARD, READINGS, THRESHOLD, WEIGHT_BOUND, act, action_index, motor_sign,
                                     policy_networks, recurrent_network, recurrent_networks, recurrent_weight_count, tabulate,
                                     undecided,
                                     weight_count)
from cga.controllers.reactive_executor import NetworkStep
from cga.controllers.recurrent import activate, check_network, forward
from cga.controllers.reactive import MOTOR_SIGNS, STATES, Sensing, state_of


def test_the_readings_are_numbered_as_the_reactive_states() -> None:
    assert READINGS.shape == (STATES[Sensing.READING], 3)
    for s1, s3, bumped in ((0, 0, False), (100, 100, True), (3, 97, True), (55, 2, False)):
        assert tuple(READINGS[state_of(Sensing.READING, s1, s3, bumped)]) == (s1 / 100, s3 / 100, float(bumped))


def test_outputs_are_thresholded_at_a_third_and_actions_indexed_as_motor_signs() -> None:
    assert [motor_sign(v) for v in (-0.9, -THRESHOLD, 0.0, THRESHOLD, 0.34)] == [-1, 0, 0, 0, 1]
    assert all(MOTOR_SIGNS[action_index(left, right)] == (left, right) for left, right in MOTOR_SIGNS)
    assert weight_count(4) == 26 and weight_count(1) == 8


@pytest.mark.parametrize("hidden", [1, 4, 6])
def test_tabulation_equals_the_reference_on_every_state(hidden: int) -> None:
    rng = np.random.default_rng(hidden)
    weights = rng.normal(0.0, 2.0, (3, weight_count(hidden)))
    tables = tabulate(weights, hidden)
    assert tables.shape == (3, 20402) and tables.dtype == np.int8
    states = np.arange(20402)
    for n in range(3):
        reference = [act(weights[n], hidden, s // 202, (s // 2) % 101, s % 2) for s in states]
        assert np.array_equal(tables[n], reference)
    assert any(len(np.unique(t)) > 1 for t in tables)   # not a test of constant tables only


def test_a_known_network_turns_toward_the_brighter_side_and_the_zero_network_is_off() -> None:
    assert set(tabulate(np.zeros((1, 26)), 4)[0].tolist()) == {action_index(0, 0)}
    # One hidden unit h = tanh(10 (S1 - S3)); left = tanh(5 h), right = tanh(-5 h).
    w = np.array([10.0, -10.0, 0.0, 0.0, 5.0, -5.0, 0.0, 0.0])
    table = tabulate(w[None], 1)[0]
    assert table[state_of(Sensing.READING, 90, 10, False)] == action_index(1, -1)
    assert table[state_of(Sensing.READING, 10, 90, True)] == action_index(-1, 1)
    assert table[state_of(Sensing.READING, 50, 50, False)] == action_index(0, 0)


def test_weights_of_the_wrong_size_are_refused() -> None:
    with pytest.raises(ValueError, match="26 weights"):
        tabulate(np.zeros((2, 25)), 4)
    with pytest.raises(ValueError):
        tabulate(np.zeros(26), 4)
    with pytest.raises(ValueError):
        weight_count(0)


def _elman(weights: np.ndarray, hidden: int, readings: list[tuple[int, int, bool]]) -> list[tuple[float, float]]:
    """The recurrent network's outputs written out as equations: every unit from the previous
    decision's values, summed from 0 left to right (inputs, then hidden units), tanh."""
    import math

    w = weights.tolist()
    a, b, c = hidden * 3, hidden * 4, hidden * 6
    h, out, outputs = [0.0] * hidden, [0.0, 0.0], []
    for s1, s3, bumped in readings:
        x = [s1 / 100.0, s3 / 100.0, 1.0 if bumped else 0.0]
        new_h = []
        for j in range(hidden):
            z = 0.0
            for i in range(3):
                z = z + x[i] * w[3 * j + i]
            for k in range(hidden):
                z = z + h[k] * w[c + 2 + hidden * j + k]
            new_h.append(math.tanh(w[a + j] + z))
        out = []
        for o in range(2):
            z = 0.0
            for k in range(hidden):
                z = z + h[k] * w[b + hidden * o + k]
            out.append(math.tanh(w[c + o] + z))
        h = new_h
        outputs.append((out[0], out[1]))
    return outputs


@pytest.mark.parametrize("hidden", [1, 4])
def test_the_recurrent_network_is_its_equations_with_the_last_decisions_values(hidden: int) -> None:
    rng = np.random.default_rng(30 + hidden)
    weights = rng.normal(0.0, 2.0, recurrent_weight_count(hidden))
    readings = [(int(a), int(b), bool(p)) for a, b, p in zip(rng.integers(0, 101, 60), rng.integers(0, 101, 60),
                                                               rng.random(60) < 0.3)]
    net = recurrent_network(weights, hidden)
    previous, current = np.zeros(int(net[0])), np.zeros(int(net[0]))
    assert [activate(net, previous, current, *r) for r in readings] == _elman(weights, hidden, readings)
    assert recurrent_weight_count(4) == 42 and int(net[0]) == 5 + hidden
    with pytest.raises(ValueError, match=f"has {recurrent_weight_count(hidden)} weights"):
        recurrent_network(weights[:-1], hidden)


def test_a_self_loop_on_a_hidden_unit_holds_a_bump() -> None:
    # one hidden unit: set by the bumper, held by its own loop; the left motor follows it
    hidden = 1
    w = np.zeros(recurrent_weight_count(hidden))
    w[2], w[3], w[8] = 10.0, -2.0, 4.0          # bumper -> h, h's bias, h -> h
    w[4], w[6] = -3.0, 1.0                      # h -> left, left's bias
    w[7] = 2.0                                  # right's bias: always forward
    step = NetworkStep(recurrent_network(w, hidden))
    picked = [step(50, 50, bumped) for bumped in [False] * 3 + [True] + [False] * 10]
    assert picked[0] == action_index(1, 1) and picked[-1] == action_index(-1, 1)


@pytest.mark.parametrize("hidden", [1, 4])
def test_a_policy_network_read_forward_picks_the_tables_action_on_every_state(hidden: int) -> None:
    """What the kernel reads at each decision (issue 24): the packed feed-forward network
    of each weight vector picks its table's action on all 20,402 states, outside the guard
    (the tanh is the C library's, the table's NumPy's); and the two tanh do differ."""
    rng = np.random.default_rng(30 + hidden)
    weights = rng.normal(0.0, 3.0, (2, weight_count(hidden)))
    nets, usable = policy_networks(weights, hidden)
    assert usable.all() and nets.shape == (2, 4096)
    tables = tabulate(weights, hidden)
    guarded = 0
    for n in range(2):
        check_network(nets[n])
        values = np.zeros(5 + hidden)
        for state in range(20402):
            left, right = forward(nets[n], values, state // 202, (state // 2) % 101, bool(state % 2))
            if undecided(left) or undecided(right):
                guarded += 1
                continue
            assert action_index(motor_sign(left), motor_sign(right)) == tables[n, state], (n, state)
    assert guarded < 5
    z = np.linspace(-3.0, 3.0, 10_001)
    assert (np.tanh(z) != np.array([math.tanh(v) for v in z])).any()   # why the guard is there


def test_an_output_on_a_threshold_is_undecided_and_large_or_non_finite_weights_are_not_read() -> None:
    assert undecided(THRESHOLD) and undecided(-THRESHOLD + GUARD / 2) and not undecided(THRESHOLD + 2 * GUARD)
    weights = np.zeros((4, weight_count(4)))
    weights[1, 16] = WEIGHT_BOUND            # one output weight at the bound: still read
    weights[2, 16:20] = WEIGHT_BOUND / 2     # its weights add up past it: the table runs
    weights[3, 0] = np.nan
    _, usable = policy_networks(weights, 4)
    assert usable.tolist() == [True, True, False, False]
    with pytest.raises(ValueError):
        policy_networks(np.zeros((2, 25)), 4)


@pytest.mark.parametrize("hidden", [1, 4, 9])
def test_a_batch_of_recurrent_networks_packs_as_each_one_alone(hidden: int) -> None:
    """CMA-ES-recurrent's batches are packed from one template: the same vectors, bit for bit
    (a -0.0 weight included), as :func:`recurrent_network` of each row; non-finite refused."""
    rng = np.random.default_rng(50 + hidden)
    weights = rng.normal(0.0, 3.0, (20, recurrent_weight_count(hidden)))
    weights[3, 0], weights[4, -1] = -0.0, 1e300
    nets = recurrent_networks(weights, hidden)
    alone = np.stack([recurrent_network(w, hidden) for w in weights])
    assert nets.tobytes() == alone.tobytes()
    weights[5, 2] = np.inf
    with pytest.raises(ValueError, match="finite"):
        recurrent_networks(weights, hidden)
    with pytest.raises(ValueError):
        recurrent_networks(weights[:, 1:], hidden)
