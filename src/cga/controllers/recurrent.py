"""A recurrent network as data, and the one step that runs it (issue 24, "Fairer neural baselines").

A reactive policy (:mod:`cga.controllers.network`) is a function of the current
reading, so it can be tabulated; a network with recurrent links carries values from
one decision to the next, and so has memory: it can "back off for a second, then
turn", or keep which side a cue was on.  This is neat-python's
:class:`neat.nn.RecurrentNetwork` (``feed_forward = False``) as plain data, run one
decision at a time:

* **Values**: ``nodes`` float64 values, index 0-2 the inputs (``S1 / 100``,
  ``S3 / 100``, the bumper 0 or 1, as :mod:`cga.controllers.network`), 3 and 4 the
  outputs (the left motor, OUT_A; the right, OUT_C), then the hidden nodes.  All start
  at 0.0.
* **A step** (:func:`activate`): the inputs are set; each evaluated node, in order, is
  ``activation(bias + response * aggregation(value_i * weight_i))`` over its links,
  every ``value_i`` the one of the *previous* step (the library's two buffers); the two
  outputs are returned, and the runner thresholds them at -1/3 and 1/3
  (:func:`cga.controllers.network.motor_sign`) into one of the 9 actions
  (:data:`cga.controllers.reactive.MOTOR_SIGNS`).  A node no link reaches keeps 0.0.
* **Packed** into one float64 vector of :data:`NETWORK_SIZE` (the method's chromosome,
  fixed in size so that a batch is one array; integers are held exactly): a header
  ``(nodes, evaluated, links)``, then per evaluated node :data:`EVAL_FIELDS` values
  ``(target, activation, aggregation, links, bias, response)``, then per link ``(source,
  weight)``, node by node; the rest 0.0.  :func:`check_network` refuses anything else.

Activations (:data:`ACTIVATIONS`) and aggregations (:data:`AGGREGATIONS`) are
neat-python's (and the plain ``tanh`` of the CMA-ES network), written out so that the reference (this function, interpreted) and the
compiled kernel (the same source, compiled by :mod:`cga.scoring.fast.world`) compute
the same floats (Python floats in the reference, so an overflow to infinity is silent,
as in the kernel): both call the C library's ``tanh`` and ``exp``, as the library does
(``tests/controllers/test_recurrent.py`` holds them to the library's ``activate``).
``mean`` is not offered: the library's is :func:`statistics.mean`, exact in rationals.
"""

from __future__ import annotations

import math
import sys

import numpy as np

__all__ = ["NETWORK_SIZE", "HEADER", "EVAL_FIELDS", "INPUT_VALUES", "OUTPUT_VALUES", "ACTIVATIONS",
           "AGGREGATIONS", "COMPENSATED_SUM", "activate", "forward", "forward_error", "check_network", "check_networks", "pack", "network_lines"]

#: Floats in a packed network (32 kB): room for 200 evaluated nodes and 1,400 links.
NETWORK_SIZE = 4096
#: The header: values, evaluated nodes, links.
HEADER = 3
#: Fields of an evaluated node: target, activation, aggregation, links, bias, response.
EVAL_FIELDS = 6
#: The values of the inputs (S1 / 100, S3 / 100, bumper) and of the outputs (left, right).
INPUT_VALUES = (0, 1, 2)
OUTPUT_VALUES = (3, 4)
#: Activation ids, as neat-python names them (``tanh`` is its ``tanh(2.5 z)``), and
#: ``plain-tanh``, ``tanh(z)``: the CMA-ES network's units (:mod:`cga.controllers.network`).
ACTIVATIONS = ("tanh", "sigmoid", "relu", "identity", "plain-tanh")
#: Aggregation ids, as neat-python names them, and ``plain-sum``: left to right from 0.0,
#: never compensated, as the NumPy tables add (the CMA-ES network's, :mod:`cga.controllers.network`,
#: and feed-forward NEAT's, :func:`cga.methods.neat_method.tabulate_network`); ``plain-mean``:
#: that sum divided by the number of links (0.0 for none), as feed-forward NEAT's table's ``mean``.
AGGREGATIONS = ("sum", "max", "plain-sum", "plain-mean")
#: Python 3.12's ``sum()`` of floats is compensated (Neumaier); neat-python's ``sum`` aggregation is ``sum()``.
COMPENSATED_SUM = sys.version_info >= (3, 12)


