"""A small reactive neural network as data, and its tabulation (issue 12, "Methods" item 6).

The neuroevolution line the paper cites (Floreano and Mondada, §I) evolves the
weights of a network that maps the sensors to the motors.  Here:

* **Inputs** (3): ``S1 / 100``, ``S3 / 100`` (whole-percent light readings,
  §III.B, so 0..1) and the bumper (0 or 1).
* **Hidden layer**: ``hidden`` tanh units (default 4), each with a bias.
* **Outputs** (2): tanh units with biases, the first for the left motor (OUT_A),
  the second for the right (OUT_C).  An output below ``-1/3`` is reverse, above
  ``1/3`` forward, otherwise off: the three motor settings get equal thirds of
  tanh's range ``(-1, 1)``, so a network whose outputs are spread evenly picks
  each setting equally often, and a zero network (every weight 0, CMA-ES's
  start) is "off, off".
* **Weights**: a flat float64 vector of ``6 * hidden + 2`` values in this order:
  the input weights ``(hidden, 3)`` row by row, the hidden biases ``(hidden,)``,
  the output weights ``(2, hidden)`` row by row, the output biases ``(2,)``.

**Recurrent** (issue 24, :func:`recurrent_network`): the same network with each hidden
unit also reading every hidden unit's value of the previous decision (``hidden x
hidden`` more weights, after the others, row by row), run as a recurrent network of
:mod:`cga.controllers.recurrent` (each unit reads the previous decision's values, so a
reading reaches the motors one decision later): it can hold a value, "I was bumped".

The network reads whole-percent readings, so it has only 101 x 101 x 2 = 20,402
inputs; :func:`tabulate` evaluates it on all of them at once (NumPy, every
network of a batch together) and gives the policy table of
:mod:`cga.controllers.reactive` (``Sensing.READING``: state
``(S1 * 101 + S3) * 2 + bumped``, action index ``3 * (left + 1) + (right + 1)``
of :data:`cga.controllers.reactive.MOTOR_SIGNS`), which the compiled evaluator
runs as a table.  :func:`act` is the readable reference for one reading; the
tests prove the two equal on every state.

**Read at each decision** (issue 24, "the study in half the time"): a run visits a few
hundred of the 20,402 states, so the search's evaluations skip the table.
:func:`policy_networks` packs each network as a feed-forward network of
:mod:`cga.controllers.recurrent` (``plain-tanh`` units, ``plain-sum``: the table's own
additions in its order), which the kernel reads at a state's first visit and keeps.
Only the tanh differs: the table's is NumPy's, the kernel's the C library's, at most a
few ulp apart (about a third of values differ).  So an output within :data:`GUARD` of a
threshold (:func:`undecided`) is not decided there: the evaluation is redone from the
table, and every action, so every result, is the table's.  The guard holds where each
output's weights and bias add up to at most :data:`WEIGHT_BOUND` in absolute value (the
two outputs then differ by less than about 1.1e-15 x that bound); a network with larger
weights is run from its table.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from cga.controllers.reactive import LIGHT_LEVELS, STATES, Sensing, action_index, check_period
from cga.controllers.recurrent import INPUT_VALUES, OUTPUT_VALUES, pack

__all__ = ["INPUTS", "OUTPUTS", "THRESHOLD", "READINGS", "weight_count", "motor_sign", "actions_of", "act",
           "tabulate", "recurrent_weight_count", "recurrent_network", "recurrent_networks", "GUARD", "WEIGHT_BOUND", "undecided",
           "policy_networks",
           "action_index", "check_period"]  # the last two are cga.controllers.reactive's

#: Network inputs: S1 / 100, S3 / 100, bumper.
INPUTS = 3
#: Network outputs: the left motor (OUT_A), the right motor (OUT_C).
OUTPUTS = 2
#: An output below ``-THRESHOLD`` is reverse, above ``THRESHOLD`` forward, else off.
THRESHOLD = 1.0 / 3.0


def _readings() -> np.ndarray:
    state = np.arange(STATES[Sensing.READING])
    bumped = state % 2
    s3 = (state // 2) % LIGHT_LEVELS
    s1 = state // (2 * LIGHT_LEVELS)
    return np.stack([s1 / 100.0, s3 / 100.0, bumped.astype(np.float64)], axis=1)


#: The network's input for every sensor state, ``(20402, 3)`` float64, row ``state``:
#: ``(S1 / 100, S3 / 100, bumped)`` with ``state = (S1 * 101 + S3) * 2 + bumped``.
READINGS = _readings()
READINGS.setflags(write=False)


def weight_count(hidden: int) -> int:
    """Weights of a network with ``hidden`` hidden units: ``6 * hidden + 2``."""
    if hidden < 1:
        raise ValueError("a network has at least one hidden unit")
    return hidden * INPUTS + hidden + OUTPUTS * hidden + OUTPUTS


def motor_sign(output: float) -> int:
    """A motor's setting for one output: -1 reverse, 0 off, 1 forward."""
    if output < -THRESHOLD:
        return -1
    if output > THRESHOLD:
        return 1
    return 0


#: An output closer than this to -1/3 or 1/3 is not decided by the kernel's tanh (see the module's text).
GUARD = 1e-9
#: The largest sum of an output's absolute weights and bias for which :data:`GUARD` holds.
WEIGHT_BOUND = 1e4


def undecided(output: float) -> bool:
    """Whether ``output``, computed with the C library's tanh, is too near a threshold
    for its motor setting to be the table's (NumPy's tanh)."""
    return abs(output - THRESHOLD) < GUARD or abs(output + THRESHOLD) < GUARD


def actions_of(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Action indices (int8) of arrays of the two outputs, thresholded as :func:`motor_sign`."""
    def sign(out: np.ndarray) -> np.ndarray:
        return (out > THRESHOLD).astype(np.int8) - (out < -THRESHOLD).astype(np.int8)

    return action_index(sign(left), sign(right)).astype(np.int8)


def _split(weights: np.ndarray, hidden: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(w_in (..., hidden, 3), b_in (..., hidden), w_out (..., 2, hidden), b_out (..., 2))``."""
    a = hidden * INPUTS
    b = a + hidden
    c = b + OUTPUTS * hidden
    lead = weights.shape[:-1]
    return (weights[..., :a].reshape(*lead, hidden, INPUTS), weights[..., a:b],
            weights[..., b:c].reshape(*lead, OUTPUTS, hidden), weights[..., c:])


def _check(weights: np.ndarray, hidden: int) -> np.ndarray:
    weights = np.asarray(weights, dtype=np.float64)
    if weights.shape[-1:] != (weight_count(hidden),):
        raise ValueError(f"a network with {hidden} hidden units has {weight_count(hidden)} weights, "
                         f"got shape {weights.shape}")
    return weights


def _layer(inputs: list[Any], weights: np.ndarray, biases: np.ndarray) -> list[Any]:
    """A tanh layer: unit ``j`` is ``tanh(((0 + w[j, 0] x[0]) + w[j, 1] x[1] + ...) + b[j])``,
    summed in that order, for inputs that are numbers (one reading) or arrays (every reading)."""
    out = []
    for w, b in zip(weights, biases):
        z: Any = 0.0
        for x, wi in zip(inputs, w):
            z = z + wi * x
        out.append(np.tanh(z + b))
    return out


def act(weights: np.ndarray, hidden: int, s1: int, s3: int, bumped: bool) -> int:
    """The reference: the action index the network ``weights`` ``(6 * hidden + 2,)`` picks
    for one reading (``s1``, ``s3`` whole percent, the bumper)."""
    w_in, b_in, w_out, b_out = _split(_check(weights, hidden), hidden)
    x = [s1 / 100.0, s3 / 100.0, float(bool(bumped))]
    left, right = _layer(_layer(x, w_in, b_in), w_out, b_out)
    return action_index(motor_sign(float(left)), motor_sign(float(right)))


def tabulate(weights: np.ndarray, hidden: int) -> np.ndarray:
    """Policy tables of networks: ``weights`` ``(n, 6 * hidden + 2)`` float64 to
    ``(n, 20402)`` int8 action indices, every sensor state at once (one network at a
    time: its arrays stay in the cache, faster than the whole batch at once)."""
    weights = _check(weights, hidden)
    if weights.ndim != 2:
        raise ValueError(f"expected weights (n, {weight_count(hidden)}), got shape {weights.shape}")
    tables = np.empty((len(weights), READINGS.shape[0]), dtype=np.int8)
    x = list(READINGS.T)
    for n, (w_in, b_in, w_out, b_out) in enumerate(zip(*_split(weights, hidden))):
        left, right = _layer(_layer(x, w_in, b_in), w_out, b_out)
        tables[n] = actions_of(left, right)
    return tables


def recurrent_weight_count(hidden: int) -> int:
    """Weights of the recurrent network with ``hidden`` hidden units: ``6 * hidden + 2 + hidden ** 2``."""
    return weight_count(hidden) + hidden * hidden


def _evals(weights: np.ndarray, hidden: int) -> list[Any]:
    """The evaluated nodes (:func:`cga.controllers.recurrent.pack`'s form) of the network of
    ``weights``: with ``hidden ** 2`` recurrent weights after the others, :func:`recurrent_network`'s
    (``sum``); without, :func:`tabulate`'s as a feed-forward network (``plain-sum``: the table's
    own additions in its order)."""
    recurrent = weights.shape[-1] == recurrent_weight_count(hidden)
    w_in, b_in, w_out, b_out = _split(weights[:weight_count(hidden)], hidden)
    w_rec = weights[weight_count(hidden):].reshape(hidden, hidden) if recurrent else np.zeros((hidden, 0))
    units = [len(INPUT_VALUES) + len(OUTPUT_VALUES) + j for j in range(hidden)]
    aggregation = "sum" if recurrent else "plain-sum"
    evals = [(units[j], "plain-tanh", aggregation, float(b_in[j]), 1.0,
              [(i, float(w)) for i, w in zip(INPUT_VALUES, w_in[j])] + [(u, float(w)) for u, w in zip(units, w_rec[j])])
             for j in range(hidden)]
    evals += [(out, "plain-tanh", aggregation, float(b_out[o]), 1.0, [(u, float(w)) for u, w in zip(units, w_out[o])])
              for o, out in enumerate(OUTPUT_VALUES)]
    return evals


def recurrent_network(weights: np.ndarray, hidden: int) -> np.ndarray:
    """The recurrent network of ``weights`` ``(6 * hidden + 2 + hidden ** 2,)`` packed
    (:func:`cga.controllers.recurrent.pack`): values 0-2 the inputs, 3-4 the outputs, 5 on
    the hidden units; hidden unit ``j`` is ``tanh(bias + sum(w_in[j, i] x_i, then
    w_rec[j, k] h_k))`` and output ``o`` is ``tanh(bias + sum(w_out[o, k] h_k))``, every value
    on the right the previous decision's."""
    weights = np.asarray(weights, dtype=np.float64)
    if weights.shape != (recurrent_weight_count(hidden),):
        raise ValueError(f"a recurrent network with {hidden} hidden units has {recurrent_weight_count(hidden)} "
                         f"weights, got shape {weights.shape}")
    return pack(_evals(weights, hidden), len(INPUT_VALUES) + len(OUTPUT_VALUES) + hidden)


def recurrent_networks(weights: np.ndarray, hidden: int) -> np.ndarray:
    """:func:`recurrent_network` of each row of ``weights`` ``(n, 6 * hidden + 2 + hidden ** 2)``,
    ``(n, NETWORK_SIZE)``: one template, checked once, with each row's weights put in.

    Raises:
        ValueError: for the wrong shape, or a weight that is not finite.
    """
    weights = np.asarray(weights, dtype=np.float64)
    if weights.ndim != 2 or weights.shape[1] != recurrent_weight_count(hidden):
        raise ValueError(f"expected weights (n, {recurrent_weight_count(hidden)}), got shape {weights.shape}")
    if not np.isfinite(weights).all():
        raise ValueError("a packed network holds only finite values")
    template, where = _template(recurrent_weight_count(hidden), hidden)
    nets = np.tile(template, (len(weights), 1))
    nets[:, where] = weights
    return nets


@functools.lru_cache(maxsize=32)
def _template(count: int, hidden: int) -> tuple[np.ndarray, np.ndarray]:
    """The packed network of ``count`` weights for ``hidden`` units (:func:`_evals`), with
    every weight 0, and where each weight goes in it (found by packing marks no structural
    field can equal: the fields are counts and indices below NETWORK_SIZE)."""
    marks = 1e6 + np.arange(count)
    net = pack(_evals(marks, hidden), len(INPUT_VALUES) + len(OUTPUT_VALUES) + hidden)
    where = np.array([int(np.flatnonzero(net == m)[0]) for m in marks])
    template = net.copy()
    template[where] = 0.0
    template.setflags(write=False)
    where.setflags(write=False)
    return template, where


def policy_networks(weights: np.ndarray, hidden: int) -> tuple[np.ndarray, np.ndarray]:
    """Networks ``weights`` ``(n, 6 * hidden + 2)`` packed as feed-forward networks of
    :mod:`cga.controllers.recurrent` that compute :func:`tabulate`'s outputs but for the
    tanh: ``(n, NETWORK_SIZE)`` float64 (one template, checked once, with each network's
    weights put in), and whether each may be read at each decision: finite weights,
    each output's within :data:`WEIGHT_BOUND` (else its table runs)."""
    weights = _check(weights, hidden)
    if weights.ndim != 2:
        raise ValueError(f"expected weights (n, {weight_count(hidden)}), got shape {weights.shape}")
    template, where = _template(weight_count(hidden), hidden)
    nets = np.tile(template, (len(weights), 1))
    finite = np.isfinite(weights).all(axis=1)
    safe = np.where(finite[:, None], weights, 0.0)   # a non-finite network is packed as zeros, and not read
    nets[:, where] = safe
    _, _, w_out, b_out = _split(np.abs(safe), hidden)
    usable = finite & ((w_out.sum(axis=-1) + b_out) <= WEIGHT_BOUND).all(axis=-1)
    return nets, usable