def _clamp(z: float) -> float:
    """neat-python's ``max(-60.0, min(60.0, z))``, comparisons as Python's (a NaN gives 60.0)."""
    z = z if z < 60.0 else 60.0
    return z if z > -60.0 else -60.0


def _activation(kind: int, z: float) -> float:
    """Activation ``kind`` (:data:`ACTIVATIONS`) of ``z``, as neat-python computes it."""
    if kind == 0:
        return math.tanh(_clamp(2.5 * z))
    if kind == 1:
        return 1.0 / (1.0 + math.exp(-_clamp(5.0 * z)))
    if kind == 2:
        return z if z > 0.0 else 0.0
    if kind == 4:
        return math.tanh(z)
    return z


def _aggregate(kind: int, net: np.ndarray, first: int, links: int, values: np.ndarray) -> float:
    """Aggregation ``kind`` (:data:`AGGREGATIONS`) of ``values[source] * weight`` over the
    ``links`` links at ``net[first:]``: ``sum()`` from 0 left to right (compensated where
    Python's is; ``plain-sum`` and ``plain-mean`` never), or ``max()`` (the first of equals;
    0.0 for none); ``plain-mean`` divides the sum by ``links`` (0.0 for none)."""
    if kind == 1:
        best = 0.0
        for j in range(links):
            x = float(values[int(net[first + 2 * j])]) * float(net[first + 2 * j + 1])
            if j == 0 or x > best:
                best = x
        return best
    total = 0.0
    compensation = 0.0
    for j in range(links):
        x = float(values[int(net[first + 2 * j])]) * float(net[first + 2 * j + 1])
        t = total + x
        if COMPENSATED_SUM and kind == 0:
            if abs(total) >= abs(x):
                compensation += (total - t) + x
            else:
                compensation += (x - t) + total
        total = t
    if COMPENSATED_SUM and kind == 0 and compensation != 0.0 and math.isfinite(compensation):
        total += compensation
    if kind == 3 and links > 0:
        return total / links
    return total


def _evaluate(net: np.ndarray, source: np.ndarray, target: np.ndarray, s1: int, s3: int, bumped: bool) -> None:
    """Set the inputs in ``source``, then each evaluated node in order into ``target``
    from the values in ``source`` (the same array for a feed-forward read)."""
    source[0] = s1 / 100.0
    source[1] = s3 / 100.0
    source[2] = 1.0 if bumped else 0.0
    evaluated = int(net[1])
    row = HEADER
    link = HEADER + EVAL_FIELDS * evaluated
    for _ in range(evaluated):
        links = int(net[row + 3])
        s = _aggregate(int(net[row + 2]), net, link, links, source)
        target[int(net[row])] = _activation(int(net[row + 1]), float(net[row + 4]) + float(net[row + 5]) * s)
        row += EVAL_FIELDS
        link += 2 * links


def activate(net: np.ndarray, previous: np.ndarray, current: np.ndarray, s1: int, s3: int,
             bumped: bool) -> tuple[float, float]:
    """One step of the packed network ``net`` on a reading (``s1``, ``s3`` whole percent,
    the bumper): its two outputs (the left motor's, the right's).

    ``previous`` holds the values of the last step (zeros before the first) and
    ``current`` receives this step's; both ``(nodes,)`` float64, and afterwards
    ``previous`` holds this step's too, ready for the next."""
    _evaluate(net, previous, current, s1, s3, bumped)
    evaluated = int(net[1])
    row = HEADER
    for _ in range(evaluated):
        target = int(net[row])
        previous[target] = current[target]
        row += EVAL_FIELDS
    return float(current[OUTPUT_VALUES[0]]), float(current[OUTPUT_VALUES[1]])


def forward(net: np.ndarray, values: np.ndarray, s1: int, s3: int, bumped: bool) -> tuple[float, float]:
    """The packed network ``net`` read as a feed-forward one (neat-python's
    :class:`neat.nn.FeedForwardNetwork`): the inputs set, then each evaluated node in
    order from the values as they are *now* (a node reads the nodes evaluated before it);
    its two outputs.  ``values`` ``(nodes,)`` float64 is the work space (a node not
    evaluated keeps what it holds: 0.0 from a zeroed buffer)."""
    _evaluate(net, values, values, s1, s3, bumped)
    return float(values[OUTPUT_VALUES[0]]), float(values[OUTPUT_VALUES[1]])


#: The unit roundoff of float64: a correctly rounded operation is off by at most this fraction.
_U = 2.0 ** -53
#: How far a ``tanh`` may be from the true value, absolutely (its values lie in -1..1): 32
#: units in the last place of 1.0, several times what the C library's and NumPy's are documented
#: and measured to stray (at most 3 ulp apart, issue 24).
_TANH_ERROR = 32 * 2.0 ** -52
#: How far an ``exp`` may be from the true value, relatively: 32 units in the last place.
_EXP_ERROR = 64 * _U


def _activation_error(kind: int, error: float, bound: float) -> tuple[float, float]:
    """Activation ``kind``'s output error and magnitude bounds from its input's (``error``
    apart at most, each at most ``bound`` in size), every operation as :func:`_activation`
    computes it, the ``tanh`` and ``exp`` of each side any within :data:`_TANH_ERROR` and
    :data:`_EXP_ERROR` of the truth."""
    if kind in (0, 4):   # tanh(fl(k z)); tanh is 1-Lipschitz
        k = 2.5 if kind == 0 else 1.0
        return k * error + 2.0 * _U * k * bound + 2.0 * _TANH_ERROR, 1.0
    if kind == 1:        # 1 / (1 + exp(-fl(5 z))): each side's result is the true one's times
        # (1 + eta), |eta| <= the exp's error, the addition's and the division's
        eta = (_EXP_ERROR + 2.0 * _U) * (1.0 + 1e-6)
        return 0.25 * (5.0 * error + 2.0 * _U * 5.0 * bound) + 2.0 * eta, 1.0
    return error, bound  # relu and identity: 1-Lipschitz and exact


def forward_error(net: np.ndarray) -> tuple[float, float]:
    """Bounds on how far each output of :func:`forward` (the left's, the right's) may lie from
    the same network computed with other ``tanh`` and ``exp`` functions (NumPy's, in a table
    such as :func:`cga.methods.neat_method.tabulate_network`), the same operations otherwise,
    on any reading: a forward error analysis in float64 (each operation off by at most
    :data:`_U`, relatively), node by node, from each node's value bound and error bound (the
    inputs exact, at most 1).  ``inf`` (or NaN) where the values may overflow, and for a
    network that reads a node before evaluating it (not feed-forward in its order: with a
    buffer kept from reading to reading, :func:`forward` reads the last reading's value there).

    A sum of ``n`` terms computed from 0.0 left to right is within ``gamma_n = n u / (1 - n u)``
    of its exact sum times the sum of the terms' sizes (Higham, *Accuracy and Stability of
    Numerical Algorithms*, 2nd ed., eq. 4.4); the compensated ``sum`` is closer.  So two
    such sums of terms ``p`` and ``p'`` differ by at most ``sum |p - p'| + 2 gamma_n sum |p|``.
    """
    net = check_network(net)
    nodes, evaluated = int(net[0]), int(net[1])
    error = [0.0] * nodes
    bound = [1.0] * len(INPUT_VALUES) + [0.0] * (nodes - len(INPUT_VALUES))
    row, link = HEADER, HEADER + EVAL_FIELDS * evaluated
    pending = {int(t) for t in net[HEADER:link:EVAL_FIELDS]}   # nodes not evaluated yet
    for _ in range(evaluated):
        target, activation, aggregation, links = (int(v) for v in net[row:row + 4])
        if any(int(net[link + 2 * j]) in pending for j in range(links)):
            return math.inf, math.inf   # a node read before it is evaluated: forward() reads the last reading's
        pending.discard(target)
        bias, response = abs(float(net[row + 4])), abs(float(net[row + 5]))
        sizes = [abs(float(net[link + 2 * j + 1])) * bound[int(net[link + 2 * j])] for j in range(links)]
        apart = [abs(float(net[link + 2 * j + 1])) * error[int(net[link + 2 * j])] + 2.0 * _U * sizes[j]
                 for j in range(links)]
        if aggregation == 1:         # max: 1-Lipschitz in the largest difference
            s_error = max(apart, default=0.0)
            s_bound = (1.0 + _U) * max(sizes, default=0.0)
        else:
            gamma = links * _U / (1.0 - links * _U)
            s_error = sum(apart) + 2.0 * gamma * (1.0 + _U) * sum(sizes)
            s_bound = (1.0 + gamma) * (1.0 + _U) * sum(sizes)
            if aggregation == 3 and links > 0:   # the sum / links
                s_error, s_bound = (s_error + 2.0 * _U * s_bound) / links, (1.0 + _U) * s_bound / links
        q_error = response * s_error + 2.0 * _U * response * s_bound      # fl(response * s)
        q_bound = (1.0 + _U) * response * s_bound
        z_bound = (1.0 + _U) * (bias + q_bound)                          # fl(bias + q)
        z_error = q_error + 2.0 * _U * z_bound
        error[target], bound[target] = _activation_error(activation, z_error, z_bound)
        row += EVAL_FIELDS
        link += 2 * links
    return error[OUTPUT_VALUES[0]], error[OUTPUT_VALUES[1]]


def _whole(value: float, low: int, high: int) -> bool:
    """Whether a finite Python float is a whole number in ``low..high``."""
    return value == int(value) and low <= value <= high


def check_network(net: np.ndarray) -> np.ndarray:
    """``net`` as a read-only float64 vector of :data:`NETWORK_SIZE`, after checking that it
    is a packed network: whole counts that fit, every target a node past the inputs
    and evaluated once, every source a node, known activations and aggregations, finite
    weights, biases and responses, and zeros past the last link.  The evaluators check
    every network of every batch (the kernel trusts its indices), so the fields are read
    once as Python floats (about 30 us a network).

    Raises:
        ValueError: naming what is wrong.
    """
    net = np.array(net, dtype=np.float64)
    if net.shape != (NETWORK_SIZE,):
        raise ValueError(f"a packed network has {NETWORK_SIZE} values, got shape {net.shape}")
    if not np.isfinite(net).all():
        raise ValueError("a packed network holds only finite values")
    nodes, evaluated, links = net[:HEADER].tolist()
    if not _whole(nodes, 5, NETWORK_SIZE) or not _whole(evaluated, 0, NETWORK_SIZE) \
            or not _whole(links, 0, NETWORK_SIZE):
        raise ValueError("a packed network's header is its whole numbers of values (at least 5), "
                         "evaluated nodes and links")
    first_link = HEADER + EVAL_FIELDS * int(evaluated)
    end = first_link + 2 * int(links)
    if end > NETWORK_SIZE:
        raise ValueError(f"the network needs {end} values, more than {NETWORK_SIZE}")
    fields = net[HEADER:first_link].tolist()
    targets, activations, aggregations, counts = (fields[k::EVAL_FIELDS] for k in range(4))
    top = int(nodes) - 1
    if not all(_whole(t, len(INPUT_VALUES), top) for t in targets) or len(set(targets)) != len(targets):
        raise ValueError("every evaluated node is a node past the inputs, evaluated once")
    if not all(_whole(a, 0, len(ACTIVATIONS) - 1) for a in activations) \
            or not all(_whole(a, 0, len(AGGREGATIONS) - 1) for a in aggregations):
        raise ValueError(f"activations are ids 0..{len(ACTIVATIONS) - 1} ({', '.join(ACTIVATIONS)}), "
                         f"aggregations 0..{len(AGGREGATIONS) - 1} ({', '.join(AGGREGATIONS)})")
    if not all(_whole(n, 0, NETWORK_SIZE) for n in counts) or int(sum(counts)) != int(links):
        raise ValueError("the evaluated nodes' link counts must add up to the header's links")
    if not all(_whole(source, 0, top) for source in net[first_link:end:2].tolist()):
        raise ValueError("every link's source is a node of the network")
    if net[end:].any():
        raise ValueError("a packed network is 0.0 past its last link")
    net.setflags(write=False)
    return net


def _one_shape(nets: np.ndarray, first: np.ndarray) -> tuple[bool, np.ndarray]:
    """Whether every row of ``nets`` has the checked network ``first``'s shape (its fields but
    the biases, responses and link weights, and 0.0 past its last link); and the biases,
    responses and weights of every row, to be checked finite."""
    evaluated, links = int(first[1]), int(first[2])
    end = HEADER + EVAL_FIELDS * evaluated + 2 * links
    floats = np.zeros(end, dtype=bool)
    rows = HEADER + EVAL_FIELDS * np.arange(evaluated)
    floats[rows + 4] = floats[rows + 5] = True
    floats[HEADER + EVAL_FIELDS * evaluated + 1 + 2 * np.arange(links)] = True
    head = nets[:, :end]
    same = bool((head[:, ~floats] == first[:end][~floats]).all()) and not nets[:, end:].any()
    return same, head[:, floats]


def check_networks(nets: np.ndarray) -> np.ndarray:
    """A batch ``(n, NETWORK_SIZE)`` of packed networks, each checked as :func:`check_network`
    checks it: at once where they all have the first one's shape (CMA-ES's), else one by one
    (NEAT's)."""
    nets = np.ascontiguousarray(nets, dtype=np.float64)
    if nets.ndim == 2 and nets.shape[1] == NETWORK_SIZE:
        if not len(nets):
            return nets
        same, values = _one_shape(nets, check_network(nets[0]))
        if same:
            if not np.isfinite(values).all():
                raise ValueError("a packed network holds only finite values")
            return nets
    return np.ascontiguousarray([check_network(n) for n in nets], dtype=np.float64)


def pack(evals: list[tuple[int, str, str, float, float, list[tuple[int, float]]]], nodes: int) -> np.ndarray:
    """A packed network of ``nodes`` values from its evaluated nodes in order, each
    ``(target, activation, aggregation, bias, response, [(source, weight), ...])`` with
    value indices (:data:`INPUT_VALUES`, :data:`OUTPUT_VALUES`, then hidden) and names
    of :data:`ACTIVATIONS` and :data:`AGGREGATIONS`.

    Raises:
        ValueError: for a name not offered, or a network that does not fit.
    """
    for _, activation, aggregation, *_ in evals:
        if activation not in ACTIVATIONS or aggregation not in AGGREGATIONS:
            raise ValueError(f"a recurrent network's nodes use activations {', '.join(ACTIVATIONS)} and "
                             f"aggregations {', '.join(AGGREGATIONS)}, not {activation} / {aggregation}")
    links = sum(len(e[5]) for e in evals)
    end = HEADER + EVAL_FIELDS * len(evals) + 2 * links
    if end > NETWORK_SIZE:
        raise ValueError(f"a network of {len(evals)} evaluated nodes and {links} links needs {end} values, "
                         f"more than {NETWORK_SIZE}")
    net = np.zeros(NETWORK_SIZE)
    net[:HEADER] = nodes, len(evals), links
    row, link = HEADER, HEADER + EVAL_FIELDS * len(evals)
    for target, activation, aggregation, bias, response, inputs in evals:
        net[row:row + EVAL_FIELDS] = (target, ACTIVATIONS.index(activation), AGGREGATIONS.index(aggregation),
                                      len(inputs), bias, response)
        row += EVAL_FIELDS
        for source, weight in inputs:
            net[link:link + 2] = source, weight
            link += 2
    return check_network(net)


_VALUE_NAMES = ("S1/100", "S3/100", "bumper", "left", "right")


def _value_name(index: int) -> str:
    return _VALUE_NAMES[index] if index < len(_VALUE_NAMES) else f"h{index - len(_VALUE_NAMES) + 1}"


def network_lines(net: np.ndarray) -> list[str]:
    """The packed network in words, one line per evaluated node:
    ``left = tanh(0.5 + 1 * sum(1.2 * S1/100, -0.3 * left))``; a value on the right is the
    previous step's."""
    net = check_network(net)
    evaluated = int(net[1])
    lines = [f"# {int(net[0])} values ({int(net[0]) - 5} hidden), {evaluated} evaluated, {int(net[2])} links; "
             "each value on the right is the previous step's"]
    row, link = HEADER, HEADER + EVAL_FIELDS * evaluated
    for _ in range(evaluated):
        target, activation, aggregation, links, bias, response = net[row:row + EVAL_FIELDS]
        terms = ", ".join(f"{net[link + 2 * j + 1]:.4g} * {_value_name(int(net[link + 2 * j]))}"
                          for j in range(int(links)))
        lines.append(f"{_value_name(int(target))} = {ACTIVATIONS[int(activation)]}({bias:.4g} + {response:.4g} * "
                     f"{AGGREGATIONS[int(aggregation)]}({terms}))")
        row += EVAL_FIELDS
        link += 2 * int(links)
    return lines
